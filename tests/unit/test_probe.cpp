// Probe models: modal, physical, transfer function; derived quantities against closed forms and
// against direct numerical evaluation of H(jw); the paper's parameter faults as documented facts;
// probe TOML files (round trip, errors, the examples in examples/).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/probe.hpp"
#include "support.hpp"

using namespace scanbound;
namespace fs = std::filesystem;

namespace {
constexpr double pi = std::numbers::pi;

// |H(j w)| evaluated directly from the polynomial, not from the engine.
double gain(double wn, double xi, double w) {
  const std::complex<double> s(0, w);
  return std::abs(wn * wn / (s * s + 2 * xi * wn * s + wn * wn));
}

// Maximum of |H| by golden-section search on [lo, hi] (unimodal there).
double argmax_gain(double wn, double xi, double lo, double hi) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = lo, b = hi;
  for (int i = 0; i < 200; ++i) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (gain(wn, xi, c) > gain(wn, xi, d))
      b = d;
    else
      a = c;
  }
  return 0.5 * (a + b);
}

using scanbound::test::expect_input_error;
}  // namespace

TEST(Probe, ModalDerivedQuantities) {
  for (double xi : {1e-4, 0.02, 0.3, 0.7, 0.70710678, 0.75, 1.0, 1.5, 5.0}) {
    SCOPED_TRACE(xi);
    const double fn = 160.0;
    const Probe p = probe_from_modal(fn, xi, 1.0);
    const auto c = characteristics(p);
    const double wn = 2 * pi * fn;
    EXPECT_NEAR(p.natural_frequency_rad_s, wn, 1e-12 * wn);
    EXPECT_NEAR(c.natural_frequency_hz, fn, 1e-12 * fn);
    EXPECT_NEAR(c.angular_natural_frequency_rad_s, wn, 1e-12 * wn);
    EXPECT_EQ(c.damping_ratio, xi);
    EXPECT_NEAR(c.group_delay_s, 2 * xi / wn, 1e-15);
    EXPECT_NEAR(c.quality_factor, 1 / (2 * xi), 1e-12 / xi);
    EXPECT_EQ(c.static_gain, 1.0);
    // damped frequency: imaginary part of the poles -xi w_n +- j w_n sqrt(1 - xi^2)
    if (xi < 1) {
      const std::complex<double> pole = -xi * wn + std::sqrt(std::complex<double>(xi * xi * wn * wn - wn * wn));
      EXPECT_NEAR(c.damped_frequency_hz, std::fabs(pole.imag()) / (2 * pi), 1e-9 * fn);
    } else {
      EXPECT_TRUE(std::isnan(c.damped_frequency_hz));
    }
    // resonance: where |H| peaks, found numerically; none (NaN) when |H| is monotone (xi >= 1/sqrt 2)
    if (xi < 0.7) {
      const double wpk = argmax_gain(wn, xi, 1e-6 * wn, 1.5 * wn);
      EXPECT_NEAR(c.resonance_frequency_hz, wpk / (2 * pi), 1e-6 * fn);
      EXPECT_NEAR(c.peak_gain, gain(wn, xi, wpk), 1e-10 * c.peak_gain);
    } else if (xi > 0.7072) {
      EXPECT_TRUE(std::isnan(c.resonance_frequency_hz));
      EXPECT_TRUE(std::isnan(c.peak_gain));
    }
    // frequency response against the polynomial
    for (double r : {0.0, 0.1, 0.9, 1.0, 1.1, 10.0}) {
      const std::complex<double> s(0, r * wn);
      const auto Href = wn * wn / (s * s + 2 * xi * wn * s + wn * wn);
      const auto H = frequency_response(p, r * wn);
      EXPECT_NEAR(std::abs(H - Href), 0.0, 1e-13 * std::abs(Href));
    }
  }
}

