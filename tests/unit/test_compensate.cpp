// Dynamic compensation (docs/compensation.md) against independent references:
// - tests/reference/compensation_reference.py (scipy.signal.lsim simulation, numpy FFT compensation)
//   wrote the noisy record compensation_scan.csv and the values compensation_expected.json;
// - closed forms (the steady sine response, a known noise level).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <vector>

#include "scanbound/compensate.hpp"
#include "scanbound/deviation.hpp"
#include "scanbound/io.hpp"
#include "scanbound/probe.hpp"
#include "support.hpp"

namespace {
using namespace scanbound;

struct Scan {
  UniformSignal y;
  std::vector<double> z;
};

Scan reference_scan() {
  const CsvTable tab = read_csv(test::source_path("tests/reference/compensation_scan.csv"));
  const std::string o = "compensation_scan.csv";
  Scan s;
  s.y = make_uniform_signal(to_si(tab.column("t", o), Quantity::time, o),
                            to_si(tab.column("z_indicated", o), Quantity::length, o));
  s.z = to_si(tab.column("z_true", o), Quantity::length, o);
  return s;
}

nlohmann::json expected() {
  std::ifstream f(test::source_path("tests/reference/compensation_expected.json"));
  return nlohmann::json::parse(f);
}

double max_abs_interior(const std::vector<double>& a, const std::vector<double>& b, std::size_t edge) {
  double m = 0;
  for (std::size_t j = edge; j + edge < a.size(); ++j) m = std::max(m, std::abs(a[j] - b[j]));
  return m;
}

Probe perturbed(double fn_factor, double xi_factor) {
  Probe p = builtin_probe("paper-table1");
  p.natural_frequency_rad_s *= fn_factor;
  p.damping_ratio *= xi_factor;
  return p;
}

TEST(Compensate, TargetVelocityIsFiveTimesTheOneMicrometreVelocity) {
  // The scenario's velocity: 5x the allowable velocity of the form measure at 1 um, which SciPy's brentq
  // found on A|H(jw) - 1| independently.
  const auto e = expected();
  const AllowableVelocity v = allowable_velocity(builtin_probe("paper-table1"), DeviationMeasure::form, 40e-6, 2e-3, 1e-6);
  EXPECT_NEAR(v.velocity_m_s, e["allowable_velocity_m_s"].get<double>(), 1e-9 * v.velocity_m_s);
}

TEST(Compensate, WienerMeetsFiftyTimesOnTheNominalModel) {
  const Scan s = reference_scan();
  const auto e = expected()["nominal"];
  const CompensationResult r = compensate(builtin_probe("paper-table1"), s.y);
  EXPECT_EQ(r.status, CompensationStatus::ok) << r.message;
  EXPECT_NEAR(r.noise_rms_m, e["noise_rms_m"].get<double>(), 1e-6 * r.noise_rms_m);
  EXPECT_NEAR(r.noise_rms_m, 20e-9, 2e-9);  // the noise the script added
  EXPECT_NEAR(r.signal_band_hz, e["signal_band_hz"].get<double>(), 1e-9 * r.signal_band_hz);
  EXPECT_NEAR(r.lambda, e["lambda"].get<double>(), 1e-6 * r.lambda);
  EXPECT_EQ(r.edge_samples, e["edge_samples"].get<std::size_t>());
  const double unc = max_abs_interior(s.y.values, s.z, r.edge_samples);
  const double err = max_abs_interior(r.z_m, s.z, r.edge_samples);
  EXPECT_NEAR(unc, e["uncompensated_max_abs_m"].get<double>(), 1e-12);
  EXPECT_NEAR(err, e["max_abs_error_m"].get<double>(), 1e-3 * err);  // numpy's FFT on the same samples
  EXPECT_GE(unc / err, 50.0);
}

TEST(Compensate, WienerMeetsTenTimesWithModelError) {
  const Scan s = reference_scan();
  const auto e = expected()["model_error"];
  const CompensationResult r = compensate(perturbed(1.005, 1.05), s.y);
  const double unc = max_abs_interior(s.y.values, s.z, r.edge_samples);
  const double err = max_abs_interior(r.z_m, s.z, r.edge_samples);
  EXPECT_NEAR(err, e["max_abs_error_m"].get<double>(), 1e-3 * err);
  EXPECT_GE(unc / err, 10.0);
}

TEST(Compensate, SmootherMeetsTheTargetsAndItsBandCoversTheNoise) {
  const Scan s = reference_scan();
  CompensationInput in;
  in.method = CompensationMethod::rts;
  const CompensationResult r = compensate(builtin_probe("paper-table1"), s.y, in);
  const double unc = max_abs_interior(s.y.values, s.z, r.edge_samples);
  const double err = max_abs_interior(r.z_m, s.z, r.edge_samples);
  EXPECT_GE(unc / err, 50.0) << err;
  const CompensationResult rm = compensate(perturbed(1.005, 1.05), s.y, in);
  EXPECT_GE(unc / max_abs_interior(rm.z_m, s.z, rm.edge_samples), 10.0);
  // On the nominal model the error is noise: the k = 2 band holds about 95 % of it.
  std::size_t inside = 0, count = 0;
  for (std::size_t j = r.edge_samples; j + r.edge_samples < s.z.size(); ++j, ++count)
    inside += std::abs(r.z_m[j] - s.z[j]) <= r.band_m[j];
  EXPECT_GE(double(inside) / double(count), 0.85);
  // The residual y - y_hat is the noise: its RMS is near the 20 nm added.
  EXPECT_NEAR(r.rms_residual_m, 20e-9, 6e-9);
}

TEST(Compensate, ModelUncertaintyWidensTheBandByTheModelChange) {
  // With u(f_n) = 0.5 % f_n the band holds at least the change of the estimate when f_n moves by it,
  // which the Wiener run with the perturbed probe gives independently of the band's code path.
  const Scan s = reference_scan();
  Probe p = builtin_probe("paper-table1");
  const double fn = p.natural_frequency_rad_s / (2 * std::numbers::pi);
  p.uncertainty = ProbeUncertainty{0.005 * fn, std::numeric_limits<double>::quiet_NaN(), "test"};
  const CompensationResult r = compensate(p, s.y);
  CompensationInput same_lambda;
  same_lambda.lambda = r.lambda;
  const CompensationResult moved = compensate(perturbed(1.005, 1.0), s.y, same_lambda);
  for (std::size_t j = r.edge_samples; j + r.edge_samples < s.z.size(); j += 37)
    EXPECT_GE(r.band_m[j] * (1 + 1e-9), 2 * std::abs(moved.z_m[j] - r.z_m[j])) << j;
}

TEST(Compensate, RecoversASteadySineExactlyWithoutNoise) {
  // Closed form: the steady response to A sin(w t) is A|H| sin(w t + arg H); the inverse of it is the
  // sine itself. The record starts mid-motion (not at rest), so the line removal and the reflection
  // are exercised. lambda given tiny: the error is then the regularization's bias at w, ~ lambda/|H|^2.
  const Probe p = builtin_probe("paper-table1");
  const double wn = p.natural_frequency_rad_s, w = 0.6 * wn, A = 10e-6, dt = 2 * std::numbers::pi / wn / 100;
  const std::complex<double> H = frequency_response(p, w);
  std::vector<double> t, y, z;
  for (int j = 0; j < 2000; ++j) {
    t.push_back(j * dt);
    z.push_back(A * std::sin(w * j * dt + 0.3));
    y.push_back(A * std::abs(H) * std::sin(w * j * dt + 0.3 + std::arg(H)));
  }
  for (auto method : {CompensationMethod::wiener, CompensationMethod::rts}) {
    CompensationInput in;
    in.method = method;
    in.lambda = 1e-8;
    in.noise_rms_m = 1e-12;
    const CompensationResult r = compensate(p, make_uniform_signal(t, y), in);
    EXPECT_LT(max_abs_interior(r.z_m, z, 100), 2e-3 * A) << to_string(method);
  }
}

TEST(Compensate, EstimatesTheNoiseFloorOfWhiteNoise) {
  std::mt19937_64 gen(7);
  std::normal_distribution<double> nd(0.0, 5e-9);
  std::vector<double> t, y;
  for (int j = 0; j < 4096; ++j) {
    t.push_back(j * 1e-4);
    y.push_back(20e-6 * std::sin(2 * std::numbers::pi * 30 * j * 1e-4) + nd(gen));
  }
  EXPECT_NEAR(estimate_noise_rms(make_uniform_signal(t, y)), 5e-9, 0.4e-9);
}

TEST(Compensate, RejectsBadInput) {
  std::vector<double> t, y;
  for (int j = 0; j < 100; ++j) { t.push_back(j * 1e-4); y.push_back(1e-6 * std::sin(j * 0.1)); }
  const UniformSignal s = make_uniform_signal(t, y);
  const Probe p = builtin_probe("paper-table1");
  CompensationInput bad_lambda, bad_noise;
  bad_lambda.lambda = -1.0;
  bad_noise.noise_rms_m = 0.0;
  EXPECT_THROW((void)compensate(p, s, bad_lambda), InputError);
  EXPECT_THROW((void)compensate(p, s, bad_noise), InputError);
  EXPECT_THROW((void)parse_compensation_method("fast", "method"), InputError);
}

}  // namespace

