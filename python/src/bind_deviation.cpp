// Closed forms (deviation.hpp, local_model.hpp): steady deviation, allowable velocity, the
// velocity-amplitude curve, the transient from rest, the local model.
#include "common.hpp"

#include "scanbound/deviation.hpp"

namespace scanbound::python {

namespace {
const py::dtype& curve_point_dtype() {
  // On the heap, never freed: a static py::object would be released after the interpreter ended.
  static const py::dtype& dt = *new py::dtype(struct_dtype(
      {{"velocity_m_s", "f8", member_offset(&CurvePoint::velocity_m_s)},
       {"frequency_hz", "f8", member_offset(&CurvePoint::frequency_hz)},
       {"amplitude_m", "f8", member_offset(&CurvePoint::amplitude_m)},
       {"amplitude_deviation_m", "f8", member_offset(&CurvePoint::amplitude_deviation_m)},
       {"form_deviation_m", "f8", member_offset(&CurvePoint::form_deviation_m)},
       {"form_lag_deviation_m", "f8", member_offset(&CurvePoint::form_lag_deviation_m)},
       {"phase_rad", "f8", member_offset(&CurvePoint::phase_rad)}},
      sizeof(CurvePoint)));
  return dt;
}

py::array curve_points(py::object self) {
  return struct_array(self.cast<const CurveResult&>().points, curve_point_dtype(), self);
}

template <double CurvePoint::*member>
py::array curve_column(py::object self) {
  // A strided view of one field of the points (no copy).
  const auto& pts = self.cast<const CurveResult&>().points;
  const double* base = pts.empty() ? nullptr : &(pts.front().*member);
  return py::array_t<double>({static_cast<py::ssize_t>(pts.size())}, {static_cast<py::ssize_t>(sizeof(CurvePoint))}, base,
                             self);
}
}  // namespace

void bind_deviation(py::module_& m) {
  m.def(
      "steady_deviation",
      [](const Probe& p, py::object measure, double amplitude_m, py::object omega) -> py::object {
        const DeviationMeasure dm = to_measure(measure);
        auto f = [&](double w) { return steady_deviation(p, dm, amplitude_m, w); };
        if (py::isinstance<py::float_>(omega) || py::isinstance<py::int_>(omega)) return py::float_(f(omega.cast<double>()));
        const InArray w = omega.cast<InArray>();
        std::vector<double> out(static_cast<std::size_t>(w.size()));
        for (std::size_t i = 0; i < out.size(); ++i) out[i] = f(w.data()[i]);
        return to_array(std::move(out), std::vector<py::ssize_t>(w.shape(), w.shape() + w.ndim()));
      },
      py::arg("probe"), py::arg("measure"), py::arg("amplitude_m"), py::arg("omega"),
      "Steady-state deviation [m] of z = A sin(omega t): amplitude A(|H| - 1), form A|H - 1|, form-lag\n"
      "A|H e^{j omega tau} - 1|; omega [rad/s] a float or an array.\n\n"
      ">>> import scanbound\n"
      ">>> p = scanbound.probe_from_modal(160, 0.02)\n"
      ">>> abs(scanbound.steady_deviation(p, 'form', 40e-6, 0.0)) < 1e-20\n"
      "True\n");
  m.def("resonance_velocity", &resonance_velocity, py::arg("probe"), py::arg("spacing_m"),
        "f_peak * l [m/s]; NaN without a resonance peak.");

  py::enum_<AllowableStatus>(m, "AllowableStatus")
      .value("ok", AllowableStatus::ok, "velocity_m_s is the first velocity at which the deviation reaches the tolerance")
      .value("unbounded", AllowableStatus::unbounded, "the deviation stays below the tolerance at every velocity");
  py::class_<AllowableVelocity>(m, "AllowableVelocity", "Unpacks as `velocity_m_s, status = result`.")
      .def_readonly("status", &AllowableVelocity::status)
      .def_readonly("velocity_m_s", &AllowableVelocity::velocity_m_s, "[m/s]")
      .def_readonly("message", &AllowableVelocity::message)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"velocity_m_s", "status"}); })
      .def("__repr__", [](const AllowableVelocity& a) {
        return std::string("<scanbound.AllowableVelocity ") + to_string(a.status) + " " + format_value(a.velocity_m_s) +
               " m/s>";
      });
  m.def(
      "allowable_velocity",
      [](const Probe& p, py::object measure, double amplitude_m, double spacing_m, double tolerance_m) {
        return allowable_velocity(p, to_measure(measure), amplitude_m, spacing_m, tolerance_m);
      },
      py::arg("probe"), py::arg("measure"), py::arg("amplitude_m"), py::arg("spacing_m"), py::arg("tolerance_m"),
      "The first velocity [m/s] at which the steady deviation reaches the tolerance [m].\n\n"
      ">>> import scanbound\n"
      ">>> a = scanbound.allowable_velocity(scanbound.builtin_probe('paper-table1'), 'amplitude', 40e-6, 2e-3, 1e-6)\n"
      ">>> v, status = a\n"
      ">>> status == scanbound.AllowableStatus.ok, round(v * 1e3, 1)  # mm/s\n"
      "(True, 50.0)\n");

  py::class_<Stage>(m, "Stage")
      .def_readonly("stage", &Stage::stage, "1, 2 or 3 (paper's I, II, III)")
      .def_readonly("from_m_s", &Stage::from_m_s, "[m/s]")
      .def_readonly("to_m_s", &Stage::to_m_s, "[m/s]")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"stage", "from_m_s", "to_m_s"}); });

  py::class_<CurveResult>(m, "CurveResult",
                          "The velocity-amplitude curve. `points` is a NumPy structured array viewing the result's\n"
                          "points (fields as CurvePoint's); each field is also an attribute (a strided view, no copy).\n"
                          "Unpacks as `velocity_m_s, amplitude_m = curve`.")
      .def_property_readonly("points", &curve_points)
      .def_property_readonly("velocity_m_s", &curve_column<&CurvePoint::velocity_m_s>, "[m/s]")
      .def_property_readonly("frequency_hz", &curve_column<&CurvePoint::frequency_hz>, "excitation v/l [Hz]")
      .def_property_readonly("amplitude_m", &curve_column<&CurvePoint::amplitude_m>, "A|H| [m]")
      .def_property_readonly("amplitude_deviation_m", &curve_column<&CurvePoint::amplitude_deviation_m>, "A(|H| - 1) [m]")
      .def_property_readonly("form_deviation_m", &curve_column<&CurvePoint::form_deviation_m>, "A|H - 1| [m]")
      .def_property_readonly("form_lag_deviation_m", &curve_column<&CurvePoint::form_lag_deviation_m>, "[m]")
      .def_property_readonly("phase_rad", &curve_column<&CurvePoint::phase_rad>, "arg H [rad]")
      .def_readonly("resonance_velocity_m_s", &CurveResult::resonance_velocity_m_s, "[m/s]; NaN if none")
      .def_readonly("allowable", &CurveResult::allowable)
      .def_readonly("stages", &CurveResult::stages)
      .def("__len__", [](const CurveResult& r) { return r.points.size(); })
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"velocity_m_s", "amplitude_m"}); });
  m.def(
      "velocity_amplitude_curve",
      [](const Probe& p, double amplitude_m, double spacing_m, double velocity_min_m_s, double velocity_max_m_s,
         std::size_t points, double tolerance_m, py::object measure, std::optional<WorkLimits> limits) {
        CurveInput in;
        in.amplitude_m = amplitude_m;
        in.spacing_m = spacing_m;
        in.velocity_min_m_s = velocity_min_m_s;
        in.velocity_max_m_s = velocity_max_m_s;
        in.points = points;
        in.tolerance_m = tolerance_m;
        in.measure = to_measure(measure);
        if (limits) in.limits = *limits;
        py::gil_scoped_release nogil;
        return velocity_amplitude_curve(p, in);
      },
      py::arg("probe"), py::kw_only(), py::arg("amplitude_m") = CurveInput{}.amplitude_m,
      py::arg("spacing_m") = CurveInput{}.spacing_m, py::arg("velocity_min_m_s") = CurveInput{}.velocity_min_m_s,
      py::arg("velocity_max_m_s") = CurveInput{}.velocity_max_m_s, py::arg("points") = CurveInput{}.points,
      py::arg("tolerance_m") = CurveInput{}.tolerance_m, py::arg("measure") = "amplitude", py::arg("limits") = py::none(),
      "The velocity-amplitude curve and the allowable velocity (CurveInput's fields as keywords, SI). The GIL\n"
      "is released.\n\n"
      ">>> import scanbound\n"
      ">>> c = scanbound.velocity_amplitude_curve(scanbound.builtin_probe('paper-table1'), points=100)\n"
      ">>> v, amp = c\n"
      ">>> v.shape, c.points.dtype.names[0], c.allowable.status\n"
      "((100,), 'velocity_m_s', <AllowableStatus.ok: 0>)\n");
  m.def("curve_point_dtype", &curve_point_dtype, "The NumPy dtype of CurveResult.points.");

  py::class_<TransientMax>(m, "TransientMax")
      .def_readonly("max_indicated_m", &TransientMax::max_indicated_m, "[m]")
      .def_readonly("amplitude_deviation_m", &TransientMax::amplitude_deviation_m, "[m]")
      .def_readonly("form_deviation_m", &TransientMax::form_deviation_m, "[m]");
  m.def("transient_max", &transient_max, py::arg("probe"), py::arg("amplitude_m"), py::arg("spacing_m"),
        py::arg("velocity_m_s"), py::arg("periods"),
        "Maxima over the first periods of a uniform sine scan from rest (closed form).");
  m.def(
      "sine_response_from_rest",
      [](const Probe& p, double amplitude_m, double omega_rad_s, const InArray& t) {
        const auto ts = as_span(t, "t_s");
        std::vector<double> z(ts.size());
        for (std::size_t i = 0; i < z.size(); ++i) z[i] = sine_response_from_rest(p, amplitude_m, omega_rad_s, ts[i]);
        return to_array(std::move(z));
      },
      py::arg("probe"), py::arg("amplitude_m"), py::arg("omega_rad_s"), py::arg("t_s"),
      "Closed form z_m(t) [m] for z = A sin(omega t) from rest, at the times t_s [s].");

  py::class_<LocalModel>(m, "LocalModel", "e = -tau dz/dt - k d2z/dt2.")
      .def_readonly("tau_s", &LocalModel::tau_s, "[s]")
      .def_readonly("k_s2", &LocalModel::k_s2, "[s^2]");
  m.def("local_model", [](const Probe& p, py::object measure) { return local_model(p, to_measure(measure)); },
        py::arg("probe"), py::arg("measure"));
  m.def(
      "local_deviation",
      [](const Probe& p, py::object measure, double slope, double curvature_1_m, double velocity_m_s,
         double acceleration_m_s2) {
        return local_deviation(p, to_measure(measure), slope, curvature_1_m, velocity_m_s, acceleration_m_s2);
      },
      py::arg("probe"), py::arg("measure"), py::arg("slope"), py::arg("curvature_1_m"), py::arg("velocity_m_s"),
      py::arg("acceleration_m_s2"), "The local (quasi-static) estimate of the deviation [m].");
}

}  // namespace scanbound::python