TEST(Probe, GroupDelayIsTheLowFrequencyPhaseSlope) {
  const Probe p = probe_from_modal(523.0, 0.37);
  const double w = 1e-4 * p.natural_frequency_rad_s;
  const double dphi = std::arg(frequency_response(p, w)) - std::arg(frequency_response(p, -w));
  // -d(arg H)/dw at w -> 0 (the correction is O((w/w_n)^2) = 1e-8 here)
  EXPECT_NEAR(-dphi / (2 * w), group_delay(p), 1e-7 * group_delay(p));
}

TEST(Probe, PhysicalParameters) {
  PhysicalInput in;
  in.inertia_kg_m2 = 3e-6;
  in.damping_n_m_s_rad = 1.2e-4;
  in.stiffness_n_m_rad = 4.5;
  in.stylus_length_m = 0.04;
  in.sensor_arm_m = 0.02;
  in.contact_stiffness_n_m = 800;
  const Probe p = probe_from_physical(in);
  EXPECT_NEAR(p.natural_frequency_rad_s, std::sqrt(4.5 / 3e-6), 1e-9);
  EXPECT_NEAR(p.damping_ratio, 1.2e-4 / (2 * std::sqrt(4.5 * 3e-6)), 1e-14);
  EXPECT_NEAR(p.static_gain, 800 * 0.04 * 0.02 / 4.5, 1e-14);
  EXPECT_EQ(p.source, "physical");
  ASSERT_TRUE(p.physical.has_value());
  EXPECT_DOUBLE_EQ(p.physical->damping_n_m_s_rad, 1.2e-4);
  EXPECT_NEAR(characteristics(p).static_gain, 800 * 0.04 * 0.02 / 4.5, 1e-14);

  // damping ratio instead of c: c is derived as 2 xi sqrt(k J)
  PhysicalInput in2 = in;
  in2.damping_n_m_s_rad.reset();
  in2.damping_ratio = 0.4;
  const Probe p2 = probe_from_physical(in2);
  EXPECT_DOUBLE_EQ(p2.damping_ratio, 0.4);
  EXPECT_NEAR(p2.physical->damping_n_m_s_rad, 0.8 * std::sqrt(4.5 * 3e-6), 1e-15);

  // both, agreeing within 1 %: accepted
  PhysicalInput in3 = in;
  in3.damping_ratio = *in.damping_n_m_s_rad / (2 * std::sqrt(4.5 * 3e-6)) * 1.005;
  EXPECT_NO_THROW(probe_from_physical(in3));
}

TEST(Probe, TransferFunction) {
  // b0 / (a2 s^2 + a1 s + a0): w_n^2 = a0/a2, 2 xi w_n = a1/a2
  const Probe p = probe_from_transfer_function({2.0, 0.5, 30.0, 2.0e5});
  const double wn = std::sqrt(2.0e5 / 0.5);
  EXPECT_NEAR(p.natural_frequency_rad_s, wn, 1e-10 * wn);
  EXPECT_NEAR(p.damping_ratio, 30.0 / 0.5 / (2 * wn), 1e-14);
  EXPECT_EQ(p.static_gain, 1.0);
  // the same system with all coefficients negated
  const Probe q = probe_from_transfer_function({-2.0, -0.5, -30.0, -2.0e5});
  EXPECT_NEAR(q.natural_frequency_rad_s, wn, 1e-10 * wn);
  EXPECT_NEAR(q.damping_ratio, p.damping_ratio, 1e-14);
}

// ---- the paper's parameter faults, as documented facts ----------------------------------------

