// The ISO 10360-5 scanning test on a reference sphere (sphere.hpp): sphere_test, its sweep and plan.
#include "common.hpp"

#include "scanbound/error.hpp"
#include "scanbound/sphere.hpp"

namespace scanbound::python {

void bind_sphere(py::module_& m) {
  py::class_<LobingHarmonic>(m, "LobingHarmonic", "A sectoral lobing harmonic of degree k of the sphere's form error.")
      .def(py::init([](int order, double amplitude_m, double phase_rad) { return LobingHarmonic{order, amplitude_m, phase_rad}; }),
           py::arg("order"), py::arg("amplitude_m"), py::arg("phase_rad") = 0.0)
      .def_readwrite("order", &LobingHarmonic::order, "k [1]")
      .def_readwrite("amplitude_m", &LobingHarmonic::amplitude_m, "A [m]")
      .def_readwrite("phase_rad", &LobingHarmonic::phase_rad, "[rad]");
  py::class_<SpherePath>(m, "SpherePath", "A circle on the sphere scanned from theta = 0 over span_rad.")
      .def(py::init([](std::string name, std::array<double, 3> e1, std::array<double, 3> e2, double h, double span) {
             return SpherePath{std::move(name), e1, e2, h, span};
           }),
           py::arg("name"), py::arg("start_direction"), py::arg("scan_direction"), py::arg("height_m") = 0.0,
           py::arg("span_rad") = SpherePath{}.span_rad)
      .def_readwrite("name", &SpherePath::name)
      .def_readwrite("start_direction", &SpherePath::start_direction, "e1 [1]")
      .def_readwrite("scan_direction", &SpherePath::scan_direction, "e2 [1]")
      .def_readwrite("height_m", &SpherePath::height_m, "h [m]")
      .def_readwrite("span_rad", &SpherePath::span_rad, "[rad]");
  m.def("iso10360_5_paths", &iso10360_5_paths, "The equator, a parallel 8 mm above it and two meridians.");

  py::class_<SphereTestInput>(m, "SphereTestInput",
                              "The sphere test's input (SI); keyword constructor with SphereTestInput's fields.")
      .def(py::init([](double sphere_diameter_m, double velocity_m_s, std::optional<double> acceleration_m_s2,
                       std::vector<LobingHarmonic> lobing, std::optional<std::vector<SpherePath>> paths,
                       double inertial_gain, std::optional<double> time_step_s, bool keep_points) {
             SphereTestInput in;
             in.sphere_diameter_m = sphere_diameter_m;
             in.velocity_m_s = velocity_m_s;
             in.acceleration_m_s2 = acceleration_m_s2;
             in.lobing = std::move(lobing);
             if (paths) in.paths = std::move(*paths);
             in.inertial_gain = inertial_gain;
             in.time_step_s = time_step_s;
             in.keep_points = keep_points;
             return in;
           }),
           py::kw_only(), py::arg("sphere_diameter_m") = SphereTestInput{}.sphere_diameter_m,
           py::arg("velocity_m_s") = SphereTestInput{}.velocity_m_s, py::arg("acceleration_m_s2") = py::none(),
           py::arg("lobing") = std::vector<LobingHarmonic>{}, py::arg("paths") = py::none(),
           py::arg("inertial_gain") = 1.0, py::arg("time_step_s") = py::none(), py::arg("keep_points") = false)
      .def_readwrite("sphere_diameter_m", &SphereTestInput::sphere_diameter_m, "[m]")
      .def_readwrite("velocity_m_s", &SphereTestInput::velocity_m_s, "[m/s]")
      .def_readwrite("acceleration_m_s2", &SphereTestInput::acceleration_m_s2, "[m/s^2] or None")
      .def_readwrite("lobing", &SphereTestInput::lobing)
      .def_readwrite("paths", &SphereTestInput::paths)
      .def_readwrite("inertial_gain", &SphereTestInput::inertial_gain, "[1]")
      .def_readwrite("time_step_s", &SphereTestInput::time_step_s, "[s] or None")
      .def_readwrite("keep_points", &SphereTestInput::keep_points);
  m.def("validate_sphere_test", py::overload_cast<const SphereTestInput&>(&validate), py::arg("input"),
        "InputError naming SphereTestInput.<field> for invalid input.");

  py::class_<SpherePathResult>(m, "SpherePathResult", "One path of the test (SI).")
      .def_readonly("name", &SpherePathResult::name)
      .def_readonly("circle_radius_m", &SpherePathResult::circle_radius_m, "[m]")
      .def_readonly("scanned_length_m", &SpherePathResult::scanned_length_m, "[m]")
      .def_readonly("run_up_length_m", &SpherePathResult::run_up_length_m, "[m]")
      .def_readonly("time_s", &SpherePathResult::time_s, "[s]")
      .def_readonly("normal_acceleration_m_s2", &SpherePathResult::normal_acceleration_m_s2, "[m/s^2]")
      .def_readonly("centripetal_acceleration_m_s2", &SpherePathResult::centripetal_acceleration_m_s2, "[m/s^2]")
      .def_readonly("points", &SpherePathResult::points)
      .def_readonly("min_radial_deviation_m", &SpherePathResult::min_radial_deviation_m, "[m]")
      .def_readonly("max_radial_deviation_m", &SpherePathResult::max_radial_deviation_m, "[m]")
      .def_readonly("max_abs_dynamic_deviation_m", &SpherePathResult::max_abs_dynamic_deviation_m, "[m]");
  py::class_<SphereTestResult>(m, "SphereTestResult",
                               "The predicted test. indicated_points_m is an (N, 3) view of the result (keep_points).\n"
                               "Unpacks as `form_range_m, size_error_m = result`.")
      .def_readonly("velocity_m_s", &SphereTestResult::velocity_m_s, "[m/s]")
      .def_readonly("acceleration_m_s2", &SphereTestResult::acceleration_m_s2, "[m/s^2] or None")
      .def_readonly("sphere_diameter_m", &SphereTestResult::sphere_diameter_m, "[m]")
      .def_readonly("tip_radius_m", &SphereTestResult::tip_radius_m, "[m]")
      .def_readonly("inertial_offset_m", &SphereTestResult::inertial_offset_m, "[m]")
      .def_readonly("centre_m", &SphereTestResult::centre_m, "[m]")
      .def_readonly("fitted_diameter_m", &SphereTestResult::fitted_diameter_m, "[m]")
      .def_readonly("size_error_m", &SphereTestResult::size_error_m, "[m]")
      .def_readonly("radius_error_m", &SphereTestResult::radius_error_m, "[m]")
      .def_readonly("form_range_m", &SphereTestResult::form_range_m, "T [m]")
      .def_readonly("time_s", &SphereTestResult::time_s, "tau [s]")
      .def_readonly("time_step_s", &SphereTestResult::time_step_s, "[s]")
      .def_readonly("points", &SphereTestResult::points)
      .def_readonly("paths", &SphereTestResult::paths)
      .def_property_readonly(
          "indicated_points_m",
          [](py::object self) {
            const auto& pts = self.cast<const SphereTestResult&>().indicated_points_m;
            return py::array_t<double>({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}},
                                       {static_cast<py::ssize_t>(sizeof(std::array<double, 3>)),
                                        static_cast<py::ssize_t>(sizeof(double))},
                                       pts.empty() ? nullptr : pts.front().data(), self);
          },
          "(N, 3) [m], a view of the result")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"form_range_m", "size_error_m"}); });
  m.def(
      "sphere_test",
      [](const Probe& p, const SphereTestInput& in) {
        py::gil_scoped_release nogil;
        return sphere_test(p, in);
      },
      py::arg("probe"), py::arg("input"),
      "Predicts the test: simulates every path and fits the least-squares sphere. The GIL is released.\n\n"
      ">>> import scanbound\n"
      ">>> p = scanbound.probe_from_modal(300, 0.3)\n"
      ">>> r = scanbound.sphere_test(p, scanbound.SphereTestInput(velocity_m_s=0.02))\n"
      ">>> T, size_error = r\n"
      ">>> len(r.paths), T < 1e-7\n"
      "(4, True)\n");
  m.def(
      "sphere_test_sweep",
      [](const Probe& p, const SphereTestInput& in, const InArray& v) {
        const auto vs = as_vector(v, "velocities_m_s");
        py::gil_scoped_release nogil;
        return sphere_test_sweep(p, in, vs);
      },
      py::arg("probe"), py::arg("input"), py::arg("velocities_m_s"), "The test at each velocity [m/s]. The GIL is released.");

  py::enum_<SpherePlanStatus>(m, "SpherePlanStatus")
      .value("ok", SpherePlanStatus::ok)
      .value("infeasible", SpherePlanStatus::infeasible);
  py::class_<SpherePlanResult>(m, "SpherePlanResult", "The plan of the sphere test. Unpacks as `velocity_m_s, status`.")
      .def_readonly("status", &SpherePlanResult::status)
      .def_readonly("message", &SpherePlanResult::message)
      .def_readonly("binding", &SpherePlanResult::binding)
      .def_readonly("message_note", &SpherePlanResult::message_note)
      .def_readonly("velocity_m_s", &SpherePlanResult::velocity_m_s, "[m/s]")
      .def_readonly("allowable_velocity_m_s", &SpherePlanResult::allowable_velocity_m_s, "[m/s]")
      .def_readonly("time_optimal_velocity_m_s", &SpherePlanResult::time_optimal_velocity_m_s, "[m/s]")
      .def_readonly("evaluations", &SpherePlanResult::evaluations)
      .def_readonly("test", &SpherePlanResult::test)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"velocity_m_s", "status"}); });
  const SpherePlanInput d{};
  m.def(
      "plan_sphere_test",
      [](const Probe& p, const SphereTestInput& in, double mpe_m, double max_velocity_m_s, double min_velocity_m_s,
         int grid_points, int bisection_steps) {
        SpherePlanInput plan;
        plan.mpe_m = mpe_m;
        plan.max_velocity_m_s = max_velocity_m_s;
        plan.min_velocity_m_s = min_velocity_m_s;
        plan.grid_points = grid_points;
        plan.bisection_steps = bisection_steps;
        py::gil_scoped_release nogil;
        return plan_sphere_test(p, in, plan);
      },
      py::arg("probe"), py::arg("input"), py::kw_only(), py::arg("mpe_m") = d.mpe_m,
      py::arg("max_velocity_m_s") = d.max_velocity_m_s, py::arg("min_velocity_m_s") = d.min_velocity_m_s,
      py::arg("grid_points") = d.grid_points, py::arg("bisection_steps") = d.bisection_steps,
      "The fastest test time with T <= MPE (SpherePlanInput's fields as keywords). The GIL is released.");
}

}  // namespace scanbound::python
