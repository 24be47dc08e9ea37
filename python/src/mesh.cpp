// Mesh I/O, topology summary and validation.
#include "bindings.hpp"
#include "toothprep/io.hpp"
#include "toothprep/mesh.hpp"
#include "toothprep/mesh/validate.hpp"

namespace toothprep::python {

void bind_mesh(py::module_& m) {
  m.def(
      "read_mesh",
      [](const std::string& path, bool weld) {
        TriMesh<double> mesh = read_mesh(path, ReadOptions{.weld_stl = weld});
        return py::make_tuple(to_numpy(std::move(mesh.V)), to_numpy(std::move(mesh.F)));
      },
      py::arg("path"), py::arg("weld") = true,
      "Reads an STL, PLY or OBJ file (mm). Returns (V, F): (n, 3) float64 and (m, 3) int32 arrays.");
  m.def(
      "write_mesh",
      [](const std::string& path, const VArray& V, const FArray& F, bool binary) {
        write_mesh(path, view_of(V, F), WriteOptions{.binary = binary});
      },
      py::arg("path"), py::arg("V"), py::arg("F"), py::arg("binary") = true, "Writes (V, F) by the file's extension.");
  m.def(
      "boundary_loops",
      [](const VArray& V, const FArray& F) {
        const auto t = build_topology(view_of(V, F));
        return t.boundary_loops;
      },
      py::arg("V"), py::arg("F"), "Ordered boundary loops as lists of vertex ids (no copy of V or F is made).");
  m.def(
      "validate",
      [](const VArray& V, const FArray& F) {
        const auto r = validate(view_of(V, F));
        return py::make_tuple(r.ok(), r.summary());
      },
      py::arg("V"), py::arg("F"), "Returns (ok, summary) of the mesh validation report.");
}

}  // namespace toothprep::python
