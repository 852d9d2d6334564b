// Surfaces (surface.hpp): every kind, a NumPy profile (x, z), and a Python function with its derivatives.
#include "common.hpp"

#include <pybind11/functional.h>

#include "scanbound/error.hpp"
#include "scanbound/surface.hpp"

namespace scanbound::python {

namespace {
// A scalar or an array of positions -> a float or an array (one C++ call per sample for slope and
// curvature, which have no block form; heights use Surface::heights).
py::object map_positions(const py::object& x, const std::function<double(double)>& f) {
  if (py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x)) return py::float_(f(x.cast<double>()));
  const InArray a = x.cast<InArray>();
  std::vector<double> out(static_cast<std::size_t>(a.size()));
  const double* in = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = f(in[i]);
  std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
  return to_array(std::move(out), shape);
}

// A Python callable wrapped for the library: it may be called with the GIL released (simulate,
// plan_scan release it), so it takes the GIL for the call.
std::function<double(double)> python_function(py::object f, const char* field) {
  if (f.is_none()) return {};
  if (!PyCallable_Check(f.ptr())) throw InputError(std::string("SurfaceFunction.") + field, py::repr(f), "must be callable");
  auto holder = std::make_shared<py::object>(std::move(f));
  // The last reference may be dropped without the GIL (a surface freed inside a released section).
  std::shared_ptr<py::object> guarded(new py::object(*holder), [](py::object* o) {
    py::gil_scoped_acquire gil;
    delete o;
  });
  holder.reset();
  return [guarded](double x) {
    py::gil_scoped_acquire gil;
    return (*guarded)(x).cast<double>();
  };
}
}  // namespace