// The paper's faults, each shown by what the library computes from the paper's printed numbers
// (the numbers typed here are the paper's; every value compared is the library's).
TEST(PaperFaults, Table1PrintedDampingIsXiTimesOneSixtyRadPerSecond) {
  const double J = 2.2e-5, k = 22.234;  // Table 1
  PhysicalInput in;
  in.inertia_kg_m2 = J;
  in.stiffness_n_m_rad = k;
  in.stylus_length_m = 0.05;
  in.sensor_arm_m = 0.026;
  in.contact_stiffness_n_m = 574;
  // Table 1's xi = 0.02 on its own J and k_sp: w_n = 1005.3 rad/s (160 Hz) and c = 8.85e-4.
  in.damping_ratio = 0.02;
  const Probe right = probe_from_physical(in);
  EXPECT_NEAR(right.natural_frequency_rad_s, 1005.3, 0.05);
  EXPECT_NEAR(characteristics(right).natural_frequency_hz, 160.0, 0.01);
  ASSERT_TRUE(right.physical.has_value());
  EXPECT_NEAR(right.physical->damping_n_m_s_rad, 8.85e-4, 0.005e-4);
  // The printed c = 1.41e-4 alone means xi = 0.0032.
  in.damping_ratio.reset();
  in.damping_n_m_s_rad = 1.41e-4;
  EXPECT_NEAR(probe_from_physical(in).damping_ratio, 0.0032, 0.00005);
  // It is what xi = 0.02 gives on a probe whose w_n is 160 rad/s (k_sp = 160^2 J): "160" taken as rad/s.
  PhysicalInput slip = in;
  slip.damping_n_m_s_rad.reset();
  slip.damping_ratio = 0.02;
  slip.stiffness_n_m_rad = 160.0 * 160.0 * J;
  const Probe p160 = probe_from_physical(slip);
  EXPECT_NEAR(p160.natural_frequency_rad_s, 160.0, 1e-9);
  EXPECT_NEAR(p160.physical->damping_n_m_s_rad, 1.41e-4, 0.005e-4);

  // The preset is the corrected one: xi = 0.02, w_n = 1005.3 rad/s, c = 8.85e-4.
  const Probe t1 = builtin_probe("paper-table1");
  EXPECT_NEAR(t1.natural_frequency_rad_s, right.natural_frequency_rad_s, 1e-9 * right.natural_frequency_rad_s);
  EXPECT_DOUBLE_EQ(t1.damping_ratio, 0.02);
  ASSERT_TRUE(t1.physical.has_value());
  EXPECT_NEAR(t1.physical->damping_n_m_s_rad, 8.846e-4, 0.001e-4);
  EXPECT_NEAR(t1.static_gain, 574 * 0.05 * 0.026 / 22.234, 1e-12);  // K0 = k_s L_s L_1 / k_sp
  EXPECT_NE(t1.note.find("1.41e-4"), std::string::npos) << t1.note;
  EXPECT_NE(t1.note.find("8.85e-4"), std::string::npos) << t1.note;

  // Building Table 1's physical input with the printed c AND xi = 0.02 contradicts.
  in.damping_n_m_s_rad = 1.41e-4;
  in.damping_ratio = 0.02;
  expect_input_error([&] { (void)probe_from_physical(in); }, {"damping", "contradicts", "0.02", "0.003188"});
  // With the corrected c both agree.
  in.damping_n_m_s_rad = 8.85e-4;
  EXPECT_NEAR(probe_from_physical(in).damping_ratio, 0.02, 1e-12);
}

