// Phantom cases: generated preparations with their ground truth, for users without data.
#include "bindings.hpp"
#include "toothprep/phantom/make_phantom.hpp"

namespace toothprep::python {

void bind_phantom(py::module_& m) {
  m.def(
      "phantom",
      [](const std::string& kind, std::uint64_t seed, double tilt_deg, double gap_mm, bool cheek, double resolution_mm) {
        phantom::PhantomOptions o;
        o.kind = parse_tooth_kind(kind);
        o.seed = seed;
        o.tilt_deg = tilt_deg;
        o.interproximal_gap_mm = gap_mm;
        o.cheek = cheek;
        o.resolution_mm = resolution_mm;
        phantom::PhantomCase c = phantom::make_phantom(o);
        auto mesh = [](TriMesh<double>& t) { return py::make_tuple(to_numpy(std::move(t.V)), to_numpy(std::move(t.F))); };
        py::dict d;
        d["prepared"] = mesh(c.prepared);
        d["unprepared"] = mesh(c.unprepared);
        d["scan"] = mesh(c.scan);
        TriMesh<double> nb;
        for (const auto& n : c.neighbours) nb = nb.V.rows() ? concatenate(nb, n) : n;
        d["neighbours"] = mesh(nb);
        d["insertion_axis"] = py::array_t<double>(3, c.insertion_axis_S.data());
        d["outward"] = py::array_t<double>(3, c.outward_S.data());
        Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = c.X_ST.matrix();
        d["X_ST"] = py::array_t<double>({4, 4}, M.data());
        d["finishing_line"] = to_numpy(MatX3<double>(c.finishing_line_S));
        d["occlusal_axial_edge"] = to_numpy(MatX3<double>(c.occlusal_axial_edge_S));
        return d;
      },
      py::arg("kind") = "molar", py::kw_only(), py::arg("seed") = 1, py::arg("tilt_deg") = 0.0, py::arg("gap_mm") = 0.2,
      py::arg("cheek") = false, py::arg("resolution_mm") = 0.15,
      "A generated full-crown preparation case (mm, scan frame): meshes as (V, F) tuples and the ground truth.");
}

}  // namespace toothprep::python
