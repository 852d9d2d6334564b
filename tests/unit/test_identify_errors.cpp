// The identification's own vocabulary (issue 10 item 2): every InputError of identify_free_decay and
// identified_probe names the field it is about ("IdentifyOptions.release_time_s", "UniformSignal.values",
// ...) and never a command-line flag; IdentifyStatus prints as it always has.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "free_decay_synth.hpp"
#include "scanbound/identify.hpp"

using namespace scanbound;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

UniformSignal decay() {
  const auto rec = test::make_decay(test::DecaySpec{});
  return make_uniform_signal(rec.t, rec.z);
}

// f() throws an InputError whose parameter is `field` and whose message holds no flag.
void expect_field_error(const std::string& field, const std::function<void()>& f, const std::string& words = "") {
  SCOPED_TRACE(field);
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.parameter(), field) << e.what();
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
    EXPECT_EQ(e.rule().find("--"), std::string::npos) << e.rule();
    if (!words.empty()) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  }
}

void expect_option_error(const std::string& field, const IdentifyOptions& opt, const std::string& words = "") {
  const UniformSignal s = decay();
  expect_field_error(field, [&] { (void)identify_free_decay(s, opt); }, words);
}

}  // namespace

TEST(IdentifyErrors, OptionsNameTheirFields) {
  const auto rec = test::make_decay(test::DecaySpec{});
  const double t_end = rec.t.back();
  for (double bad : {-1.0, t_end + 1, kInf, kNaN}) {
    IdentifyOptions o;
    o.release_time_s = bad;
    expect_option_error("IdentifyOptions.release_time_s", o);
  }
  {
    IdentifyOptions o;
    o.release_time_s = t_end + 1;
    expect_option_error("IdentifyOptions.release_time_s", o, "is outside the recording");
  }
  for (double bad : {-1.0, t_end + 1, kInf, kNaN}) {
    IdentifyOptions o;
    o.end_time_s = bad;
    expect_option_error("IdentifyOptions.end_time_s", o);
  }
  {
    IdentifyOptions o;
    o.release_time_s = rec.release_time_s + 0.1;
    o.end_time_s = rec.release_time_s + 0.1;  // no samples after the release
    expect_option_error("IdentifyOptions.end_time_s", o, "at least 16 samples after the release");
  }
  for (double bad : {0.0, -5.0, kInf, kNaN}) {
    IdentifyOptions o;
    o.min_cycles = bad;
    expect_option_error("IdentifyOptions.min_cycles", o);
  }
  for (double bad : {kInf, -kInf, kNaN}) {
    IdentifyOptions o;
    o.min_snr_db = bad;
    expect_option_error("IdentifyOptions.min_snr_db", o);
  }
  for (double bad : {0.0, -0.1, 1.0, 2.0, kNaN}) {
    IdentifyOptions o;
    o.max_damping_ratio = bad;
    expect_option_error("IdentifyOptions.max_damping_ratio", o);
  }
}

// Limits that are allowed: a negative SNR threshold, a damping limit just below 1, an empty
// release and end (detected).
TEST(IdentifyErrors, ValidOptionsRun) {
  const UniformSignal s = decay();
  IdentifyOptions o;
  o.min_snr_db = -10;
  o.max_damping_ratio = 0.99;
  o.min_cycles = 0.5;
  const IdentifyResult r = identify_free_decay(s, o);
  EXPECT_EQ(r.status, IdentifyStatus::ok) << r.message;
  EXPECT_FALSE(o.release_time_s.has_value());
  EXPECT_FALSE(o.end_time_s.has_value());
}

TEST(IdentifyErrors, RecordingNamesTheSignalsFields) {
  UniformSignal s;
  s.time_step_s = 1e-3;
  s.values.assign(50, 1e-6);
  expect_field_error("UniformSignal.values", [&] { (void)identify_free_decay(s); }, "at least 64 samples");
  s.values.assign(100, 1e-6);
  expect_field_error("UniformSignal.values", [&] { (void)identify_free_decay(s); }, "flat signal");
  s.values[7] = kNaN;
  expect_field_error("UniformSignal.values", [&] { (void)identify_free_decay(s); }, "sample 8 is not finite");
  for (double dt : {0.0, -1e-3, kNaN, kInf}) {
    s.time_step_s = dt;
    expect_field_error("UniformSignal.time_step_s", [&] { (void)identify_free_decay(s); });
  }
}

TEST(IdentifyErrors, NoProbeWithoutAModelNamesTheStatus) {
  test::DecaySpec p;
  p.decay_cycles = 3;
  p.tail_cycles = 0;
  const auto rec = test::make_decay(p);
  const IdentifyResult r = identify_free_decay(make_uniform_signal(rec.t, rec.z));
  ASSERT_EQ(r.status, IdentifyStatus::too_few_cycles) << r.message;
  expect_field_error("IdentifyResult.status", [&] { (void)identified_probe(r); }, "'too_few_cycles'");
  expect_field_error("IdentifyResult.status", [] { (void)identified_probe(IdentifyResult{}); }, "'no_oscillation'");
}

// No library message names a flag, whatever the outcome.
TEST(IdentifyErrors, StatusMessagesNameNoFlag) {
  for (double xi : {0.0225, 0.5}) {
    for (double noise : {0.01, 0.3}) {
      test::DecaySpec p;
      p.damping_ratio = xi;
      p.noise = noise;
      const auto rec = test::make_decay(p);
      const IdentifyResult r = identify_free_decay(make_uniform_signal(rec.t, rec.z));
      EXPECT_EQ(r.message.find("--"), std::string::npos) << r.message;
      EXPECT_EQ(r.segment.description.find("--"), std::string::npos) << r.segment.description;
    }
  }
}

TEST(IdentifyErrors, StatusStringsAreTodays) {
  EXPECT_STREQ(to_string(IdentifyStatus::ok), "ok");
  EXPECT_STREQ(to_string(IdentifyStatus::too_few_cycles), "too_few_cycles");
  EXPECT_STREQ(to_string(IdentifyStatus::low_snr), "low_snr");
  EXPECT_STREQ(to_string(IdentifyStatus::no_oscillation), "no_oscillation");
  EXPECT_STREQ(to_string(IdentifyStatus::overdamped), "overdamped");
  EXPECT_STREQ(to_string(IdentifyStatus::no_decay), "no_decay");
  EXPECT_STREQ(to_string(IdentifyStatus::saturated), "saturated");
  EXPECT_EQ(IdentifyResult{}.status, IdentifyStatus::no_oscillation);
}
