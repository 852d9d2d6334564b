// The plan module's own vocabulary (issue 10 item 2): every error names a field of the struct it
// comes from ("PlanInput.tolerance_m") and no flag; messages name fields, never flags; the remedies
// a message recommends come as PlanRemedy values; the status enums' strings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "scanbound/plan.hpp"

using namespace scanbound;

namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

Probe probe() { return builtin_probe("paper-table1"); }

// The error f throws: its parameter names a field of `structure` and it mentions no flag.
void expect_field_error(const std::function<void()>& f, const std::string& structure, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << what << ": no InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(e.parameter().starts_with(structure + ".")) << what << ": " << e.what();
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << what << ": " << e.what();
    EXPECT_EQ(e.rule().find("--"), std::string::npos) << what << ": " << e.rule();
  }
}

bool has(const std::vector<PlanRemedy>& rs, PlanRemedy r) { return std::find(rs.begin(), rs.end(), r) != rs.end(); }

void expect_plain_message(const PlanResult& r) {
  EXPECT_EQ(r.message.find("--"), std::string::npos) << r.message;
  EXPECT_EQ(r.reference.find("--"), std::string::npos) << r.reference;
}

}  // namespace

TEST(PlanVocabulary, EveryInputErrorNamesAPlanInputField) {
  const std::vector<std::pair<std::string, std::function<void(PlanInput&)>>> bad = {
      {"tolerance 0", [](PlanInput& in) { in.tolerance_m = 0; }},
      {"tolerance < 0", [](PlanInput& in) { in.tolerance_m = -1e-6; }},
      {"tolerance nan", [](PlanInput& in) { in.tolerance_m = not_a_number; }},
      {"v_max 0", [](PlanInput& in) { in.max_velocity_m_s = 0; }},
      {"v_max inf", [](PlanInput& in) { in.max_velocity_m_s = INFINITY; }},
      {"v_min < 0", [](PlanInput& in) { in.min_velocity_m_s = -0.1; }},
      {"v_min > v_max", [](PlanInput& in) { in.min_velocity_m_s = 0.3; }},
      {"a_max 0", [](PlanInput& in) { in.max_acceleration_m_s2 = 0; }},
      {"jerk < 0", [](PlanInput& in) { in.max_jerk_m_s3 = -1; }},
      {"jerk 0", [](PlanInput& in) { in.max_jerk_m_s3 = 0; }},
      {"jerk nan", [](PlanInput& in) { in.max_jerk_m_s3 = not_a_number; }},
      {"jerk with a start velocity", [](PlanInput& in) { in.max_jerk_m_s3 = 10, in.start_velocity_m_s = 0.01; }},
      {"jerk with an end velocity", [](PlanInput& in) { in.max_jerk_m_s3 = 10, in.end_velocity_m_s = 0.01; }},
      {"start < 0", [](PlanInput& in) { in.start_velocity_m_s = -0.01; }},
      {"start > v_max", [](PlanInput& in) { in.start_velocity_m_s = 0.3; }},
      {"end > v_max", [](PlanInput& in) { in.end_velocity_m_s = 0.3; }},
      {"measure amplitude", [](PlanInput& in) { in.measure = DeviationMeasure::amplitude; }},
      {"cutoff < 0", [](PlanInput& in) { in.cutoff_m = -1e-3; }},
      {"cutoff nan", [](PlanInput& in) { in.cutoff_m = not_a_number; }},
      {"tip radius 0", [](PlanInput& in) { in.tip_radius_m = 0; }},
      {"tip radius < 0", [](PlanInput& in) { in.tip_radius_m = -1e-3; }},
      {"tip envelope without a tip", [](PlanInput& in) { in.verify_against = VerifyAgainst::tip_envelope; }},
      {"mean line with a tip", [](PlanInput& in) { in.verify_against = VerifyAgainst::mean_line, in.tip_radius_m = 1e-3; }},
      {"length 0", [](PlanInput& in) { in.length_m = 0; }},
      {"length < 0", [](PlanInput& in) { in.length_m = -1e-3; }},
      {"grid points 1", [](PlanInput& in) { in.grid_points = 1; }},
      {"grid points 0", [](PlanInput& in) { in.grid_points = 0; }},
      {"max iterations 0", [](PlanInput& in) { in.max_iterations = 0; }},
  };
  const Surface arc = parse_surface_spec("paper-arc");
  for (const auto& [what, edit] : bad) {
    PlanInput in;
    edit(in);
    expect_field_error([&] { validate(in); }, "PlanInput", what);
    expect_field_error([&] { (void)plan_scan(probe(), arc, in); }, "PlanInput", what + " (plan_scan)");
  }
  EXPECT_NO_THROW(validate(PlanInput{}));
}

TEST(PlanVocabulary, SurfaceDependentErrorsNameAPlanInputField) {
  const Probe p = probe();
  PlanInput in;
  // no natural length
  expect_field_error([&] { (void)plan_scan(p, parse_surface_spec("sine:amplitude=1um,spacing=2mm"), in); }, "PlanInput",
                     "no length");
  // longer than the sampled profile; a cutoff longer than the profile (given, and the default)
  SampledProfile sp{{0, 0.1e-3, 0.2e-3}, {0, 0, 0}};
  const Surface shortp = sampled_surface(sp);
  PlanInput longer;
  longer.length_m = 1e-3;
  expect_field_error([&] { (void)plan_scan(p, shortp, longer); }, "PlanInput", "length > profile");
  PlanInput cut;
  cut.cutoff_m = 1e-3;
  expect_field_error([&] { (void)plan_scan(p, shortp, cut); }, "PlanInput", "cutoff > profile");
  expect_field_error([&] { (void)plan_scan(p, shortp, in); }, "PlanInput", "default cutoff > profile");
  // the analytic surface's tip envelope would need too many points
  PlanInput env;
  env.tip_radius_m = 1e-3;
  env.tolerance_m = 1e-15;
  env.length_m = 0.1;
  env.baselines = false;
  expect_field_error([&] { (void)plan_scan(p, parse_surface_spec("sine:amplitude=1um,spacing=2mm"), env); }, "PlanInput",
                     "envelope points");
}

