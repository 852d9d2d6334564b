// Free-decay identification against synthetic recordings made from the model's closed form
// (free_decay_synth.hpp), with seeded noise.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "free_decay_synth.hpp"
#include "scanbound/identify.hpp"
#include "scanbound/probe.hpp"
#include "support.hpp"

using namespace scanbound;
using scanbound::test::DecaySpec;
using scanbound::test::make_decay;

namespace {

IdentifyResult identify(const DecaySpec& p, const IdentifyOptions& opt = {}) {
  const auto r = make_decay(p);
  return identify_free_decay(make_uniform_signal(r.t, r.z), opt);
}

std::string describe(const DecaySpec& p) {
  return "f_n " + std::to_string(p.natural_frequency_hz) + " Hz, xi " + std::to_string(p.damping_ratio) + ", fs/f_n " +
         std::to_string(p.sampling_ratio) + ", noise " + std::to_string(p.noise) + ", seed " + std::to_string(p.seed);
}

}  // namespace

// The precision target: f_n within 0.05 % and xi within 2 % at SNR >= 40 dB (noise 1 % of B),
// over f_n 20 Hz - 2 kHz, sampling 5-20x f_n, with offset, drift and a contact segment.
// At 40 dB this holds for light damping (xi <= 0.02 here). A heavily damped decay holds only a few
// cycles, and the data themselves then do not determine f_n to 0.05 % at 40 dB: the fit's
// uncertainty (validated by the coverage test below) already exceeds the target, so those cases are
// checked at the SNR where the target is statistically reachable (70 dB), and the test asserts that
// at 40 dB it is the information, not the algorithm, that falls short.
TEST(Identify, PrecisionAcrossTheRangeAt40dB) {
  unsigned seed = 11;
  for (double fn : {20.0, 144.0, 2000.0})
    for (double q : {5.0, 10.0, 20.0})
      for (double xi : {0.002, 0.0225}) {
        DecaySpec p;
        p.natural_frequency_hz = fn;
        p.damping_ratio = xi;
        p.sampling_ratio = q;
        p.noise = 0.01;
        p.drift_m_s = 1e-7 * fn;
        p.seed = seed++;
        const auto r = identify(p);
        SCOPED_TRACE(describe(p));
        ASSERT_EQ(r.status, Status::ok) << r.message;
        EXPECT_GE(r.snr_db, 39.0);
        EXPECT_LT(std::abs(r.natural_frequency_hz / fn - 1), 5e-4);
        EXPECT_LT(std::abs(r.damping_ratio / xi - 1), 0.02);
      }
}

TEST(Identify, HeavyDampingPrecisionWhereTheDataAllowIt) {
  unsigned seed = 101;
  for (double fn : {20.0, 2000.0})
    for (double q : {5.0, 20.0})
      for (double xi : {0.05, 0.1, 0.2}) {
        DecaySpec p;
        p.natural_frequency_hz = fn;
        p.damping_ratio = xi;
        p.sampling_ratio = q;
        p.seed = seed++;
        SCOPED_TRACE(describe(p));
        p.noise = 10e-3;  // 40 dB: the reported uncertainty is what limits
        const auto r40 = identify(p);
        ASSERT_TRUE(r40.has_estimate()) << r40.message;
        EXPECT_LT(std::abs(r40.natural_frequency_hz - fn), 4 * r40.natural_frequency_uncertainty_hz);
        EXPECT_LT(std::abs(r40.damping_ratio - xi), 4 * r40.damping_ratio_uncertainty);
        p.noise = 0.3e-3;  // 70 dB
        const auto r = identify(p);
        ASSERT_EQ(r.status, Status::ok) << r.message;
        EXPECT_LT(std::abs(r.natural_frequency_hz / fn - 1), 5e-4);
        EXPECT_LT(std::abs(r.damping_ratio / xi - 1), 0.02);
      }
  // At 40 dB, xi = 0.2 sampled at 5x: the fit's own standard uncertainty of f_n is several times the
  // 0.05 % target, so no estimator could meet it on such data.
  DecaySpec p;
  p.damping_ratio = 0.2;
  p.sampling_ratio = 5;
  p.noise = 0.01;
  const auto r = identify(p);
  EXPECT_GT(r.natural_frequency_uncertainty_hz / r.natural_frequency_hz, 2 * 5e-4);
}