TEST(PaperFaults, Eq10IsA160HzProbeNotThe144HzPrototype) {
  // Eq. 10 as printed: G(s) = 13 / (0.22 s^2 + 8.9573 s + 222300).
  const Probe eq10 = probe_from_transfer_function({13, 0.22, 8.9573, 222300});
  EXPECT_NEAR(characteristics(eq10).natural_frequency_hz, 159.98, 0.005);
  EXPECT_NEAR(eq10.damping_ratio, 0.02025, 0.000005);
  const Probe e = builtin_probe("paper-eq10");
  EXPECT_NEAR(characteristics(e).natural_frequency_hz, characteristics(eq10).natural_frequency_hz, 1e-9);
  EXPECT_NEAR(e.damping_ratio, eq10.damping_ratio, 1e-12);
  const Probe proto = builtin_probe("paper-prototype");
  EXPECT_GT(std::fabs(characteristics(e).natural_frequency_hz - characteristics(proto).natural_frequency_hz), 15.0);
  EXPECT_GT(std::fabs(e.damping_ratio - proto.damping_ratio), 0.002);
  EXPECT_NE(e.note.find("159.98"), std::string::npos) << e.note;

  // Sec. IV-A's "xi w_n = 3.204" for the 144 Hz / 0.0225 prototype: the library's xi w_n is 20.36 1/s;
  // 3.204 gives 0.0225 only divided by f_n in Hz (0.02225, itself 1.1 % below the printed 0.0225),
  // while divided by w_n in rad/s it would be 0.0035.
  EXPECT_NEAR(characteristics(proto).natural_frequency_hz, 144.0, 1e-12);
  EXPECT_DOUBLE_EQ(proto.damping_ratio, 0.0225);
  EXPECT_NEAR(proto.damping_ratio * proto.natural_frequency_rad_s, 20.36, 0.005);
  EXPECT_NEAR(3.204 / characteristics(proto).natural_frequency_hz, 0.02225, 0.000001);
  EXPECT_NEAR(3.204 / proto.natural_frequency_rad_s, 0.0035, 0.00005);
  EXPECT_NEAR(proto.natural_frequency_rad_s, 904.78, 0.005);
  EXPECT_NE(proto.note.find("3.204"), std::string::npos) << proto.note;
}

TEST(Probe, PresetsAndUnknownNames) {
  EXPECT_EQ(builtin_probe_names(), (std::vector<std::string>{"paper-table1", "paper-eq10", "paper-prototype"}));
  for (const auto& n : builtin_probe_names()) EXPECT_EQ(resolve_probe(n).name, n);
  expect_input_error([] { (void)builtin_probe("paper-table2"); }, {"probe", "paper-table2", "paper-table1"});
  expect_input_error([] { (void)resolve_probe("no-such-probe"); }, {"no-such-probe"});
  expect_input_error([] { (void)resolve_probe("/nonexistent/dir/p.toml"); }, {"/nonexistent/dir/p.toml", "does not exist"});
}

// ---- bad input: xi <= 0, w_n <= 0, NaN/inf ---------------------------------------------------

TEST(Probe, InvalidModalValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  expect_input_error([] { (void)probe_from_modal(160, 0); }, {"damping ratio", "0"});
  expect_input_error([] { (void)probe_from_modal(160, -0.1); }, {"damping ratio", "-0.1"});
  expect_input_error([] { (void)probe_from_modal(0, 0.02); }, {"natural_frequency", "0"});
  expect_input_error([] { (void)probe_from_modal(-5, 0.02); }, {"natural_frequency", "-5"});
  expect_input_error([&] { (void)probe_from_modal(nan, 0.02); }, {"natural_frequency", "nan"});
  expect_input_error([&] { (void)probe_from_modal(inf, 0.02); }, {"natural_frequency", "inf"});
  expect_input_error([&] { (void)probe_from_modal(160, nan); }, {"damping ratio", "nan"});
  expect_input_error([&] { (void)probe_from_modal(160, inf); }, {"damping ratio"});
  expect_input_error([&] { (void)probe_from_modal(160, 0.02, 0.0); }, {"static gain"});
  expect_input_error([&] { (void)probe_from_modal(160, 0.02, nan); }, {"static gain"});
  Probe p = probe_from_modal(160, 0.02);
  p.natural_frequency_rad_s = -1;
  EXPECT_THROW(validate(p), InputError);
}

