// Mesh analysis: tool axis, finishing line, tooth frame, occluso-axial split.
#include "bindings.hpp"
#include "toothprep/analysis.hpp"
#include "toothprep/mesh.hpp"

namespace toothprep::python {

namespace {
py::array mat_to_numpy(const MatX3<double>& P) { return to_numpy(MatX3<double>(P)); }
py::array iso_to_numpy(const Isometry3<double>& X) {
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = X.matrix();
  return py::array_t<double>({4, 4}, M.data());
}
}  // namespace

void bind_analysis(py::module_& m) {
  m.def(
      "analyse",
      [](const VArray& V, const FArray& F, const std::string& tooth, std::optional<std::array<double, 3>> outward, double k,
         bool area_weighted) {
        const MeshView<double> mesh = view_of(V, F);
        const Topology topo = build_topology(mesh);
        const auto g = face_geometry(mesh);
        ToolAxisOptions<double> to;
        to.k = k;
        to.area_weighted = area_weighted;
        const auto ax = tool_axis(mesh, g, to);
        const auto fl = finishing_line(mesh, topo, ax.axis);
        py::dict d;
        d["tool_axis"] = py::array_t<double>(3, ax.axis.data());
        d["objective"] = ax.objective;
        d["covered_faces"] = ax.covered_faces;
        d["usable_faces"] = ax.usable_faces;
        d["fraction_by_count"] = ax.fraction_by_count;
        d["fraction_by_area"] = ax.fraction_by_area;
        d["undercut_faces"] = py::array_t<int>(static_cast<py::ssize_t>(ax.undercut.faces.size()), ax.undercut.faces.data());
        d["undercut_area_mm2"] = ax.undercut.area_mm2;
        d["finishing_line"] = mat_to_numpy(fl.points);
        d["finishing_line_vertices"] = py::array_t<int>(static_cast<py::ssize_t>(fl.vertex_ids.size()), fl.vertex_ids.data());
        d["finishing_line_perimeter_mm"] = fl.perimeter_mm;
        py::list holes;
        for (const auto& h : fl.holes) {
          py::dict hd;
          hd["area_mm2"] = h.projected_area_mm2;
          hd["perimeter_mm"] = h.perimeter_mm;
          hd["centroid"] = py::array_t<double>(3, h.centroid.data());
          holes.append(hd);
        }
        d["holes"] = holes;
        if (outward) {
          const Vec3<double> o((*outward)[0], (*outward)[1], (*outward)[2]);
          const ToothKind kind = parse_tooth_kind(tooth);
          const auto tf = tooth_frame(mesh, fl, ax.axis, kind, o);
          d["X_ST"] = iso_to_numpy(tf.X_ST);
          if (is_posterior(kind)) {
            const auto split = occlusal_axial_split(mesh, fl, tf.X_ST);
            d["occlusal_axial_found"] = split.found;
            d["occlusal_axial_loop"] = mat_to_numpy(split.loop_S);
            std::vector<int> labels;
            for (auto l : split.labels) labels.push_back(static_cast<int>(l));
            d["face_labels"] = py::array_t<int>(static_cast<py::ssize_t>(labels.size()), labels.data());
          }
        }
        return d;
      },
      py::arg("V"), py::arg("F"), py::arg("tooth") = "molar", py::arg("outward") = py::none(), py::arg("k") = 100.0,
      py::arg("area_weighted") = false,
      "Analyses a prepared-tooth design: tool axis (max sum of sigmoid(k z.n)), undercuts, finishing line and, with "
      "`outward`, the tooth frame X_ST (4x4) and for posterior teeth the occluso-axial loop and face labels "
      "(0 shoulder, 1 axial, 2 occlusal). V and F are used without copies when float64/int32 C-contiguous.");
}

}  // namespace toothprep::python
