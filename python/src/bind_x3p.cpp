// X3P files (x3p.hpp): read and write, and profiles from a surface's row or column.
#include "common.hpp"

#include <cstdint>

#include "scanbound/error.hpp"
#include "scanbound/x3p.hpp"

namespace scanbound::python {

GapOptions gap_options(py::handle fill, std::optional<double> max_gap_m);  // bind_gaps.cpp

namespace {
X3PLimits x3p_limits(std::size_t max_points, std::size_t max_xml_bytes, std::size_t max_xml_depth) {
  X3PLimits l;
  l.max_points = max_points;
  l.max_xml_bytes = max_xml_bytes;
  l.max_xml_depth = max_xml_depth;
  return l;
}
X3PWriteOptions write_options(std::string probing_system, std::string comment, std::string date) {
  X3PWriteOptions o;
  o.probing_system = std::move(probing_system);
  o.comment = std::move(comment);
  o.date = std::move(date);
  return o;
}
std::span<const std::uint8_t> byte_span(const py::bytes& b) {
  const std::string_view v(b);
  return {reinterpret_cast<const std::uint8_t*>(v.data()), v.size()};
}
template <class T, std::vector<double> T::*member>
py::array_t<double> view(py::object self) {
  return member_array(self.cast<const T&>().*member, self);
}
}  // namespace

void bind_x3p(py::module_& m) {
  py::enum_<X3PFeature>(m, "X3PFeature", "Record1 FeatureType: PRF, SUR or PCL.")
      .value("profile", X3PFeature::profile)
      .value("surface", X3PFeature::surface)
      .value("point_cloud", X3PFeature::point_cloud);
  py::enum_<X3PDataType>(m, "X3PDataType", "An axis's DataType: I, L, F or D.")
      .value("int16", X3PDataType::int16)
      .value("int32", X3PDataType::int32)
      .value("float32", X3PDataType::float32)
      .value("float64", X3PDataType::float64);
  py::class_<X3PAxis>(m, "X3PAxis", "One axis of Record1; a stored value s means offset_m + increment_m * s [m].")
      .def_readonly("incremental", &X3PAxis::incremental)
      .def_readonly("data_type", &X3PAxis::data_type)
      .def_readonly("increment_m", &X3PAxis::increment_m, "[m]")
      .def_readonly("offset_m", &X3PAxis::offset_m, "[m]");

  auto f = py::class_<X3PFile>(m, "X3PFile",
                               "The contents of an X3P file (SI). z_m is a view of the file's heights (x fastest, NaN where\n"
                               "missing); `z` is the same storage shaped (size_y, size_x).");
  f.def_readonly("feature", &X3PFile::feature)
      .def_readonly("revision", &X3PFile::revision)
      .def_readonly("x", &X3PFile::x)
      .def_readonly("y", &X3PFile::y)
      .def_readonly("z_axis", &X3PFile::z, "Record1's CZ axis")
      .def_readonly("rotation", &X3PFile::rotation, "r11..r33 [1] or None")
      .def_readonly("size_x", &X3PFile::size_x)
      .def_readonly("size_y", &X3PFile::size_y)
      .def_property_readonly("z_m", &view<X3PFile, &X3PFile::z_m>, "heights [m], x fastest")
      .def_property_readonly(
          "z",
          [](py::object self) {
            const auto& file = self.cast<const X3PFile&>();
            const auto sx = static_cast<py::ssize_t>(file.size_x), sy = static_cast<py::ssize_t>(file.size_y);
            return py::array_t<double>({sy, sx}, {static_cast<py::ssize_t>(sizeof(double)) * sx,
                                                  static_cast<py::ssize_t>(sizeof(double))},
                                       file.z_m.data(), self);
          },
          "heights [m] as (size_y, size_x), a view of z_m (PCL: (1, N))")
      .def_property_readonly("x_m", &view<X3PFile, &X3PFile::x_m>, "per point x [m] when CX is absolute, else empty")
      .def_property_readonly("y_m", &view<X3PFile, &X3PFile::y_m>, "per point y [m] when CY is absolute, else empty")
      .def_readonly("missing_points", &X3PFile::missing_points)
      .def_readonly("binary", &X3PFile::binary);
  using TextField = std::pair<const char*, std::string X3PFile::*>;
  for (const auto& [name, member] : std::initializer_list<TextField>{{"date", &X3PFile::date}, {"creator", &X3PFile::creator},
                              {"manufacturer", &X3PFile::manufacturer}, {"model", &X3PFile::model},
                              {"serial", &X3PFile::serial}, {"instrument_version", &X3PFile::instrument_version},
                              {"probing_system", &X3PFile::probing_system}, {"identification", &X3PFile::identification},
                              {"comment", &X3PFile::comment}})
    f.def_readonly(name, member);
  f.def("__repr__", [](const X3PFile& x) {
    return "<scanbound.X3PFile " + std::to_string(x.size_x) + " x " + std::to_string(x.size_y) + ", " +
           std::to_string(x.missing_points) + " missing>";
  });

  const X3PLimits dl{};
  m.def(
      "read_x3p",
      [](const std::string& path, std::size_t max_points, std::size_t max_xml_bytes, std::size_t max_xml_depth) {
        const auto lim = x3p_limits(max_points, max_xml_bytes, max_xml_depth);
        py::gil_scoped_release nogil;
        return read_x3p(path, lim);
      },
      py::arg("path"), py::kw_only(), py::arg("max_points") = dl.max_points, py::arg("max_xml_bytes") = dl.max_xml_bytes,
      py::arg("max_xml_depth") = dl.max_xml_depth,
      "Reads an X3P file (X3PLimits' fields as keywords). InputError naming the path for a malformed file. The\n"
      "GIL is released.");
  m.def(
      "parse_x3p",
      [](const py::bytes& data, const std::string& origin, std::size_t max_points, std::size_t max_xml_bytes,
         std::size_t max_xml_depth) {
        return parse_x3p(byte_span(data), origin, x3p_limits(max_points, max_xml_bytes, max_xml_depth));
      },
      py::arg("data"), py::arg("origin") = "x3p bytes", py::kw_only(), py::arg("max_points") = dl.max_points,
      py::arg("max_xml_bytes") = dl.max_xml_bytes, py::arg("max_xml_depth") = dl.max_xml_depth,
      "The same from the bytes of an X3P file (format_x3p_profile's output, for instance).\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> x = np.arange(5) * 1e-6\n"
      ">>> f = scanbound.parse_x3p(scanbound.format_x3p_profile(x, np.array([0.0, 1e-7, np.nan, 3e-7, 4e-7])))\n"
      ">>> f.feature, f.size_x, f.missing_points, f.z.shape\n"
      "(<X3PFeature.profile: 0>, 5, 1, (1, 5))\n");

  py::class_<X3PProfile>(m, "X3PProfile", "A profile out of an X3P file: x, z [m] (views), NaN where missing. Unpacks as\n"
                                          "`x, z = profile`.")
      .def_property_readonly("x", &view<X3PProfile, &X3PProfile::x>, "[m]")
      .def_property_readonly("z", &view<X3PProfile, &X3PProfile::z>, "[m]")
      .def_readonly("description", &X3PProfile::description)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"x", "z"}); });
  m.def(
      "x3p_profile",
      [](const X3PFile& file, std::optional<std::size_t> row, std::optional<std::size_t> column, const std::string& origin) {
        return x3p_profile(file, X3PProfileSelection{row, column}, origin);
      },
      py::arg("file"), py::kw_only(), py::arg("row") = py::none(), py::arg("column") = py::none(),
      py::arg("origin") = "x3p",
      "The profile along x at y index `row`, or along y at x index `column` (0-based; X3PProfileSelection's\n"
      "fields). A profile (PRF) is its own row 0. InputError naming X3PProfileSelection.row/.column.");

  py::class_<X3PLoadedProfile>(m, "X3PLoadedProfile",
                               "A profile read from an X3P file without missing points: x, z [m] (views), gaps, description.\n"
                               "Unpacks as `x, z = profile`.")
      .def_property_readonly("x", &view<X3PLoadedProfile, &X3PLoadedProfile::x>, "[m]")
      .def_property_readonly("z", &view<X3PLoadedProfile, &X3PLoadedProfile::z>, "[m]")
      .def_readonly("gaps", &X3PLoadedProfile::gaps)
      .def_readonly("description", &X3PLoadedProfile::description)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"x", "z"}); });
  m.def(
      "load_x3p_profile",
      [](const std::string& path, std::optional<std::size_t> row, std::optional<std::size_t> column, py::object fill,
         std::optional<double> max_gap_m) {
        X3PReadOptions opt;
        opt.selection = X3PProfileSelection{row, column};
        opt.gaps = gap_options(fill, max_gap_m);
        py::gil_scoped_release nogil;
        return load_x3p_profile(path, opt);
      },
      py::arg("path"), py::kw_only(), py::arg("row") = py::none(), py::arg("column") = py::none(),
      py::arg("fill") = "none", py::arg("max_gap_m") = py::none(),
      "read_x3p, x3p_profile and close_gaps in one (X3PReadOptions' fields as keywords). The GIL is released.");

  m.def(
      "format_x3p_profile",
      [](const InArray& x, const InArray& z, std::string probing_system, std::string comment, std::string date) {
        return py::bytes(format_x3p_profile(as_vector(x, "x_m"), as_vector(z, "z_m"),
                                            write_options(std::move(probing_system), std::move(comment), std::move(date))));
      },
      py::arg("x_m"), py::arg("z_m"), py::kw_only(), py::arg("probing_system") = X3PWriteOptions{}.probing_system,
      py::arg("comment") = "", py::arg("date") = "",
      "A profile as the bytes of an X3P file: x [m] uniformly spaced, z [m] (NaN = missing), stored as float64\n"
      "(reads back bit for bit). X3PWriteOptions' fields as keywords. The arrays are copied once.");
  m.def(
      "write_x3p_profile",
      [](const std::string& path, const InArray& x, const InArray& z, std::string probing_system, std::string comment,
         std::string date) {
        write_x3p_profile(path, as_vector(x, "x_m"), as_vector(z, "z_m"),
                          write_options(std::move(probing_system), std::move(comment), std::move(date)));
      },
      py::arg("path"), py::arg("x_m"), py::arg("z_m"), py::kw_only(),
      py::arg("probing_system") = X3PWriteOptions{}.probing_system, py::arg("comment") = "", py::arg("date") = "",
      "Writes format_x3p_profile's bytes to path atomically.");
  m.def(
      "md5_hex", [](const py::bytes& data) { return md5_hex(byte_span(data)); }, py::arg("data"),
      "MD5 of bytes as 32 hex digits.\n\n"
      ">>> import scanbound\n"
      ">>> scanbound.md5_hex(b'abc')\n"
      "'900150983cd24fb0d6963f7d28e17f72'\n");
}

}  // namespace scanbound::python