TEST(Probe, InvalidPhysicalValues) {
  PhysicalInput base;
  base.inertia_kg_m2 = 2.2e-5;
  base.damping_ratio = 0.02;
  base.stiffness_n_m_rad = 22.234;
  base.stylus_length_m = 0.05;
  base.sensor_arm_m = 0.026;
  base.contact_stiffness_n_m = 574;
  EXPECT_NO_THROW(probe_from_physical(base));
  auto with = [&](auto mod) {
    PhysicalInput in = base;
    mod(in);
    return in;
  };
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.inertia_kg_m2 = 0; })); }, {"inertia"});
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.stiffness_n_m_rad = -1; })); }, {"stiffness"});
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.stylus_length_m = 0; })); }, {"stylus_length"});
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.sensor_arm_m = NAN; })); }, {"sensor_arm"});
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.contact_stiffness_n_m = 0; })); },
                     {"contact_stiffness"});
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.damping_ratio.reset(); })); }, {"damping", "required"});
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.damping_ratio = 0; })); }, {"damping_ratio"});
  expect_input_error([&] { (void)probe_from_physical(with([](auto& i) { i.damping_ratio = NAN; })); }, {"damping_ratio"});
  expect_input_error(
      [&] {
        (void)probe_from_physical(with([](auto& i) {
          i.damping_ratio.reset();
          i.damping_n_m_s_rad = 0;
        }));
      },
      {"damping"});
}

TEST(Probe, InvalidTransferFunctions) {
  expect_input_error([] { (void)probe_from_transfer_function({13, 0.22, 8.9573, -222300}); }, {"denominator"});
  expect_input_error([] { (void)probe_from_transfer_function({13, 0, 8.9573, 222300}); }, {"denominator"});
  expect_input_error([] { (void)probe_from_transfer_function({13, 0.22, 0, 222300}); }, {"damping ratio"});
  expect_input_error([] { (void)probe_from_transfer_function({13, 0.22, -8.9573, 222300}); }, {"damping ratio"});
  expect_input_error([] { (void)probe_from_transfer_function({0, 0.22, 8.9573, 222300}); }, {"numerator"});
  expect_input_error([] { (void)probe_from_transfer_function({13, NAN, 8.9573, 222300}); }, {"nan"});
}

// ---- probe files -------------------------------------------------------------------------------

namespace {
void expect_same_probe(const Probe& a, const Probe& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.source, b.source);
  EXPECT_NEAR(a.natural_frequency_rad_s, b.natural_frequency_rad_s, 1e-12 * a.natural_frequency_rad_s);
  EXPECT_NEAR(a.damping_ratio, b.damping_ratio, 1e-12 * a.damping_ratio);
  EXPECT_NEAR(a.static_gain, b.static_gain, 1e-12 * a.static_gain);
  EXPECT_EQ(a.physical.has_value(), b.physical.has_value());
  if (a.physical && b.physical) {
    EXPECT_NEAR(a.physical->inertia_kg_m2, b.physical->inertia_kg_m2, 1e-12 * a.physical->inertia_kg_m2);
    EXPECT_NEAR(a.physical->damping_n_m_s_rad, b.physical->damping_n_m_s_rad, 1e-12 * a.physical->damping_n_m_s_rad);
    EXPECT_NEAR(a.physical->contact_stiffness_n_m, b.physical->contact_stiffness_n_m, 1e-9);
  }
  EXPECT_EQ(a.transfer_function.has_value(), b.transfer_function.has_value());
  if (a.transfer_function && b.transfer_function) {
    EXPECT_DOUBLE_EQ(a.transfer_function->b0, b.transfer_function->b0);
    EXPECT_DOUBLE_EQ(a.transfer_function->a2, b.transfer_function->a2);
    EXPECT_DOUBLE_EQ(a.transfer_function->a1, b.transfer_function->a1);
    EXPECT_DOUBLE_EQ(a.transfer_function->a0, b.transfer_function->a0);
  }
  EXPECT_EQ(a.uncertainty.has_value(), b.uncertainty.has_value());
  if (a.uncertainty && b.uncertainty) {
    EXPECT_DOUBLE_EQ(a.uncertainty->natural_frequency_hz, b.uncertainty->natural_frequency_hz);
    EXPECT_DOUBLE_EQ(a.uncertainty->damping_ratio, b.uncertainty->damping_ratio);
    EXPECT_EQ(a.uncertainty->method, b.uncertainty->method);
  }
}
}  // namespace

