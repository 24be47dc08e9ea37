// Planning: the whole preparation plan as a Python object with numpy fields.
#include "bindings.hpp"
#include "planning_types.hpp"
#include "toothprep/planning.hpp"
#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/pose/yaw_frame.hpp"

namespace toothprep::python {

void bind_planning(py::module_& m) {
  py::class_<PyPlan>(m, "Plan", "A planned preparation: the 6-DOF toolpath and its summary (scan frame, mm, s).")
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
      }, "(n, 3) handpiece y axis (out of the mouth) in the scan frame")
      .def_property_readonly("axis", [](const PyPlan& p) { const Vec3<double> a = p.toolpath.axis_S(); return py::array_t<double>(3, a.data()); },
                             "unit bur axis (tip to shank), scan frame")
      .def_property_readonly("feed_mm_s", [](const PyPlan& p) {
        Eigen::VectorXd v(static_cast<Eigen::Index>(p.toolpath.points.size()));
        for (std::size_t i = 0; i < p.toolpath.points.size(); ++i) v(static_cast<Eigen::Index>(i)) = p.toolpath.points[i].feed_mm_s;
        return to_numpy(std::move(v));
      })
      .def_property_readonly("time_s", [](const PyPlan& p) {
        Eigen::VectorXd v(static_cast<Eigen::Index>(p.toolpath.points.size()));
        for (std::size_t i = 0; i < p.toolpath.points.size(); ++i) v(static_cast<Eigen::Index>(i)) = p.toolpath.points[i].time_s;
        return to_numpy(std::move(v));
      }, "cumulative time at each point, s")
      .def_property_readonly("segments", [](const PyPlan& p) {
        std::vector<std::string> s;
        for (const auto& q : p.toolpath.points) s.emplace_back(to_string(q.segment));
        return s;
      }, "stage of each point: entry, prefinishing, axial, transition, occlusal, exit, link")
      .def_property_readonly("X_ST", [](const PyPlan& p) {
        Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = p.toolpath.X_ST.matrix();
        return py::array_t<double>({4, 4}, M.data());
      }, "tooth frame in the scan frame (4x4)")
      .def_property_readonly("protection_points", [](const PyPlan& p) {
        std::vector<std::pair<std::size_t, double>> v;
        for (const auto& q : p.toolpath.protection_points) v.emplace_back(q.index, q.penetration_mm);
        return v;
      }, "(index, penetration_mm) of points kept inside the finishing-line footprint")
      .def_readonly("total_time_s", &PyPlan::total_time_s)
      .def_readonly("length_mm", &PyPlan::length_mm)
      .def_readonly("stage_time_s", &PyPlan::stage_time_s)
      .def("write_json", [](const PyPlan& p, const std::string& path) { write_toolpath_json(path, p.toolpath); })
      .def("write_csv", [](const PyPlan& p, const std::string& path) { write_toolpath_csv(path, p.toolpath); })
      .def("__len__", [](const PyPlan& p) { return p.toolpath.points.size(); });

  m.def(
      "plan",
      [](const VArray& V, const FArray& F, const std::string& tooth, std::optional<std::array<double, 3>> outward,
         std::optional<std::pair<VArray, FArray>> scan, std::optional<std::pair<VArray, FArray>> original, const std::string& bur,
         double max_step_mm) {
        const MeshView<double> mesh = view_of(V, F);
        std::optional<TriMesh<double>> scan_m, orig_m;
        if (scan) scan_m = copy_mesh(scan->first, scan->second);
        if (original) orig_m = copy_mesh(original->first, original->second);
        AnalysisInputs<double> ai;
        ai.tooth = parse_tooth_kind(tooth);
        if (outward) ai.outward_S = Vec3<double>((*outward)[0], (*outward)[1], (*outward)[2]);
        ai.scan_S = scan_m ? &*scan_m : nullptr;
        ai.unprepared_S = orig_m ? &*orig_m : nullptr;
        PlanOptions<double> po;
        po.cutter = parse_cutter_spec(bur);
        po.max_step_mm = max_step_mm;
        PreparationPlan<double> pp;
        {
          py::gil_scoped_release release;
          pp = plan_preparation(mesh, ai, po);
        }
        if (!pp.plan.ok) throw InputError("plan infeasible: " + pp.plan.reason);
        PyPlan out;
        out.toolpath = std::move(pp.plan.toolpath);
        pose::yaw_frame(out.toolpath);
        out.total_time_s = pp.plan.summary.time_s;
        out.length_mm = pp.plan.summary.length_mm;
        for (const auto& st : pp.plan.summary.stages)
          if (st.points > 0) out.stage_time_s[std::string(to_string(st.segment))] = st.time_s;
        return out;
      },
      py::arg("V"), py::arg("F"), py::kw_only(), py::arg("tooth"), py::arg("outward") = py::none(), py::arg("scan") = py::none(),
      py::arg("original") = py::none(), py::arg("bur") = "flat:d=1.0,l=4.0", py::arg("max_step_mm") = 0.05,
      "Plans the full preparation of a prepared-tooth design (V, F in the scan frame, mm). `scan` and `original` are "
      "(V, F) tuples. Raises InputError for bad input and for an infeasible plan.");
  m.def("read_toolpath", [](const std::string& path) {
    PyPlan p;
    p.toolpath = read_toolpath_json<double>(path);
    p.total_time_s = p.toolpath.total_time_s();
    const auto s = summarize(p.toolpath);
    p.length_mm = s.length_mm;
    for (const auto& st : s.stages)
      if (st.points > 0) p.stage_time_s[std::string(to_string(st.segment))] = st.time_s;
    return p;
  }, py::arg("path"), "Reads a toolpath.json written by `toothprep plan` or Plan.write_json.");
}

}  // namespace toothprep::python