void bind_surface(py::module_& m) {
  py::class_<Surface>(m, "Surface",
                      "A surface z(x) along the scan [m] (cheap to copy). Build one with sine_surface, bump_surface,\n"
                      "tilt_surface, sampled_surface (NumPy x, z), function_surface, parse_surface_spec; add two with +.\n\n"
                      ">>> import numpy as np, scanbound\n"
                      ">>> s = scanbound.sine_surface(40e-6, 2e-3)\n"
                      ">>> np.allclose(s.heights(np.array([0.0, 0.5e-3])), [0.0, 40e-6])\n"
                      "True\n")
      .def(py::init<>(), "The flat zero surface.")
      .def("height", &Surface::height, py::arg("x"), "z(x) [m] at one position x [m].")
      .def(
          "heights",
          [](const Surface& s, const InArray& x, std::optional<py::array> out) {
            const auto xs = as_span(x, "x");
            if (out) {
              const auto o = as_out_span(*out, xs.size(), "out");
              py::gil_scoped_release nogil;
              s.heights(xs, o);
              return py::object(*out);
            }
            std::vector<double> z(xs.size());
            {
              py::gil_scoped_release nogil;
              s.heights(xs, z);
            }
            return py::object(to_array(std::move(z)));
          },
          py::arg("x"), py::arg("out") = py::none(),
          "z(x) [m] for an array of positions x [m] (read in place when C-contiguous float64, else converted\n"
          "once). With out (a C-contiguous float64 array of the same size, which may be x itself) the heights are\n"
          "written there and out is returned.")
      .def("slope", [](const Surface& s, const py::object& x) { return map_positions(x, [&](double v) { return s.slope(v); }); },
           py::arg("x"), "dz/dx [1] at x [m] (a float or an array).")
      .def("curvature",
           [](const Surface& s, const py::object& x) { return map_positions(x, [&](double v) { return s.curvature(v); }); },
           py::arg("x"), "d2z/dx2 [1/m] at x [m] (a float or an array).")
      .def("length", &Surface::length, "Natural length [m]; 0 if unbounded.")
      .def("shortest_feature", &Surface::shortest_feature, "Shortest length scale of its content [m].")
      .def("period", &Surface::period, "Period [m]; 0 if not periodic.")
      .def("start", &Surface::start, "Start [m] (first sample of a sampled profile, else 0).")
      .def("description", &Surface::description)
      .def(
          "sampled",
          [](py::object self) -> py::object {
            const SampledProfile* p = self.cast<const Surface&>().sampled();
            if (!p) return py::none();
            return py::make_tuple(member_array(p->x, self), member_array(p->z, self));
          },
          "(x, z) [m] of a sampled profile (views of the surface's samples), else None.")
      .def("components", &Surface::components, "The components of a sum (a single surface is its own).")
      .def("__add__", [](const Surface& a, const Surface& b) { return sum_surface({a, b}); })
      .def("__repr__", [](const Surface& s) { return "<scanbound.Surface " + s.description() + ">"; });

  m.def("sine_surface", &sine_surface, py::arg("amplitude_m"), py::arg("spacing_m"), py::arg("phase_rad") = 0.0,
        py::arg("length_m") = 0.0, "z = A sin(2 pi x / l + phase): A [m], l [m], phase [rad], natural length [m] (0 = unbounded).");
  m.def("bump_surface", &bump_surface, py::arg("height_m"), py::arg("width_m"), py::arg("start_m"),
        py::arg("total_length_m"), "Raised-cosine bump of height h [m] over width w [m] from x0 [m].");
  m.def("tilt_surface", &tilt_surface, py::arg("slope"), "z = slope * x.");
  m.def("sum_surface", &sum_surface, py::arg("parts"), "The sum of surfaces.");
  m.def(
      "sampled_surface",
      [](const InArray& x, const InArray& z, std::string description) {
        return sampled_surface(SampledProfile{as_vector(x, "x"), as_vector(z, "z")}, std::move(description));
      },
      py::arg("x"), py::arg("z"), py::arg("description") = "sampled profile",
      "A sampled profile: positions x [m] (strictly increasing, >= 2) and heights z [m], linear between\n"
      "samples. The surface keeps its own copy of the samples (one copy, made here).\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> s = scanbound.sampled_surface(np.array([0.0, 1e-3, 2e-3]), np.array([0.0, 2e-6, 0.0]))\n"
      ">>> s.height(0.5e-3)\n"
      "1e-06\n");
  m.def(
      "function_surface",
      [](py::object height, py::object slope, py::object curvature, double shortest_feature_m, double length_m,
         double period_m, std::string description) {
        SurfaceFunction f;
        f.height = python_function(std::move(height), "height");
        f.slope = python_function(std::move(slope), "slope");
        f.curvature = python_function(std::move(curvature), "curvature");
        f.shortest_feature_m = shortest_feature_m;
        f.length_m = length_m;
        f.period_m = period_m;
        f.description = std::move(description);
        return function_surface(std::move(f));
      },
      py::arg("height"), py::arg("slope"), py::arg("curvature"), py::kw_only(), py::arg("shortest_feature_m"),
      py::arg("length_m") = 0.0, py::arg("period_m") = 0.0, py::arg("description") = "user-defined surface",
      "A surface from Python functions of x [m]: height z(x) [m], slope dz/dx [1], curvature d2z/dx2 [1/m]\n"
      "(SurfaceFunction's fields). Each call goes through the interpreter: for long simulations prefer a\n"
      "sampled_surface of the heights.\n\n"
      ">>> import math, scanbound\n"
      ">>> s = scanbound.function_surface(lambda x: 1e-6 * math.cos(2000 * x), lambda x: -2e-3 * math.sin(2000 * x),\n"
      "...                                lambda x: -4.0 * math.cos(2000 * x), shortest_feature_m=3.14e-3, length_m=20e-3)\n"
      ">>> s.height(0.0)\n"
      "1e-06\n");
  m.def("has_sampled_component", &has_sampled_component, py::arg("surface"));
  m.def("builtin_surface_names", &builtin_surface_names, "'paper-sine', 'paper-arc', 'paper-runout'.");
  m.def("parse_surface_spec", static_cast<Surface (*)(const std::string&)>(&parse_surface_spec), py::arg("spec"),
        "A surface spec: 'sine:amplitude=40um,spacing=2mm', 'bump:height=200um,width=30mm', 'paper-arc',\n"
        "SPEC+SPEC, FILE.csv, or a profile FILE.x3p.\n\n"
        ">>> import scanbound\n"
        ">>> round(scanbound.parse_surface_spec('paper-arc').length(), 6)\n"
        "0.09\n");
  m.def("load_surface_csv", &load_surface_csv, py::arg("path"), "A sampled profile from CSV (units in the header).");
}

}  // namespace scanbound::python
