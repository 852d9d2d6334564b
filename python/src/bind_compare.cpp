// Comparing scans (compare.hpp): statistics of a difference, compare_scans, relative_deviation.
#include "common.hpp"

#include "scanbound/compare.hpp"
#include "scanbound/error.hpp"

namespace scanbound::python {

namespace {
// A measured scan: a sampled Surface (sampled_surface, load_surface_csv) or a pair of arrays (x, z) [m].
SampledProfile to_profile(py::handle h, const char* name) {
  if (py::isinstance<Surface>(h)) {
    const SampledProfile* p = h.cast<const Surface&>().sampled();
    if (!p) throw InputError(name, h.cast<const Surface&>().description(), "must be a sampled profile (or a pair x, z)");
    return *p;
  }
  const auto pair = h.cast<py::sequence>();
  if (pair.size() != 2) throw InputError(name, py::repr(h), "must be a sampled Surface or a pair (x, z) of arrays");
  return SampledProfile{as_vector(pair[0].cast<InArray>(), name), as_vector(pair[1].cast<InArray>(), name)};
}
Surface to_surface(py::handle h, const char* name) {
  if (py::isinstance<Surface>(h)) return h.cast<Surface>();
  return sampled_surface(to_profile(h, name), "reference");
}
CompareOptions compare_options(bool align, std::optional<double> max_shift_m, bool remove_line,
                               std::optional<double> bin_width_m, std::optional<double> grid_step_m, double min_overlap) {
  CompareOptions o;
  o.align = align;
  o.max_shift_m = max_shift_m;
  o.remove_line = remove_line;
  o.bin_width_m = bin_width_m;
  o.grid_step_m = grid_step_m;
  o.min_overlap = min_overlap;
  return o;
}
template <class T, std::vector<double> T::*member>
py::array_t<double> view(py::object self) {
  return member_array(self.cast<const T&>().*member, self);
}
}  // namespace

void bind_compare(py::module_& m) {
  py::class_<DifferenceStats>(m, "DifferenceStats", "Statistics of a difference series [m].")
      .def_readonly("count", &DifferenceStats::count)
      .def_readonly("mean_m", &DifferenceStats::mean_m, "[m]")
      .def_readonly("mean_abs_m", &DifferenceStats::mean_abs_m, "[m]")
      .def_readonly("median_m", &DifferenceStats::median_m, "[m]")
      .def_readonly("mode_m", &DifferenceStats::mode_m, "[m]")
      .def_readonly("mode_bin_width_m", &DifferenceStats::mode_bin_width_m, "[m]")
      .def_readonly("rms_m", &DifferenceStats::rms_m, "[m]")
      .def_readonly("max_abs_m", &DifferenceStats::max_abs_m, "[m]")
      .def_readonly("p95_m", &DifferenceStats::p95_m, "95th percentile of |d| [m]");
  m.def(
      "percentile", [](const InArray& v, double q) { return percentile(as_span(v, "values"), q); }, py::arg("values"),
      py::arg("q"),
      "The percentile at fraction q in [0, 1], numpy.percentile's 'linear' (read in place).\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> scanbound.percentile(np.array([1.0, 2.0, 3.0, 4.0]), 0.5)\n"
      "2.5\n");
  m.def(
      "difference_stats",
      [](const InArray& d, std::optional<double> bin_width_m) {
        const auto s = as_span(d, "d");
        py::gil_scoped_release nogil;
        return difference_stats(s, bin_width_m);
      },
      py::arg("d"), py::kw_only(), py::arg("bin_width_m") = py::none(),
      "Mean, |mean|, median, mode (histogram: bin_width_m or Freedman-Diaconis), RMS, max |d|, p95 of d [m]\n"
      "(read in place when C-contiguous float64).");
  py::class_<Histogram>(m, "Histogram", "Unpacks as `counts, edges_m = histogram` (numpy.histogram's order).")
      .def_property_readonly("edges_m", &view<Histogram, &Histogram::edges_m>, "[m]")
      .def_property_readonly("counts",
                             [](const Histogram& h) {
                               std::vector<double> c(h.counts.begin(), h.counts.end());
                               return to_array(std::move(c));
                             },
                             "samples per bin (as float64)")
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"counts", "edges_m"}); });
  m.def(
      "difference_histogram",
      [](const InArray& d, std::optional<double> bin_width_m) { return difference_histogram(as_span(d, "d"), bin_width_m); },
      py::arg("d"), py::kw_only(), py::arg("bin_width_m") = py::none(), "The histogram difference_stats uses for the mode.");

  py::class_<CompareResult>(m, "CompareResult",
                            "The outcome of compare_scans: shift, line, the difference d(x) (views) and its statistics.\n"
                            "Unpacks as `x_m, difference_m = result`.")
      .def_readonly("shift_m", &CompareResult::shift_m, "[m]")
      .def_readonly("correlation", &CompareResult::correlation, "[1]")
      .def_readonly("grid_step_m", &CompareResult::grid_step_m, "[m]")
      .def_readonly("line_removed", &CompareResult::line_removed)
      .def_readonly("line_slope", &CompareResult::line_slope, "[1]")
      .def_readonly("line_offset_m", &CompareResult::line_offset_m, "[m]")
      .def_readonly("subtracted", &CompareResult::subtracted)
      .def_property_readonly("x_m", &view<CompareResult, &CompareResult::x_m>, "[m]")
      .def_property_readonly("difference_m", &view<CompareResult, &CompareResult::difference_m>, "[m]")
      .def_readonly("stats", &CompareResult::stats)
      .def_readonly("reference", &CompareResult::reference)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"x_m", "difference_m"}); });

  const CompareOptions d{};
  m.def(
      "compare_scans",
      [](py::object measured, py::object reference, std::optional<Surface> subtract, bool align,
         std::optional<double> max_shift_m, bool remove_line, std::optional<double> bin_width_m,
         std::optional<double> grid_step_m, double min_overlap) {
        CompareInput in;
        in.measured = to_profile(measured, "CompareInput.measured");
        in.reference = to_surface(reference, "CompareInput.reference");
        in.subtract = std::move(subtract);
        in.options = compare_options(align, max_shift_m, remove_line, bin_width_m, grid_step_m, min_overlap);
        py::gil_scoped_release nogil;
        return compare_scans(in);
      },
      py::arg("measured"), py::arg("reference"), py::kw_only(), py::arg("subtract") = py::none(),
      py::arg("align") = d.align, py::arg("max_shift_m") = py::none(), py::arg("remove_line") = d.remove_line,
      py::arg("bin_width_m") = py::none(), py::arg("grid_step_m") = py::none(), py::arg("min_overlap") = d.min_overlap,
      "A measured scan (a sampled Surface or a pair x, z [m]) against a reference (any Surface, or a pair):\n"
      "aligned by cross-correlation, a map subtracted, a line removed, the statistics of the difference\n"
      "(CompareOptions' fields as keywords). A pair of arrays is copied once. The GIL is released.\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> x = np.linspace(0, 20e-3, 2001)\n"
      ">>> ref = scanbound.sine_surface(5e-6, 2e-3) + scanbound.sine_surface(1e-6, 0.7e-3)\n"
      ">>> r = scanbound.compare_scans((x, ref.heights(x - 0.15e-3)), ref, max_shift_m=0.5e-3)\n"
      ">>> round(r.shift_m * 1e3, 4), r.stats.max_abs_m < 1e-8\n"
      "(0.15, True)\n");

  py::class_<RelativeEntry>(m, "RelativeEntry", "One fast scan against the slow one; predicted is None without a probe.")
      .def_readonly("measured", &RelativeEntry::measured)
      .def_readonly("predicted", &RelativeEntry::predicted)
      .def_readonly("velocity_m_s", &RelativeEntry::velocity_m_s, "[m/s]");
  py::class_<RelativeResult>(m, "RelativeResult", "relative_deviation's outcome; iterates over its entries.")
      .def_readonly("slow_velocity_m_s", &RelativeResult::slow_velocity_m_s, "[m/s]")
      .def_readonly("entries", &RelativeResult::entries)
      .def("__len__", [](const RelativeResult& r) { return r.entries.size(); })
      .def("__iter__", [](py::object self) { return py::iter(self.attr("entries")); });
  m.def(
      "relative_deviation",
      [](py::object slow, const py::sequence& fast, std::vector<std::string> names, const InArray& velocities_m_s,
         std::optional<Probe> probe, bool align, std::optional<double> max_shift_m, bool remove_line,
         std::optional<double> bin_width_m, std::optional<double> grid_step_m, double min_overlap) {
        RelativeInput in;
        in.slow = to_profile(slow, "RelativeInput.slow");
        for (const auto& f : fast) in.fast.push_back(to_profile(f, "RelativeInput.fast"));
        in.names = std::move(names);
        in.velocities_m_s = velocities_m_s.size() ? as_vector(velocities_m_s, "velocities_m_s") : std::vector<double>{};
        in.probe = std::move(probe);
        in.options = compare_options(align, max_shift_m, remove_line, bin_width_m, grid_step_m, min_overlap);
        py::gil_scoped_release nogil;
        return relative_deviation(in);
      },
      py::arg("slow"), py::arg("fast"), py::kw_only(), py::arg("names") = std::vector<std::string>{},
      py::arg("velocities_m_s") = py::array_t<double>(0), py::arg("probe") = py::none(), py::arg("align") = d.align,
      py::arg("max_shift_m") = py::none(), py::arg("remove_line") = d.remove_line, py::arg("bin_width_m") = py::none(),
      py::arg("grid_step_m") = py::none(), py::arg("min_overlap") = d.min_overlap,
      "Each fast scan against the slow one (paper Fig. 14); with velocities_m_s [m/s] (slow first) and a probe,\n"
      "the model's prediction too (RelativeInput's and CompareOptions' fields as keywords). The GIL is released.");
}

}  // namespace scanbound::python
