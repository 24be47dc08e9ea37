// Planning: the whole preparation plan as a Python object with numpy fields.
#include "bindings.hpp"
#include "planning_types.hpp"
#include "toothprep/planning.hpp"
#include "toothprep/planning/rest_material.hpp"
#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/pose/yaw_frame.hpp"

namespace toothprep::python {

namespace {
void fill_summary(PyPlan& p) {
  const auto s = summarize(p.toolpath);
  p.total_time_s = p.toolpath.total_time_s();
  p.length_mm = s.length_mm;
  for (const auto& st : s.stages)
    if (st.points > 0) p.stage_time_s[std::string(to_string(st.segment))] = st.time_s;
}
py::dict rest_region_dict(const RestRegion<double>& r) {
  py::dict d;
  d["max_mm"] = r.max_mm;
  d["mean_mm"] = r.mean_mm;
  d["area_mm2"] = r.area_mm2;
  d["vertices"] = vec_to_numpy(std::vector<std::int64_t>(r.vertices.begin(), r.vertices.end()));
  d["location"] = r.location;
  d["at"] = vec3(r.deepest_S);
  d["cause"] = std::string(to_string(r.cause));
  d["concave_radius_mm"] = r.concave_radius_mm;
  d["reason"] = r.reason;
  return d;
}

void bind_rest_material(py::module_& m) {
  using RM = RestMaterial<double>;
  py::class_<RM>(m, "RestMaterial",
                 "The design surface a plan leaves under material (rest material), found from the plan's swept bur: a residual "
                 "per design vertex and the regions above the tolerance, each placed and explained (docs/planning.md).")
      .def_readonly("tolerance_mm", &RM::tolerance_mm, "residual above which a vertex is rest material, mm")
      .def_property_readonly("residual_mm", [](const RM& r) { return vec_to_numpy(std::vector<double>(r.residual_mm)); },
                             "(n,) thickness of tooth the plan leaves over each design vertex, mm (>= 0)")
      .def_property_readonly("regions", [](const RM& r) {
        py::list l;
        for (const auto& g : r.regions) l.append(rest_region_dict(g));
        return l;
      }, "regions above the tolerance, deepest first: dicts with max_mm, mean_mm, area_mm2, vertices, location, at, cause, "
         "concave_radius_mm, reason")
      .def_readonly("area_mm2", &RM::rest_area_mm2, "area of every region, mm²")
      .def_readonly("design_area_mm2", &RM::design_area_mm2, "area of the design, mm²")
      .def_readonly("max_mm", &RM::max_mm, "largest residual, mm")
      .def_property_readonly("coverage", &RM::coverage, "share of the design's area within the tolerance")
      .def("__repr__", [](const RM& r) {
        char b[160];
        std::snprintf(b, sizeof b, "<RestMaterial %zu regions, %.2f mm2, max %.3f mm, coverage %.1f %%>", r.regions.size(), r.rest_area_mm2,
                      r.max_mm, 100 * r.coverage());
        return std::string(b);
      });
  m.def(
      "rest_material",
      [](const PyPlan& plan, const VArray& V, const FArray& F, std::optional<std::pair<VArray, FArray>> original, double tolerance_mm,
         int threads) {
        const MeshView<double> design = view_of(V, F);
        std::optional<TriMesh<double>> orig_m;
        if (original) orig_m = copy_mesh(original->first, original->second);
        RestMaterialOptions<double> o;
        o.tolerance_mm = tolerance_mm;
        o.threads = threads_of(threads);
        py::gil_scoped_release release;
        return orig_m ? rest_material(design, plan.toolpath, *orig_m, o) : rest_material(design, plan.toolpath, o);
      },
      py::arg("plan"), py::arg("V"), py::arg("F"), py::kw_only(), py::arg("original") = py::none(), py::arg("tolerance_mm") = 0.05,
      py::arg("threads") = 0,
      "The rest material of `plan` over its design (V, F, scan frame, mm): per vertex the distance to the nearest point the "
      "bur sweeps, bounded by `original` (the unprepared tooth, a (V, F) tuple) when given; the regions above `tolerance_mm` "
      "with their area, depth, location and cause. `threads` 0 = all hardware threads, 1 = the calling thread. Raises "
      "InputError for a tolerance <= 0 or an empty design.");
}
}  // namespace

void bind_planning(py::module_& m) {
  bind_rest_material(m);
  py::class_<PyPlan>(m, "Plan",
                     "A planned preparation: the 6-DOF toolpath (bur tip centres, the constant bur axis, the handpiece yaw "
                     "per point, feeds and times) and its summary. Scan frame, mm, s.")
      .def_property_readonly("points", [](const PyPlan& p) {
        MatX3<double> P(static_cast<Eigen::Index>(p.toolpath.points.size()), 3);
        for (std::size_t i = 0; i < p.toolpath.points.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = p.toolpath.p_S(i).transpose();
        return to_numpy(std::move(P));
      }, "(n, 3) bur tip centres in the scan frame, mm")
      .def_property_readonly("yaw", [](const PyPlan& p) {
        MatX3<double> Y(static_cast<Eigen::Index>(p.toolpath.points.size()), 3);
        for (std::size_t i = 0; i < p.toolpath.points.size(); ++i)
          Y.row(static_cast<Eigen::Index>(i)) = (p.toolpath.X_ST.linear() * p.toolpath.points[i].yaw_T).transpose();
        return to_numpy(std::move(Y));
      }, "(n, 3) handpiece y axis (out of the mouth) in the scan frame, unit")
      .def_property_readonly("axis", [](const PyPlan& p) { return vec3(p.toolpath.axis_S()); },
                             "unit bur axis (tip to shank), scan frame")
      .def_property_readonly("feed_mm_s", [](const PyPlan& p) {
        std::vector<double> v;
        for (const auto& q : p.toolpath.points) v.push_back(q.feed_mm_s);
        return vec_to_numpy(std::move(v));
      }, "(n,) feed used to reach each point, mm/s")
      .def_property_readonly("time_s", [](const PyPlan& p) {
        std::vector<double> v;
        for (const auto& q : p.toolpath.points) v.push_back(q.time_s);
        return vec_to_numpy(std::move(v));
      }, "(n,) cumulative time at each point, s")
      .def_property_readonly("segments", [](const PyPlan& p) {
        std::vector<std::string> s;
        for (const auto& q : p.toolpath.points) s.emplace_back(to_string(q.segment));
        return str_array(s);
      }, "(n,) numpy str array: the stage of each point (entry, prefinishing, axial, transition, occlusal, exit, link)")
      .def_property_readonly("X_ST", [](const PyPlan& p) { return mat4(p.toolpath.X_ST); }, "tooth frame in the scan frame (4x4)")
      .def_property_readonly("protection_indices", [](const PyPlan& p) {
        std::vector<std::int64_t> v;
        for (const auto& q : p.toolpath.protection_points) v.push_back(static_cast<std::int64_t>(q.index));
        return vec_to_numpy(std::move(v));
      }, "(k,) int64 indices of the points kept inside the finishing-line footprint (adjacent-teeth protection)")
      .def_property_readonly("protection_penetration_mm", [](const PyPlan& p) {
        std::vector<double> v;
        for (const auto& q : p.toolpath.protection_points) v.push_back(q.penetration_mm);
        return vec_to_numpy(std::move(v));
      }, "(k,) how deep the cutter reaches into the design at those points, mm")
      .def_property_readonly("cutter", [](const PyPlan& p) {
        const auto& c = p.toolpath.cutter;
        return py::make_tuple(std::string(to_string(c.kind)), 2 * c.radius_mm, c.flute_length_mm);
      }, "(kind, diameter_mm, flute_length_mm) of the bur the plan was made for")
      .def_readonly("total_time_s", &PyPlan::total_time_s, "the whole preparation, s")
      .def_readonly("length_mm", &PyPlan::length_mm, "path length, mm")
      .def_readonly("stage_time_s", &PyPlan::stage_time_s, "time per stage (stages with points only), s")
      .def_readonly("warnings", &PyPlan::warnings, "the planner's warnings, in words")
      .def("write_json", [](const PyPlan& p, const std::filesystem::path& path) { write_toolpath_json(path.string(), p.toolpath); },
           py::arg("path"), "Writes the toolpath as toolpath.json (docs/toolpath-format.md); `path` is a str or os.PathLike.")
      .def("write_csv", [](const PyPlan& p, const std::filesystem::path& path) { write_toolpath_csv(path.string(), p.toolpath); },
           py::arg("path"), "Writes the toolpath as CSV (index,segment,x,y,z,axis_*,yaw_*,feed_mm_s,time_s; scan frame, mm).")
      .def("__len__", [](const PyPlan& p) { return p.toolpath.points.size(); })
      .def("__repr__", [](const PyPlan& p) {
        char b[160];
        std::snprintf(b, sizeof b, "<Plan %zu points, %.1f mm, %.1f min>", p.toolpath.points.size(), p.length_mm, p.total_time_s / 60);
        return std::string(b);
      });

  m.def(
      "plan",
      [](const VArray& V, const FArray& F, const py::object& tooth, std::optional<DArray> outward, std::optional<MeshArg> scan,
         std::optional<MeshArg> original, const std::string& bur, double max_step_mm, int threads, long long max_points) {
        const MeshView<double> mesh = view_of(V, F);
        std::optional<TriMesh<double>> scan_m, orig_m;
        if (scan) scan_m = copy_mesh(scan->first, scan->second);
        if (original) orig_m = copy_mesh(original->first, original->second);
        AnalysisInputs<double> ai;
        ai.tooth = tooth_of(tooth);
        if (outward) ai.outward_S = vec3_of(*outward, "outward");
        ai.scan_S = scan_m ? &*scan_m : nullptr;
        ai.unprepared_S = orig_m ? &*orig_m : nullptr;
        if (!ai.outward_S && !ai.scan_S) throw InputError("plan: give outward (out of the mouth) or a scan to suggest it");
        PlanOptions<double> po;
        po.cutter = bur_of(bur);
        po.max_step_mm = max_step_mm;
        po.threads = threads_of(threads);
        if (max_points < 1) throw InputError("plan: max_points " + std::to_string(max_points) + ": expected at least 1");
        po.max_points = max_points;
        PreparationPlan<double> pp;
        {
          py::gil_scoped_release release;
          pp = plan_preparation(mesh, ai, po);
        }
        if (!pp.plan.ok) throw PlanInfeasibleError("plan infeasible: " + pp.plan.reason);
        PyPlan out;
        out.toolpath = std::move(pp.plan.toolpath);
        pose::yaw_frame(out.toolpath);
        out.warnings = pp.plan.diagnostics.warnings;
        fill_summary(out);
        return out;
      },
      py::arg("V"), py::arg("F"), py::kw_only(), py::arg("tooth"), py::arg("outward") = py::none(), py::arg("scan") = py::none(),
      py::arg("original") = py::none(), py::arg("bur") = "flat:d=1.0,l=4.0", py::arg("max_step_mm") = 0.05, py::arg("threads") = 2,
      py::arg("max_points") = 1000000LL,
      "Plans the full preparation of a prepared-tooth design (V, F in the scan frame, mm): pre-finishing, axial layers, "
      "transition, occlusal spiral, links, staged feeds and the handpiece yaw. `tooth` is a kind or an FDI number; "
      "`outward` the out-of-the-mouth direction (else suggested from `scan`); `scan` and `original` (the unprepared "
      "tooth, the stock) are (V, F) tuples; `bur` a catalogue code ('856-016', 'SF-10') or a description "
      "('flat:d=1.0,l=4.0'); `threads` 0 = all hardware threads, 1 = the calling thread (the plan does not depend on "
      "it); `max_points` bounds the path (a larger one is refused before it is planned). Raises InputError for bad input and PlanInfeasible when no plan can be made. The plan is not yet checked: "
      "check_plan gives its safety verdict.");
  m.def("read_toolpath", [](const std::filesystem::path& path) {
    PyPlan p;
    p.toolpath = read_toolpath_json<double>(path.string());
    fill_summary(p);
    return p;
  }, py::arg("path"), "Reads a toolpath.json written by `toothprep plan` or Plan.write_json (str or os.PathLike).");
}

}  // namespace toothprep::python
