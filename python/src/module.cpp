// The `toothprep` Python module: meshes as numpy arrays, analysis, planning, simulation and evaluation.
#include "bindings.hpp"
#include "toothprep/core/error.hpp"

PYBIND11_MODULE(toothprep, m) {
  namespace py = pybind11;
  m.doc() = "toothprep: coverage planning for robotic full-crown tooth preparation (millimetres, seconds, radians)";
  py::register_exception<toothprep::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<toothprep::IoError>(m, "IoError", PyExc_OSError);
  toothprep::python::bind_mesh(m);
  toothprep::python::bind_analysis(m);
  toothprep::python::bind_planning(m);
  toothprep::python::bind_simulation(m);
  toothprep::python::bind_phantom(m);
  toothprep::python::bind_safety(m);
}
