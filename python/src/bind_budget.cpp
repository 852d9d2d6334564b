// Bounded work (budget.hpp): WorkLimits, the `limits` keyword of simulate, velocity_amplitude_curve,
// spectrum_sweep and plan_scan.
#include "common.hpp"

#include "scanbound/budget.hpp"
#include "scanbound/error.hpp"

namespace scanbound::python {

void bind_budget(py::module_& m) {
  py::class_<WorkLimits>(m, "WorkLimits",
                         "Limits on the work of one analysis call: a request beyond them is an InputError giving the\n"
                         "estimate, the limit and how to shrink it (never a MemoryError or a run that does not end).\n"
                         "Given as `limits=` to simulate, velocity_amplitude_curve, spectrum_sweep and plan_scan.\n\n"
                         ">>> import scanbound\n"
                         ">>> lim = scanbound.WorkLimits(max_memory_bytes=1e6)\n"
                         ">>> try:\n"
                         "...     scanbound.simulate(scanbound.builtin_probe('paper-table1'), scanbound.sine_surface(40e-6, 2e-3),\n"
                         "...                        scanbound.uniform_motion(0.03), length_m=0.1, limits=lim)\n"
                         "... except scanbound.InputError as e:\n"
                         "...     print('WorkLimits.max_memory_bytes' in str(e))\n"
                         "True\n")
      .def(py::init([](double max_memory_bytes, double max_evaluations) {
             WorkLimits w;
             w.max_memory_bytes = max_memory_bytes;
             w.max_evaluations = max_evaluations;
             return w;
           }),
           py::kw_only(), py::arg("max_memory_bytes") = WorkLimits{}.max_memory_bytes,
           py::arg("max_evaluations") = WorkLimits{}.max_evaluations)
      .def_readwrite("max_memory_bytes", &WorkLimits::max_memory_bytes, "memory for the result and working arrays [B]")
      .def_readwrite("max_evaluations", &WorkLimits::max_evaluations, "model evaluations [1]")
      .def("__repr__", [](const WorkLimits& w) {
        return "WorkLimits(max_memory_bytes=" + format_value(w.max_memory_bytes) +
               ", max_evaluations=" + format_value(w.max_evaluations) + ")";
      });
  m.attr("max_input_file_bytes") = max_input_file_bytes;
  m.def("format_bytes", &format_bytes, py::arg("bytes"),
        "'2.1 GB', '340 MB', '12 kB', '512 B' (decimal units).\n\n"
        ">>> import scanbound\n"
        ">>> scanbound.format_bytes(2.1e9)\n"
        "'2.1 GB'\n");
}

}  // namespace scanbound::python
