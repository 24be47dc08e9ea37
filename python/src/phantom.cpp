// Phantom cases: generated preparations with their ground truth, for users without data.
#include "bindings.hpp"
#include "toothprep/phantom/make_phantom.hpp"

namespace toothprep::python {

void bind_phantom(py::module_& m) {
  m.def(
      "phantom",
      [](const py::object& kind, std::uint64_t seed, double tilt_deg, double gap_mm, bool cheek, double resolution_mm) {
        phantom::PhantomOptions o;
        o.kind = tooth_of(kind);
        o.seed = seed;
        o.tilt_deg = tilt_deg;
        o.interproximal_gap_mm = gap_mm;
        o.cheek = cheek;
        o.resolution_mm = resolution_mm;
        phantom::PhantomCase c = phantom::make_phantom(o);
        auto mesh = [](TriMesh<double>& t) { return mesh_tuple(std::move(t)); };
        py::dict d;
        d["prepared"] = mesh(c.prepared);
        d["unprepared"] = mesh(c.unprepared);
        d["scan"] = mesh(c.scan);
        TriMesh<double> nb;
        for (const auto& n : c.neighbours) nb = nb.V.rows() ? concatenate(nb, n) : n;
        d["neighbours"] = mesh(nb);
        d["insertion_axis"] = vec3(c.insertion_axis_S);
        d["outward"] = vec3(c.outward_S);
        d["X_ST"] = mat4(c.X_ST);
        d["scan_target_faces"] = vec_to_numpy(std::vector<int>(c.scan_target_faces.begin(), c.scan_target_faces.end()));
        d["finishing_line"] = to_numpy(MatX3<double>(c.finishing_line_S));
        d["occlusal_axial_edge"] = to_numpy(MatX3<double>(c.occlusal_axial_edge_S));
        return d;
      },
      py::arg("kind") = "molar", py::kw_only(), py::arg("seed") = 1, py::arg("tilt_deg") = 0.0, py::arg("gap_mm") = 0.2,
      py::arg("cheek") = false, py::arg("resolution_mm") = 0.15,
      "A generated full-crown preparation case (mm, scan frame) for users without data: `kind` is a tooth kind or an "
      "FDI number. Returns a dict of (V, F) tuples (prepared, unprepared, scan, neighbours) and the ground truth: "
      "insertion_axis, outward, X_ST (4x4), finishing_line and occlusal_axial_edge (n, 3), scan_target_faces.");
}

}  // namespace toothprep::python
