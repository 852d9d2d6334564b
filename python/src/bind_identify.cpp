// Recordings (signal.hpp) and the free-decay identification (identify.hpp).
#include "common.hpp"

#include "scanbound/identify.hpp"
#include "scanbound/signal.hpp"

namespace scanbound::python {

namespace {
SignalOptions signal_options(bool resample, double max_jitter, std::size_t min_samples, bool allow_flat) {
  SignalOptions o;
  o.resample = resample;
  o.max_jitter = max_jitter;
  o.min_samples = min_samples;
  o.allow_flat = allow_flat;
  return o;
}
IdentifyOptions identify_options(std::optional<double> release_time_s, std::optional<double> end_time_s,
                                 double min_cycles, double min_snr_db, double max_damping_ratio) {
  IdentifyOptions o;
  o.release_time_s = release_time_s;
  o.end_time_s = end_time_s;
  o.min_cycles = min_cycles;
  o.min_snr_db = min_snr_db;
  o.max_damping_ratio = max_damping_ratio;
  return o;
}
}  // namespace

void bind_identify(py::module_& m) {
  py::class_<UniformSignal>(m, "UniformSignal", "A uniformly sampled signal (make_uniform_signal, load_signal_csv).")
      .def_readonly("start_time_s", &UniformSignal::start_time_s, "t_0 [s]")
      .def_readonly("time_step_s", &UniformSignal::time_step_s, "dt [s]")
      .def_property_readonly("values",
                             [](py::object self) { return member_array(self.cast<const UniformSignal&>().values, self); },
                             "samples (SI), a view of the signal's storage")
      .def_property_readonly("t",
                             [](const UniformSignal& s) {
                               std::vector<double> t(s.values.size());
                               for (std::size_t i = 0; i < t.size(); ++i) t[i] = s.start_time_s + static_cast<double>(i) * s.time_step_s;
                               return to_array(std::move(t));
                             },
                             "the sample times t_0 + i dt [s] (computed)")
      .def_readonly("resampled", &UniformSignal::resampled)
      .def_readonly("jitter", &UniformSignal::jitter, "[1]")
      .def_readonly("origin", &UniformSignal::origin)
      .def("sample_rate_hz", &UniformSignal::sample_rate_hz)
      .def("__len__", [](const UniformSignal& s) { return s.values.size(); });
  m.def(
      "make_uniform_signal",
      [](const InArray& t, const InArray& values, bool resample, double max_jitter, std::size_t min_samples,
         bool allow_flat, const std::string& origin) {
        return make_uniform_signal(as_vector(t, "t_s"), as_vector(values, "values"),
                                   signal_options(resample, max_jitter, min_samples, allow_flat), origin);
      },
      py::arg("t_s"), py::arg("values"), py::kw_only(), py::arg("resample") = false,
      py::arg("max_jitter") = SignalOptions{}.max_jitter, py::arg("min_samples") = SignalOptions{}.min_samples,
      py::arg("allow_flat") = false, py::arg("origin") = "signal",
      "Checks time stamps t_s [s] and values (SI) and makes a uniformly sampled signal (SignalOptions' fields\n"
      "as keywords). The arrays are copied once into the signal.");
  m.def(
      "load_signal_csv",
      [](const std::string& path, bool resample, double max_jitter, std::size_t min_samples, bool allow_flat,
         const std::string& column, const std::string& time_column) {
        return load_signal_csv(path, signal_options(resample, max_jitter, min_samples, allow_flat), column, time_column);
      },
      py::arg("path"), py::kw_only(), py::arg("resample") = false, py::arg("max_jitter") = SignalOptions{}.max_jitter,
      py::arg("min_samples") = SignalOptions{}.min_samples, py::arg("allow_flat") = false, py::arg("column") = "",
      py::arg("time_column") = "", "A recording from CSV (units in the header, e.g. t_s,z_um).");

  py::enum_<IdentifyStatus>(m, "IdentifyStatus", "The outcome of identify_free_decay; only ok gives a probe model.")
      .value("ok", IdentifyStatus::ok)
      .value("too_few_cycles", IdentifyStatus::too_few_cycles)
      .value("low_snr", IdentifyStatus::low_snr)
      .value("no_oscillation", IdentifyStatus::no_oscillation)
      .value("overdamped", IdentifyStatus::overdamped)
      .value("no_decay", IdentifyStatus::no_decay)
      .value("saturated", IdentifyStatus::saturated);

  py::class_<DecaySegment>(m, "DecaySegment", "What was found in the recording.")
      .def_readonly("release_time_s", &DecaySegment::release_time_s, "[s]")
      .def_readonly("start_time_s", &DecaySegment::start_time_s, "[s]")
      .def_readonly("end_time_s", &DecaySegment::end_time_s, "[s]")
      .def_readonly("start_index", &DecaySegment::start_index)
      .def_readonly("end_index", &DecaySegment::end_index)
      .def_readonly("release_in_record", &DecaySegment::release_in_record)
      .def_readonly("ends_in_noise", &DecaySegment::ends_in_noise)
      .def_readonly("clipped_samples", &DecaySegment::clipped_samples)
      .def_readonly("outlier_samples", &DecaySegment::outlier_samples)
      .def_readonly("description", &DecaySegment::description);

  auto r = py::class_<IdentifyResult>(m, "IdentifyResult",
                                      "The outcome of identify_free_decay (status, message, estimates with standard\n"
                                      "uncertainties). Unpacks as `natural_frequency_hz, damping_ratio = result`.");
  r.def_readonly("status", &IdentifyResult::status).def_readonly("message", &IdentifyResult::message);
#define SCANBOUND_PY_FIELD(name) r.def_readonly(#name, &IdentifyResult::name)
  SCANBOUND_PY_FIELD(natural_frequency_hz);
  SCANBOUND_PY_FIELD(natural_frequency_uncertainty_hz);
  SCANBOUND_PY_FIELD(damping_ratio);
  SCANBOUND_PY_FIELD(damping_ratio_uncertainty);
  SCANBOUND_PY_FIELD(damped_frequency_hz);
  SCANBOUND_PY_FIELD(damped_frequency_uncertainty_hz);
  SCANBOUND_PY_FIELD(decay_rate_1_s);
  SCANBOUND_PY_FIELD(decay_rate_uncertainty_1_s);
  SCANBOUND_PY_FIELD(quality_factor);
  SCANBOUND_PY_FIELD(quality_factor_uncertainty);
  SCANBOUND_PY_FIELD(amplitude_m);
  SCANBOUND_PY_FIELD(phase_rad);
  SCANBOUND_PY_FIELD(offset_m);
  SCANBOUND_PY_FIELD(drift_m_s);
  SCANBOUND_PY_FIELD(residual_rms_m);
  SCANBOUND_PY_FIELD(snr_db);
  SCANBOUND_PY_FIELD(cycles_used);
  SCANBOUND_PY_FIELD(samples_used);
  SCANBOUND_PY_FIELD(fft_frequency_hz);
  SCANBOUND_PY_FIELD(envelope_decay_rate_1_s);
  SCANBOUND_PY_FIELD(envelope_damping_ratio);
  SCANBOUND_PY_FIELD(detection_statistic);
  SCANBOUND_PY_FIELD(iterations);
  SCANBOUND_PY_FIELD(sample_rate_hz);
  SCANBOUND_PY_FIELD(start_time_s);
  SCANBOUND_PY_FIELD(segment);
#undef SCANBOUND_PY_FIELD
  r.def("has_estimate", &IdentifyResult::has_estimate)
      .def(
          "model",
          [](const IdentifyResult& res, const InArray& t) {
            const auto ts = as_span(t, "t_s");
            std::vector<double> z(ts.size());
            for (std::size_t i = 0; i < z.size(); ++i) z[i] = res.model(ts[i]);
            return to_array(std::move(z));
          },
          py::arg("t_s"), "The fitted model z(t) [m] at the times t_s [s] (NaN without an estimate).")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"natural_frequency_hz", "damping_ratio"}); })
      .def("__repr__", [](const IdentifyResult& res) {
        return std::string("<scanbound.IdentifyResult ") + to_string(res.status) +
               " f_n=" + format_value(res.natural_frequency_hz) + " Hz, xi=" + format_value(res.damping_ratio) + ">";
      });

  m.def(
      "identify_free_decay",
      [](const UniformSignal& rec, std::optional<double> release_time_s, std::optional<double> end_time_s,
         double min_cycles, double min_snr_db, double max_damping_ratio) {
        const auto opt = identify_options(release_time_s, end_time_s, min_cycles, min_snr_db, max_damping_ratio);
        py::gil_scoped_release nogil;
        return identify_free_decay(rec, opt);
      },
      py::arg("recording"), py::kw_only(), py::arg("release_time_s") = py::none(), py::arg("end_time_s") = py::none(),
      py::arg("min_cycles") = IdentifyOptions{}.min_cycles, py::arg("min_snr_db") = IdentifyOptions{}.min_snr_db,
      py::arg("max_damping_ratio") = IdentifyOptions{}.max_damping_ratio,
      "Identifies f_n and xi from a free decay in a UniformSignal (IdentifyOptions' fields as keywords). An\n"
      "analysis that runs but finds no trustworthy model returns a status, not an exception. The GIL is released.\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> t = np.arange(4000) / 5000.0\n"
      ">>> wn, xi = 2 * np.pi * 160, 0.02\n"
      ">>> z = 5e-6 * np.exp(-xi * wn * t) * np.cos(wn * np.sqrt(1 - xi**2) * t)\n"
      ">>> z += np.random.default_rng(1).normal(0, 2e-9, t.size)\n"
      ">>> r = scanbound.identify_free_decay(scanbound.make_uniform_signal(t, z))\n"
      ">>> f_n, xi_hat = r\n"
      ">>> r.status, round(f_n, 1), round(xi_hat, 3)\n"
      "(<IdentifyStatus.ok: 0>, 160.0, 0.02)\n");
  m.def(
      "identify_free_decay",
      [](const InArray& t, const InArray& z, std::optional<double> release_time_s, std::optional<double> end_time_s,
         double min_cycles, double min_snr_db, double max_damping_ratio) {
        const UniformSignal rec = make_uniform_signal(as_vector(t, "t_s"), as_vector(z, "values"));
        const auto opt = identify_options(release_time_s, end_time_s, min_cycles, min_snr_db, max_damping_ratio);
        py::gil_scoped_release nogil;
        return identify_free_decay(rec, opt);
      },
      py::arg("t_s"), py::arg("z"), py::kw_only(), py::arg("release_time_s") = py::none(),
      py::arg("end_time_s") = py::none(), py::arg("min_cycles") = IdentifyOptions{}.min_cycles,
      py::arg("min_snr_db") = IdentifyOptions{}.min_snr_db,
      py::arg("max_damping_ratio") = IdentifyOptions{}.max_damping_ratio,
      "The same from times t_s [s] and heights z [m] (make_uniform_signal with its default options).");
  m.def("identified_probe", &identified_probe, py::arg("result"), py::arg("name") = "identified",
        "The identified probe (modal, with its uncertainty); InputError unless the status is ok.");
}

}  // namespace scanbound::python