TEST(ProbeFile, ParsesEachModelTable) {
  const Probe m = parse_probe_toml(R"(name = "m1"
[modal]
natural_frequency = "2.5kHz"
damping_ratio = 0.3
static_gain = 0.5
)");
  EXPECT_EQ(m.name, "m1");
  EXPECT_NEAR(m.natural_frequency_rad_s, 2 * pi * 2500, 1e-9);
  EXPECT_DOUBLE_EQ(m.damping_ratio, 0.3);
  EXPECT_DOUBLE_EQ(m.static_gain, 0.5);

  const Probe r = parse_probe_toml("[modal]\nnatural_frequency = \"1005.3 rad/s\"\ndamping_ratio = 1\n");
  EXPECT_NEAR(r.natural_frequency_rad_s, 1005.3, 1e-9);
  EXPECT_EQ(r.static_gain, 1.0);

  const Probe ph = parse_probe_toml(R"([physical]
inertia = "2.2e-5 kg*m^2"
damping = "8.85e-4 N*m*s/rad"
stiffness = "22.234 N*m/rad"
stylus_length = "50mm"
sensor_arm = "26 mm"
contact_stiffness = "574 N/m"
)");
  EXPECT_NEAR(ph.natural_frequency_rad_s, std::sqrt(22.234 / 2.2e-5), 1e-9);
  EXPECT_NEAR(ph.damping_ratio, 8.85e-4 / (2 * std::sqrt(22.234 * 2.2e-5)), 1e-12);
  EXPECT_NEAR(ph.static_gain, 574 * 0.05 * 0.026 / 22.234, 1e-12);

  const Probe tf = parse_probe_toml(R"([transfer_function]
numerator = [13.0]
denominator = [0.22, 8.9573, 222300.0]
)");
  EXPECT_NEAR(tf.natural_frequency_rad_s, std::sqrt(222300 / 0.22), 1e-9);
  EXPECT_NEAR(tf.damping_ratio, 8.9573 / (2 * std::sqrt(222300 * 0.22)), 1e-14);
}

TEST(ProbeFile, RoundTripsEveryModelWithUncertainty) {
  ProbeUncertainty u;
  u.natural_frequency_hz = 0.37;
  u.damping_ratio = 0.0011;
  u.method = "free-decay fit";

  Probe modal = probe_from_modal(144.0, 0.0225, 0.8, "proto");
  modal.uncertainty = u;
  Probe phys = builtin_probe("paper-table1");
  phys.uncertainty = u;
  Probe tf = builtin_probe("paper-eq10");
  tf.uncertainty = u;
  Probe overdamped = probe_from_modal(20.0, 3.5, 1.0, "slow");

  const auto dir = test::temp_dir("probe-roundtrip");
  for (const Probe* p : {&modal, &phys, &tf, &overdamped}) {
    SCOPED_TRACE(p->name);
    const std::string text = probe_to_toml(*p);
    expect_same_probe(*p, parse_probe_toml(text, "text"));
    const std::string path = (dir / (p->name + ".toml")).string();
    save_probe_file(*p, path);
    expect_same_probe(*p, load_probe_file(path));
    expect_same_probe(*p, resolve_probe(path));
  }
  fs::remove_all(dir);
}

