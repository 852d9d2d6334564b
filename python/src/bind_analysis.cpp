// Analyses on simulated scans (analysis.hpp): period peaks, the acceleration curve, the spectrum sweep.
#include "common.hpp"

#include "scanbound/analysis.hpp"

namespace scanbound::python {

namespace {
const py::dtype& peak_dtype() {
  // On the heap, never freed: a static py::object would be released after the interpreter ended.
  static const py::dtype& dt = *new py::dtype(struct_dtype({{"index", "i4", member_offset(&PeakHeight::index)},
                                            {"position_m", "f8", member_offset(&PeakHeight::position_m)},
                                            {"velocity_m_s", "f8", member_offset(&PeakHeight::velocity_m_s)},
                                            {"indicated_height_m", "f8", member_offset(&PeakHeight::indicated_height_m)}},
                                           sizeof(PeakHeight)));
  return dt;
}
const py::dtype& sweep_point_dtype() {
  static_assert(sizeof(std::size_t) == 8, "u8 below");
  // On the heap, never freed: a static py::object would be released after the interpreter ended.
  static const py::dtype& dt = *new py::dtype(struct_dtype(
      {{"velocity_m_s", "f8", member_offset(&SweepPoint::velocity_m_s)},
       {"excitation_frequency_hz", "f8", member_offset(&SweepPoint::excitation_frequency_hz)},
       {"dominant_frequency_hz", "f8", member_offset(&SweepPoint::dominant_frequency_hz)},
       {"dominant_amplitude_m", "f8", member_offset(&SweepPoint::dominant_amplitude_m)},
       {"steady_amplitude_m", "f8", member_offset(&SweepPoint::steady_amplitude_m)},
       {"deviation_dominant_frequency_hz", "f8", member_offset(&SweepPoint::deviation_dominant_frequency_hz)},
       {"deviation_dominant_amplitude_m", "f8", member_offset(&SweepPoint::deviation_dominant_amplitude_m)},
       {"analysed_duration_s", "f8", member_offset(&SweepPoint::analysed_duration_s)},
       {"samples", "u8", member_offset(&SweepPoint::samples)},
       {"steps_per_period", "u8", member_offset(&SweepPoint::steps_per_period)},
       {"time_step_s", "f8", member_offset(&SweepPoint::time_step_s)}},
      sizeof(SweepPoint)));
  return dt;
}

// The result of acceleration_amplitude_curve: one AccelPoint per acceleration.
struct AccelerationCurve {
  std::vector<AccelPoint> points;
};

template <double SweepPoint::*member>
py::array sweep_column(py::object self) {
  const auto& pts = self.cast<const SweepResult&>().points;
  const double* base = pts.empty() ? nullptr : &(pts.front().*member);
  return py::array_t<double>({static_cast<py::ssize_t>(pts.size())}, {static_cast<py::ssize_t>(sizeof(SweepPoint))}, base,
                             self);
}
}  // namespace

void bind_analysis(py::module_& m) {
  m.def("peak_dtype", &peak_dtype, "The NumPy dtype of period_peaks' records (index, position_m, velocity_m_s, indicated_height_m).");
  m.def(
      "period_peaks",
      [](const SimulationResult& r, double spacing_m) { return struct_array(period_peaks(r, spacing_m), peak_dtype()); },
      py::arg("result"), py::arg("spacing_m"),
      "A_k for every complete period of spacing_m [m] of a simulated scan: a structured array (peak_dtype()).");

  py::class_<AccelPoint>(m, "AccelPoint", "One acceleration of the acceleration curve; peaks as structured arrays.")
      .def_readonly("acceleration_m_s2", &AccelPoint::acceleration_m_s2, "[m/s^2]")
      .def_readonly("delta_amplitude_m", &AccelPoint::delta_amplitude_m, "A_last - A_first [m]")
      .def_property_readonly("peaks", [](py::object self) { return struct_array(self.cast<const AccelPoint&>().peaks, peak_dtype(), self); })
      .def_property_readonly("all_peaks",
                             [](py::object self) { return struct_array(self.cast<const AccelPoint&>().all_peaks, peak_dtype(), self); });
  py::class_<AccelerationCurve>(m, "AccelerationCurve",
                                "The amplitude change of accelerated scans (paper Fig. 6-7). Unpacks as\n"
                                "`acceleration_m_s2, delta_amplitude_m = curve`.")
      .def_readonly("points", &AccelerationCurve::points, "one AccelPoint per acceleration")
      .def_property_readonly("acceleration_m_s2",
                             [](const AccelerationCurve& c) {
                               std::vector<double> a;
                               for (const auto& p : c.points) a.push_back(p.acceleration_m_s2);
                               return to_array(std::move(a));
                             }, "[m/s^2]")
      .def_property_readonly("delta_amplitude_m",
                             [](const AccelerationCurve& c) {
                               std::vector<double> d;
                               for (const auto& p : c.points) d.push_back(p.delta_amplitude_m);
                               return to_array(std::move(d));
                             }, "[m]")
      .def("__len__", [](const AccelerationCurve& c) { return c.points.size(); })
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"acceleration_m_s2", "delta_amplitude_m"}); });
  m.def(
      "acceleration_amplitude_curve",
      [](const Probe& p, const InArray& accelerations_m_s2, double amplitude_m, double spacing_m, double velocity_m_s,
         int first_peak, int last_peak, std::optional<double> length_m, std::optional<double> time_step_s) {
        AccelInput in;
        in.accelerations_m_s2 = as_vector(accelerations_m_s2, "accelerations_m_s2");
        in.amplitude_m = amplitude_m;
        in.spacing_m = spacing_m;
        in.velocity_m_s = velocity_m_s;
        in.first_peak = first_peak;
        in.last_peak = last_peak;
        in.length_m = length_m;
        in.time_step_s = time_step_s;
        py::gil_scoped_release nogil;
        return AccelerationCurve{acceleration_amplitude_curve(p, in)};
      },
      py::arg("probe"), py::arg("accelerations_m_s2"), py::kw_only(), py::arg("amplitude_m") = AccelInput{}.amplitude_m,
      py::arg("spacing_m") = AccelInput{}.spacing_m, py::arg("velocity_m_s") = AccelInput{}.velocity_m_s,
      py::arg("first_peak") = 1, py::arg("last_peak") = 5, py::arg("length_m") = py::none(),
      py::arg("time_step_s") = py::none(),
      "Delta A = A_last - A_first of accelerated scans, one per acceleration [m/s^2] (AccelInput's fields as\n"
      "keywords). The GIL is released.\n\n"
      ">>> import scanbound\n"
      ">>> c = scanbound.acceleration_amplitude_curve(scanbound.builtin_probe('paper-table1'), [0.05, 0.2])\n"
      ">>> a, d = c\n"
      ">>> list(a), len(c.points[0].all_peaks) >= 5\n"
      "([0.05, 0.2], True)\n");

  py::class_<SweepResult>(m, "SweepResult",
                          "The spectrum against velocity. `points` is a structured array viewing the result's points\n"
                          "(SweepPoint's fields); the float fields are attributes too (strided views). Unpacks as\n"
                          "`velocity_m_s, dominant_amplitude_m = result`.")
      .def_property_readonly("points", [](py::object self) { return struct_array(self.cast<const SweepResult&>().points, sweep_point_dtype(), self); })
      .def_property_readonly("velocity_m_s", &sweep_column<&SweepPoint::velocity_m_s>, "[m/s]")
      .def_property_readonly("excitation_frequency_hz", &sweep_column<&SweepPoint::excitation_frequency_hz>, "[Hz]")
      .def_property_readonly("dominant_frequency_hz", &sweep_column<&SweepPoint::dominant_frequency_hz>, "[Hz]")
      .def_property_readonly("dominant_amplitude_m", &sweep_column<&SweepPoint::dominant_amplitude_m>, "[m]")
      .def_property_readonly("steady_amplitude_m", &sweep_column<&SweepPoint::steady_amplitude_m>, "[m]")
      .def_property_readonly("deviation_dominant_frequency_hz", &sweep_column<&SweepPoint::deviation_dominant_frequency_hz>, "[Hz]")
      .def_property_readonly("deviation_dominant_amplitude_m", &sweep_column<&SweepPoint::deviation_dominant_amplitude_m>, "[m]")
      .def_readonly("resonance_velocity_m_s", &SweepResult::resonance_velocity_m_s, "[m/s]")
      .def("__len__", [](const SweepResult& r) { return r.points.size(); })
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"velocity_m_s", "dominant_amplitude_m"}); });
  m.def(
      "spectrum_sweep",
      [](const Probe& p, const InArray& velocities_m_s, double amplitude_m, double spacing_m, int periods,
         bool skip_transient, py::object window, int samples_per_period, std::optional<WorkLimits> limits) {
        SweepInput in;
        in.velocities_m_s = as_vector(velocities_m_s, "velocities_m_s");
        in.amplitude_m = amplitude_m;
        in.spacing_m = spacing_m;
        in.periods = periods;
        in.skip_transient = skip_transient;
        in.window = to_window(window);
        in.samples_per_period = samples_per_period;
        if (limits) in.limits = *limits;
        py::gil_scoped_release nogil;
        return spectrum_sweep(p, in);
      },
      py::arg("probe"), py::arg("velocities_m_s"), py::kw_only(), py::arg("amplitude_m") = SweepInput{}.amplitude_m,
      py::arg("spacing_m") = SweepInput{}.spacing_m, py::arg("periods") = SweepInput{}.periods,
      py::arg("skip_transient") = true, py::arg("window") = "hann",
      py::arg("samples_per_period") = SweepInput{}.samples_per_period, py::arg("limits") = py::none(),
      "Simulates a uniform sine scan at each velocity [m/s] and takes the dominant spectral peak of z_m and of\n"
      "e (SweepInput's fields as keywords). The GIL is released.");
}

}  // namespace scanbound::python
