// The paper reproduced: claims against the model (same library calls as the CLI) and its figures.
#include "scanbound/paper.hpp"
#include "scanbound/analysis.hpp"

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>

#include "scanbound/deviation.hpp"
#include "scanbound/error.hpp"
#include "scanbound/io.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/surface.hpp"

namespace scanbound::paper {

namespace {
constexpr double two_pi = 2 * std::numbers::pi;

// Time step of the accelerated scans [s]: 5 µs (T_n/1250 for paper-table1; a round value, so that the
// CLI line of each claim can give it as --time-step 5us). The error of ΔA falls as dt^2: at the
// default T_n/100 = 62.5 µs the values came out 2.6-3.3e-4 low and the 100 mm/s² whole-acceleration
// value read 1.289 µm for 1.290; at 5 µs they are within 2e-6 (the printed digits are exact;
// test_paper.cpp checks them against Boost.Odeint).
constexpr double accel_time_step_s = 5e-6;
constexpr const char* accel_time_step_cli = " --time-step 5us";

// ΔA = A_last - A_first of an accelerated scan from rest over z = A sin(2 pi x/l) (the CLI's accel).
double delta_a(const Probe& p, double A, double l, double v, double a, int first, int last) {
  AccelInput in;
  in.time_step_s = accel_time_step_s;
  in.amplitude_m = A;
  in.spacing_m = l;
  in.velocity_m_s = v;
  in.accelerations_m_s2 = {a};
  in.first_peak = first;
  in.last_peak = last;
  return acceleration_amplitude_curve(p, in).front().delta_amplitude_m;
}

// The last sine crest (at x = (k - 3/4) l) passed while still accelerating to v at a: the paper's
// "whole acceleration process".
int crests_during_acceleration(double l, double v, double a) {
  const double d = v * v / (2 * a);
  return static_cast<int>(std::floor((d - 0.25 * l) / l)) + 1;
}

// The paper's strategy as published for the A200/30 arc (Sec. IV-D): 200 mm/s^2 over each 30 mm
// flat (up, then down to the feature velocity), a uniform 40 mm/s over the 30 mm arc.
PlanInput published_plan_input() {
  PlanInput in;
  in.tolerance_m = 0.08e-6;
  in.max_velocity_m_s = 0.2;
  in.max_acceleration_m_s2 = 0.2;
  in.published = paper_arc_published_strategy();
  return in;
}

std::string fmtv(double v, int sig = 4) { return fmt::format("{:.{}g}", v, sig); }

// Paper Eq. 7: the cantilever displacement x_o(t) [m] for the force F = k_s A sin(w t), w = 2 pi v/l,
// from rest, as printed:
//   x_o = (2 pi A c k_s l^3 L_s L_1 v e^{-c t/(2J)} Q1 - Q2) / Q3,
//   Q1 = cosh(t R/J) - J sinh(t R/J) (B - T) / R,   R = sqrt(c^2/4 - J k_sp)  (imaginary for xi < 1),
//   T  = (4 pi^2 v^2 J^2 - k_sp J l^2) / (c J l^2),
//   Q2 = A k_s L_s L_1 [(4 pi^2 J l^2 v^2 - k_sp l^4) sin(w t) + 2 pi c l^3 v cos(w t)],
//   Q3 = 16 pi^4 J^2 v^4 + 4 pi^2 c^2 l^2 v^2 - 8 pi^2 J k_sp l^2 v^2 + k_sp^2 l^4,
// with B = (c - 2)/(2J) as printed. The derivation (x = x_ss + x_h, x_h(0) = -x_ss(0) = K c w/D,
// x_h'(0) = -K (k_sp - J w^2) w/D, K = A k_s L_s L_1, D = Q3/l^4, x_h = e^{-c t/(2J)} [x_h(0) cosh(t R/J)
// + (x_h'(0) + c x_h(0)/(2J)) J sinh(t R/J)/R]) gives the bracket c/(2J) + T after a '+': i.e. B = -c/(2J)
// with the printed '-' signs (the printed "(c-2)" reads as "(-c)").
double eq7_response(const PhysicalParameters& q, double A, double l, double v, double t, bool corrected) {
  const double J = q.inertia_kg_m2, c = q.damping_n_m_s_rad, k = q.stiffness_n_m_rad;
  const double ks = q.contact_stiffness_n_m, LsL1 = q.stylus_length_m * q.sensor_arm_m;
  const double pi = std::numbers::pi, w = 2 * pi * v / l;
  const std::complex<double> R = std::sqrt(std::complex<double>(c * c / 4 - J * k, 0));
  const double T = (4 * pi * pi * v * v * J * J - k * J * l * l) / (c * J * l * l);
  const double B = corrected ? -c / (2 * J) : (c - 2) / (2 * J);
  const std::complex<double> Q1 = std::cosh(t * R / J) - J * std::sinh(t * R / J) * (B - T) / R;
  const double Q2 = A * ks * LsL1 * ((4 * pi * pi * J * l * l * v * v - k * l * l * l * l) * std::sin(w * t) +
                                     2 * pi * c * l * l * l * v * std::cos(w * t));
  const double Q3 = 16 * std::pow(pi, 4) * J * J * std::pow(v, 4) + 4 * pi * pi * c * c * l * l * v * v -
                    8 * pi * pi * J * k * l * l * v * v + k * k * std::pow(l, 4);
  const std::complex<double> x = (2 * pi * A * c * ks * l * l * l * LsL1 * v * std::exp(-c * t / (2 * J)) * Q1 - Q2) / Q3;
  return x.real();
}

// max |Eq. 7 - exact| / max |exact| over the first `periods` excitation periods [1]; exact: the
// closed form z_m of simulate.hpp (tested against Boost.Odeint) times K0 = k_s L_s L_1 / k_sp.
double eq7_error(const Probe& p, double A, double l, double v, int periods, bool corrected) {
  const PhysicalParameters& q = *p.physical;
  const double w = two_pi * v / l, T = periods * l / v;
  double worst = 0, peak = 0;
  const int n = 20000;
  for (int i = 0; i <= n; ++i) {
    const double t = T * i / n;
    const double exact = p.static_gain * sine_response_from_rest(p, A, w, t);
    worst = std::max(worst, std::fabs(eq7_response(q, A, l, v, t, corrected) - exact));
    peak = std::max(peak, std::fabs(exact));
  }
  return worst / peak;
}

struct ClaimBuilder {
  std::vector<Claim> out;
  // rel/abs: "agrees" within abs_tol (the paper's printed precision); "close" within close_rel.
  Claim& add(std::string id, std::string where, std::string claim, double paper, std::string paper_text,
             std::string unit, double model_si, double scale, std::string how, std::string cli, std::string ptr,
             double abs_tol, double close_rel, std::string reason) {
    Claim c;
    c.id = std::move(id);
    c.where = std::move(where);
    c.claim = std::move(claim);
    c.paper_value = paper;
    c.paper_text = std::move(paper_text);
    c.unit = std::move(unit);
    c.model_si = model_si;
    c.model_value = model_si * scale;
    c.how = std::move(how);
    c.cli = std::move(cli);
    c.json_pointer = std::move(ptr);
    const double d = std::fabs(c.model_value - paper);
    c.verdict = d <= abs_tol ? Verdict::agrees : d <= close_rel * std::fabs(paper) ? Verdict::close : Verdict::differs;
    c.reason = std::move(reason);
    out.push_back(std::move(c));
    return out.back();
  }
};
}  // namespace

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::agrees: return "agrees";
    case Verdict::close: return "close";
    case Verdict::differs: return "differs";
    case Verdict::paper_fault: return "paper fault";
  }
  return "?";
}

