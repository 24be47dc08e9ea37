// Mesh I/O, topology summary and validation.
#include "bindings.hpp"
#include "toothprep/io.hpp"
#include "toothprep/mesh.hpp"
#include "toothprep/mesh/validate.hpp"

namespace toothprep::python {

void bind_mesh(py::module_& m) {
  m.def(
      "read_mesh",
      [](const std::filesystem::path& path, bool weld) {
        TriMesh<double> mesh = read_mesh(path, ReadOptions{.weld_stl = weld});
        return mesh_tuple(std::move(mesh));
      },
      py::arg("path"), py::arg("weld") = true,
      "Reads an STL (binary or ASCII), PLY or OBJ file, in mm. `path` is a str or os.PathLike. Returns (V, F): (n, 3) "
      "float64 vertices and (m, 3) int32 faces. STL's per-triangle vertices are welded unless weld=False. Raises IoError "
      "naming the file, the byte or line and the problem.");
  m.def(
      "write_mesh",
      [](const std::filesystem::path& path, const VArray& V, const FArray& F, bool binary) {
        write_mesh(path, view_of(V, F), WriteOptions{.binary = binary});
      },
      py::arg("path"), py::arg("V"), py::arg("F"), py::arg("binary") = true,
      "Writes (V, F) as STL, PLY or OBJ by the extension of `path` (str or os.PathLike); binary where the format allows.");
  m.def(
      "boundary_loops",
      [](const VArray& V, const FArray& F) {
        auto t = build_topology(view_of(V, F));
        py::list loops;
        for (auto& l : t.boundary_loops) loops.append(vec_to_numpy(std::move(l)));
        return loops;
      },
      py::arg("V"), py::arg("F"),
      "The ordered boundary loops of the mesh: a list of int32 arrays of vertex ids (V and F are not copied when "
      "float64/int32 C-contiguous). A prepared tooth has exactly one: its finishing line.");
  m.def(
      "validate",
      [](const VArray& V, const FArray& F) {
        const auto r = validate(view_of(V, F));
        return py::make_tuple(r.ok(), r.summary());
      },
      py::arg("V"), py::arg("F"),
      "Checks a mesh (non-finite coordinates, degenerate and duplicate faces, non-manifold edges, orientation). Returns "
      "(ok, summary) with the findings in words.");
}

}  // namespace toothprep::python
