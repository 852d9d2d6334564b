// The scan plan (plan.hpp): plan_scan, its result, the plan as a motion.
#include "common.hpp"

#include "scanbound/plan.hpp"

namespace scanbound::python {

namespace {
template <class R, std::vector<double> R::*member>
py::array_t<double> view(py::object self) {
  return member_array(self.cast<const R&>().*member, self);
}
VerifyAgainst to_verify_against(py::handle h) {
  if (py::isinstance<py::str>(h)) {
    std::string s = h.cast<std::string>();
    for (auto v : {VerifyAgainst::automatic, VerifyAgainst::profile, VerifyAgainst::tip_envelope, VerifyAgainst::mean_line}) {
      std::string name = to_string(v), alt = name;
      for (auto& c : alt) c = c == '-' ? '_' : c;
      if (s == name || s == alt) return v;
    }
    throw InputError("PlanInput.verify_against", s, "is not one of automatic, profile, tip-envelope, mean-line");
  }
  return h.cast<VerifyAgainst>();
}
}  // namespace

void bind_plan(py::module_& m) {
  py::enum_<PlanStatus>(m, "PlanStatus")
      .value("ok", PlanStatus::ok, "verified within the tolerance: use the plan")
      .value("infeasible", PlanStatus::infeasible, "no motion within the limits meets the tolerance: see remedies")
      .value("not_converged", PlanStatus::not_converged, "verification ended above the tolerance: see remedies");
  py::enum_<PlanRemedy>(m, "PlanRemedy")
      .value("raise_tolerance", PlanRemedy::raise_tolerance)
      .value("lower_min_velocity", PlanRemedy::lower_min_velocity)
      .value("lower_start_velocity", PlanRemedy::lower_start_velocity)
      .value("lower_end_velocity", PlanRemedy::lower_end_velocity)
      .value("raise_max_acceleration", PlanRemedy::raise_max_acceleration)
      .value("raise_max_iterations", PlanRemedy::raise_max_iterations)
      .value("give_tip_radius", PlanRemedy::give_tip_radius);
  py::enum_<Binding>(m, "Binding")
      .value("tolerance", Binding::tolerance)
      .value("velocity", Binding::velocity)
      .value("acceleration", Binding::acceleration)
      .value("jerk", Binding::jerk);
  py::enum_<BaselineStatus>(m, "BaselineStatus")
      .value("ok", BaselineStatus::ok)
      .value("exceeds", BaselineStatus::exceeds)
      .value("infeasible", BaselineStatus::infeasible);
  py::enum_<VerifyAgainst>(m, "VerifyAgainst", "What plan_scan verifies against; also given by name ('tip-envelope').")
      .value("automatic", VerifyAgainst::automatic)
      .value("profile", VerifyAgainst::profile)
      .value("tip_envelope", VerifyAgainst::tip_envelope)
      .value("mean_line", VerifyAgainst::mean_line);

  py::class_<PublishedStrategy>(m, "PublishedStrategy", "The paper's as-published strategy (SI fields).")
      .def(py::init<>())
      .def_readwrite("feature_from_m", &PublishedStrategy::feature_from_m, "[m]")
      .def_readwrite("feature_to_m", &PublishedStrategy::feature_to_m, "[m]")
      .def_readwrite("feature_velocity_m_s", &PublishedStrategy::feature_velocity_m_s, "[m/s]")
      .def_readwrite("acceleration_m_s2", &PublishedStrategy::acceleration_m_s2, "[m/s^2]")
      .def_readwrite("max_velocity_m_s", &PublishedStrategy::max_velocity_m_s, "[m/s]");
  m.def("paper_arc_published_strategy", &paper_arc_published_strategy);

  py::class_<PlanSegment>(m, "PlanSegment")
      .def_readonly("from_m", &PlanSegment::from_m, "[m]")
      .def_readonly("to_m", &PlanSegment::to_m, "[m]")
      .def_readonly("max_velocity_m_s", &PlanSegment::max_velocity_m_s, "[m/s]")
      .def_readonly("binding", &PlanSegment::binding);

  py::class_<Baseline>(m, "Baseline", "A baseline strategy verified like the plan. Unpacks as `x_m, v_m_s = baseline`.")
      .def_readonly("status", &Baseline::status)
      .def_readonly("velocity_m_s", &Baseline::velocity_m_s, "[m/s]")
      .def_readonly("scan_time_s", &Baseline::scan_time_s, "[s]")
      .def_readonly("max_deviation_m", &Baseline::max_deviation_m, "[m]")
      .def_readonly("max_deviation_position_m", &Baseline::max_deviation_position_m, "[m]")
      .def_readonly("description", &Baseline::description)
      .def_property_readonly("x_m", &view<Baseline, &Baseline::x_m>, "[m]")
      .def_property_readonly("v_m_s", &view<Baseline, &Baseline::v_m_s>, "[m/s]")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"x_m", "v_m_s"}); });

  auto r = py::class_<PlanResult>(m, "PlanResult",
                                  "The outcome of plan_scan: status, message, remedies, the plan at the grid knots\n"
                                  "(x_m, t_s, v_m_s, a_m_s2, e_m, jerk_m_s3: views of the result's storage), the verified\n"
                                  "deviation and the baselines. Unpacks as `x_m, v_m_s = plan`.");
  r.def_readonly("status", &PlanResult::status).def_readonly("message", &PlanResult::message).def_readonly("remedies", &PlanResult::remedies);
  r.def_property_readonly("x_m", &view<PlanResult, &PlanResult::x_m>, "knots [m]")
      .def_property_readonly("t_s", &view<PlanResult, &PlanResult::t_s>, "time at the knots [s]")
      .def_property_readonly("timepts", &view<PlanResult, &PlanResult::t_s>, "time at the knots [s] (python-control's name)")
      .def_property_readonly("v_m_s", &view<PlanResult, &PlanResult::v_m_s>, "[m/s]")
      .def_property_readonly("a_m_s2", &view<PlanResult, &PlanResult::a_m_s2>, "[m/s^2]")
      .def_property_readonly("e_m", &view<PlanResult, &PlanResult::e_m>, "simulated deviation [m]")
      .def_property_readonly("jerk_m_s3", &view<PlanResult, &PlanResult::jerk_m_s3>, "[m/s^3]");