TEST(Identify, NoiseFreeDecayToMachinePrecision) {
  for (double xi : {0.002, 0.05, 0.2}) {
    DecaySpec p;
    p.natural_frequency_hz = 733;
    p.damping_ratio = xi;
    p.sampling_ratio = 7;
    p.noise = 0;
    const auto r = identify(p);
    SCOPED_TRACE(describe(p));
    ASSERT_EQ(r.status, Status::ok) << r.message;
    EXPECT_NEAR(r.natural_frequency_hz, 733, 733 * 1e-10);
    EXPECT_NEAR(r.damping_ratio, xi, xi * 1e-9);
    EXPECT_NEAR(r.offset_m + r.drift_m_s * (0 - r.start_time_s), p.offset_m, 1e-12);
    EXPECT_NEAR(r.drift_m_s, p.drift_m_s, 1e-12);
    // The release between samples is found to a fraction of a step.
    const auto rec = make_decay(p);
    EXPECT_NEAR(r.segment.release_time_s, rec.release_time_s, 0.05 * rec.time_step_s);
    EXPECT_TRUE(r.segment.release_in_record);
  }
}

// The reported standard uncertainties are honest: over 200 seeded trials spanning the whole range
// (f_n 20 Hz - 2 kHz, xi 0.002 - 0.2, f_s 5-20x f_n, noise 0-5 % of B, random offset, drift, contact
// length and sign of the deflection), |error| <= 2u (k = 2, 95 % nominal) in at least 90 % of the
// trials for both f_n and xi, and |error| <= u in 55-82 % (68 % nominal: neither inflated nor
// optimistic).
TEST(Identify, UncertaintiesCoverTheTruth) {
  std::mt19937_64 g(20240611);
  std::uniform_real_distribution<double> U(0, 1);
  const int trials = 200;
  int k1f = 0, k2f = 0, k1x = 0, k2x = 0, estimates = 0;
  for (int k = 0; k < trials; ++k) {
    DecaySpec p;
    p.natural_frequency_hz = 20 * std::pow(100.0, U(g));
    p.damping_ratio = 0.002 * std::pow(100.0, U(g));
    p.sampling_ratio = 5 + 15 * U(g);
    p.noise = 0.05 * U(g);
    p.offset_m = (U(g) - 0.5) * 100e-6;
    p.drift_m_s = (U(g) - 0.5) * 2e-7 * p.natural_frequency_hz;
    p.deflection_m = (10 + 30 * U(g)) * 1e-6 * (U(g) < 0.5 ? -1 : 1);
    p.contact_cycles = 3 + 17 * U(g);
    p.release_offset_samples = U(g);
    p.seed = 1000 + static_cast<unsigned>(k);
    const auto r = identify(p);
    SCOPED_TRACE(describe(p));
    ASSERT_TRUE(r.has_estimate()) << r.message;
    ++estimates;
    const double ef = std::abs(r.natural_frequency_hz - p.natural_frequency_hz) / r.natural_frequency_uncertainty_hz;
    const double ex = std::abs(r.damping_ratio - p.damping_ratio) / r.damping_ratio_uncertainty;
    k1f += ef <= 1;
    k2f += ef <= 2;
    k1x += ex <= 1;
    k2x += ex <= 2;
  }
  EXPECT_EQ(estimates, trials);
  EXPECT_GE(k2f, 0.90 * trials) << "f_n within 2u in " << k2f << " of " << trials;
  EXPECT_GE(k2x, 0.90 * trials) << "xi within 2u in " << k2x << " of " << trials;
  EXPECT_GE(k1f, 0.55 * trials);
  EXPECT_LE(k1f, 0.82 * trials);
  EXPECT_GE(k1x, 0.55 * trials);
  EXPECT_LE(k1x, 0.82 * trials);
}