// A table, one entry per claim of the paper (long by content, not by logic: each entry is a few lines
// of data and the computation that checks it).
std::vector<Claim> paper_claims() {
  const Probe t1 = builtin_probe("paper-table1");
  const Probe e10 = builtin_probe("paper-eq10");
  const Probe pr = builtin_probe("paper-prototype");
  const auto ct1 = characteristics(t1), ce10 = characteristics(e10), cpr = characteristics(pr);
  ClaimBuilder b;
  const double mm = 1e3, um = 1e6;

  // ---- The probe constants ----
  b.add("table1-natural-frequency", "Table 1", "w_n = 160 Hz from J = 2.2e-5, k_sp = 22.234", 160, "160 Hz", "Hz",
        ct1.natural_frequency_hz, 1, "characteristics(builtin_probe(\"paper-table1\")).natural_frequency_hz",
        "--probe paper-table1 probe", "/natural_frequency_hz", 0.5, 0.01,
        "sqrt(k_sp/J) = 1005.3 rad/s = 160.0 Hz: the table's 'w_n = 160 Hz' is f_n (labelled w_n, a unit slip).");
  {
    PhysicalInput in;
    in.inertia_kg_m2 = 2.2e-5;
    in.damping_n_m_s_rad = 1.41e-4;
    in.stiffness_n_m_rad = 22.234;
    in.stylus_length_m = 50e-3;
    in.sensor_arm_m = 26e-3;
    in.contact_stiffness_n_m = 574;
    const Probe printed = probe_from_physical(in, "table1-printed-c");
    auto& c = b.add("table1-damping", "Table 1", "ζ = 0.02 together with c = 1.41e-4", 0.02, "0.02 (with c = 1.41e-4)",
                    "1", printed.damping_ratio, 1,
                    "probe_from_physical({J, c = 1.41e-4, k_sp, ...}).damping_ratio", "", "", 1e-4, 0.01,
                    fmt::format("The printed c is 2·ζ·160·J, i.e. w_n = 160 taken as rad/s. With w_n = 1005.3 rad/s, "
                                "ζ = 0.02 needs c = {:.4g} N·m·s/rad; the printed c means ζ = {:.4f}. The project "
                                "uses ζ = 0.02 (paper-table1).",
                                t1.physical->damping_n_m_s_rad, printed.damping_ratio));
    c.verdict = Verdict::paper_fault;
  }
  {
    auto& c = b.add("eq10-natural-frequency", "Sec. IV-A, Eq. 10", "Eq. 10 is the identified prototype (144 Hz)", 144,
                    "144 Hz", "Hz", ce10.natural_frequency_hz, 1,
                    "characteristics(builtin_probe(\"paper-eq10\")).natural_frequency_hz", "--probe paper-eq10 probe",
                    "/natural_frequency_hz", 0.5, 0.01,
                    "Eq. 10 gives sqrt(222300/0.22)/2π = 159.98 Hz: it is Table 1's FEA model scaled by 1e4 "
                    "(0.22 = 1e4·J, 13 = 1e4·L_s·L_1, 222300 = 1e4·k_sp), not the 144 Hz prototype.");
    c.verdict = Verdict::paper_fault;
  }
  {
    auto& c = b.add("eq10-damping", "Sec. IV-A, Eq. 10", "Eq. 10 has the identified ζ = 0.0225", 0.0225, "0.0225", "1",
                    ce10.damping_ratio, 1, "characteristics(builtin_probe(\"paper-eq10\")).damping_ratio",
                    "--probe paper-eq10 probe", "/damping_ratio", 5e-5, 0.01,
                    fmt::format("a1/(2 sqrt(a0 a2)) = {:.5f}; Eq. 10's a1 = 8.9573 is 1e4·c with c = 8.96e-4 "
                                "(ζ ≈ 0.02), a third damping value next to Table 1's printed c (ζ = 0.0032) and the "
                                "identified 0.0225.",
                                ce10.damping_ratio));
    c.verdict = Verdict::paper_fault;
  }
  {
    const double xi_rad = 3.204 / pr.natural_frequency_rad_s;
    auto& c = b.add("identified-damping", "Sec. IV-A, Fig. 9c", "ξ·w_n = 3.204 with f_n = 144 Hz gives ξ = 0.0225",
                    0.0225, "0.0225", "1", xi_rad, 1, "3.204 / builtin_probe(\"paper-prototype\").natural_frequency_rad_s",
                    "", "", 5e-5, 0.01,
                    fmt::format("With w_n = 2π·144 rad/s, ξ = 3.204/904.8 = {:.5f}. 0.0225 needs w_n in Hz "
                                "(3.204/144 = {:.5f}, and that rounds to 0.0223, not 0.0225). The decay rate of the "
                                "identified model is ξ·w_n = {:.4g} 1/s.",
                                xi_rad, 3.204 / 144, pr.damping_ratio * pr.natural_frequency_rad_s));
    c.verdict = Verdict::paper_fault;
  }
  b.add("bode-peak", "Sec. III-A, Fig. 10", "the response peaks at 160 Hz (the natural frequency)", 160, "160 Hz", "Hz",
        ce10.resonance_frequency_hz, 1, "characteristics(builtin_probe(\"paper-eq10\")).resonance_frequency_hz",
        "--probe paper-eq10 probe", "/resonance_frequency_hz", 0.5, 0.01,
        fmt::format("|H| peaks at f_n·sqrt(1 - 2ξ²) = {:.5g} Hz, gain {:.4g} ({:.3g} dB). The paper calls w_d = "
                    "w_n·sqrt(1 - ξ²) (f_d = {:.5g} Hz) the resonance frequency; the peak is at w_n·sqrt(1 - 2ξ²) "
                    "(negligible difference at ξ = 0.02).",
                    ce10.resonance_frequency_hz, ce10.peak_gain, 20 * std::log10(ce10.peak_gain), ce10.damped_frequency_hz));

  // ---- Eq. 7, the response from rest (Sec. III-A), with Table 1's J, k_sp, L_s, L_1, k_s, xi = 0.02 ----
  {
    const double A = 40e-6, l = 2e-3, v = 0.1;
    const double printed_err = eq7_error(t1, A, l, v, 10, false), fixed_err = eq7_error(t1, A, l, v, 10, true);
    auto& c = b.add("eq7-printed", "Sec. III-A, Eq. 7",
                    "Eq. 7 is the response x_o(t) from rest (A = 40 µm, l = 2 mm, 100 mm/s, first 10 periods)", 0,
                    "exact", "%", printed_err, 100,
                    "max |Eq. 7 as printed - exact| / max |exact|, exact = K0 · sine_response_from_rest(paper-table1)",
                    "", "", 1e-9, 0,
                    fmt::format("As printed, Eq. 7 is {:.3g} % off the exact response at 100 mm/s ({:.3g} % at 5 mm/s, "
                                "{:.3g} % at 160 mm/s): its '(c-2)/(2J)' adds a number to a damping coefficient (dimensionally inconsistent). The "
                                "transient's bracket must be c/(2J) + (4π²v²J² - k_sp J l²)/(c J l²) after a '+' "
                                "(equivalently: '(c-2)/(2J)' read as '-c/(2J)' with the printed signs): see "
                                "eq7-corrected.",
                                printed_err * 100, eq7_error(t1, A, l, 0.005, 10, false) * 100,
                                eq7_error(t1, A, l, 0.16, 10, false) * 100));
    c.verdict = Verdict::paper_fault;
    b.add("eq7-corrected", "Sec. III-A, Eq. 7", "Eq. 7 corrected (the bracket c/(2J) + T after '+') is the response from rest",
          0, "exact", "%", fixed_err, 100,
          "max |Eq. 7 corrected - exact| / max |exact|, exact = K0 · sine_response_from_rest(paper-table1)", "", "",
          1e-9, 0,
          fmt::format("Corrected, Eq. 7 matches the exact response to {:.2g} of its maximum: the steady part "
                      "-Q2/Q3 and the prefactor are right as printed, only Q1's bracket is wrong.",
                      fixed_err));
  }

  // ---- Velocity-amplitude curve (Sec. III-A, Fig. 4-5), probe of Table 1 ----
  b.add("resonance-a80", "Sec. III-A, Fig. 4b", "A80/2: the amplitude peaks at about 320 mm/s", 320, "≈ 320 mm/s", "mm/s",
        resonance_velocity(t1, 2e-3), mm, "resonance_velocity(paper-table1, l = 2 mm)",
        "--probe paper-table1 curve --peak-to-valley 80um --spacing 2mm", "/resonance_velocity_m_s", 5, 0.02,
        "f_peak·l = 159.94 Hz × 2 mm.");
  const double spacings[] = {2e-3, 1e-3, 0.5e-3, 0.2e-3};
  const double printed[] = {0.32, 0.16, 0.08, 0.032};
  const double tol[] = {0.005, 0.005, 0.005, 0.0005};
  for (int i = 0; i < 4; ++i) {
    const double l = spacings[i];
    b.add(fmt::format("resonance-l{}mm", fmtv(l * mm)), "Sec. III-A, Fig. 5b",
          fmt::format("resonance velocity for l = {} mm", fmtv(l * mm)), printed[i], fmt::format("{} m/s", printed[i]),
          "m/s", resonance_velocity(t1, l), 1, fmt::format("resonance_velocity(paper-table1, l = {} mm)", fmtv(l * mm)),
          fmt::format("--probe paper-table1 curve --peak-to-valley 80um --spacing {}mm", fmtv(l * mm)),
          "/resonance_velocity_m_s", tol[i], 0.02, "The resonance velocity is f_peak·l: proportional to the spacing.");
  }
  b.add("resonance-a5", "Sec. III-A, Fig. 5a", "the peak stays at 0.32 m/s for amplitudes 80 … 5 µm", 0.32, "0.32 m/s",
        "m/s", resonance_velocity(t1, 2e-3), 1, "resonance_velocity(paper-table1, l = 2 mm): independent of A",
        "--probe paper-table1 curve --peak-to-valley 5um --spacing 2mm", "/resonance_velocity_m_s", 0.005, 0.02,
        "The model is linear: the amplitude scales the curve, it does not move the peak.");
  {
    const auto a40 = allowable_velocity(t1, DeviationMeasure::amplitude, 40e-6, 2e-3, 1e-6);
    const auto a80 = allowable_velocity(t1, DeviationMeasure::amplitude, 80e-6, 2e-3, 1e-6);
    b.add("allowable-1um", "Sec. III-A, Fig. 4b", "steady deviation ≤ 1.0 µm allows (0, 48] mm/s (A80/2)", 48,
          "48 mm/s", "mm/s", a40.velocity_m_s, mm,
          "allowable_velocity(paper-table1, amplitude, A = 40 µm, l = 2 mm, 1 µm)",
          "--probe paper-table1 curve --peak-to-valley 80um --spacing 2mm --tolerance 1um", "/allowable_velocity_m_s",
          1, 0.05,
          fmt::format("Exact root of A(|H| - 1) = 1 µm: {:.4g} mm/s with the 80 µm read as peak-to-valley "
                      "(A = 40 µm); the paper's 48 is a graph read-off 4 % low. Read as a semi-amplitude "
                      "A = 80 µm the model gives {:.4g} mm/s, so the paper's '80 µm' here is a peak-to-valley height.",
                      a40.velocity_m_s * mm, a80.velocity_m_s * mm));
  }

  // ---- Accelerated scans (Sec. III-B, Fig. 6), A80/2 read as peak-to-valley (A = 40 µm) ----
  {
    const double d40 = delta_a(t1, 40e-6, 2e-3, 0.03, 0.05, 1, 5);
    const double d80 = delta_a(t1, 80e-6, 2e-3, 0.03, 0.05, 1, 5);
    b.add("accel-30mm-s", "Sec. III-B, Fig. 6a", "ΔA = A_5 - A_1 = 0.3 µm at 50 mm/s² up to 30 mm/s", 0.3, "0.3 µm",
          "µm", d40, um, "acceleration_amplitude_curve(paper-table1, A = 40 µm, l = 2 mm, v = 30 mm/s, a = 50 mm/s², peaks 1,5, dt = 5 µs)",
          std::string("--probe paper-table1 accel --peak-to-valley 80um --spacing 2mm --velocity 30mm/s --acceleration 50mm/s^2 --peaks 1,5") +
              accel_time_step_cli,
          "/points/0/delta_amplitude_m", 0.05, 0.1,
          fmt::format("Exact simulation; A = 40 µm (80 µm peak-to-valley). With A = 80 µm it would be {:.3g} µm.", d80 * um));
  }
  const double accs[] = {0.2, 0.15, 0.1, 0.05};
  const double pa[] = {1.15, 0.9, 0.56, 0.31};
  const double whole[] = {1.15, 1.16, 1.22, 1.32};
  double whole_model[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4; ++i) {
    const double a = accs[i];
    const double d = delta_a(t1, 40e-6, 2e-3, 0.06, a, 1, 5);
    b.add(fmt::format("accel-60mm-s-{}", fmtv(a * mm)), "Sec. III-B, Fig. 6b",
          fmt::format("ΔA = A_5 - A_1 at {} mm/s² up to 60 mm/s", fmtv(a * mm)), pa[i], fmt::format("{} µm", pa[i]),
          "µm", d, um,
          fmt::format("acceleration_amplitude_curve(paper-table1, A = 40 µm, l = 2 mm, v = 60 mm/s, a = {} mm/s², peaks 1,5, dt = 5 µs)", fmtv(a * mm)),
          fmt::format("--probe paper-table1 accel --peak-to-valley 80um --spacing 2mm --velocity 60mm/s --acceleration {}mm/s^2 --peaks 1,5{}",
                      fmtv(a * mm), accel_time_step_cli),
          "/points/0/delta_amplitude_m", 0.005, 0.15,
          "The model's ΔA is proportional to the acceleration (quasi-steady: A_k - A ≈ A r_k², r_k = v_k/(l f_n) with "
          "v_k² = 2 a x_k, 0.0063-0.0065 µm per mm/s²); the paper's four values are 2-12 % lower and not "
          "proportional (0.0056-0.0062 µm per mm/s²). Unexplained: the paper's sampling of its response and its peak "
          "picking are not stated.");
    const int n = crests_during_acceleration(2e-3, 0.06, a);
    const double dw = delta_a(t1, 40e-6, 2e-3, 0.06, a, 1, n);
    b.add(fmt::format("accel-whole-{}", fmtv(a * mm)), "Sec. III-B, Fig. 6b",
          fmt::format("ΔA over the whole acceleration at {} mm/s² to 60 mm/s", fmtv(a * mm)), whole[i],
          fmt::format("{} µm", whole[i]), "µm", dw, um,
          fmt::format("acceleration_amplitude_curve(..., a = {} mm/s², peaks 1,{}, dt = 5 µs): the last crest before v = 60 mm/s", fmtv(a * mm), n),
          fmt::format("--probe paper-table1 accel --peak-to-valley 80um --spacing 2mm --velocity 60mm/s --acceleration {}mm/s^2 --peaks 1,{}{}",
                      fmtv(a * mm), n, accel_time_step_cli),
          "/points/0/delta_amplitude_m", 0.005, 0.15,
          fmt::format("Up to crest {} (the last one passed while accelerating, {:.3g} mm of acceleration), reached at "
                      "{:.3g} mm/s. Quasi-statically ΔA ≈ A (v_n² - v_1²)/(l f_n)² with v_k² = 2 a x_k: it is set by "
                      "the speed at the last and the first crest, not by the distance swept (see accel-whole-trend).",
                      n, 0.06 * 0.06 / (2 * a) * mm, std::sqrt(2 * a * (n - 0.75) * 2e-3) * mm));
    whole_model[i] = dw;
  }
  {
    auto& c = b.add("accel-whole-trend", "Sec. III-B, Fig. 6b",
                    "over the whole acceleration ΔA grows as the acceleration falls: ΔA(150 mm/s²)/ΔA(200 mm/s²) > 1",
                    whole[1] / whole[0], "1.16/1.15 = 1.009", "1", whole_model[1] / whole_model[0], 1, "ratio of accel-whole-150 to accel-whole-200",
                    "", "", 0.0005, 0,
                    fmt::format("The model does not follow the paper's trend: {:.3f} / {:.3f} / {:.3f} / {:.3f} µm at "
                                "200 / 150 / 100 / 50 mm/s² (paper 1.15 / 1.16 / 1.22 / 1.32, rising as a falls). At "
                                "150 mm/s² the last crest passed while accelerating (x = 10.5 mm) is met at 56.1 mm/s, at "
                                "200 mm/s² (x = 8.5 mm) at 58.3 mm/s: ΔA ≈ A (v_n² - v_1²)/(l f_n)² follows the speed at "
                                "the crests, which falls and rises with where the last crest lies, not the paper's "
                                "'longer distance swept'.",
                                whole_model[0] * um, whole_model[1] * um, whole_model[2] * um, whole_model[3] * um));
    c.verdict = Verdict::differs;
  }

  // ---- The A200/30 arc (Sec. IV-D), with Eq. 10's model (the paper's "theoretical calculations") ----
  b.add("arc-resonance", "Sec. IV-D", "resonance velocity of the large curved surface (l = 30 mm)", 4.784, "4.784 m/s",
        "m/s", resonance_velocity(e10, 30e-3), 1, "resonance_velocity(paper-eq10, l = 30 mm)",
        "--probe paper-eq10 curve --amplitude 100um --spacing 30mm --velocities 10mm/s:6m/s",
        "/resonance_velocity_m_s", 0.0005, 0.01,
        fmt::format("f_peak·l = {:.5g} Hz × 30 mm; the paper's 4.784 m/s means 159.47 Hz (0.3 % lower, unexplained). "
                    "With the identified 144 Hz prototype it would be {:.4g} m/s.",
                    ce10.resonance_frequency_hz, resonance_velocity(pr, 30e-3)));
  {
    const double A = 100e-6, l = 30e-3, v = 0.2;
    const double dev100 = steady_deviation(e10, DeviationMeasure::amplitude, A, two_pi * v / l);
    const double dev200 = steady_deviation(e10, DeviationMeasure::amplitude, 2 * A, two_pi * v / l);
    b.add("arc-200mm-s", "Sec. IV-D", "amplitude deviation 0.3 µm at the guide's 200 mm/s", 0.3, "0.3 µm", "µm", dev100,
          um, "steady_deviation(paper-eq10, amplitude, A = 100 µm, w = 2π·200 mm/s / 30 mm)",
          "--probe paper-eq10 curve --amplitude 100um --spacing 30mm --velocities 199mm/s:201mm/s --points 3",
          "/points/1/amplitude_deviation_m", 0.05, 0.1,
          fmt::format("The arc is 200 µm high: a raised cosine of semi-amplitude 100 µm, giving {:.3g} µm. The paper's "
                      "0.3 µm fits a semi-amplitude of 200 µm ({:.3g} µm): here its 'amplitude' is the semi-amplitude, "
                      "in the A80/2 results the peak-to-valley height. The paper is not consistent.",
                      dev100 * um, dev200 * um));
  }
  const Surface arc = parse_surface_spec("paper-arc");
  {
    const SimulationResult r = simulate(e10, arc, parse_motion_spec("accel:acceleration=200mm/s^2,velocity=200mm/s", 0.09));
    b.add("arc-accelerated", "Sec. IV-D", "swept with an acceleration of no more than 200 mm/s²: deviation 0.5 µm", 0.5,
          "0.5 µm", "µm", r.max_abs_deviation_m, um,
          "simulate(paper-eq10, paper-arc, accel_motion(200 mm/s², 200 mm/s)).max_abs_deviation_m",
          "--probe paper-eq10 simulate --surface paper-arc --motion accel:acceleration=200mm/s^2,velocity=200mm/s",
          "/max_abs_deviation_m", 0.05, 0.1,
          fmt::format("Accelerating from rest at 200 mm/s² over the whole 90 mm (reaching {:.0f} mm/s at the end; "
                      "the guide's 200 mm/s is never reached), max |z_m - z| = {:.3g} µm. The paper does not say "
                      "which motion gives its 0.5 µm.",
                      std::sqrt(2 * 0.2 * 0.09) * mm, r.max_abs_deviation_m * um));
  }
  {
    const PlanResult r = plan_scan(e10, arc, published_plan_input());
    const double pub = r.paper_as_published ? r.paper_as_published->max_deviation_m : NAN;
    auto& c = b.add("arc-published-strategy", "Sec. IV-D", "200 mm/s² over the flats, 40 mm/s across the arc: deviation < 0.08 µm",
                    0.08, "< 0.08 µm", "µm", pub, um,
                    "plan_scan(paper-eq10, paper-arc, {0.08 µm, 200 mm/s, 200 mm/s², published}).paper_as_published",
                    "--probe paper-eq10 plan --surface paper-arc --tolerance 0.08um --max-velocity 200mm/s --max-acceleration 200mm/s^2",
                    "/baselines/paper_as_published/max_deviation_m", 0, 0,
                    fmt::format("Verified by exact simulation: max |z_m - z| = {:.3g} µm, inside 0.08 µm. The "
                                "planner's fastest profile for the same tolerance takes {:.3g} s against {:.3g} s.",
                                pub * um, r.scan_time_s,
                                r.paper_as_published ? r.paper_as_published->scan_time_s : NAN));
    c.verdict = pub < 0.08e-6 ? Verdict::agrees : Verdict::differs;
  }

  // ---- Experiments (Sec. IV-B, IV-C): what the model says about the reported numbers ----
  {
    const double vr = resonance_velocity(pr, 170e-6);
    auto& c = b.add("runout-stages", "Sec. IV-B, Fig. 13",
                    "runout (1 µm at 170 µm pitch) runs through stages I-III within 0.2-16 mm/s", 16, "≤ 16 mm/s",
                    "mm/s", vr, mm, "resonance_velocity(paper-prototype, l = 170 µm)",
                    "--probe paper-prototype curve --amplitude 1um --spacing 170um --velocities 0.2mm/s:40mm/s",
                    "/resonance_velocity_m_s", 0, 0,
                    fmt::format("Resonance at f_peak·l = {:.4g} Hz × 170 µm = {:.3g} mm/s, above the 16 mm/s the "
                                "paper scanned, so stage III was not reached by the runout. At 16 mm/s the runout "
                                "excites {:.3g} Hz, not 142-144 Hz.",
                                cpr.resonance_frequency_hz, vr * mm, 0.016 / 170e-6));
    c.verdict = Verdict::differs;
  }
  {
    auto& c = b.add("runout-low-speed", "Sec. IV-B, Fig. 13", "at 0.2 mm/s the dominant frequency is 100.1 Hz", 100.1,
                    "100.1 Hz", "Hz", 0.2e-3 / 170e-6, 1, "excitation frequency v/l = 0.2 mm/s / 170 µm", "", "", 0.5, 0.02,
                    "A 170 µm pitch at 0.2 mm/s excites 1.18 Hz; a 100 Hz line cannot come from the runout through the "
                    "model (it would need a 2 µm pitch). Its source is not explained in the paper.");
    c.verdict = Verdict::differs;
  }
  {
    const double peak = cpr.peak_gain * 1e-6;
    auto& c = b.add("runout-peak-amplitude", "Sec. IV-B, Fig. 13", "largest response amplitude 0.457 µm at 142.4 Hz",
                    0.457, "0.457 µm", "µm", peak, um, "characteristics(paper-prototype).peak_gain × 1 µm", "", "", 0.01, 0.1,
                    fmt::format("A 1 µm excitation at the prototype's resonance gives {:.3g} µm (peak gain {:.3g}); "
                                "0.457 µm is a gain of 0.46, i.e. no resonance. The runout is not a pure sine at the "
                                "probe's input (the paper notes this).",
                                peak * um, cpr.peak_gain));
    c.verdict = Verdict::differs;
  }
  b.add("accel-band-70mm-s", "Sec. IV-C, Fig. 15h", "accelerating to 70 mm/s gives a band from 0 to 35 Hz (l = 2 mm)", 35,
        "35 Hz", "Hz", 0.07 / 2e-3, 1, "excitation frequency v/l at the end of the acceleration", "", "", 0.5, 0.02,
        "The band sweeps f = v(t)/l from 0 to 70 mm/s / 2 mm.");
  {
    const double d30 = steady_deviation(pr, DeviationMeasure::amplitude, 40e-6, two_pi * 0.03 / 2e-3);
    const double d60 = steady_deviation(pr, DeviationMeasure::amplitude, 40e-6, two_pi * 0.06 / 2e-3);
    auto& c = b.add("sine-60mm-s", "Sec. IV-C, Fig. 14", "mean relative deviation 0.930 µm at 30 mm/s, 1.510 µm at 60 mm/s",
                    1.51, "1.510 µm (60 mm/s)", "µm", d60, um,
                    "steady_deviation(paper-prototype, amplitude, A = 40 µm, w = 2π·60 mm/s / 2 mm)",
                    "--probe paper-prototype curve --peak-to-valley 80um --spacing 2mm --velocities 30mm/s:60mm/s --points 2",
                    "/points/1/amplitude_deviation_m", 0.05, 0.1,
                    fmt::format("The model's amplitude deviation is {:.3g} µm at 30 mm/s and {:.3g} µm at 60 mm/s (ratio "
                                "{:.2f}, ∝ v²); the paper's means of relative deviation grow by 1.6 only. The "
                                "measured quantity (a mean over the profile, after removing the runout) is not the "
                                "model's; not comparable without the data.",
                                d30 * um, d60 * um, d60 / d30));
    c.verdict = Verdict::differs;
  }
  return b.out;
}

