// Probes (probe.hpp): from modal values, physical parameters, a transfer function, a TOML file, a preset.
#include "common.hpp"

#include <cmath>

#include "scanbound/error.hpp"
#include "scanbound/probe.hpp"

namespace scanbound::python {

void bind_probe(py::module_& m) {
  py::class_<PhysicalParameters>(m, "PhysicalParameters", "Physical parameters of the stylus suspension (SI).")
      .def(py::init<>())
      .def_readwrite("inertia_kg_m2", &PhysicalParameters::inertia_kg_m2, "J [kg*m^2]")
      .def_readwrite("damping_n_m_s_rad", &PhysicalParameters::damping_n_m_s_rad, "c [N*m*s/rad]")
      .def_readwrite("stiffness_n_m_rad", &PhysicalParameters::stiffness_n_m_rad, "k_sp [N*m/rad]")
      .def_readwrite("stylus_length_m", &PhysicalParameters::stylus_length_m, "L_s [m]")
      .def_readwrite("sensor_arm_m", &PhysicalParameters::sensor_arm_m, "L_1 [m]")
      .def_readwrite("contact_stiffness_n_m", &PhysicalParameters::contact_stiffness_n_m, "k_s [N/m]");

  py::class_<TransferFunction>(m, "TransferFunction", "b0 / (a2 s^2 + a1 s + a0), SI coefficients.")
      .def(py::init([](double b0, double a2, double a1, double a0) { return TransferFunction{b0, a2, a1, a0}; }),
           py::arg("b0"), py::arg("a2"), py::arg("a1"), py::arg("a0"))
      .def_readwrite("b0", &TransferFunction::b0)
      .def_readwrite("a2", &TransferFunction::a2)
      .def_readwrite("a1", &TransferFunction::a1)
      .def_readwrite("a0", &TransferFunction::a0);

  py::class_<ProbeUncertainty>(m, "ProbeUncertainty", "Standard uncertainties (NaN where unknown).")
      .def(py::init<>())
      .def_readwrite("natural_frequency_hz", &ProbeUncertainty::natural_frequency_hz, "u(f_n) [Hz]")
      .def_readwrite("damping_ratio", &ProbeUncertainty::damping_ratio, "u(xi) [1]")
      .def_readwrite("method", &ProbeUncertainty::method);

  py::class_<ProbeCharacteristics>(m, "ProbeCharacteristics", "Derived quantities of a probe (NaN where none).")
      .def_readonly("natural_frequency_hz", &ProbeCharacteristics::natural_frequency_hz, "f_n [Hz]")
      .def_readonly("angular_natural_frequency_rad_s", &ProbeCharacteristics::angular_natural_frequency_rad_s,
                    "w_n [rad/s]")
      .def_readonly("damping_ratio", &ProbeCharacteristics::damping_ratio, "xi [1]")
      .def_readonly("damped_frequency_hz", &ProbeCharacteristics::damped_frequency_hz, "f_d [Hz]")
      .def_readonly("resonance_frequency_hz", &ProbeCharacteristics::resonance_frequency_hz, "peak of |H| [Hz]")
      .def_readonly("peak_gain", &ProbeCharacteristics::peak_gain, "|H| at the peak [1]")
      .def_readonly("static_gain", &ProbeCharacteristics::static_gain, "K0 [m/m]")
      .def_readonly("group_delay_s", &ProbeCharacteristics::group_delay_s, "tau = 2 xi / w_n [s]")
      .def_readonly("quality_factor", &ProbeCharacteristics::quality_factor, "Q = 1/(2 xi) [1]");

  py::class_<Probe>(m, "Probe",
                    "A probe H(s) = w_n^2 / (s^2 + 2 xi w_n s + w_n^2). Build one with probe_from_modal,\n"
                    "probe_from_physical, probe_from_transfer_function, builtin_probe or load_probe_file.\n\n"
                    ">>> import scanbound\n"
                    ">>> p = scanbound.builtin_probe('paper-table1')\n"
                    ">>> round(p.characteristics().natural_frequency_hz, 1)\n"
                    "160.0\n")
      .def_readwrite("name", &Probe::name)
      .def_readwrite("natural_frequency_rad_s", &Probe::natural_frequency_rad_s, "w_n [rad/s]")
      .def_readwrite("damping_ratio", &Probe::damping_ratio, "xi [1]")
      .def_readwrite("static_gain", &Probe::static_gain, "K0 [m/m]")
      .def_readwrite("source", &Probe::source, "'modal', 'physical' or 'transfer_function'")
      .def_readwrite("physical", &Probe::physical, "PhysicalParameters or None")
      .def_readwrite("transfer_function", &Probe::transfer_function, "TransferFunction or None")
      .def_readwrite("uncertainty", &Probe::uncertainty, "ProbeUncertainty or None")
      .def_readwrite("note", &Probe::note)
      .def_readwrite("tip_radius_m", &Probe::tip_radius_m, "stylus tip radius [m] or None")
      .def("characteristics", [](const Probe& p) { return characteristics(p); })
      .def("group_delay", [](const Probe& p) { return group_delay(p); }, "tau = 2 xi / w_n [s]")
      .def("to_toml", [](const Probe& p) { return probe_to_toml(p); }, "The probe file's text (TOML).")
      .def("__repr__", [](const Probe& p) {
        return "<scanbound.Probe '" + p.name + "' f_n=" + format_value(p.natural_frequency_rad_s / (2 * M_PI)) +
               " Hz, xi=" + format_value(p.damping_ratio) + ">";
      });

  m.def("probe_from_modal", &probe_from_modal, py::arg("natural_frequency_hz"), py::arg("damping_ratio"),
        py::arg("static_gain") = 1.0, py::arg("name") = "modal",
        "A probe from modal values f_n [Hz] and xi [1].\n\n"
        ">>> import scanbound\n"
        ">>> p = scanbound.probe_from_modal(160, 0.02)\n"
        ">>> round(p.natural_frequency_rad_s, 3)\n"
        "1005.31\n");
  m.def(
      "probe_from_physical",
      [](double inertia_kg_m2, double stiffness_n_m_rad, double stylus_length_m, double sensor_arm_m,
         double contact_stiffness_n_m, std::optional<double> damping_n_m_s_rad, std::optional<double> damping_ratio,
         std::string name) {
        PhysicalInput in;
        in.inertia_kg_m2 = inertia_kg_m2;
        in.stiffness_n_m_rad = stiffness_n_m_rad;
        in.stylus_length_m = stylus_length_m;
        in.sensor_arm_m = sensor_arm_m;
        in.contact_stiffness_n_m = contact_stiffness_n_m;
        in.damping_n_m_s_rad = damping_n_m_s_rad;
        in.damping_ratio = damping_ratio;
        return probe_from_physical(in, std::move(name));
      },
      py::kw_only(), py::arg("inertia_kg_m2"), py::arg("stiffness_n_m_rad"), py::arg("stylus_length_m"),
      py::arg("sensor_arm_m"), py::arg("contact_stiffness_n_m"), py::arg("damping_n_m_s_rad") = py::none(),
      py::arg("damping_ratio") = py::none(), py::arg("name") = "physical",
      "A probe from physical parameters (PhysicalInput's fields, SI): give damping_n_m_s_rad or damping_ratio\n"
      "(or both, agreeing to 1 %).");
  m.def("probe_from_transfer_function",
        [](double b0, double a2, double a1, double a0, std::string name) {
          return probe_from_transfer_function(TransferFunction{b0, a2, a1, a0}, std::move(name));
        },
        py::arg("b0"), py::arg("a2"), py::arg("a1"), py::arg("a0"), py::arg("name") = "transfer_function",
        "A probe from b0 / (a2 s^2 + a1 s + a0): w_n = sqrt(a0/a2), xi = a1 / (2 sqrt(a0 a2)).\n\n"
        ">>> import scanbound\n"
        ">>> wn = 1000.0\n"
        ">>> p = scanbound.probe_from_transfer_function(wn**2, 1, 2 * 0.1 * wn, wn**2)\n"
        ">>> round(p.damping_ratio, 12), round(p.natural_frequency_rad_s, 9)\n"
        "(0.1, 1000.0)\n");
  m.def("builtin_probe_names", &builtin_probe_names, "The presets: 'paper-table1', 'paper-eq10', 'paper-prototype'.");
  m.def("builtin_probe", &builtin_probe, py::arg("name"), "A preset probe (builtin_probe_names()).");
  m.def("resolve_probe", &resolve_probe, py::arg("name_or_file"), "A preset name or a path to a .toml probe file.");
  m.def("load_probe_file", &load_probe_file, py::arg("path"), "Loads a probe file (TOML).");
  m.def("parse_probe_toml", &parse_probe_toml, py::arg("text"), py::arg("origin") = "probe file",
        "Parses a probe file's text (TOML).");
  m.def("probe_to_toml", &probe_to_toml, py::arg("probe"), "The probe file's text (TOML).");
  m.def("save_probe_file", &save_probe_file, py::arg("probe"), py::arg("path"), "Writes a probe file atomically.");
  m.def("characteristics", &characteristics, py::arg("probe"), "Derived quantities (ProbeCharacteristics).");
  m.def("group_delay", &group_delay, py::arg("probe"), "tau = 2 xi / w_n [s].");
  m.def(
      "_frequency_response",
      [](const Probe& p, const InArray& omega) {
        const auto w = as_span(omega, "omega");
        std::vector<std::complex<double>> h(w.size());
        for (std::size_t i = 0; i < w.size(); ++i) h[i] = frequency_response(p, w[i]);
        return to_array(std::move(h));
      },
      py::arg("probe"), py::arg("omega"), "H(j omega) at omega [rad/s] (complex array); see frequency_response.");
}

}  // namespace scanbound::python
