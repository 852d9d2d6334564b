#include "common.hpp"

#include <algorithm>
#include <string>

#include "scanbound/error.hpp"

namespace scanbound::python {

namespace {
std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}
}  // namespace

std::span<const double> as_span(const InArray& a, const char* name) {
  py::ssize_t longer = 0;
  for (py::ssize_t i = 0; i < a.ndim(); ++i) longer += a.shape(i) > 1 ? 1 : 0;
  if (a.ndim() == 0 || longer > 1)
    throw InputError(name, "shape " + shape_text(a), "must be one-dimensional: (N,), (1, N) or (N, 1)");
  return {a.data(), static_cast<std::size_t>(a.size())};
}

std::vector<double> as_vector(const InArray& a, const char* name) {
  const auto s = as_span(a, name);
  return {s.begin(), s.end()};
}

std::span<double> as_out_span(py::array& out, std::size_t n, const char* name) {
  if (!py::isinstance<py::array_t<double>>(out) || !(out.flags() & py::array::c_style) || !out.writeable())
    throw InputError(name, "dtype " + py::str(out.dtype()).cast<std::string>(),
                     "must be a writable C-contiguous float64 array");
  if (static_cast<std::size_t>(out.size()) != n)
    throw InputError(name, "shape " + shape_text(out), "must have as many elements as the input (" + std::to_string(n) + ")");
  return {static_cast<double*>(out.mutable_data()), n};
}

py::array_t<double> to_array(std::vector<double>&& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return to_array(std::move(v), {n});
}

py::array_t<double> to_array(std::vector<double>&& v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<double>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(double);
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = stride;
    stride *= shape[i];
  }
  return py::array_t<double>(shape, strides, heap->data(), owner);
}

py::array_t<std::complex<double>> to_array(std::vector<std::complex<double>>&& v) {
  auto* heap = new std::vector<std::complex<double>>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<std::complex<double>>*>(p); });
  return py::array_t<std::complex<double>>({static_cast<py::ssize_t>(heap->size())}, heap->data(), owner);
}

py::array_t<double> member_array(const std::vector<double>& v, py::handle owner) {
  return py::array_t<double>({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(double))}, v.data(),
                             owner);
}

py::dtype struct_dtype(const std::vector<DtypeField>& fields, std::size_t itemsize) {
  py::list names, formats, offsets;
  for (const auto& f : fields) {
    names.append(f.name);
    formats.append(f.format);
    offsets.append(f.offset);
  }
  py::dict spec;
  spec["names"] = names;
  spec["formats"] = formats;
  spec["offsets"] = offsets;
  spec["itemsize"] = itemsize;
  return py::dtype::from_args(spec);
}

DeviationMeasure to_measure(py::handle h) {
  if (py::isinstance<py::str>(h)) {
    std::string s = h.cast<std::string>();
    std::replace(s.begin(), s.end(), '_', '-');
    return parse_measure(s);
  }
  return h.cast<DeviationMeasure>();
}

Window to_window(py::handle h) {
  if (py::isinstance<py::str>(h)) {
    std::string s = h.cast<std::string>();
    std::replace(s.begin(), s.end(), '_', '-');
    return parse_window(s);
  }
  return h.cast<Window>();
}

py::iterator iterate_attributes(py::handle self, std::initializer_list<const char*> names) {
  py::list items;
  for (const char* n : names) items.append(self.attr(n));
  return py::iter(items);
}

}  // namespace scanbound::python