// Paper Sec. IV-A, Fig. 9: the prototype (f_n = 144 Hz, xi = 0.0225) pressed 30 um into a mirror and
// released; a decay like Fig. 9(a) sampled at 5 kHz with 0.1 um noise is identified back, and the
// identified probe file is a probe file like any other.
TEST(Identify, PaperPrototypeIdentifiedBack) {
  DecaySpec p;
  p.natural_frequency_hz = 144;
  p.damping_ratio = 0.0225;
  p.sampling_ratio = 5000.0 / 144;
  p.deflection_m = 30e-6;
  p.noise = 0.1e-6 / 30e-6;
  p.contact_cycles = 30;
  p.decay_cycles = 60;
  p.tail_cycles = 40;
  const auto r = identify(p);
  ASSERT_EQ(r.status, Status::ok) << r.message;
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 5e-4);
  EXPECT_NEAR(r.damping_ratio, 0.0225, 0.0225 * 0.02);
  EXPECT_NEAR(r.decay_rate_1_s, 0.0225 * 2 * std::numbers::pi * 144, 0.02 * 0.0225 * 2 * std::numbers::pi * 144);
  // The paper's own steps (FFT peak, log-envelope fit) are reported as the starting values.
  EXPECT_NEAR(r.fft_frequency_hz, 144 * std::sqrt(1 - 0.0225 * 0.0225), 1.0);
  EXPECT_NEAR(r.envelope_damping_ratio, 0.0225, 0.0225 * 0.15);

  const Probe probe = identified_probe(r, "prototype");
  const Probe preset = builtin_probe("paper-prototype");
  EXPECT_NEAR(probe.natural_frequency_rad_s, preset.natural_frequency_rad_s, preset.natural_frequency_rad_s * 5e-4);
  EXPECT_NEAR(probe.damping_ratio, preset.damping_ratio, preset.damping_ratio * 0.02);
  const auto dir = scanbound::test::temp_dir("identify");
  const std::string path = (dir / "prototype.toml").string();
  save_probe_file(probe, path);
  const Probe back = load_probe_file(path);
  EXPECT_NEAR(back.natural_frequency_rad_s, probe.natural_frequency_rad_s, 1e-9 * probe.natural_frequency_rad_s);
  EXPECT_NEAR(back.damping_ratio, probe.damping_ratio, 1e-12);
  ASSERT_TRUE(back.uncertainty.has_value());
  EXPECT_NEAR(back.uncertainty->natural_frequency_hz, r.natural_frequency_uncertainty_hz, 1e-9);
  EXPECT_NEAR(back.uncertainty->damping_ratio, r.damping_ratio_uncertainty, 1e-12);
  std::filesystem::remove_all(dir);
}

TEST(Identify, ClippedStartIsLeftOut) {
  DecaySpec p;
  p.deflection_m = 30e-6;
  p.offset_m = 0;
  p.drift_m_s = 0;
  p.noise = 0.002;
  p.clip_m = 22e-6;  // the first peaks exceed the sensor's range
  const auto r = identify(p);
  ASSERT_EQ(r.status, Status::ok) << r.message;
  EXPECT_GT(r.segment.clipped_samples, 0u);
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 5e-4);
  EXPECT_NEAR(r.damping_ratio, 0.0225, 0.0225 * 0.02);
}

TEST(Identify, DecayAlreadyUnderWayAtTheStart) {
  DecaySpec p;
  p.contact_cycles = 0;
  p.release_offset_samples = -3.6;  // released 3.6 samples before the record starts
  const auto r = identify(p);
  ASSERT_EQ(r.status, Status::ok) << r.message;
  EXPECT_FALSE(r.segment.release_in_record);
  EXPECT_EQ(r.segment.start_index, 0u);
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 5e-4);
  EXPECT_NEAR(r.damping_ratio, 0.0225, 0.0225 * 0.02);
}

TEST(Identify, GivenReleaseAndEnd) {
  DecaySpec p;
  const auto rec = make_decay(p);
  IdentifyOptions opt;
  opt.release_time_s = rec.release_time_s + 0.002;
  opt.end_time_s = rec.release_time_s + 0.2;
  const auto r = identify_free_decay(make_uniform_signal(rec.t, rec.z), opt);
  ASSERT_EQ(r.status, Status::ok) << r.message;
  EXPECT_GE(r.segment.start_time_s, opt.release_time_s);
  EXPECT_LE(r.segment.end_time_s, opt.end_time_s + 1e-12);
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 1e-3);
}