#define SCANBOUND_PY_FIELD(name) r.def_readonly(#name, &PlanResult::name)
  SCANBOUND_PY_FIELD(scan_time_s);
  SCANBOUND_PY_FIELD(max_deviation_m);
  SCANBOUND_PY_FIELD(max_deviation_position_m);
  SCANBOUND_PY_FIELD(tolerance_m);
  SCANBOUND_PY_FIELD(iterations);
  SCANBOUND_PY_FIELD(measure);
  SCANBOUND_PY_FIELD(cutoff_m);
  SCANBOUND_PY_FIELD(reference);
  SCANBOUND_PY_FIELD(verified_against);
  SCANBOUND_PY_FIELD(tip_radius_m);
  SCANBOUND_PY_FIELD(surface);
  SCANBOUND_PY_FIELD(verification_surface);
  SCANBOUND_PY_FIELD(plan_source);
  SCANBOUND_PY_FIELD(segments);
  SCANBOUND_PY_FIELD(min_tightening);
  SCANBOUND_PY_FIELD(jerk_window_s);
  SCANBOUND_PY_FIELD(infeasible_position_m);
  SCANBOUND_PY_FIELD(infeasible_from_m);
  SCANBOUND_PY_FIELD(infeasible_to_m);
  SCANBOUND_PY_FIELD(smallest_deviation_m);
