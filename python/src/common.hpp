#pragma once
// Shared helpers of the Python bindings (docs/python.md): NumPy arrays in and out without element-wise
// copies, argument conversions, and the bind_<module> functions each python/src/bind_<module>.cpp defines.
//
// Outputs: a std::vector the library returned is moved into a heap object owned by a py::capsule, and
// the array views its storage (to_array): nothing is copied. An array member of a result object (a
// bound C++ struct) is a view of the result's own vector whose base is the result object (member_array):
// the array keeps the result alive, and nothing is copied either.
// Inputs: InArray (py::array_t<double, c_style | forcecast>) reads a C-contiguous float64 array in place
// and converts anything else (other dtype, non-contiguous slice, list) once into a temporary.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <complex>
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "scanbound/measure.hpp"
#include "scanbound/spectrum.hpp"

namespace scanbound::python {

namespace py = pybind11;

/// A float64 array argument: read in place when C-contiguous float64, otherwise converted once.
using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// The samples of a one-dimensional argument: shape (N,), or (1, N) / (N, 1) (any shape with at most one
/// dimension longer than 1). Otherwise InputError naming `name` and the shape.
[[nodiscard]] std::span<const double> as_span(const InArray& a, const char* name);
/// The same, copied once into a vector (for library functions that keep or take a std::vector).
[[nodiscard]] std::vector<double> as_vector(const InArray& a, const char* name);
/// A writable output array `out` of n float64 (C-contiguous, else InputError naming `out`).
[[nodiscard]] std::span<double> as_out_span(py::array& out, std::size_t n, const char* name);

/// Moves v into a capsule-owned heap vector and returns a 1-D array viewing it (no copy).
[[nodiscard]] py::array_t<double> to_array(std::vector<double>&& v);
/// The same with a shape (row-major), whose product must be v.size().
[[nodiscard]] py::array_t<double> to_array(std::vector<double>&& v, std::vector<py::ssize_t> shape);
[[nodiscard]] py::array_t<std::complex<double>> to_array(std::vector<std::complex<double>>&& v);

/// A 1-D float64 view of a vector that lives in the object `owner` (a bound result): base = owner.
[[nodiscard]] py::array_t<double> member_array(const std::vector<double>& v, py::handle owner);

/// A read-only-layout structured dtype of a C++ struct of numbers, for zero-copy views of a vector of
/// structs (the curve's points): fields (name, NumPy format "f8"/"i4"/"u8", byte offset).
struct DtypeField {
  const char* name;
  const char* format;
  std::size_t offset;
};
[[nodiscard]] py::dtype struct_dtype(const std::vector<DtypeField>& fields, std::size_t itemsize);
/// Offset of a member (for struct_dtype).
template <class T, class M>
std::size_t member_offset(M T::*m) {
  const T t{};
  return static_cast<std::size_t>(reinterpret_cast<const char*>(&(t.*m)) - reinterpret_cast<const char*>(&t));
}
/// A 1-D structured array viewing the vector of structs `v` held by `owner` (no copy).
template <class T>
py::array struct_array(const std::vector<T>& v, const py::dtype& dt, py::handle owner) {
  return py::array(dt, {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, v.data(), owner);
}
/// The same, owning the vector through a capsule.
template <class T>
py::array struct_array(std::vector<T>&& v, const py::dtype& dt) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array(dt, {static_cast<py::ssize_t>(heap->size())}, {static_cast<py::ssize_t>(sizeof(T))}, heap->data(),
                   owner);
}

/// A DeviationMeasure argument: the enum, or its name ("amplitude", "form", "form-lag"/"form_lag").
[[nodiscard]] DeviationMeasure to_measure(py::handle h);
/// A Window argument: the enum, or a name parse_window takes ("hann", "flat-top", "rectangular", ...).
[[nodiscard]] Window to_window(py::handle h);

/// `(a, b, ...)` unpacking of a result: an iterator over the given attributes of self.
[[nodiscard]] py::iterator iterate_attributes(py::handle self, std::initializer_list<const char*> names);

/// One function per library module (python/src/bind_<module>.cpp), called in this order by module.cpp.
void bind_errors_and_units(py::module_& m);
void bind_budget(py::module_& m);
void bind_probe(py::module_& m);
void bind_surface(py::module_& m);
void bind_filter(py::module_& m);
void bind_motion(py::module_& m);
void bind_simulate(py::module_& m);
void bind_deviation(py::module_& m);
void bind_spectrum(py::module_& m);
void bind_analysis(py::module_& m);
void bind_identify(py::module_& m);
void bind_plan(py::module_& m);
void bind_gaps(py::module_& m);
void bind_x3p(py::module_& m);
void bind_compare(py::module_& m);
void bind_roundness(py::module_& m);
void bind_compensate(py::module_& m);
void bind_contact(py::module_& m);
void bind_sphere(py::module_& m);
void bind_bounds(py::module_& m);
void bind_json(py::module_& m);

}  // namespace scanbound::python