// ---------------------------------------------------------------------------------------------
// A table, one entry per figure of the paper (long by content, as paper_claims).
std::vector<PaperFigure> paper_figures() {
  const Probe t1 = builtin_probe("paper-table1");
  const Probe e10 = builtin_probe("paper-eq10");
  const Probe pr = builtin_probe("paper-prototype");
  std::vector<PaperFigure> figs;
  const double A = 40e-6, l = 2e-3;

  {  // Fig. 4a
    const auto tc = plot::transient_curve(t1, A, l, 5e-3, 0.16, 64, 10);
    auto f = plot::transient_figure(t1, A, l, {5e-3, 40e-3, 80e-3, 120e-3, 160e-3}, 10, tc, 1e-6);
    f.title = "Fig. 4a: start-up oscillation, A80/2 (A = 40 µm), probe paper-table1, 5-160 mm/s";
    double mx = 0;
    for (const auto& t : tc.transient) mx = std::max(mx, t.amplitude_deviation_m);
    figs.push_back({"fig4a",
                    fmt::format("Start-up from rest over the first 10 periods (closed form). The transient adds to the "
                                "steady deviation: at 160 mm/s the maximum z_m - A is {:.3g} µm against {:.3g} µm in the "
                                "steady state.",
                                tc.transient.back().amplitude_deviation_m * 1e6, tc.steady_deviation_m.back() * 1e6),
                    f});
  }
  CurveInput base;
  base.amplitude_m = A;
  base.spacing_m = l;
  base.velocity_min_m_s = 2e-3;
  base.velocity_max_m_s = 0.6;
  base.points = 1200;
  base.tolerance_m = 1e-6;
  {  // Fig. 4b
    const auto r = velocity_amplitude_curve(t1, base);
    auto f = plot::curve_figure(t1, base, r);
    f.title = "Fig. 4b: velocity-amplitude curve, A80/2 (A = 40 µm), probe paper-table1";
    figs.push_back({"fig4b",
                    fmt::format("Steady-state indicated amplitude, 2-600 mm/s. Stage I ends at the allowable velocity "
                                "{:.4g} mm/s (|A_m - A| = 1 µm; the paper reads 48 mm/s), the peak is at {:.4g} mm/s "
                                "(paper: about 320 mm/s), peak amplitude {:.4g} µm.",
                                r.allowable.velocity_m_s * 1e3, r.resonance_velocity_m_s * 1e3,
                                A * characteristics(t1).peak_gain * 1e6),
                    f});
  }
  {  // Fig. 4c-d: spectrum against velocity (simulated scans, FFT)
    SweepInput in;
    in.amplitude_m = A;
    in.spacing_m = l;
    for (int i = 0; i < 60; ++i) in.velocities_m_s.push_back(5e-3 + (0.6 - 5e-3) * i / 59.0);
    const auto sw = spectrum_sweep(t1, in);
    plot::Figure f;
    f.title = "Fig. 4c-d: dominant frequency and its amplitude against velocity, A80/2, probe paper-table1";
    plot::Panel c, d;
    c.title = "Fig. 4c: dominant frequency of z_m (FFT of simulated scans)";
    c.x_label = "scan velocity v [mm/s]";
    c.y_label = "dominant frequency [Hz]";
    d.title = "Fig. 4d: amplitude at the dominant frequency";
    d.x_label = "scan velocity v [mm/s]";
    d.y_label = "amplitude [µm]";
    d.legend = "top right";
    plot::Series fs, fl, as, ac;
    fs.label = "FFT of the simulated scan";
    fs.style = plot::Style::points;
    fl.label = "f = v/l";
    fl.dashed = true;
    as.label = "FFT of the simulated scan";
    as.style = plot::Style::points;
    ac.label = "closed form A|H(j 2π v/l)|";
    ac.dashed = true;
    double best = 0, best_v = 0;
    for (const auto& pt : sw.points) {
      fs.x.push_back(pt.velocity_m_s * 1e3);
      fs.y.push_back(pt.dominant_frequency_hz);
      fl.x.push_back(pt.velocity_m_s * 1e3);
      fl.y.push_back(pt.excitation_frequency_hz);
      as.x.push_back(pt.velocity_m_s * 1e3);
      as.y.push_back(pt.dominant_amplitude_m * 1e6);
      if (pt.dominant_amplitude_m > best) best = pt.dominant_amplitude_m, best_v = pt.velocity_m_s;
    }
    for (int i = 0; i <= 600; ++i) {
      const double v = 5e-3 + (0.6 - 5e-3) * i / 600.0;
      ac.x.push_back(v * 1e3);
      ac.y.push_back(curve_point(t1, A, l, v).amplitude_m * 1e6);
    }
    c.series = {fs, fl};
    d.series = {as, ac};
    f.panels = {c, d};
    figs.push_back({"fig4cd",
                    fmt::format("The dominant frequency follows f = v/l (linear, paper Fig. 4c); its amplitude peaks "
                                "near the resonance velocity {:.4g} mm/s (largest on this 60-velocity grid: {:.4g} µm at "
                                "{:.4g} mm/s), as the paper's Fig. 4d.",
                                sw.resonance_velocity_m_s * 1e3, best * 1e6, best_v * 1e3),
                    f});
  }
  {  // Fig. 5a
    std::vector<CurveInput> ins;
    std::vector<CurveResult> rs;
    std::vector<std::string> labels;
    for (double pv : {80e-6, 60e-6, 40e-6, 20e-6, 5e-6}) {
      CurveInput in = base;
      in.amplitude_m = pv / 2;
      ins.push_back(in);
      rs.push_back(velocity_amplitude_curve(t1, in));
      labels.push_back(fmt::format("{:g} µm peak-to-valley", pv * 1e6));
    }
    auto f = plot::curve_family_figure(t1, ins, rs, labels, "Fig. 5a: velocity-amplitude curves for amplitudes 80 … 5 µm, l = 2 mm");
    figs.push_back({"fig5a",
                    fmt::format("Every curve peaks at {:.4g} mm/s whatever the amplitude (paper: 0.32 m/s); the "
                                "allowable velocity for 1 µm rises from {:.4g} mm/s (80 µm) to {:.4g} mm/s (5 µm).",
                                rs[0].resonance_velocity_m_s * 1e3, rs[0].allowable.velocity_m_s * 1e3,
                                rs[4].allowable.velocity_m_s * 1e3),
                    f});
  }
  {  // Fig. 5b
    std::vector<CurveInput> ins;
    std::vector<CurveResult> rs;
    std::vector<std::string> labels;
    std::string numbers;
    for (double sp : {2e-3, 1e-3, 0.5e-3, 0.2e-3}) {
      CurveInput in = base;
      in.spacing_m = sp;
      ins.push_back(in);
      rs.push_back(velocity_amplitude_curve(t1, in));
      labels.push_back(fmt::format("l = {:g} mm", sp * 1e3));
      numbers += fmt::format("{}{:.4g} m/s (l = {:g} mm)", numbers.empty() ? "" : ", ", rs.back().resonance_velocity_m_s, sp * 1e3);
    }
    auto f = plot::curve_family_figure(t1, ins, rs, labels, "Fig. 5b: velocity-amplitude curves for spacings 2 … 0.2 mm, A = 40 µm");
    figs.push_back({"fig5b", "Resonance velocities " + numbers + " (paper: 0.32, 0.16, 0.08, 0.032 m/s).", f});
  }
  for (double v : {0.03, 0.06}) {  // Fig. 6a, 6b
    AccelInput in;
    in.amplitude_m = A;
    in.spacing_m = l;
    in.velocity_m_s = v;
    in.accelerations_m_s2 = {0.05, 0.1, 0.15, 0.2};
    const auto pts = acceleration_amplitude_curve(t1, in);
    auto f = plot::accel_figure(t1, in, pts);
    const bool a = v < 0.05;
    f.title = fmt::format("Fig. 6{}: accelerated scans to {:g} mm/s, A80/2 (A = 40 µm), probe paper-table1", a ? 'a' : 'b', v * 1e3);
    std::string numbers;
    for (const auto& pt : pts)
      numbers += fmt::format("{}{:.3g} µm at {:g} mm/s²", numbers.empty() ? "" : ", ", pt.delta_amplitude_m * 1e6,
                             pt.acceleration_m_s2 * 1e3);
    figs.push_back({a ? "fig6a" : "fig6b",
                    fmt::format("ΔA = A_5 - A_1: {} (paper: {}).", numbers,
                                a ? "0.3 µm at 50 mm/s²" : "1.15, 0.9, 0.56, 0.31 µm at 200, 150, 100, 50 mm/s²"),
                    f});
  }
  {  // Fig. 7a, 7b
    std::vector<double> accs;
    for (int i = 0; i <= 6; ++i) accs.push_back(0.05 + 0.025 * i);
    auto family = [&](const std::vector<std::pair<double, double>>& cases) {
      std::vector<std::vector<AccelPoint>> out;
      for (auto [amp, sp] : cases) {
        AccelInput in;
        in.amplitude_m = amp;
        in.spacing_m = sp;
        in.velocity_m_s = 0.06;
        in.accelerations_m_s2 = accs;
        out.push_back(acceleration_amplitude_curve(t1, in));
      }
      return out;
    };
    const auto fa = family({{40e-6, 2e-3}, {30e-6, 2e-3}, {20e-6, 2e-3}, {10e-6, 2e-3}});
    auto f7a = plot::accel_family_figure(fa, {"80 µm peak-to-valley", "60 µm", "40 µm", "20 µm"},
                                         "Fig. 7a: ΔA = A_5 - A_1 against acceleration for several amplitudes, l = 2 mm, to 60 mm/s");
    figs.push_back({"fig7a",
                    fmt::format("ΔA grows linearly with the acceleration and in proportion to the amplitude: at 200 mm/s² "
                                "{:.3g} µm (80 µm p-v) down to {:.3g} µm (20 µm p-v).",
                                fa[0].back().delta_amplitude_m * 1e6, fa[3].back().delta_amplitude_m * 1e6),
                    f7a});
    const auto fb = family({{40e-6, 2e-3}, {40e-6, 1e-3}, {40e-6, 0.5e-3}});
    auto f7b = plot::accel_family_figure(fb, {"l = 2000 µm", "l = 1000 µm", "l = 500 µm"},
                                         "Fig. 7b: ΔA = A_5 - A_1 against acceleration for several spacings, A = 40 µm, to 60 mm/s");
    figs.push_back({"fig7b",
                    fmt::format("At 200 mm/s²: ΔA = {:.3g} µm (l = 2000 µm), {:.3g} µm (1000 µm), {:.3g} µm (500 µm): the "
                                "small spacing gives the large increase the paper reports for l = 500 µm.",
                                fb[0].back().delta_amplitude_m * 1e6, fb[1].back().delta_amplitude_m * 1e6,
                                fb[2].back().delta_amplitude_m * 1e6),
                    f7b});
  }
  {  // Fig. 10
    auto f = plot::probe_bode_figure({e10, t1, pr}, 1, 2000);
    f.title = "Fig. 10: Bode diagram of Eq. 10 (paper-eq10), with paper-table1 and the identified prototype";
    const auto c = characteristics(e10);
    figs.push_back({"fig10",
                    fmt::format("Eq. 10 peaks at {:.5g} Hz with {:.3g} dB; the identified prototype (144 Hz, ξ = 0.0225) "
                                "peaks at {:.5g} Hz: Eq. 10 is not the identified model (see the table).",
                                c.resonance_frequency_hz, 20 * std::log10(c.peak_gain),
                                characteristics(pr).resonance_frequency_hz),
                    f});
  }
  return figs;
}