TEST(PlanVocabulary, GridAndResultErrorsNameTheirFields) {
  const Probe p = probe();
  GridProblem g;
  g.x_m = {0, 1e-3, 2e-3};
  g.slope = {0, 0};
  g.curvature_1_m = {0, 0, 0};
  g.tolerance_m = {1e-7, 1e-7, 1e-7};
  expect_field_error([&] { (void)plan_on_grid(p, g, GridLimits{}); }, "GridProblem", "slope count");
  g.slope.push_back(0);
  g.acceleration_m_s2 = {0.2};
  expect_field_error([&] { (void)plan_on_grid(p, g, GridLimits{}); }, "GridProblem", "acceleration count");
  g.acceleration_m_s2.clear();
  EXPECT_EQ(plan_on_grid(p, g, GridLimits{}).status, GridStatus::ok);
  expect_field_error([&] { (void)plan_motion(PlanResult{}); }, "PlanResult", "no motion");
}

// The infeasible and not-converged cases the tests exercise: the message names fields (no flag),
// and the remedies are what it recommends.
TEST(PlanVocabulary, InfeasibleResultsCarryRemedies) {
  const Probe p = probe();
  const Surface arc = parse_surface_spec("paper-arc");
  {  // no velocity >= v_min meets the tolerance on the arc
    PlanInput in;
    in.min_velocity_m_s = 0.15;
    const PlanResult r = plan_scan(p, arc, in);
    ASSERT_EQ(r.status, PlanStatus::infeasible);
    expect_plain_message(r);
    EXPECT_NE(r.message.find("PlanInput.min_velocity_m_s"), std::string::npos) << r.message;
    EXPECT_EQ(r.remedies, (std::vector<PlanRemedy>{PlanRemedy::lower_min_velocity, PlanRemedy::raise_tolerance}));
  }
  {  // too fast at the start to slow down for the arc
    PlanInput in;
    in.start_velocity_m_s = 0.19;
    in.baselines = false;
    const PlanResult r = plan_scan(p, arc, in);
    ASSERT_EQ(r.status, PlanStatus::infeasible);
    expect_plain_message(r);
    EXPECT_EQ(r.remedies, (std::vector<PlanRemedy>{PlanRemedy::lower_start_velocity}));
  }
  {  // too fast at the end
    PlanInput in;
    in.end_velocity_m_s = 0.195;
    in.baselines = false;
    const PlanResult r = plan_scan(p, arc, in);
    ASSERT_EQ(r.status, PlanStatus::infeasible);
    expect_plain_message(r);
    for (PlanRemedy m : {PlanRemedy::lower_min_velocity, PlanRemedy::lower_end_velocity, PlanRemedy::raise_max_acceleration,
                         PlanRemedy::raise_tolerance})
      EXPECT_TRUE(has(r.remedies, m)) << to_string(m) << ": " << r.message;
  }
  {  // a step in a sampled profile: a tip radius bridges it
    SampledProfile sp;
    for (int i = 0; i <= 2000; ++i) {
      sp.x.push_back(i * 5e-6);
      sp.z.push_back(i * 5e-6 >= 4e-3 ? 20e-6 : 0.0);
    }
    PlanInput in;
    in.cutoff_m = 0;
    const PlanResult r = plan_scan(p, sampled_surface(sp), in);
    ASSERT_EQ(r.status, PlanStatus::infeasible);
    expect_plain_message(r);
    EXPECT_NE(r.message.find("PlanInput.tip_radius_m"), std::string::npos) << r.message;
    EXPECT_EQ(r.remedies, (std::vector<PlanRemedy>{PlanRemedy::give_tip_radius, PlanRemedy::raise_tolerance}));
  }
  {  // not converged in one round
    PlanInput in;
    in.tolerance_m = 20e-9;
    in.max_iterations = 1;
    in.baselines = false;
    const PlanResult r = plan_scan(p, arc, in);
    ASSERT_EQ(r.status, PlanStatus::not_converged);
    expect_plain_message(r);
    EXPECT_EQ(r.remedies, (std::vector<PlanRemedy>{PlanRemedy::raise_max_iterations, PlanRemedy::raise_tolerance}));
  }
  {  // verified: nothing to do
    const PlanResult r = plan_scan(p, arc, PlanInput{});
    ASSERT_EQ(r.status, PlanStatus::ok);
    expect_plain_message(r);
    EXPECT_TRUE(r.remedies.empty());
  }
}

TEST(PlanVocabulary, StatusStringsAreTodays) {
  EXPECT_STREQ(to_string(PlanStatus::ok), "ok");
  EXPECT_STREQ(to_string(PlanStatus::infeasible), "infeasible");
  EXPECT_STREQ(to_string(PlanStatus::not_converged), "not_converged");
  EXPECT_STREQ(to_string(BaselineStatus::ok), "ok");
  EXPECT_STREQ(to_string(BaselineStatus::exceeds), "exceeds");
  EXPECT_STREQ(to_string(BaselineStatus::infeasible), "infeasible");
  EXPECT_STREQ(to_string(GridStatus::ok), "ok");
  EXPECT_STREQ(to_string(GridStatus::infeasible), "infeasible");
  EXPECT_STREQ(to_string(PlanRemedy::raise_tolerance), "raise_tolerance");
  EXPECT_STREQ(to_string(PlanRemedy::give_tip_radius), "give_tip_radius");
}
