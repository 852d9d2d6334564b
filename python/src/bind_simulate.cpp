// The exact simulation (simulate.hpp): simulate, choose_time_step, the FOH discretisation and filter.
#include "common.hpp"

#include <pybind11/eigen.h>

#include "scanbound/error.hpp"
#include "scanbound/simulate.hpp"

namespace scanbound::python {

namespace {
template <std::vector<double> SimulationSeries::*member>
py::array_t<double> series_view(py::object self) {
  return member_array(self.cast<const SimulationResult&>().series.*member, self);
}
}  // namespace

void bind_simulate(py::module_& m) {
  py::class_<DiscreteSystem>(m, "DiscreteSystem",
                             "Exact first-order-hold discretisation: x_{k+1} = phi x_k + gamma0 u_k + gamma1 (u_{k+1} - u_k).")
      .def_readonly("phi", &DiscreteSystem::phi)
      .def_readonly("gamma0", &DiscreteSystem::gamma0)
      .def_readonly("gamma1", &DiscreteSystem::gamma1)
      .def_readonly("time_step_s", &DiscreteSystem::time_step_s, "dt [s]");
  m.def("discretize_foh", &discretize_foh, py::arg("probe"), py::arg("time_step_s"),
        "The probe's exact FOH discretisation at time step dt [s].");
  m.def(
      "filter_foh",
      [](const DiscreteSystem& sys, const InArray& input, std::optional<py::array> out) {
        const auto u = as_span(input, "input");
        if (out) {
          const auto o = as_out_span(*out, u.size(), "out");
          py::gil_scoped_release nogil;
          filter_foh(sys, u, o);
          return py::object(*out);
        }
        std::vector<double> y(u.size());
        {
          py::gil_scoped_release nogil;
          filter_foh(sys, u, y);
        }
        return py::object(to_array(std::move(y)));
      },
      py::arg("system"), py::arg("input"), py::arg("out") = py::none(),
      "Runs the discrete system over the uniformly sampled input u [m] from the equilibrium [u_0, 0]; returns\n"
      "z_m [m] at the same samples. input is read in place when C-contiguous float64 (else converted once);\n"
      "with out (same size, may be input itself) the result is written there.\n\n"
      ">>> import numpy as np, scanbound\n"
      ">>> sys = scanbound.discretize_foh(scanbound.probe_from_modal(160, 0.02), 1e-5)\n"
      ">>> y = scanbound.filter_foh(sys, np.ones(100))\n"
      ">>> round(float(y[-1]), 12)\n"
      "1.0\n");

  py::class_<SimulationResult>(m, "SimulationResult",
                               "The outcome of simulate. The series (t, x, v, a, z, z_m, e, e_local) are NumPy views of the\n"
                               "result's own storage (no copy; each keeps the result alive). Like python-control's time\n"
                               "responses it unpacks as `t, z_m = result`; `timepts` is t, `outputs` z_m, `inputs` z.")
      .def_property_readonly("t", &series_view<&SimulationSeries::t>, "time [s]")
      .def_property_readonly("timepts", &series_view<&SimulationSeries::t>, "time [s] (python-control's name)")
      .def_property_readonly("x", &series_view<&SimulationSeries::x>, "position [m]")
      .def_property_readonly("v", &series_view<&SimulationSeries::v>, "velocity [m/s]")
      .def_property_readonly("a", &series_view<&SimulationSeries::a>, "acceleration [m/s^2]")
      .def_property_readonly("z", &series_view<&SimulationSeries::z>, "true height [m]")
      .def_property_readonly("inputs", &series_view<&SimulationSeries::z>, "true height [m] (the probe's input)")
      .def_property_readonly("z_m", &series_view<&SimulationSeries::z_m>, "indicated height [m]")
      .def_property_readonly("outputs", &series_view<&SimulationSeries::z_m>, "indicated height [m] (the probe's output)")
      .def_property_readonly("e", &series_view<&SimulationSeries::e>, "deviation z_m - z [m]")
      .def_property_readonly("e_local", &series_view<&SimulationSeries::e_local>,
                             "local quasi-static estimate of e [m] (only with local_estimate)")
      .def_readonly("duration_s", &SimulationResult::duration_s, "[s]")
      .def_readonly("samples", &SimulationResult::samples)
      .def_readonly("time_step_s", &SimulationResult::time_step_s, "[s]")
      .def_readonly("max_abs_deviation_m", &SimulationResult::max_abs_deviation_m, "max |e| [m]")
      .def_readonly("max_abs_deviation_position_m", &SimulationResult::max_abs_deviation_position_m, "[m]")
      .def_readonly("rms_deviation_m", &SimulationResult::rms_deviation_m, "[m]")
      .def_readonly("local_estimate_computed", &SimulationResult::local_estimate_computed)
      .def_readonly("max_abs_local_deviation_m", &SimulationResult::max_abs_local_deviation_m, "[m]")
      .def_readonly("max_abs_local_deviation_position_m", &SimulationResult::max_abs_local_deviation_position_m, "[m]")
      .def_readonly("local_cutoff_m", &SimulationResult::local_cutoff_m, "[m]")
      .def_readonly("local_derivatives", &SimulationResult::local_derivatives)
      .def("__iter__", [](py::object self) { return iterate_attributes(self, {"t", "z_m"}); })
      .def("__repr__", [](const SimulationResult& r) {
        return "<scanbound.SimulationResult " + std::to_string(r.samples) + " samples, max |e| = " +
               format_value(r.max_abs_deviation_m) + " m>";
      });

  m.def("choose_time_step", &choose_time_step, py::arg("probe"), py::arg("surface"), py::arg("motion"),
        "The default time step [s]: min(T_n / 100, shortest feature / v_max / 100).");
  m.def(
      "simulate",
      [](const Probe& p, const Surface& s, const Motion& mo, std::optional<double> length_m,
         std::optional<double> time_step_s, std::optional<double> duration_s, bool keep_series, bool local_estimate,
         std::optional<double> local_cutoff_m, std::size_t max_samples, std::optional<WorkLimits> limits) {
        SimulationOptions opt;
        opt.length_m = length_m;
        opt.time_step_s = time_step_s;
        opt.duration_s = duration_s;
        opt.keep_series = keep_series;
        opt.local_estimate = local_estimate;
        opt.local_cutoff_m = local_cutoff_m;
        opt.max_samples = max_samples;
        if (limits) opt.limits = *limits;
        py::gil_scoped_release nogil;
        return simulate(p, s, mo, opt);
      },
      py::arg("probe"), py::arg("surface"), py::arg("motion"), py::kw_only(), py::arg("length_m") = py::none(),
      py::arg("time_step_s") = py::none(), py::arg("duration_s") = py::none(), py::arg("keep_series") = true,
      py::arg("local_estimate") = false, py::arg("local_cutoff_m") = py::none(),
      py::arg("max_samples") = SimulationOptions{}.max_samples, py::arg("limits") = py::none(),
      "Simulates exactly what the probe indicates for the surface scanned with the motion (SimulationOptions'\n"
      "fields as keywords, SI). Returns a SimulationResult (`t, z_m = result`). The GIL is released.\n\n"
      ">>> import scanbound\n"
      ">>> r = scanbound.simulate(scanbound.builtin_probe('paper-table1'), scanbound.parse_surface_spec('paper-sine'),\n"
      "...                        scanbound.uniform_motion(0.03))\n"
      ">>> t, z_m = r\n"
      ">>> t.shape == z_m.shape == (r.samples,)\n"
      "True\n"
      ">>> round(r.max_abs_deviation_m * 1e6, 2)  # um\n"
      "3.76\n");
}

}  // namespace scanbound::python
