// ISO 16610-21 Gaussian filter and the stylus-tip envelope (filter.hpp).
#include "common.hpp"

#include "scanbound/filter.hpp"

namespace scanbound::python {

void bind_filter(py::module_& m) {
  m.def("gaussian_filter_alpha", &gaussian_filter_alpha, "alpha = sqrt(ln 2 / pi).");
  m.def("gaussian_transmission", py::vectorize(&gaussian_transmission), py::arg("wavelength_m"), py::arg("cutoff_m"),
        "Transmission of the mean line for wavelength [m] at cutoff [m] (50 % at the cutoff).\n\n"
        ">>> import scanbound\n"
        ">>> round(float(scanbound.gaussian_transmission(0.25e-3, 0.25e-3)), 12)\n"
        "0.5\n");
  m.def(
      "gaussian_filter",
      [](const InArray& x, const InArray& z, double cutoff_m, double truncation) {
        auto xs = as_vector(x, "x_m"), zs = as_vector(z, "z_m");
        py::gil_scoped_release nogil;
        auto w = gaussian_filter(xs, zs, GaussianFilterOptions{cutoff_m, truncation});
        py::gil_scoped_acquire gil;
        return to_array(std::move(w));
      },
      py::arg("x_m"), py::arg("z_m"), py::arg("cutoff_m") = 0.25e-3, py::arg("truncation") = 1.0,
      "ISO 16610-21 mean line of the profile (x_m, z_m) [m] at cutoff_m [m], at the same positions.\n"
      "x_m and z_m are copied once (the library takes vectors).");
  m.def(
      "tip_envelope",
      [](const InArray& x, const InArray& z, double tip_radius_m, const InArray& at) {
        auto xs = as_vector(x, "x_m"), zs = as_vector(z, "z_m"), a = as_vector(at, "at_m");
        py::gil_scoped_release nogil;
        auto e = tip_envelope(xs, zs, tip_radius_m, a);
        py::gil_scoped_acquire gil;
        return to_array(std::move(e));
      },
      py::arg("x_m"), py::arg("z_m"), py::arg("tip_radius_m"), py::arg("at_m"),
      "The profile as a ball of radius tip_radius_m [m] meets it (ISO 16610-41 closing), at at_m [m].");
  m.def("mean_line_surface", &mean_line_surface, py::arg("surface"), py::arg("cutoff_m"),
        "The surface with every sampled component replaced by its mean line at cutoff_m [m].");
}

}  // namespace scanbound::python
