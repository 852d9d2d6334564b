// Dynamic compensation (compensate.hpp): the true profile recovered from the indicated record.
#include "common.hpp"

#include "scanbound/compensate.hpp"
#include "scanbound/error.hpp"

namespace scanbound::python {

namespace {
template <std::vector<double> CompensationResult::*member>
py::array_t<double> view(py::object self) {
  return member_array(self.cast<const CompensationResult&>().*member, self);
}
CompensationMethod to_method(py::handle h) {
  if (py::isinstance<py::str>(h)) return parse_compensation_method(h.cast<std::string>(), "CompensationInput.method");
  return h.cast<CompensationMethod>();
}
CompensationResult run(const Probe& p, const UniformSignal& y, py::handle method, std::optional<double> lambda,
                       std::optional<double> noise_rms_m, double coverage_factor) {
  CompensationInput in;
  in.method = to_method(method);
  in.lambda = lambda;
  in.noise_rms_m = noise_rms_m;
  in.coverage_factor = coverage_factor;
  py::gil_scoped_release nogil;
  return compensate(p, y, in);
}
}  // namespace

void bind_compensate(py::module_& m) {
  py::enum_<CompensationMethod>(m, "CompensationMethod", "wiener or rts; also given by name.")
      .value("wiener", CompensationMethod::wiener)
      .value("rts", CompensationMethod::rts);
  py::enum_<CompensationStatus>(m, "CompensationStatus")
      .value("ok", CompensationStatus::ok)
      .value("noise_floor_not_found", CompensationStatus::noise_floor_not_found);
  py::class_<CompensationResult>(m, "CompensationResult",
                                 "The outcome of compensate: z_m, band_m, residual_m [m] are views of the result.\n"
                                 "Unpacks as `z_m, band_m = result`.")
      .def_property_readonly("z_m", &view<&CompensationResult::z_m>, "estimated true height [m]")
      .def_property_readonly("band_m", &view<&CompensationResult::band_m>, "half-width of the k-sigma band [m]")
      .def_property_readonly("residual_m", &view<&CompensationResult::residual_m>, "y - H z_hat [m]")
      .def_readonly("lambda_", &CompensationResult::lambda, "the Tikhonov weight used [1] (C++ `lambda`)")
      .def_readonly("method", &CompensationResult::method)
      .def_readonly("noise_rms_m", &CompensationResult::noise_rms_m, "[m]")
      .def_readonly("signal_band_hz", &CompensationResult::signal_band_hz, "[Hz]")
      .def_readonly("edge_samples", &CompensationResult::edge_samples)
      .def_readonly("coverage_factor", &CompensationResult::coverage_factor, "[1]")
      .def_readonly("max_abs_band_m", &CompensationResult::max_abs_band_m, "[m]")
      .def_readonly("rms_residual_m", &CompensationResult::rms_residual_m, "[m]")
      .def_readonly("status", &CompensationResult::status)
      .def_readonly("message", &CompensationResult::message)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"z_m", "band_m"}); });
  const CompensationInput d{};
  m.def("compensate", &run, py::arg("probe"), py::arg("indicated"), py::kw_only(), py::arg("method") = "wiener",
        py::arg("lambda_") = py::none(), py::arg("noise_rms_m") = py::none(),
        py::arg("coverage_factor") = d.coverage_factor,
        "The true profile from the indicated record (a UniformSignal [m]) by a regularised inverse of H\n"
        "(CompensationInput's fields as keywords; `lambda` is spelt lambda_). The GIL is released.");
  m.def(
      "compensate",
      [](const Probe& p, const InArray& t, const InArray& y, py::object method, std::optional<double> lambda,
         std::optional<double> noise_rms_m, double coverage_factor) {
        const UniformSignal s = make_uniform_signal(as_vector(t, "t_s"), as_vector(y, "values"));
        return run(p, s, method, lambda, noise_rms_m, coverage_factor);
      },
      py::arg("probe"), py::arg("t_s"), py::arg("indicated"), py::kw_only(), py::arg("method") = "wiener",
      py::arg("lambda_") = py::none(), py::arg("noise_rms_m") = py::none(),
      py::arg("coverage_factor") = d.coverage_factor,
      "The same from times t_s [s] and indicated heights [m] (copied once into a UniformSignal).\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> p = scanbound.probe_from_modal(160, 0.05)\n"
      ">>> t = np.arange(8192) * 1e-4\n"
      ">>> z = 1e-6 * np.sin(2 * np.pi * 20 * t)\n"
      ">>> y = scanbound.filter_foh(scanbound.discretize_foh(p, 1e-4), z)\n"
      ">>> r = scanbound.compensate(p, t, y, noise_rms_m=1e-10, lambda_=1e-8)\n"
      ">>> z_hat, band = r\n"
      ">>> e = r.edge_samples + 100\n"
      ">>> bool(np.max(np.abs(z_hat - z)[e:-e]) < 1e-8)\n"
      "True\n");
  m.def("estimate_noise_rms", &estimate_noise_rms, py::arg("indicated"),
        "The white-noise level [m] of a record (UniformSignal) from its periodogram.");
}

}  // namespace scanbound::python