#undef SCANBOUND_PY_FIELD
  // The baselines (None when not computed), as objects inside the result (their arrays are views too).
  auto baseline = [](std::optional<Baseline> PlanResult::*member) {
    return [member](py::object self) -> py::object {
      const auto& b = self.cast<const PlanResult&>().*member;
      if (!b) return py::none();
      return py::cast(&*b, py::return_value_policy::reference_internal, self);
    };
  };
  r.def_property_readonly("constant_velocity", baseline(&PlanResult::constant_velocity), "Baseline or None")
      .def_property_readonly("paper_strategy", baseline(&PlanResult::paper_strategy), "Baseline or None")
      .def_property_readonly("paper_as_published", baseline(&PlanResult::paper_as_published), "Baseline or None");
  r.def("motion", [](const PlanResult& p) { return plan_motion(p); }, "The plan as a Motion (plan_motion).")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"x_m", "v_m_s"}); })
      .def("__repr__", [](const PlanResult& p) {
        return std::string("<scanbound.PlanResult ") + to_string(p.status) + " scan_time=" + format_value(p.scan_time_s) +
               " s>";
      });

  m.def(
      "plan_scan",
      [](const Probe& p, const Surface& s, double tolerance_m, double max_velocity_m_s, double min_velocity_m_s,
         double max_acceleration_m_s2, std::optional<double> max_jerk_m_s3, double start_velocity_m_s,
         double end_velocity_m_s, py::object measure, std::optional<double> cutoff_m, py::object verify_against,
         std::optional<double> tip_radius_m, std::optional<double> length_m, std::optional<std::size_t> grid_points,
         int max_iterations, bool baselines, std::optional<PublishedStrategy> published, std::optional<WorkLimits> limits) {
        PlanInput in;
        in.tolerance_m = tolerance_m;
        in.max_velocity_m_s = max_velocity_m_s;
        in.min_velocity_m_s = min_velocity_m_s;
        in.max_acceleration_m_s2 = max_acceleration_m_s2;
        in.max_jerk_m_s3 = max_jerk_m_s3;
        in.start_velocity_m_s = start_velocity_m_s;
        in.end_velocity_m_s = end_velocity_m_s;
        in.measure = to_measure(measure);
        in.cutoff_m = cutoff_m;
        in.verify_against = to_verify_against(verify_against);
        in.tip_radius_m = tip_radius_m;
        in.length_m = length_m;
        in.grid_points = grid_points;
        in.max_iterations = max_iterations;
        in.baselines = baselines;
        in.published = published;
        if (limits) in.limits = *limits;
        py::gil_scoped_release nogil;
        return plan_scan(p, s, in);
      },
      py::arg("probe"), py::arg("surface"), py::kw_only(), py::arg("tolerance_m") = PlanInput{}.tolerance_m,
      py::arg("max_velocity_m_s") = PlanInput{}.max_velocity_m_s, py::arg("min_velocity_m_s") = 0.0,
      py::arg("max_acceleration_m_s2") = PlanInput{}.max_acceleration_m_s2, py::arg("max_jerk_m_s3") = py::none(),
      py::arg("start_velocity_m_s") = 0.0, py::arg("end_velocity_m_s") = 0.0, py::arg("measure") = "form",
      py::arg("cutoff_m") = py::none(), py::arg("verify_against") = "automatic", py::arg("tip_radius_m") = py::none(),
      py::arg("length_m") = py::none(), py::arg("grid_points") = py::none(),
      py::arg("max_iterations") = PlanInput{}.max_iterations, py::arg("baselines") = true,
      py::arg("published") = py::none(), py::arg("limits") = py::none(),
      "The fastest verified scan within the tolerance (PlanInput's fields as keywords, SI). Invalid input raises\n"
      "InputError naming the PlanInput field; an infeasible problem is a status. The GIL is released.\n\n"
      ">>> import scanbound\n"
      ">>> plan = scanbound.plan_scan(scanbound.builtin_probe('paper-table1'), scanbound.parse_surface_spec('paper-sine'),\n"
      "...                            tolerance_m=1e-6, grid_points=201, baselines=False)\n"
      ">>> x, v = plan\n"
      ">>> plan.status, plan.max_deviation_m <= 1e-6, x.shape == v.shape\n"
      "(<PlanStatus.ok: 0>, True, True)\n");
  m.def("plan_motion", &plan_motion, py::arg("plan"), "The plan as a Motion (table_motion over x - x_0).");
  m.def("static_velocity_limit",
        [](const Probe& p, py::object measure, double slope, double curvature_1_m, double tolerance_m) {
          return static_velocity_limit(p, to_measure(measure), slope, curvature_1_m, tolerance_m);
        },
        py::arg("probe"), py::arg("measure"), py::arg("slope"), py::arg("curvature_1_m"), py::arg("tolerance_m"),
        "The largest v [m/s] with |e_local(v, a = 0)| <= tolerance for all smaller v.");
}

}  // namespace scanbound::python