TEST(ProbeFile, MissingAndContradictoryFields) {
  // missing fields
  expect_input_error([] { (void)parse_probe_toml("[modal]\ndamping_ratio = 0.02\n"); }, {"modal.natural_frequency", "required"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\n"); }, {"modal.damping_ratio", "required"});
  expect_input_error(
      [] {
        (void)parse_probe_toml(R"([physical]
inertia = "2.2e-5 kg*m^2"
stiffness = "22.234 N*m/rad"
stylus_length = "50mm"
sensor_arm = "26mm"
contact_stiffness = "574 N/m"
)");
      },
      {"damping", "required"});
  expect_input_error(
      [] {
        (void)parse_probe_toml(R"([physical]
inertia = "2.2e-5 kg*m^2"
damping_ratio = 0.02
stylus_length = "50mm"
sensor_arm = "26mm"
contact_stiffness = "574 N/m"
)");
      },
      {"physical.stiffness", "required"});
  expect_input_error([] { (void)parse_probe_toml("[transfer_function]\nnumerator = [13.0]\n"); },
                     {"transfer_function.denominator", "required"});
  expect_input_error([] { (void)parse_probe_toml("[transfer_function]\nnumerator = [13.0]\ndenominator = [0.22, 8.9]\n"); },
                     {"denominator", "three"});
  expect_input_error([] { (void)parse_probe_toml("name = \"x\"\n"); }, {"exactly one"});
  expect_input_error([] { (void)parse_probe_toml(""); }, {"exactly one"});

  // contradictory: both c and xi that disagree (Table 1's printed c with xi = 0.02)
  expect_input_error(
      [] {
        (void)parse_probe_toml(R"([physical]
inertia = "2.2e-5 kg*m^2"
damping = "1.41e-4 N*m*s/rad"
damping_ratio = 0.02
stiffness = "22.234 N*m/rad"
stylus_length = "50mm"
sensor_arm = "26mm"
contact_stiffness = "574 N/m"
)");
      },
      {"damping", "0.000141", "contradicts", "0.02"});

  // two model tables
  expect_input_error(
      [] {
        (void)parse_probe_toml(R"([modal]
natural_frequency = "160Hz"
damping_ratio = 0.02
[transfer_function]
numerator = [13.0]
denominator = [0.22, 8.9573, 222300.0]
)");
      },
      {"2 model tables", "exactly one"});
}

// Issue 15 item 3: values where the model's arithmetic fails are refused with the range, not passed
// on to give a "verified 0 m" or a -nan curve.
TEST(Probe, ValuesOutsideTheModelsRangeAreRefused) {
  expect_input_error([] { (void)probe_from_modal(160, 1e308); }, {"damping ratio", "1e+308", "[1e-06, 1000]"});
  expect_input_error([] { (void)probe_from_modal(160, 1e-9); }, {"damping ratio", "1e-09", "[1e-06, 1000]"});
  expect_input_error([] { (void)probe_from_modal(1e-300, 0.02); }, {"natural frequency f_n", "1e-300 Hz", "[0.001, 1e+07]"});
  expect_input_error([] { (void)probe_from_modal(1e9, 0.02); }, {"natural frequency f_n", "1e+09 Hz", "1e+07"});
  expect_input_error([] { (void)probe_from_modal(160, 0.02, 1e12); }, {"static gain", "[1e-09, 1e+09]"});
  // The ends of the range are a probe: a 1 mHz and a 10 MHz one, xi from 1e-6 to 1e3.
  EXPECT_NO_THROW(probe_from_modal(1e-3, 1e-6));
  EXPECT_NO_THROW(probe_from_modal(1e7, 1e3));
  // A model key that is not a table ("modal = 5" gave f_n = 0 Hz and was written back unreadable).
  expect_input_error([] { (void)parse_probe_toml("modal = 5\n"); }, {"modal", "5", "must be a table"});
}

TEST(ProbeFile, UnknownKeysBareNumbersAndBadValues) {
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\nmass = 3\n"); },
                     {"modal", "mass", "not a known key"});
  expect_input_error([] { (void)parse_probe_toml("colour = \"red\"\n[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n"); },
                     {"colour", "not a known key"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n[uncertainty]\nfoo = 1\n"); },
                     {"uncertainty", "foo"});
  // bare numbers for dimensional fields
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = 160\ndamping_ratio = 0.02\n"); },
                     {"modal.natural_frequency", "160", "units", "Hz"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160\"\ndamping_ratio = 0.02\n"); },
                     {"modal.natural_frequency", "bare number", "Hz"});
  expect_input_error(
      [] {
        (void)parse_probe_toml(R"([physical]
inertia = 2.2e-5
damping_ratio = 0.02
stiffness = "22.234 N*m/rad"
stylus_length = "50mm"
sensor_arm = "26mm"
contact_stiffness = "574 N/m"
)");
      },
      {"physical.inertia", "kg*m^2"});
  expect_input_error(
      [] {
        (void)parse_probe_toml(R"([physical]
inertia = "2.2e-5 kg*m^2"
damping_ratio = 0.02
stiffness = "22.234 N*m/rad"
stylus_length = 0.05
sensor_arm = "26mm"
contact_stiffness = "574 N/m"
)");
      },
      {"physical.stylus_length", "units"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0.02\n[uncertainty]\nnatural_frequency = 0.4\n"); },
                     {"uncertainty.natural_frequency"});
  // wrong units, damping ratio <= 0, NaN, a string for a dimensionless value, not TOML
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160mm\"\ndamping_ratio = 0.02\n"); },
                     {"modal.natural_frequency", "unit"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = 0\n"); },
                     {"damping"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = -0.5\n"); },
                     {"damping"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"0Hz\"\ndamping_ratio = 0.02\n"); },
                     {"natural_frequency"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"nan Hz\"\ndamping_ratio = 0.02\n"); },
                     {"natural_frequency", "finite"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = nan\n"); },
                     {"modal.damping_ratio", "finite"});
  expect_input_error([] { (void)parse_probe_toml("[modal]\nnatural_frequency = \"160Hz\"\ndamping_ratio = \"0.02\"\n"); },
                     {"modal.damping_ratio", "number"});
  expect_input_error([] { (void)parse_probe_toml("[modal\nnatural_frequency = \"160Hz\"\n", "bad.toml"); },
                     {"bad.toml", "TOML"});
  expect_input_error(
      [] {
        (void)parse_probe_toml(R"([physical]
inertia = "2.2e-5 kg*m^2"
damping = "-1e-4 N*m*s/rad"
stiffness = "22.234 N*m/rad"
stylus_length = "50mm"
sensor_arm = "26mm"
contact_stiffness = "574 N/m"
)");
      },
      {"physical.damping"});
}

