// Mesh analysis: tool axis, finishing line, tooth frame, occluso-axial split, and the outward suggestion.
#include "bindings.hpp"
#include "toothprep/analysis.hpp"
#include "toothprep/mesh.hpp"

namespace toothprep::python {

namespace {
py::dict suggestion_dict(const OutwardSuggestion<double>& s) {
  py::dict d;
  d["found"] = s.found;
  d["outward"] = vec3(s.outward_S);
  d["confidence"] = s.confidence;
  d["mesiodistal"] = vec3(s.mesiodistal_S);
  d["neighbour_centroids"] = points_to_numpy(s.neighbour_centroids_S);
  d["arch_offset_mm"] = s.arch_offset_mm;
  d["arch_cue"] = s.arch_cue;
  d["open_side_cue"] = s.open_side_cue;
  d["reason"] = s.reason;
  return d;
}
}  // namespace

void bind_analysis(py::module_& m) {
  m.def(
      "analyse",
      [](const VArray& V, const FArray& F, const py::object& tooth, std::optional<DArray> outward, double k, bool area_weighted) {
        const MeshView<double> mesh = view_of(V, F);
        const ToothKind kind = tooth_of(tooth);
        const Topology topo = build_topology(mesh);
        const auto g = face_geometry(mesh);
        ToolAxisOptions<double> to;
        to.k = k;
        to.area_weighted = area_weighted;
        const auto ax = tool_axis(mesh, g, to);
        const auto fl = finishing_line(mesh, topo, ax.axis);
        py::dict d;
        d["tool_axis"] = vec3(ax.axis);
        d["objective"] = ax.objective;
        d["covered_faces"] = ax.covered_faces;
        d["usable_faces"] = ax.usable_faces;
        d["fraction_by_count"] = ax.fraction_by_count;
        d["fraction_by_area"] = ax.fraction_by_area;
        d["undercut_faces"] = vec_to_numpy(std::vector<int>(ax.undercut.faces));
        d["undercut_area_mm2"] = ax.undercut.area_mm2;
        d["finishing_line"] = to_numpy(MatX3<double>(fl.points));
        d["finishing_line_vertices"] = vec_to_numpy(std::vector<int>(fl.vertex_ids));
        d["finishing_line_perimeter_mm"] = fl.perimeter_mm;
        py::list holes;
        for (const auto& h : fl.holes) {
          py::dict hd;
          hd["area_mm2"] = h.projected_area_mm2;
          hd["perimeter_mm"] = h.perimeter_mm;
          hd["centroid"] = vec3(h.centroid);
          holes.append(hd);
        }
        d["holes"] = holes;
        if (outward) {
          const Vec3<double> o = vec3_of(*outward, "outward");
          const auto tf = tooth_frame(mesh, fl, ax.axis, kind, o);
          d["X_ST"] = mat4(tf.X_ST);
          if (is_posterior(kind)) {
            const auto split = occlusal_axial_split(mesh, fl, tf.X_ST);
            d["occlusal_axial_found"] = split.found;
            d["occlusal_axial_loop"] = to_numpy(MatX3<double>(split.loop_S));
            std::vector<int> labels;
            for (auto l : split.labels) labels.push_back(static_cast<int>(l));
            d["face_labels"] = vec_to_numpy(std::move(labels));
          }
        }
        return d;
      },
      py::arg("V"), py::arg("F"), py::arg("tooth") = "molar", py::arg("outward") = py::none(), py::arg("k") = 100.0,
      py::arg("area_weighted") = false,
      "Analyses a prepared-tooth design (V, F; mm): the tool axis maximising sum(sigmoid(k z.n)), undercut faces, the "
      "finishing line and other boundary loops (`holes`: design defects). `tooth` is a kind (molar, premolar, canine, "
      "incisor) or an FDI number (e.g. 36). With `outward` (out of the mouth, any length) also the tooth frame X_ST "
      "(4x4) and, for molars and premolars, the occluso-axial loop and face labels (0 shoulder, 1 axial, 2 occlusal). "
      "Every array is a numpy array; V and F are used without copies when float64/int32 C-contiguous.");
  m.def(
      "suggest_outward",
      [](const VArray& V, const FArray& F, const VArray& scan_V, const FArray& scan_F, std::optional<DArray> axis) {
        const MeshView<double> prep = view_of(V, F), scan = view_of(scan_V, scan_F);
        Vec3<double> a;
        if (axis) {
          a = vec3_of(*axis, "axis");
        } else {
          const auto g = face_geometry(prep);
          a = tool_axis(prep, g).axis;
        }
        OutwardSuggestion<double> s;
        {
          py::gil_scoped_release release;
          s = suggest_outward(prep, scan, a);
        }
        return suggestion_dict(s);
      },
      py::arg("V"), py::arg("F"), py::arg("scan_V"), py::arg("scan_F"), py::arg("axis") = py::none(),
      "Suggests the out-of-the-mouth direction of the prepared tooth (V, F) from the intraoral scan (same frame, mm): "
      "the arch's convexity at the neighbouring crowns and the open side away from soft tissue. `axis` defaults to the "
      "tool axis of the design. Returns a dict: found, outward (unit, orthogonal to the axis), confidence in [0, 1] "
      "(below about 0.3: ask the user), mesiodistal, neighbour_centroids (k, 3), arch_offset_mm, arch_cue, open_side_cue "
      "and reason (which cue decided, or why nothing was found).");
}

}  // namespace toothprep::python
