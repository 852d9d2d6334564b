// Closed profiles and roundness (roundness.hpp): profiles, the least-squares circle and RONt, the
// closed-profile Gaussian filter, the probe on a rotation, analyse_roundness and plan_closed_profile.
#include "common.hpp"

#include "scanbound/error.hpp"
#include "scanbound/roundness.hpp"

namespace scanbound::python {

namespace {
template <class T, std::vector<double> T::*member>
py::array_t<double> view(py::object self) {
  return member_array(self.cast<const T&>().*member, self);
}
Rotation rotation(double speed_rad_s, std::optional<double> acceleration_rad_s2) {
  Rotation r;
  r.speed_rad_s = speed_rad_s;
  r.acceleration_rad_s2 = acceleration_rad_s2;
  return r;
}
}  // namespace

void bind_roundness(py::module_& m) {
  py::class_<Harmonic>(m, "Harmonic", "One harmonic A cos(k theta + phi) of a closed profile.")
      .def(py::init([](int upr, double amplitude_m, double phase_rad) { return Harmonic{upr, amplitude_m, phase_rad}; }),
           py::arg("upr"), py::arg("amplitude_m"), py::arg("phase_rad") = 0.0)
      .def_readwrite("upr", &Harmonic::upr, "k [UPR]")
      .def_readwrite("amplitude_m", &Harmonic::amplitude_m, "A [m]")
      .def_readwrite("phase_rad", &Harmonic::phase_rad, "phi [rad]")
      .def("__repr__", [](const Harmonic& h) {
        return "Harmonic(upr=" + std::to_string(h.upr) + ", amplitude_m=" + format_value(h.amplitude_m) +
               ", phase_rad=" + format_value(h.phase_rad) + ")";
      });

  py::class_<ClosedProfile>(m, "ClosedProfile",
                            "A closed profile r(theta) over one revolution: theta_rad [rad], r_m [m] (views of the\n"
                            "profile's storage). Unpacks as `theta, r = profile`.")
      .def_property_readonly("theta_rad", &view<ClosedProfile, &ClosedProfile::theta_rad>, "[rad]")
      .def_property_readonly("r_m", &view<ClosedProfile, &ClosedProfile::r_m>, "[m]")
      .def_readonly("nominal_radius_m", &ClosedProfile::nominal_radius_m, "R_0 [m]")
      .def_readonly("harmonics", &ClosedProfile::harmonics, "the harmonics of a profile made from them, else []")
      .def_readonly("description", &ClosedProfile::description)
      .def("__len__", [](const ClosedProfile& p) { return p.r_m.size(); })
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"theta_rad", "r_m"}); })
      .def("__repr__", [](const ClosedProfile& p) { return "<scanbound.ClosedProfile " + p.description + ">"; });

  m.def(
      "closed_profile",
      [](const InArray& theta, const InArray& r, std::string description, const std::string& origin) {
        return closed_profile(as_vector(theta, "theta_rad"), as_vector(r, "r_m"), std::move(description), origin);
      },
      py::arg("theta_rad"), py::arg("r_m"), py::arg("description") = "closed profile",
      py::arg("origin") = "ClosedProfile",
      "A measured closed profile from angles [rad] and radii [m] (copied once); checks that it goes round.");
  m.def("harmonic_profile", &harmonic_profile, py::arg("nominal_radius_m"), py::arg("harmonics"),
        py::arg("samples") = 0,
        "r(theta) = R_0 + sum A_k cos(k theta + phi_k) on a uniform grid (samples = 0: automatic).\n\n"
        ">>> import scanbound\n"
        ">>> p = scanbound.harmonic_profile(10e-3, [scanbound.Harmonic(3, 1e-6)])\n"
        ">>> theta, r = p\n"
        ">>> len(p), round(scanbound.ront(p) * 1e6, 4)\n"
        "(8192, 2.0)\n");
  m.def("load_closed_profile_csv", &load_closed_profile_csv, py::arg("path"),
        "CSV with theta and r columns, units in the header (theta_deg,r_um).");
  m.def("is_closed_profile_spec", &is_closed_profile_spec, py::arg("spec"));
  m.def("parse_closed_profile_spec", &parse_closed_profile_spec, py::arg("spec"),
        "'roundness:radius=10mm,harmonics=2:1um/15:0.5um' or FILE.csv.");

  py::class_<Rotation>(m, "Rotation", "The part's rotation: speed Omega [rad/s], optional run-up acceleration [rad/s^2].")
      .def(py::init(&rotation), py::arg("speed_rad_s"), py::arg("acceleration_rad_s2") = py::none())
      .def_readwrite("speed_rad_s", &Rotation::speed_rad_s, "Omega [rad/s]")
      .def_readwrite("acceleration_rad_s2", &Rotation::acceleration_rad_s2, "alpha [rad/s^2] or None");
  m.def("parse_rotation_spec", &parse_rotation_spec, py::arg("spec"), py::arg("radius_m"),
        "'rotation:speed=30rpm[,acceleration=10rad/s^2]' or 'rotation:velocity=30mm/s' at radius [m].");

  py::class_<LeastSquaresCircle>(m, "LeastSquaresCircle", "Unpacks as `centre_x_m, centre_y_m, radius_m = circle`.")
      .def_readonly("centre_x_m", &LeastSquaresCircle::centre_x_m, "a [m]")
      .def_readonly("centre_y_m", &LeastSquaresCircle::centre_y_m, "b [m]")
      .def_readonly("radius_m", &LeastSquaresCircle::radius_m, "R [m]")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"centre_x_m", "centre_y_m", "radius_m"}); });
  m.def(
      "least_squares_circle",
      [](const InArray& theta, const InArray& r) {
        return least_squares_circle(as_vector(theta, "theta_rad"), as_vector(r, "r_m"));
      },
      py::arg("theta_rad"), py::arg("r_m"),
      "The linearised least-squares circle (R, a, b) of samples theta [rad], r [m] (copied once).\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> th = np.linspace(0, 2 * np.pi, 360, endpoint=False)\n"
      ">>> a, b, R = scanbound.least_squares_circle(th, 5e-3 + 2e-6 * np.cos(th) - 1e-6 * np.sin(th))\n"
      ">>> round(a * 1e6, 9), round(b * 1e6, 9), round(R * 1e3, 9)\n"
      "(2.0, -1.0, 5.0)\n");
  m.def("least_squares_circle", py::overload_cast<const ClosedProfile&>(&least_squares_circle), py::arg("profile"));
  m.def("ront", &ront, py::arg("profile"), "RONt [m]: peak-to-valley about the least-squares circle.");
  m.def("roundness_filter_cutoffs", &roundness_filter_cutoffs, "[15, 50, 150, 500] UPR.");
  m.def("roundness_transmission", py::vectorize(&roundness_transmission), py::arg("upr"), py::arg("cutoff_upr"),
        "a_k = exp(-pi (alpha k / UPR_c)^2) [1] (vectorised).");
  m.def("filter_closed_profile", &filter_closed_profile, py::arg("profile"), py::arg("cutoff_upr"),
        "The closed-profile Gaussian filter (ISO 12181-2) at cutoff [UPR] on the uniform grid.");
  m.def("uniform_closed_profile", &uniform_closed_profile, py::arg("profile"), "The uniform analysis grid.");
  m.def("indicated_steady_state", &indicated_steady_state, py::arg("probe"), py::arg("profile"), py::arg("speed_rad_s"),
        "The periodic steady state at speed [rad/s]: harmonic k times H(j k Omega).");
  m.def("settling_time", &settling_time, py::arg("probe"), "ln(1e6) / sigma [s].");

  py::class_<SimulatedRevolution>(m, "SimulatedRevolution", "The last whole revolution of simulate_rotation.")
      .def_readonly("indicated", &SimulatedRevolution::indicated)
      .def_readonly("run_up_s", &SimulatedRevolution::run_up_s, "[s]")
      .def_readonly("settling_s", &SimulatedRevolution::settling_s, "[s]")
      .def_readonly("duration_s", &SimulatedRevolution::duration_s, "[s]")
      .def_readonly("revolutions", &SimulatedRevolution::revolutions, "[1]")
      .def_readonly("time_step_s", &SimulatedRevolution::time_step_s, "[s]");
  m.def(
      "simulate_rotation",
      [](const Probe& p, const ClosedProfile& prof, const Rotation& rot) {
        py::gil_scoped_release nogil;
        return simulate_rotation(p, prof, rot);
      },
      py::arg("probe"), py::arg("profile"), py::arg("rotation"),
      "What the probe indicates on the rotating part (run-up, settling, one revolution). The GIL is released.");

  py::class_<RoundnessFigures>(m, "RoundnessFigures", "Roundness of one profile, unfiltered and filtered.")
      .def_readonly("circle", &RoundnessFigures::circle)
      .def_readonly("ront_m", &RoundnessFigures::ront_m, "[m]")
      .def_readonly("ront_filtered_m", &RoundnessFigures::ront_filtered_m, "[m] or None")
      .def("ront_used_m", &RoundnessFigures::ront_used_m, "filtered when a filter is given, else unfiltered [m]");
  py::class_<RoundnessResult>(m, "RoundnessResult",
                              "The outcome of analyse_roundness. Unpacks as `true_profile, indicated = result`\n"
                              "(RoundnessFigures).")
      .def_readonly("true_profile", &RoundnessResult::true_profile)
      .def_readonly("indicated", &RoundnessResult::indicated)
      .def_readonly("simulated", &RoundnessResult::simulated, "RoundnessFigures or None")
      .def_readonly("dynamic_error_m", &RoundnessResult::dynamic_error_m, "[m]")
      .def_readonly("simulated_dynamic_error_m", &RoundnessResult::simulated_dynamic_error_m, "[m] or None")
      .def_readonly("simulation", &RoundnessResult::simulation, "SimulatedRevolution or None")
      .def_readonly("speed_rad_s", &RoundnessResult::speed_rad_s, "[rad/s]")
      .def_readonly("tangential_velocity_m_s", &RoundnessResult::tangential_velocity_m_s, "[m/s]")
      .def_readonly("true_grid", &RoundnessResult::true_grid)
      .def_readonly("indicated_grid", &RoundnessResult::indicated_grid)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"true_profile", "indicated"}); });
  m.def(
      "analyse_roundness",
      [](const Probe& p, const ClosedProfile& prof, double speed_rad_s, std::optional<double> acceleration_rad_s2,
         std::optional<int> filter_upr, bool simulate) {
        RoundnessInput in;
        in.rotation = rotation(speed_rad_s, acceleration_rad_s2);
        in.filter_upr = filter_upr;
        in.simulate = simulate;
        py::gil_scoped_release nogil;
        return analyse_roundness(p, prof, in);
      },
      py::arg("probe"), py::arg("profile"), py::kw_only(), py::arg("speed_rad_s"),
      py::arg("acceleration_rad_s2") = py::none(), py::arg("filter_upr") = py::none(), py::arg("simulate") = true,
      "RONt of the true, the steady-state indicated and (simulate=True) the simulated profile (RoundnessInput's\n"
      "fields as keywords; rotation as speed_rad_s, acceleration_rad_s2). The GIL is released.\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> p = scanbound.probe_from_modal(160, 0.02)\n"
      ">>> prof = scanbound.harmonic_profile(10e-3, [scanbound.Harmonic(15, 1e-6)])\n"
      ">>> r = scanbound.analyse_roundness(p, prof, speed_rad_s=2 * np.pi, simulate=False)\n"
      ">>> true, ind = r\n"
      ">>> round(true.ront_m * 1e6, 4), r.simulated is None\n"
      "(2.0, True)\n");

  py::enum_<ClosedPlanStatus>(m, "ClosedPlanStatus")
      .value("ok", ClosedPlanStatus::ok)
      .value("infeasible", ClosedPlanStatus::infeasible)
      .value("not_verified", ClosedPlanStatus::not_verified);
  py::class_<ClosedPlanResult>(m, "ClosedPlanResult", "The outcome of plan_closed_profile. Unpacks as `speed_rad_s, status`.")
      .def_readonly("status", &ClosedPlanResult::status)
      .def_readonly("message", &ClosedPlanResult::message)
      .def_readonly("speed_rad_s", &ClosedPlanResult::speed_rad_s, "[rad/s]")
      .def_readonly("limited_by_max_speed", &ClosedPlanResult::limited_by_max_speed)
      .def_readonly("ront_true_m", &ClosedPlanResult::ront_true_m, "[m]")
      .def_readonly("dynamic_error_m", &ClosedPlanResult::dynamic_error_m, "[m]")
      .def_readonly("simulated_dynamic_error_m", &ClosedPlanResult::simulated_dynamic_error_m, "[m]")
      .def_readonly("run_up_s", &ClosedPlanResult::run_up_s, "[s]")
      .def_readonly("run_up_revolutions", &ClosedPlanResult::run_up_revolutions, "[1]")
      .def_readonly("settling_s", &ClosedPlanResult::settling_s, "[s]")
      .def_readonly("scan_time_s", &ClosedPlanResult::scan_time_s, "[s]")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"speed_rad_s", "status"}); })
      .def("__repr__", [](const ClosedPlanResult& r) {
        return std::string("<scanbound.ClosedPlanResult ") + to_string(r.status) + " speed=" +
               format_value(r.speed_rad_s) + " rad/s>";
      });
  m.def(
      "plan_closed_profile",
      [](const Probe& p, const ClosedProfile& prof, double tolerance_m, double max_speed_rad_s,
         std::optional<double> acceleration_rad_s2, std::optional<int> filter_upr) {
        ClosedPlanInput in;
        in.tolerance_m = tolerance_m;
        in.max_speed_rad_s = max_speed_rad_s;
        in.acceleration_rad_s2 = acceleration_rad_s2;
        in.filter_upr = filter_upr;
        py::gil_scoped_release nogil;
        return plan_closed_profile(p, prof, in);
      },
      py::arg("probe"), py::arg("profile"), py::kw_only(), py::arg("tolerance_m"), py::arg("max_speed_rad_s"),
      py::arg("acceleration_rad_s2") = py::none(), py::arg("filter_upr") = py::none(),
      "The fastest speed [rad/s] whose |RONt error| stays within tolerance_m, verified by simulation\n"
      "(ClosedPlanInput's fields as keywords). The GIL is released.");
}

}  // namespace scanbound::python
