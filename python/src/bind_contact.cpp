// Stylus lift-off (contact.hpp): the contact model, the closed-form lift-off velocity, simulate_contact.
#include "common.hpp"

#include <functional>

#include "scanbound/contact.hpp"
#include "scanbound/error.hpp"

namespace scanbound::python {

namespace {
// A float or an array of velocities -> a float or an array of the same shape (one call per element).
py::object map_velocity(const py::object& v, const std::function<double(double)>& f) {
  if (py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)) return py::float_(f(v.cast<double>()));
  const InArray a = v.cast<InArray>();
  std::vector<double> out(static_cast<std::size_t>(a.size()));
  const double* in = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = f(in[i]);
  return to_array(std::move(out), std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
}
template <std::vector<double> ContactSeries::*member>
py::array_t<double> series_view(py::object self) {
  return member_array(self.cast<const ContactResult&>().series.*member, self);
}
}  // namespace

void bind_contact(py::module_& m) {
  py::class_<ContactModel>(m, "ContactModel", "The contact's static load: F0 [N] and the preload deflection delta0 [m].")
      .def(py::init([](double f0, double d0) { return ContactModel{f0, d0}; }), py::arg("measuring_force_n"),
           py::arg("preload_deflection_m"))
      .def_readwrite("measuring_force_n", &ContactModel::measuring_force_n, "F0 [N]")
      .def_readwrite("preload_deflection_m", &ContactModel::preload_deflection_m, "delta0 [m]");
  m.def("contact_model", &contact_model, py::arg("probe"), "F0 and delta0 from the probe (InputError if it has none).");
  m.def(
      "steady_min_contact_force",
      [](const Probe& p, const ContactModel& c, double amplitude_m, double spacing_m, const py::object& v) {
        return map_velocity(v, [&](double x) { return steady_min_contact_force(p, c, amplitude_m, spacing_m, x); });
      },
      py::arg("probe"), py::arg("contact"),
        py::arg("amplitude_m"), py::arg("spacing_m"), py::arg("velocity_m_s"),
        "F0 (1 - A|H(jw) - 1|/delta0) [N] on z = A sin(2 pi x/l) at velocity v [m/s] (a float, or an array of velocities).\n\n"
        ">>> import scanbound\n"
        ">>> c = scanbound.ContactModel(0.1, 10e-6)\n"
        ">>> p = scanbound.probe_from_modal(160, 0.02)\n"
        ">>> float(scanbound.steady_min_contact_force(p, c, 40e-6, 2e-3, 0.0))\n"
        "0.1\n");
  m.def(
      "steady_min_force_position",
      [](const Probe& p, double spacing_m, const py::object& v) {
        return map_velocity(v, [&](double x) { return steady_min_force_position(p, spacing_m, x); });
      },
      py::arg("probe"), py::arg("spacing_m"),
        py::arg("velocity_m_s"), "Where in the period [0, l) the steady minimum force occurs [m] (a float or an array).");
  py::enum_<LiftoffStatus>(m, "LiftoffStatus").value("ok", LiftoffStatus::ok).value("never", LiftoffStatus::never);
  py::class_<LiftoffVelocity>(m, "LiftoffVelocity", "Unpacks as `velocity_m_s, status = result`.")
      .def_readonly("status", &LiftoffVelocity::status)
      .def_readonly("velocity_m_s", &LiftoffVelocity::velocity_m_s, "[m/s]; inf when never")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"velocity_m_s", "status"}); });
  m.def("liftoff_velocity", &liftoff_velocity, py::arg("probe"), py::arg("contact"), py::arg("amplitude_m"),
        py::arg("spacing_m"), "The lowest velocity at which the steady contact force reaches zero (closed form).");

  py::class_<FlightInterval>(m, "FlightInterval", "One free flight of the tip.")
      .def_readonly("start_s", &FlightInterval::start_s, "[s]")
      .def_readonly("end_s", &FlightInterval::end_s, "[s]")
      .def_readonly("start_position_m", &FlightInterval::start_position_m, "[m]")
      .def_readonly("end_position_m", &FlightInterval::end_position_m, "[m]")
      .def_readonly("max_gap_m", &FlightInterval::max_gap_m, "[m]")
      .def_readonly("landed", &FlightInterval::landed);
  py::enum_<ContactStatus>(m, "ContactStatus")
      .value("in_contact", ContactStatus::in_contact)
      .value("lifted_off", ContactStatus::lifted_off);
  py::class_<ContactResult>(m, "ContactResult",
                            "The outcome of simulate_contact; the series t, x, z, u, force are views of the result.\n"
                            "Unpacks as `t, u = result` (u the indicated height); `timepts` is t.")
      .def_readonly("status", &ContactResult::status)
      .def_readonly("min_contact_force_n", &ContactResult::min_contact_force_n, "[N]")
      .def_readonly("min_force_position_m", &ContactResult::min_force_position_m, "[m]")
      .def_readonly("min_force_time_s", &ContactResult::min_force_time_s, "[s]")
      .def_readonly("flights", &ContactResult::flights)
      .def_readonly("time_step_s", &ContactResult::time_step_s, "[s]")
      .def_property_readonly("t", &series_view<&ContactSeries::t>, "time [s]")
      .def_property_readonly("timepts", &series_view<&ContactSeries::t>, "time [s]")
      .def_property_readonly("x", &series_view<&ContactSeries::x>, "position [m]")
      .def_property_readonly("z", &series_view<&ContactSeries::z>, "surface height [m]")
      .def_property_readonly("u", &series_view<&ContactSeries::u>, "stylus (indicated) height [m]")
      .def_property_readonly("force", &series_view<&ContactSeries::force>, "contact force [N]")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"t", "u"}); });
  m.def(
      "simulate_contact",
      [](const Probe& p, const ContactModel& c, const Surface& s, const Motion& mo, std::optional<double> length_m,
         std::optional<double> time_step_s, bool keep_series, std::size_t max_samples) {
        ContactOptions o;
        o.length_m = length_m;
        o.time_step_s = time_step_s;
        o.keep_series = keep_series;
        o.max_samples = max_samples;
        py::gil_scoped_release nogil;
        return simulate_contact(p, c, s, mo, o);
      },
      py::arg("probe"), py::arg("contact"), py::arg("surface"), py::arg("motion"), py::kw_only(),
      py::arg("length_m") = py::none(), py::arg("time_step_s") = py::none(), py::arg("keep_series") = true,
      py::arg("max_samples") = ContactOptions{}.max_samples,
      "Simulation with free flight (ContactOptions' fields as keywords). Lift-off is a status. The GIL is released.\n\n"
      ">>> import scanbound\n"
      ">>> p = scanbound.probe_from_modal(160, 0.02)\n"
      ">>> r = scanbound.simulate_contact(p, scanbound.ContactModel(0.1, 10e-6), scanbound.sine_surface(40e-6, 2e-3),\n"
      "...                                scanbound.uniform_motion(0.5), length_m=10e-3)\n"
      ">>> t, u = r\n"
      ">>> r.status, len(r.flights) > 0, t.shape == u.shape\n"
      "(<ContactStatus.lifted_off: 1>, True, True)\n");
}

}  // namespace scanbound::python
