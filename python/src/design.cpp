// Design: a full-crown preparation target derived from an unprepared tooth and its neighbours.
#include "bindings.hpp"
#include "toothprep/design.hpp"

namespace toothprep::python {

void bind_design(py::module_& m) {
  m.def(
      "design",
      [](const VArray& V, const FArray& F, const py::object& tooth, std::vector<MeshArg> neighbours, std::optional<DArray> axis,
         std::optional<double> axial_mm, std::optional<double> occlusal_mm, std::optional<double> convergence_deg,
         std::optional<double> shoulder_mm) {
        const TriMesh<double> unprepared = copy_mesh(V, F);
        if (neighbours.size() > 2) throw InputError("design: give at most two neighbouring crowns (mesial, distal)");
        CrownDesignOptions<double> o;
        o.tooth = tooth_of(tooth);
        if (axis) o.insertion_axis_S = vec3_of(*axis, "axis");
        for (const auto& [nv, nf] : neighbours) o.neighbours_S.push_back(copy_mesh(nv, nf));
        if (axial_mm) o.axial_reduction_mm = *axial_mm;
        if (occlusal_mm) o.occlusal_reduction_mm = *occlusal_mm;
        if (convergence_deg) o.convergence_deg = *convergence_deg;
        if (shoulder_mm) o.shoulder_width_mm = *shoulder_mm;
        CrownDesign<double> d;
        {
          py::gil_scoped_release release;
          d = design_crown_preparation(unprepared, o);
        }
        if (!d.ok) throw DesignInfeasibleError("no preparation can be designed: " + d.reason);
        std::vector<std::string> warnings;
        py::object outward = py::none();
        double offset = std::numeric_limits<double>::quiet_NaN();
        if (o.neighbours_S.size() == 2) {
          auto centroid = [](const TriMesh<double>& t) { return Vec3<double>(t.V.colwise().mean().transpose()); };
          const auto a = buccal_from_neighbours(d.insertion_axis_S, centroid(unprepared), centroid(o.neighbours_S[0]), centroid(o.neighbours_S[1]));
          outward = vec3(a.outward);
          offset = a.offset_mm;
          if (a.offset_mm < 0.3)
            warnings.push_back("the tooth stands only " + std::to_string(a.offset_mm).substr(0, 5) +
                               " mm buccal of its neighbours' chord: check the suggested outward direction");
        }
        const auto& r = d.report;
        for (const auto& w : r.warnings) warnings.push_back(w);
        py::dict rep;
        rep["min_axial_reduction_mm"] = r.min_axial_reduction_mm;
        rep["mean_axial_reduction_mm"] = r.mean_axial_reduction_mm;
        rep["min_occlusal_reduction_mm"] = r.min_occlusal_reduction_mm;
        rep["mean_occlusal_reduction_mm"] = r.mean_occlusal_reduction_mm;
        rep["raised_occlusal_fraction"] = r.raised_occlusal_fraction;
        rep["convergence_deg"] = r.convergence_deg;
        rep["min_convergence_deg"] = r.min_convergence_deg;
        rep["max_convergence_deg"] = r.max_convergence_deg;
        rep["min_shoulder_width_mm"] = r.min_shoulder_width_mm;
        rep["mean_shoulder_width_mm"] = r.mean_shoulder_width_mm;
        rep["max_shoulder_width_mm"] = r.max_shoulder_width_mm;
        rep["undercut_area_mm2"] = r.undercut_area_mm2;
        rep["min_stump_radius_mm"] = r.min_stump_radius_mm;
        rep["min_margin_height_mm"] = r.min_margin_height_mm;
        rep["max_margin_height_mm"] = r.max_margin_height_mm;
        rep["min_neighbour_clearance_mm"] = r.min_neighbour_clearance_mm;
        rep["thin_points"] = points_to_numpy(r.thin_points_S);
        py::dict out;
        out["prepared"] = mesh_tuple(std::move(d.prepared_S));
        out["finishing_line"] = to_numpy(std::move(d.finishing_line_S));
        out["line_angle"] = to_numpy(std::move(d.line_angle_S));
        out["insertion_axis"] = vec3(d.insertion_axis_S);
        out["X_SD"] = mat4(d.X_SD);
        out["outward"] = outward;
        out["offset_from_neighbours_chord_mm"] = offset;
        out["report"] = rep;
        out["warnings"] = warnings;
        return out;
      },
      py::arg("V"), py::arg("F"), py::kw_only(), py::arg("tooth") = "molar", py::arg("neighbours") = std::vector<MeshArg>{},
      py::arg("axis") = py::none(), py::arg("axial_mm") = py::none(), py::arg("occlusal_mm") = py::none(),
      py::arg("convergence_deg") = py::none(), py::arg("shoulder_mm") = py::none(),
      "Designs a full-crown preparation from the unprepared tooth (V, F; a closed crown or one open at the cervical end, "
      "mm): flat shoulder, tapered axial walls, rounded line angle, occlusal surface at the reduction depth. `tooth` is a "
      "kind or an FDI number; `neighbours` up to two (V, F) crowns (mesial, distal) lower the margin where they overhang "
      "it and, with both, give the out-of-the-mouth direction buccal of their chord. Defaults: axial 1.2 mm, occlusal "
      "1.8 mm, convergence 10 degrees, shoulder 1.0 mm. Returns a dict: prepared (V, F), finishing_line and line_angle "
      "(n, 3), insertion_axis, X_SD (4x4), outward (or None), offset_from_neighbours_chord_mm, report (achieved values) "
      "and warnings. Raises DesignInfeasible when no preparation can be made, InputError for bad input.");
}

}  // namespace toothprep::python