// ---------------------------------------------------------------------------------------------
std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string paper_index_html(const std::vector<Claim>& claims, const std::vector<PaperFigure>& figures,
                             const std::vector<std::string>& svgs) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>scanbound: the paper reproduced</title>\n";
  h += "<style>body{font-family:sans-serif;margin:2em;max-width:1200px;color:#222}"
       "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #bbb;padding:4px 6px;vertical-align:top}"
       "th{background:#eee}tr.agrees td.v{background:#d8f0d8}tr.close td.v{background:#eef6cc}"
       "tr.differs td.v{background:#fde2c8}tr.paper-fault td.v{background:#f6cccc}"
       "figure{margin:2em 0}figcaption{font-size:14px;margin-top:.5em}svg{max-width:100%;height:auto}"
       "code{font-size:12px}</style>\n</head><body>\n";
  h += "<h1>Scanning Strategy of Deviation-Boundary Prediction Based on Probe Dynamics — reproduced by scanbound</h1>\n";
  h += "<p>Every quantitative claim of the paper next to the model's value, computed by the same library calls "
       "as the command line (the <code>CLI</code> column gives the command; its <code>--json</code> output holds the "
       "value in SI at the given key). Probes: <code>paper-table1</code> (Table 1, ζ = 0.02), <code>paper-eq10</code> "
       "(Eq. 10), <code>paper-prototype</code> (144 Hz, ζ = 0.0225). The paper's '80 µm' amplitude of A80/2 is "
       "read as a peak-to-valley height (semi-amplitude 40 µm), as its own numbers require.</p>\n";
  int counts[4] = {0, 0, 0, 0};
  for (const auto& c : claims) counts[static_cast<int>(c.verdict)]++;
  h += fmt::format("<p>{} claims: {} agree, {} close, {} differ, {} paper faults.</p>\n", claims.size(), counts[0],
                   counts[1], counts[2], counts[3]);
  h += "<table id=\"claims\"><tr><th>where</th><th>claim</th><th>paper</th><th>model</th><th>unit</th><th>verdict</th>"
       "<th>reason</th><th>CLI</th></tr>\n";
  for (const auto& c : claims) {
    std::string cls = to_string(c.verdict);
    for (auto& ch : cls)
      if (ch == ' ') ch = '-';
    h += fmt::format(
        "<tr class=\"{}\" id=\"{}\" data-model-si=\"{:.17g}\"><td>{}</td><td>{}</td><td>{}</td><td class=\"m\">{}</td><td>{}</td>"
        "<td class=\"v\">{}</td><td>{}</td><td><code>{}</code>{}</td></tr>\n",
        cls, html_escape(c.id), c.model_si, html_escape(c.where), html_escape(c.claim), html_escape(c.paper_text),
        html_escape(fmt::format("{:.4g}", c.model_value)), html_escape(c.unit), to_string(c.verdict), html_escape(c.reason),
        c.cli.empty() ? "—" : html_escape("scanbound --json " + c.cli),
        c.json_pointer.empty() ? "" : "<br>key <code>" + html_escape(c.json_pointer) + "</code>");
  }
  h += "</table>\n<h2>Figures</h2>\n";
  for (std::size_t i = 0; i < figures.size(); ++i) {
    h += "<figure id=\"" + html_escape(figures[i].id) + "\">\n";
    if (i < svgs.size()) h += svgs[i];
    h += "\n<figcaption><b>" + html_escape(figures[i].figure.title) + ".</b> " + html_escape(figures[i].caption) +
         "</figcaption>\n</figure>\n";
  }
  h += "</body></html>\n";
  return h;
}

PaperOutput write_paper(const std::string& dir, const PaperOptions& opt) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw InputError("-o", dir, "cannot be created as a folder");
  plot::check_plot_path((fs::path(dir) / "fig.svg").string(), "-o");
  PaperOutput out;
  out.claims = paper_claims();
  const auto figs = paper_figures();
  std::vector<std::string> svgs;
  for (const auto& f : figs) {
    const std::string path = (fs::path(dir) / (f.id + ".svg")).string();
    plot::render(f.figure, path, {opt.keep_scripts});
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string svg = ss.str();
    const auto pos = svg.find("<svg");
    svgs.push_back(pos == std::string::npos ? std::string() : svg.substr(pos));
    out.files.push_back(path);
  }
  const std::string index = (fs::path(dir) / "index.html").string();
  write_file_atomic(index, paper_index_html(out.claims, figs, svgs));
  out.files.push_back(index);
  return out;
}

}  // namespace scanbound::paper
