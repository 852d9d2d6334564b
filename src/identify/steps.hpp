#pragma once
// The steps of identify_free_decay (include/scanbound/identify.hpp), one file each in src/identify/;
// internal, not installed. In the order the pipeline (identify_free_decay.cpp) runs them:
//   decay_model.cpp           the decay model: its scaled form, normal equations, evaluation
//   recording.cpp             1. the recording: checked, outliers replaced, scaled, clipped samples weighted 0
//   starting_frequencies.cpp  2. starting frequencies: spectrogram of the first differences, agitated frame
//   segment.cpp               3. segment location: release and noise end from the band envelope
//   fit.cpp                   4. fit and refinement: the paper's starting values, Levenberg-Marquardt,
//                                release walked back and noise end moved, refit
//   classify.cpp              5. statistics and classification: covariance, estimates, description, status
#include <Eigen/Core>
#include <complex>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "scanbound/identify.hpp"

namespace scanbound::detail::identify {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// ---------------------------------------------------------------------------------------------
// The decay model (decay_model.cpp)

// The recording in scaled units: y_i = (z_i - z_ref) / S, weight 0 for clipped samples and outliers.
struct Data {
  std::vector<double> y;
  std::vector<double> w;
  double dt = 0;
  std::size_t n() const { return y.size(); }
};

// Model over a window [i0, i1) with tau = (i - i0) dt / T in [0, 1):
//   m(tau) = e^{-s tau} (a cos(w tau) + b sin(w tau)) + c0 + c1 tau,   x = [a, b, s, w, c0, c1]
// (s = sigma T, w = omega T, c1 = drift T: all O(1) on the window, which keeps J^T J well scaled).
// Its Jacobian rows are
//   [e cos, e sin, -tau e (a cos + b sin), tau e (b cos - a sin), 1, tau],  e = e^{-s tau}.
// e^{(-s + i w) tau} comes from a complex recurrence, re-synchronised every 256 samples.
struct Normal {
  Mat6 N = Mat6::Zero();  // J^T W J
  Vec6 g = Vec6::Zero();  // J^T W f, f = model - data
  double ff = 0;          // f^T W f
  double m = 0;           // sum of weights (samples used)
};

// Calls visit(i, tau, e cos, e sin, oscillation, model) for every sample of [i0, i1).
template <class Visit>
void sweep_model(const Data& d, std::size_t i0, std::size_t i1, double T, const Vec6& x, Visit&& visit) {
  const double a = x[0], b = x[1], s = x[2], w = x[3], c0 = x[4], c1 = x[5];
  const double dtau = d.dt / T;
  const std::complex<double> rho = std::exp(std::complex<double>(-s * dtau, w * dtau));
  std::complex<double> u;
  for (std::size_t i = i0; i < i1; ++i) {
    const double tau = static_cast<double>(i - i0) * dtau;
    if (((i - i0) & 255) == 0) u = std::exp(std::complex<double>(-s * tau, w * tau));
    const double ec = u.real(), es = u.imag();
    const double osc = a * ec + b * es;
    visit(i, tau, ec, es, osc, osc + c0 + c1 * tau);
    u *= rho;
  }
}

// The normal equations of the model x over [i0, i1) (window length T [s]).
Normal accumulate(const Data& d, std::size_t i0, std::size_t i1, double T, const Vec6& x);

// Upper-triangular R with R^T R = N, via the Jacobi-scaled Cholesky factor (a tiny ridge if N is
// numerically singular). Returns false if N is unusable.
bool cholesky_upper(const Mat6& N, Mat6& R, Vec6& dscale);

// The covariance C = s2 N^{-1} of the parameters from the normal matrix N; `fallback` when N cannot
// be factored.
Mat6 covariance(const Mat6& N, double s2, const Mat6& fallback);

// Physical parameters with time origin t_s (index i_s): z = S y + z_ref with
// y = e^{-sigma (t - t_s)} (a cos omega (t - t_s) + b sin omega (t - t_s)) + c0 + c1 (t - t_s).
struct Params {
  double a = 0, b = 0, sigma = 0, omega = 0, c0 = 0, c1 = 0;  // scaled units; sigma, omega [1/s]; c1 [1/s]
};

Vec6 to_x(const Params& p, double T);
Params from_x(const Vec6& x, double T);
// The same model with its origin moved by delta [s].
Params shift_origin(const Params& p, double delta);
// y at tau_s [s] after the origin.
double eval_model(const Params& p, double tau_s);

// The q-quantile of v (nearest rank below, NaN for an empty v).
double percentile(std::vector<double> v, double q);

// ---------------------------------------------------------------------------------------------
// Step 1: the recording (recording.cpp)

struct Recording {
  Data d;                              // scaled samples and weights
  std::size_t n = 0;                   // samples
  double dt = 0;                       // [s]
  double fs = 0;                       // 1 / dt [Hz]
  double t0 = 0;                       // time of the first sample [s]
  double zref = 0;                     // z of y = 0: the median [m]
  double S = 0;                        // z per unit of y: max |z - z_ref| [m]
  double clip_lo = 0, clip_hi = 0;     // the record's extreme values (where clipping sits) [m]
  std::vector<std::size_t> outliers;   // indices of the outlier samples
  double first_outlier_m = kNaN;       // the recorded value of the first outlier [m]
  double time_of(double i) const { return t0 + i * dt; }
};

// InputError for a recording that cannot be analysed (too short, not finite, flat).
Recording prepare_recording(const UniformSignal& rec);

// ---------------------------------------------------------------------------------------------
// Step 2: starting frequencies (starting_frequencies.cpp)

struct StartingFrequencies {
  double scored = kNaN;    // f1: the spectrogram's best-scored frame and bin [Hz]
  double raw = kNaN;       // the spectrogram's raw maximum [Hz]
  double agitated = kNaN;  // the spectrum of the frame whose first differences vary most [Hz]
};

StartingFrequencies starting_frequencies(const Recording& r);

// ---------------------------------------------------------------------------------------------
// Step 3: segment location (segment.cpp)

// The decay window as the envelope places it (or the options give it), before any fit.
struct SegmentGuess {
  std::vector<double> env;   // envelope of the band-passed analytic signal (scaled units)
  double e_floor = 0;        // its 10th percentile: the noise floor
  double cycle = 0;          // samples per cycle of the starting frequency
  std::size_t cyc = 0;       // ceil(cycle)
  std::size_t i_s = 0;       // first sample of the fit
  std::size_t i_end = 0;     // one past its last sample
};

// InputError if the given release or end lies outside the recording.
SegmentGuess locate_segment(const Recording& r, const IdentifyOptions& opt, double f1);

// ---------------------------------------------------------------------------------------------
// Step 4: fit and refinement (fit.cpp)

// The paper's method, kept as the starting point.
struct StartValues {
  double fft_frequency_hz = kNaN;         // interpolated FFT peak of the decay [Hz]
  double envelope_decay_rate_1_s = kNaN;  // log-envelope fit, NaN if it gave no positive rate [1/s]
  double envelope_damping_ratio = kNaN;   // from the two above [1]
  double sigma0 = kNaN;                   // the decay rate the fit starts from [1/s]
  double omega0 = kNaN;                   // the damped angular frequency it starts from [rad/s]
};

StartValues starting_values(const Recording& r, const SegmentGuess& g, double f1);

struct FitOutcome {
  Params p;
  int iterations = 0;
  bool ok = false;
};

// The fitted decay with its settled window.
struct Refinement {
  FitOutcome fit;                  // the last fit (p with origin at i_s)
  std::size_t i_s = 0, i_end = 0;  // the fitted window [i_s, i_end)
  int iterations = 0;              // LM iterations of all fits
  bool settled = false;            // the start is settled (given, or found by the walk back)
  bool release_in_record = false;  // the walk back stopped at a sample that does not fit (contact)
  bool release_clipped = false;    // ... at a clipped sample
  bool ends_in_noise = false;      // the model sinks into the noise before the record's end
  double release_time_s = kNaN;    // the release (given, or the model's stationary point) [s]
};

Refinement fit_and_refine(const Recording& r, const IdentifyOptions& opt, const SegmentGuess& g, const StartValues& sv);

// ---------------------------------------------------------------------------------------------
// Step 5: statistics and classification (classify.cpp)

// The one result without an estimate (saturated, no_oscillation exits): status, message, what was
// found, and the diagnostics the exit has.
IdentifyResult result_without_estimate(IdentifyStatus status, std::string message, const DecaySegment& segment,
                                       double sample_rate_hz, int iterations, double fft_frequency_hz = kNaN,
                                       double detection_statistic = kNaN);

// The segment's fields from the refined window (description still empty).
DecaySegment decay_segment(const Recording& r, const IdentifyOptions& opt, const Refinement& fit);

// Whether too much of the window is clipped to fit it (starting frequency f1 [Hz]), and that exit.
bool saturated(const Recording& r, const DecaySegment& seg, double f1);
IdentifyResult saturated_result(const Recording& r, const DecaySegment& seg, int iterations);

// Estimates, uncertainties, residual and detection statistic of the fit p on [i_s, i_end) into res.
void decay_statistics(const Recording& r, const Params& p, std::size_t i_s, std::size_t i_end, IdentifyResult& res);

// One sentence: what was found (release, window, clipped samples, outliers).
std::string describe_segment(const Recording& r, const IdentifyOptions& opt, const Refinement& fit,
                             const IdentifyResult& res);

// Status and message of an estimate (res filled by decay_statistics); a no_oscillation outcome comes
// back as a result without an estimate.
IdentifyResult classify(const Recording& r, const IdentifyOptions& opt, const Refinement& fit, IdentifyResult res);

}  // namespace scanbound::detail::identify