TEST(ProbeFile, ExamplesLoad) {
  const Probe modal = load_probe_file(test::source_path("examples/data/probe-modal.toml"));
  // the paper's prototype: f_n = 144 Hz, xi = 0.0225, K0 = 1, with its [uncertainty] table
  EXPECT_EQ(modal.source, "modal");
  EXPECT_EQ(modal.name, "prototype-modal");
  EXPECT_NEAR(modal.natural_frequency_rad_s, 2 * pi * 144.0, 1e-12 * 2 * pi * 144.0);
  EXPECT_DOUBLE_EQ(modal.damping_ratio, 0.0225);
  EXPECT_DOUBLE_EQ(modal.static_gain, 1.0);
  ASSERT_TRUE(modal.uncertainty.has_value());
  EXPECT_DOUBLE_EQ(modal.uncertainty->natural_frequency_hz, 0.5);
  EXPECT_DOUBLE_EQ(modal.uncertainty->damping_ratio, 0.001);
  EXPECT_EQ(modal.uncertainty->method, "free-decay fit (paper Fig. 9)");

  // Paper Table 1 with the corrected c = 8.85e-4 N m s/rad: xi = 0.02, f_n = 160 Hz
  const Probe phys = load_probe_file(test::source_path("examples/data/probe-physical.toml"));
  EXPECT_EQ(phys.source, "physical");
  EXPECT_NEAR(phys.natural_frequency_rad_s / (2 * pi), 160.0, 0.01);
  EXPECT_NEAR(phys.damping_ratio, 0.02, 0.0001);
  EXPECT_NEAR(phys.static_gain, 574 * 0.05 * 0.026 / 22.234, 1e-9);

  // Eq. 10: f_n = 159.98 Hz, xi = 0.02025
  const Probe tf = load_probe_file(test::source_path("examples/data/probe-transfer-function.toml"));
  EXPECT_EQ(tf.source, "transfer_function");
  EXPECT_NEAR(tf.natural_frequency_rad_s / (2 * pi), 159.98, 0.005);
  EXPECT_NEAR(tf.damping_ratio, 0.02025, 0.000005);
}
