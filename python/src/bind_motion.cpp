// Motions (motion.hpp): uniform, accelerated, trapezoid, S-curve, velocity table, logged.
#include "common.hpp"

#include "scanbound/motion.hpp"

namespace scanbound::python {

namespace {
py::object map_times(const py::object& t, const std::function<double(double)>& f) {
  if (py::isinstance<py::float_>(t) || py::isinstance<py::int_>(t)) return py::float_(f(t.cast<double>()));
  const InArray a = t.cast<InArray>();
  std::vector<double> out(static_cast<std::size_t>(a.size()));
  const double* in = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = f(in[i]);
  std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
  return to_array(std::move(out), shape);
}
}  // namespace

void bind_motion(py::module_& m) {
  py::class_<Motion>(m, "Motion",
                     "A motion x(t) [m] from x = 0 at t = 0. Build one with uniform_motion, accel_motion,\n"
                     "trapezoid_motion, scurve_motion, table_motion, log_motion or parse_motion_spec.\n\n"
                     ">>> import scanbound\n"
                     ">>> mo = scanbound.accel_motion(0.2, 0.06)\n"
                     ">>> round(mo.position(0.1), 12), mo.max_velocity()\n"
                     "(0.001, 0.06)\n")
      .def("position", &Motion::position, py::arg("t"), "x(t) [m] at one time t [s].")
      .def(
          "positions",
          [](const Motion& mo, const InArray& t, std::optional<py::array> out) {
            const auto ts = as_span(t, "t");
            if (out) {
              const auto o = as_out_span(*out, ts.size(), "out");
              py::gil_scoped_release nogil;
              mo.positions(ts, o);
              return py::object(*out);
            }
            std::vector<double> x(ts.size());
            {
              py::gil_scoped_release nogil;
              mo.positions(ts, x);
            }
            return py::object(to_array(std::move(x)));
          },
          py::arg("t"), py::arg("out") = py::none(),
          "x(t) [m] for an array of times t [s] (read in place when C-contiguous float64, else converted once);\n"
          "with out (same size, may be t itself) written there.")
      .def("velocity", [](const Motion& mo, const py::object& t) { return map_times(t, [&](double v) { return mo.velocity(v); }); },
           py::arg("t"), "v(t) [m/s] (a float or an array of times [s]).")
      .def("acceleration",
           [](const Motion& mo, const py::object& t) { return map_times(t, [&](double v) { return mo.acceleration(v); }); },
           py::arg("t"), "a(t) [m/s^2] (a float or an array of times [s]).")
      .def("time_at", &Motion::time_at, py::arg("x"), "Time [s] at which x [m] is first reached; inf if never.")
      .def("max_velocity", &Motion::max_velocity, "Largest velocity [m/s].")
      .def("description", &Motion::description)
      .def("is_table", &Motion::is_table)
      .def("__repr__", [](const Motion& mo) { return "<scanbound.Motion " + mo.description() + ">"; });

  m.def("uniform_motion", &uniform_motion, py::arg("velocity_m_s"), "Uniform velocity [m/s] from t = 0.");
  m.def("accel_motion", &accel_motion, py::arg("acceleration_m_s2"), py::arg("velocity_m_s"),
        "From rest at acceleration [m/s^2] up to velocity [m/s], then uniform.");
  m.def("trapezoid_motion", &trapezoid_motion, py::arg("velocity_m_s"), py::arg("acceleration_m_s2"), py::arg("length_m"),
        "Trapezoid over length [m]: accelerate, cruise, decelerate to rest.");
  m.def("scurve_motion", &scurve_motion, py::arg("velocity_m_s"), py::arg("acceleration_m_s2"), py::arg("jerk_m_s3"),
        py::arg("length_m"), "Jerk-limited trapezoid (S-curve) over length [m].");
  m.def(
      "table_motion",
      [](const InArray& x, const InArray& v) { return table_motion(as_vector(x, "x_m"), as_vector(v, "v_m_s")); },
      py::arg("x_m"), py::arg("v_m_s"),
      "Velocity table v_i [m/s] at positions x_i [m] (x_0 = 0), v^2 linear in x between knots (copied once).");
  m.def(
      "log_motion",
      [](const InArray& t, const InArray& x, const std::string& origin, double max_gap_ratio) {
        return log_motion(as_vector(t, "t_s"), as_vector(x, "x_m"), origin, max_gap_ratio);
      },
      py::arg("t_s"), py::arg("x_m"), py::arg("origin") = "motion log", py::arg("max_gap_ratio") = 10.0,
      "A logged motion: times t_s [s], positions x_m [m] (copied once), monotone cubic Hermite in between.");
  m.def("load_motion_log_csv", &load_motion_log_csv, py::arg("path"), py::arg("max_gap_ratio") = 10.0);
  m.def("load_motion_table_csv", &load_motion_table_csv, py::arg("path"));
  m.def("parse_motion_spec", &parse_motion_spec, py::arg("spec"), py::arg("length_m"),
        "A motion spec: 'uniform:velocity=30mm/s', 'accel:acceleration=200mm/s^2,velocity=60mm/s',\n"
        "'trapezoid:...', 'scurve:...', 'plan:FILE.csv', 'log:FILE.csv'; length_m [m] for the trapezoids.");
}

}  // namespace scanbound::python
