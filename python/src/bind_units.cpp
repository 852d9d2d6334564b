// Errors (scanbound.InputError), the enums shared by several analyses, and units (units.hpp).
#include "common.hpp"

#include "scanbound/error.hpp"
#include "scanbound/units.hpp"

namespace scanbound::python {

void bind_errors_and_units(py::module_& m) {
  // scanbound.InputError subclasses ValueError; it carries the library's message and its three parts.
  // Allocated once and never destroyed: a static py::object would be released after the interpreter ended.
  static auto* input_error_type = new py::exception<InputError>(m, "InputError", PyExc_ValueError);
  auto& input_error = *input_error_type;
  input_error.doc() =
      "Invalid input (a ValueError): the library's message names the parameter (a field such as\n"
      "'PlanInput.tolerance_m' or an argument), the bad value and the rule. Attributes: parameter, value, rule.\n\n"
      ">>> import scanbound\n"
      ">>> try:\n"
      "...     scanbound.probe_from_modal(-160, 0.02)\n"
      "... except ValueError as e:\n"
      "...     print(type(e).__name__, e.parameter)\n"
      "InputError natural_frequency\n";
  py::register_exception_translator([](std::exception_ptr p) {
    auto& input_error = *input_error_type;
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object instance = py::reinterpret_borrow<py::object>(input_error.ptr())(e.what());
      instance.attr("parameter") = e.parameter();
      instance.attr("value") = e.value();
      instance.attr("rule") = e.rule();
      PyErr_SetObject(input_error.ptr(), instance.ptr());
    }
  });

  py::enum_<DeviationMeasure>(m, "DeviationMeasure",
                              "What 'the deviation' of a scan means (measure.hpp). Functions that take a measure\n"
                              "also take its name: 'amplitude', 'form', 'form-lag'.")
      .value("amplitude", DeviationMeasure::amplitude, "A_m - A: indicated minus true amplitude (the paper's)")
      .value("form", DeviationMeasure::form, "max |z_m - z|")
      .value("form_lag", DeviationMeasure::form_lag, "max |z_m(t + tau) - z(t)|, tau = 2 xi / w_n");

  py::enum_<Quantity>(m, "Quantity", "Physical quantities that units.parse_quantity converts to SI.")
      .value("length", Quantity::length)
      .value("velocity", Quantity::velocity)
      .value("acceleration", Quantity::acceleration)
      .value("jerk", Quantity::jerk)
      .value("frequency", Quantity::frequency)
      .value("time", Quantity::time)
      .value("inertia", Quantity::inertia)
      .value("rotational_stiffness", Quantity::rotational_stiffness)
      .value("linear_stiffness", Quantity::linear_stiffness)
      .value("rotational_damping", Quantity::rotational_damping)
      .value("angle", Quantity::angle);

  m.def("parse_quantity", &parse_quantity, py::arg("text"), py::arg("quantity"), py::arg("parameter") = "value",
        "Parses '80um', '30mm/s', '160Hz', '1005 rad/s' into SI (Hz for a frequency). A bare number or a unit of\n"
        "another quantity is an InputError naming `parameter`. scanbound.units has one function per quantity.\n\n"
        ">>> import scanbound\n"
        ">>> scanbound.parse_quantity('2.5mm', scanbound.Quantity.length)\n"
        "0.0025\n");
  m.def("format_quantity", &format_quantity, py::arg("value"), py::arg("quantity"), py::arg("significant") = 4,
        "Formats an SI value with a unit chosen for its magnitude.\n\n"
        ">>> import scanbound\n"
        ">>> scanbound.format_quantity(0.0481, scanbound.Quantity.velocity)\n"
        "'48.1 mm/s'\n");
  m.def("accepted_units", &accepted_units, py::arg("quantity"), "The units parse_quantity accepts for `quantity`.");
}

}  // namespace scanbound::python
