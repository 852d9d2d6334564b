// Bounds under model uncertainty (bounds.hpp): the parameter box and the worst cases over it.
#include "common.hpp"

#include "scanbound/bounds.hpp"
#include "scanbound/error.hpp"

namespace scanbound::python {

void bind_bounds(py::module_& m) {
  py::class_<ParameterBox>(m, "ParameterBox", "The box [f_n -+ k u_f] x [xi -+ k u_xi] at coverage k.")
      .def_readonly("natural_frequency_lo_hz", &ParameterBox::natural_frequency_lo_hz, "[Hz]")
      .def_readonly("natural_frequency_hi_hz", &ParameterBox::natural_frequency_hi_hz, "[Hz]")
      .def_readonly("damping_ratio_lo", &ParameterBox::damping_ratio_lo, "[1]")
      .def_readonly("damping_ratio_hi", &ParameterBox::damping_ratio_hi, "[1]")
      .def_readonly("coverage", &ParameterBox::coverage, "k [1]");
  m.def("uncertainty_box", &uncertainty_box, py::arg("probe"), py::arg("coverage"),
        "The box at coverage k from probe.uncertainty (InputError naming Probe.uncertainty if it has none).");
  m.def("probe_at", &probe_at, py::arg("probe"), py::arg("natural_frequency_hz"), py::arg("damping_ratio"),
        "The probe with f_n [Hz] and xi replaced (the uncertainty dropped).");
  py::class_<DeviationBound>(m, "DeviationBound", "Unpacks as `deviation_m, natural_frequency_hz, damping_ratio`.")
      .def_readonly("deviation_m", &DeviationBound::deviation_m, "[m]")
      .def_readonly("natural_frequency_hz", &DeviationBound::natural_frequency_hz, "[Hz]")
      .def_readonly("damping_ratio", &DeviationBound::damping_ratio, "[1]")
      .def_readonly("at_corner", &DeviationBound::at_corner)
      .def("__iter__", [](py::object self) {
        return iterate_attributes(self, {"deviation_m", "natural_frequency_hz", "damping_ratio"});
      });
  m.def(
      "steady_deviation_bound",
      [](const Probe& p, const ParameterBox& box, py::object measure, double amplitude_m, double omega_rad_s) {
        const auto mm = to_measure(measure);
        py::gil_scoped_release nogil;
        return steady_deviation_bound(p, box, mm, amplitude_m, omega_rad_s);
      },
      py::arg("probe"), py::arg("box"), py::arg("measure"), py::arg("amplitude_m"), py::arg("omega_rad_s"),
      "max over the box of |steady_deviation| [m] for z = A sin(omega t), omega [rad/s].\n\n"
      ">>> import scanbound\n"
      ">>> p = scanbound.probe_from_modal(160, 0.02)\n"
      ">>> u = scanbound.ProbeUncertainty(); u.natural_frequency_hz = 2.0; u.damping_ratio = 0.002\n"
      ">>> p.uncertainty = u\n"
      ">>> box = scanbound.uncertainty_box(p, 2.0)\n"
      ">>> b, f, xi = scanbound.steady_deviation_bound(p, box, 'amplitude', 1e-6, 0.0)\n"
      ">>> b, box.natural_frequency_lo_hz\n"
      "(0.0, 156.0)\n");
  m.def(
      "allowable_velocity_bound",
      [](const Probe& p, const ParameterBox& box, py::object measure, double amplitude_m, double spacing_m,
         double tolerance_m) {
        const auto mm = to_measure(measure);
        py::gil_scoped_release nogil;
        return allowable_velocity_bound(p, box, mm, amplitude_m, spacing_m, tolerance_m);
      },
      py::arg("probe"), py::arg("box"), py::arg("measure"), py::arg("amplitude_m"), py::arg("spacing_m"),
      py::arg("tolerance_m"), "The least over the box of each model's allowable velocity (AllowableVelocity).");
}

}  // namespace scanbound::python
