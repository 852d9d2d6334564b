// The extension module scanbound._scanbound; the package scanbound (python/scanbound/__init__.py)
// re-exports it. Each library module has its python/src/bind_<module>.cpp: a new module adds its
// file, declares bind_<module> in common.hpp and calls it here (after the modules whose types it uses).
#include "common.hpp"

#include "scanbound/version.hpp"

PYBIND11_MODULE(_scanbound, m) {
  namespace sp = scanbound::python;
  m.doc() = "scanbound: dynamic deviation of contact scanning probes and the fastest scan within a tolerance";
  m.attr("__version__") = scanbound::version_string;
  sp::bind_errors_and_units(m);
  sp::bind_budget(m);
  sp::bind_probe(m);
  sp::bind_surface(m);
  sp::bind_filter(m);
  sp::bind_motion(m);
  sp::bind_simulate(m);
  sp::bind_deviation(m);
  sp::bind_spectrum(m);
  sp::bind_analysis(m);
  sp::bind_identify(m);
  sp::bind_plan(m);
  sp::bind_gaps(m);
  sp::bind_x3p(m);
  sp::bind_compare(m);
  sp::bind_roundness(m);
  sp::bind_compensate(m);
  sp::bind_contact(m);
  sp::bind_sphere(m);
  sp::bind_bounds(m);
  sp::bind_json(m);
}
