// The results as JSON (json.hpp): scanbound.to_json(result) -> the dict the command line's --json prints.
#include "common.hpp"

#include "scanbound/json.hpp"

namespace scanbound::python {

namespace {
template <class T>
void def_to_json(py::module_& m) {
  m.def(
      "to_json",
      [](const T& v) {
        const nlohmann::json j = v;
        return py::module_::import("json").attr("loads")(j.dump());
      },
      py::arg("result"),
      "The result as a dict with the keys of the command line's --json (SI units in the names; NaN and inf\n"
      "are None).");
}
}  // namespace

void bind_json(py::module_& m) {
  def_to_json<Probe>(m);
  def_to_json<CurveResult>(m);
  def_to_json<SimulationResult>(m);
  def_to_json<SweepResult>(m);
  def_to_json<AmplitudeSpectrum>(m);
  def_to_json<PowerSpectralDensity>(m);
  def_to_json<Spectrogram>(m);
  def_to_json<IdentifyResult>(m);
  def_to_json<PlanResult>(m);
  def_to_json<AccelPoint>(m);
  def_to_json<SpectralPeak>(m);
}

}  // namespace scanbound::python