// Below resonance the band edge f_s can lie under sqrt(2) f_n, where |H(f_s)| >= 1: compensation must
// still not take content away. The steady sine (closed form, as above) at r = 0.1 and 0.3 with 20 nm of
// white noise: the compensated error is a fraction of the uncompensated deviation A|H - 1| (a constant
// weight lambda = |H(f_s)|^2 >= 1, the rule before session 7, removed up to half of the sine).
TEST(Compensate, DoesNotRemoveContentWhenTheBandEdgeIsBelowResonance) {
  const Probe p = builtin_probe("paper-table1");
  const double wn = p.natural_frequency_rad_s, A = 40e-6, dt = 2 * std::numbers::pi / wn / 100;
  for (double r : {0.1, 0.3}) {
    const double w = r * wn;
    const std::complex<double> H = frequency_response(p, w);
    std::mt19937_64 gen(14);
    std::normal_distribution<double> noise(0.0, 20e-9);
    std::vector<double> t, y, z;
    for (int j = 0; j < 8000; ++j) {
      t.push_back(j * dt);
      z.push_back(A * std::sin(w * j * dt + 0.3));
      y.push_back(A * std::abs(H) * std::sin(w * j * dt + 0.3 + std::arg(H)) + noise(gen));
    }
    for (auto method : {CompensationMethod::wiener, CompensationMethod::rts}) {
      CompensationInput in;
      in.method = method;
      const CompensationResult c = compensate(p, make_uniform_signal(t, y), in);
      const double unc = A * std::abs(H - 1.0);
      const double err = max_abs_interior(c.z_m, z, std::max<std::size_t>(c.edge_samples, 200));
      EXPECT_LT(err, 0.2 * unc) << "r = " << r << " " << to_string(method) << ", f_s = " << c.signal_band_hz;
    }
  }
}
