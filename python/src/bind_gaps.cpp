// Missing points of a sampled profile (gaps.hpp): close_gaps and its report.
#include "common.hpp"

#include <algorithm>

#include "scanbound/error.hpp"
#include "scanbound/gaps.hpp"

namespace scanbound::python {

GapFill to_gap_fill(py::handle h) {
  if (py::isinstance<py::str>(h)) {
    const std::string s = h.cast<std::string>();
    if (s == "none") return GapFill::none;
    if (s == "linear") return GapFill::linear;
    throw InputError("GapOptions.fill", s, "must be 'none' or 'linear'");
  }
  return h.cast<GapFill>();
}

GapOptions gap_options(py::handle fill, std::optional<double> max_gap_m) {
  GapOptions g;
  g.fill = to_gap_fill(fill);
  g.max_gap_m = max_gap_m;
  return g;
}

void bind_gaps(py::module_& m) {
  py::enum_<GapFill>(m, "GapFill", "What close_gaps does with an interior gap; also given by name ('none', 'linear').")
      .value("none", GapFill::none, "an interior gap is an error")
      .value("linear", GapFill::linear, "bridged by the straight line between its valid neighbours");

  py::class_<GapReport>(m, "GapReport", "What was done with the missing points (counts [1], lengths [m]).")
      .def_readonly("trimmed_start", &GapReport::trimmed_start)
      .def_readonly("trimmed_end", &GapReport::trimmed_end)
      .def_readonly("bridged_gaps", &GapReport::bridged_gaps)
      .def_readonly("bridged_points", &GapReport::bridged_points)
      .def_readonly("longest_bridge_m", &GapReport::longest_bridge_m, "[m]")
      .def("summary", &GapReport::summary)
      .def("__repr__", [](const GapReport& g) { return "<scanbound.GapReport " + g.summary() + ">"; });

  py::class_<GapResult>(m, "GapResult", "A profile without missing points: x, z [m] (views of the result) and report.\n"
                                        "Unpacks as `x, z = result`.")
      .def_property_readonly("x", [](py::object self) { return member_array(self.cast<const GapResult&>().x, self); }, "[m]")
      .def_property_readonly("z", [](py::object self) { return member_array(self.cast<const GapResult&>().z, self); }, "[m]")
      .def_readonly("report", &GapResult::report)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"x", "z"}); });

  m.def(
      "close_gaps",
      [](const InArray& x, const InArray& z, py::object fill, std::optional<double> max_gap_m, const std::string& origin) {
        const auto opt = gap_options(fill, max_gap_m);
        return close_gaps(as_vector(x, "x"), as_vector(z, "z"), opt, origin);
      },
      py::arg("x"), py::arg("z"), py::kw_only(), py::arg("fill") = "none", py::arg("max_gap_m") = py::none(),
      py::arg("origin") = "profile",
      "Removes the missing points (z not finite) of a profile x, z [m] at its ends; interior gaps are an\n"
      "InputError (fill='none') or bridged linearly (fill='linear', at most max_gap_m [m] long). GapOptions'\n"
      "fields as keywords; the arrays are copied once.\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> r = scanbound.close_gaps(np.arange(6.0), np.array([np.nan, 1.0, np.nan, 3.0, 4.0, np.nan]), fill='linear')\n"
      ">>> x, z = r\n"
      ">>> z.tolist(), r.report.trimmed_start, r.report.bridged_points\n"
      "([1.0, 2.0, 3.0, 4.0], 1, 1)\n");
}

}  // namespace scanbound::python