// Outcomes that are not errors: a status, a message that says what to do, no probe.
TEST(Identify, TooFewCycles) {
  DecaySpec p;
  p.decay_cycles = 3;
  p.tail_cycles = 0;
  const auto r = identify(p);
  EXPECT_EQ(r.status, Status::too_few_cycles) << r.message;
  EXPECT_LT(r.cycles_used, 5);
  EXPECT_NE(r.message.find("record longer"), std::string::npos) << r.message;
  EXPECT_THROW(identified_probe(r), InputError);
}

TEST(Identify, LowSnr) {
  DecaySpec p;
  p.noise = 0.2;  // 14 dB
  const auto r = identify(p);
  EXPECT_EQ(r.status, Status::low_snr) << r.message;
  EXPECT_LT(r.snr_db, 20);
  EXPECT_NE(r.message.find("average several releases"), std::string::npos) << r.message;
  EXPECT_THROW(identified_probe(r), InputError);
}

TEST(Identify, NoOscillationInNoise) {
  std::mt19937_64 g(5);
  std::normal_distribution<double> nd(0, 1e-6);
  std::vector<double> t(4000), z(4000);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = 1e-3 * static_cast<double>(i);
    z[i] = 3e-6 + nd(g);
  }
  const auto r = identify_free_decay(make_uniform_signal(t, z));
  EXPECT_EQ(r.status, Status::no_oscillation) << r.message;
  EXPECT_FALSE(r.has_estimate());
  EXPECT_NE(r.message.find("release"), std::string::npos);
  EXPECT_THROW(identified_probe(r), InputError);
}

TEST(Identify, OverdampedDecay) {
  for (double xi : {0.5, 2.0}) {
    DecaySpec p;
    p.damping_ratio = xi;
    p.noise = 0.002;
    p.decay_cycles = 8;
    const auto r = identify(p);
    SCOPED_TRACE(describe(p));
    EXPECT_EQ(r.status, Status::overdamped) << r.message;
    EXPECT_NE(r.message.find("frequency response"), std::string::npos) << r.message;
    EXPECT_THROW(identified_probe(r), InputError);
  }
}

TEST(Identify, BadInputIsAnError) {
  DecaySpec p;
  auto rec = make_decay(p);
  // Fewer than 64 samples.
  std::vector<double> t(rec.t.begin(), rec.t.begin() + 40), z(rec.z.begin(), rec.z.begin() + 40);
  EXPECT_THROW(make_uniform_signal(t, z), InputError);
  // NaN.
  auto zn = rec.z;
  zn[100] = NAN;
  EXPECT_THROW(make_uniform_signal(rec.t, zn), InputError);
  // Flat.
  std::vector<double> flat(rec.z.size(), 1e-6);
  EXPECT_THROW(make_uniform_signal(rec.t, flat), InputError);
  // Repeated and decreasing time stamps.
  auto tr = rec.t;
  tr[50] = tr[49];
  EXPECT_THROW(make_uniform_signal(tr, rec.z), InputError);
  auto td = rec.t;
  std::swap(td[50], td[51]);
  EXPECT_THROW(make_uniform_signal(td, rec.z), InputError);
  // Jitter beyond 1 % of a step: an error, or resampled when asked.
  auto tj = rec.t;
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> U(-0.05, 0.05);
  for (auto& v : tj) v += U(g) * rec.time_step_s;
  try {
    make_uniform_signal(tj, rec.z);
    FAIL() << "jitter accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--resample"), std::string::npos) << e.what();
  }
  SignalOptions so;
  so.resample = true;
  const auto s = make_uniform_signal(tj, rec.z, so);
  EXPECT_TRUE(s.resampled);
  const auto r = identify_free_decay(s);
  ASSERT_TRUE(r.has_estimate()) << r.message;
  EXPECT_NEAR(r.natural_frequency_hz, 144, 144 * 2e-3);
  // Jitter within 1 % is accepted as uniform.
  auto ts = rec.t;
  for (auto& v : ts) v += 0.1 * U(g) * rec.time_step_s;
  EXPECT_NO_THROW(make_uniform_signal(ts, rec.z));
}
