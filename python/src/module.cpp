// The compiled part of the `toothprep` Python package (imported as toothprep._toothprep; the package's
// __init__ re-exports it): meshes as numpy arrays, analysis, design, contact kernels, planning, the safety
// verdict, robot programs, simulation and evaluation.
#include "bindings.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/version.hpp"

std::string_view toothprep_bur_catalogue_json();

namespace toothprep::python {
const BurCatalogue& bur_catalogue() {
  static const BurCatalogue cat = parse_bur_catalogue(toothprep_bur_catalogue_json(), "the shipped bur catalogue (burs.json)");
  return cat;
}
}  // namespace toothprep::python

PYBIND11_MODULE(_toothprep, m) {
  namespace py = pybind11;
  m.doc() = "toothprep: coverage planning for robotic full-crown tooth preparation (millimetres, seconds, radians).";
  m.attr("__version__") = std::string(toothprep::version_string);
  // Errors: bad input (a file, an array, a value) vs a valid input that has no plan or no design.
  py::register_exception<toothprep::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<toothprep::IoError>(m, "IoError", PyExc_OSError);
  static py::exception<std::runtime_error> infeasible(m, "Infeasible", PyExc_RuntimeError);
  infeasible.attr("__doc__") = "A valid input for which no result exists (base of PlanInfeasible and DesignInfeasible).";
  py::register_exception<toothprep::python::PlanInfeasibleError>(m, "PlanInfeasible", infeasible.ptr()).attr("__doc__") =
      "No plan can be made for this (valid) design, e.g. the cutter does not fit inside the finishing line.";
  py::register_exception<toothprep::python::DesignInfeasibleError>(m, "DesignInfeasible", infeasible.ptr()).attr("__doc__") =
      "No preparation can be designed for this (valid) crown.";
  m.attr("InputError").attr("__doc__") = "Bad input: a value, an array or a file's content that cannot be used (a ValueError).";
  m.attr("IoError").attr("__doc__") = "A file that cannot be read or written (an OSError).";
  toothprep::python::bind_mesh(m);
  toothprep::python::bind_analysis(m);
  toothprep::python::bind_contact(m);
  toothprep::python::bind_design(m);
  toothprep::python::bind_planning(m);
  toothprep::python::bind_robot(m);
  toothprep::python::bind_simulation(m);
  toothprep::python::bind_phantom(m);
  toothprep::python::bind_safety(m);
}
