// The safety verdict of a plan (safety/plan_safety.hpp) as one structured Python result: the same
// checks, statuses, values, thresholds and locations as `toothprep plan` prints and writes to plan.json.
#include "bindings.hpp"
#include "planning_types.hpp"
#include "toothprep/analysis/finishing_line.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/safety/obstacles.hpp"
#include "toothprep/safety/plan_safety.hpp"

namespace toothprep::python {

namespace {

py::array vec3(const Vec3<double>& v) { return py::array_t<double>(3, v.data()); }

py::dict location_dict(const safety::SafetyLocation& w) {
  py::dict d;
  d["first"] = w.first;
  d["last"] = w.last;
  d["at"] = w.at;
  d["value_mm"] = w.value;
  d["tip_S"] = vec3(w.p_tip_S);
  d["contact_S"] = w.has_contact_point ? py::object(vec3(w.p_contact_S)) : py::object(py::none());
  d["part"] = w.part;
  d["segment"] = w.segment;
  d["touches"] = w.touches;
  d["collision"] = w.collision;
  d["depth_mm"] = w.depth_mm;
  return d;
}

py::dict check_dict(const safety::SafetyCheck& c) {
  py::dict d;
  d["id"] = c.id;
  d["title"] = c.title;
  d["status"] = std::string(safety::to_string(c.status));
  d["passed"] = c.passed();
  d["value"] = c.value;
  d["threshold"] = c.threshold;
  d["unit"] = c.unit;
  d["limit"] = c.upper_limit ? "at most" : "at least";
  d["points"] = c.num_points;
  d["runs"] = c.num_runs;
  py::list where;
  for (const auto& w : c.where) where.append(location_dict(w));
  d["where"] = where;
  d["message"] = c.message;
  return d;
}

Isometry3<double> iso_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) throw py::value_error("X_BS must be a 4x4 array");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = a.at(r, c);
  return pose::rigid_from_matrix(M, "X_BS");
}

}  // namespace

void bind_safety(py::module_& m) {
  using safety::CheckStatus;
  py::class_<safety::SafetyLocation>(m, "SafetyLocation", "Where a check fails: a run of path points and its worst point (scan frame, mm).")
      .def_readonly("first", &safety::SafetyLocation::first)
      .def_readonly("last", &safety::SafetyLocation::last)
      .def_readonly("at", &safety::SafetyLocation::at)
      .def_readonly("value_mm", &safety::SafetyLocation::value, "the check's measure at `at` (a distance or a depth)")
      .def_property_readonly("tip_S", [](const safety::SafetyLocation& w) { return vec3(w.p_tip_S); })
      .def_property_readonly("contact_S", [](const safety::SafetyLocation& w) {
        return w.has_contact_point ? py::object(vec3(w.p_contact_S)) : py::object(py::none());
      })
      .def_readonly("part", &safety::SafetyLocation::part)
      .def_readonly("segment", &safety::SafetyLocation::segment)
      .def_readonly("touches", &safety::SafetyLocation::touches)
      .def_readonly("collision", &safety::SafetyLocation::collision)
      .def_readonly("depth_mm", &safety::SafetyLocation::depth_mm)
      .def("to_dict", &location_dict);
  py::class_<safety::SafetyCheck>(m, "SafetyCheck", "One check of the verdict: id, status, measured value, threshold, where, why.")
      .def_readonly("id", &safety::SafetyCheck::id)
      .def_readonly("title", &safety::SafetyCheck::title)
      .def_property_readonly("status", [](const safety::SafetyCheck& c) { return std::string(safety::to_string(c.status)); },
                             "'passed', 'failed' or 'not checked'")
      .def_property_readonly("passed", &safety::SafetyCheck::passed)
      .def_readonly("value", &safety::SafetyCheck::value)
      .def_readonly("threshold", &safety::SafetyCheck::threshold)
      .def_readonly("unit", &safety::SafetyCheck::unit)
      .def_property_readonly("limit", [](const safety::SafetyCheck& c) { return c.upper_limit ? "at most" : "at least"; })
      .def_readonly("points", &safety::SafetyCheck::num_points)
      .def_readonly("runs", &safety::SafetyCheck::num_runs)
      .def_readonly("where", &safety::SafetyCheck::where)
      .def_readonly("message", &safety::SafetyCheck::message)
      .def("to_dict", &check_dict)
      .def("__repr__", [](const safety::SafetyCheck& c) { return "<SafetyCheck " + c.id + " " + std::string(safety::to_string(c.status)) + ">"; });
  py::class_<safety::PlanSafety>(m, "PlanSafety",
                                 "The safety verdict of a plan: safe only when every check passed (no robot program otherwise).")
      .def_property_readonly("safe", &safety::PlanSafety::safe)
      .def_readonly("checks", &safety::PlanSafety::checks)
      .def_property_readonly("blocking", [](const safety::PlanSafety& s) {
        std::vector<safety::SafetyCheck> out;
        for (const auto* c : s.blocking()) out.push_back(*c);
        return out;
      }, "the checks that failed or could not be run")
      .def_property_readonly("clearance_mm", [](const safety::PlanSafety& s) {
        Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(s.clearance_mm.data(), static_cast<Eigen::Index>(s.clearance_mm.size()));
        return to_numpy(std::move(v));
      }, "per point: the smallest distance of any bur or handpiece solid to the obstacles (lower bound), mm")
      .def("__getitem__", [](const safety::PlanSafety& s, const std::string& id) {
        const auto* c = s.find(id);
        if (!c) throw py::key_error(id);
        return *c;
      })
      .def("to_dict", [](const safety::PlanSafety& s) {
        py::dict d;
        d["safe"] = s.safe();
        py::list checks;
        for (const auto& c : s.checks) checks.append(check_dict(c));
        d["checks"] = checks;
        return d;
      }, "the same fields as plan.json's 'safety'")
      .def("__bool__", &safety::PlanSafety::safe)
      .def("__repr__", [](const safety::PlanSafety& s) { return std::string("<PlanSafety ") + (s.safe() ? "safe" : "BLOCKED") + ">"; });

  m.def(
      "check_plan",
      [](const PyPlan& plan, const VArray& V, const FArray& F, std::optional<std::pair<VArray, FArray>> scan,
         std::optional<std::pair<VArray, FArray>> original, std::optional<std::pair<VArray, FArray>> neighbours,
         std::vector<int> target_faces, std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>> X_BS,
         std::optional<std::string> handpiece, double bur_clearance_mm, double handpiece_clearance_mm, double design_tolerance_mm,
         std::size_t max_points, double margin_band_mm, int threads) {
        const TriMesh<double> design = copy_mesh(V, F);
        std::optional<TriMesh<double>> scan_m, orig_m, nb_m;
        if (scan) scan_m = copy_mesh(scan->first, scan->second);
        if (original) orig_m = copy_mesh(original->first, original->second);
        if (neighbours) nb_m = copy_mesh(neighbours->first, neighbours->second);
        const auto hp = handpiece ? pose::read_handpiece(*handpiece) : pose::default_handpiece();
        const Isometry3<double> X = X_BS ? iso_of(*X_BS) : safety::nominal_X_BS(plan.toolpath.X_ST);
        safety::PlanSafetyOptions o;
        o.bur_clearance_mm = bur_clearance_mm;
        o.handpiece_clearance_mm = handpiece_clearance_mm;
        o.design_tolerance_mm = design_tolerance_mm;
        o.max_points = max_points;
        o.threads = threads;
        safety::PlanSafety out;
        {
          py::gil_scoped_release release;
          const Toolpath<double>& tp = plan.toolpath;
          // The finishing line seen along the plan's bur axis: the same loop the planner used.
          const auto fl = finishing_line(design, build_topology(design), tp.axis_S());
          safety::ObstacleScene sc;
          sc.scan = scan_m ? &*scan_m : nullptr;
          sc.target = orig_m ? &*orig_m : nullptr;
          sc.neighbours = nb_m ? &*nb_m : nullptr;
          sc.target_faces = target_faces;
          sc.finishing_line_S = fl.points;
          sc.X_ST = tp.X_ST;
          sc.margin_band_mm = margin_band_mm;
          const auto ob = safety::scene_obstacles(sc);
          std::vector<double> t;
          for (const auto& p : tp.points) t.push_back(p.time_s);
          const auto X_BF = pose::flange_poses<double>(pose::tool_poses_B(tp, X), hp.X_HF);
          const auto robot = pose::ur3e<double>();
          const auto reach = pose::check_reachability(robot, std::span<const Isometry3<double>>(X_BF), std::span<const double>(t));
          out = safety::plan_safety(design, tp, ob.any ? &ob.obstacles : nullptr, hp, &reach, o);
        }
        return out;
      },
      py::arg("plan"), py::arg("V"), py::arg("F"), py::kw_only(), py::arg("scan") = py::none(), py::arg("original") = py::none(),
      py::arg("neighbours") = py::none(), py::arg("target_faces") = std::vector<int>{}, py::arg("X_BS") = py::none(),
      py::arg("handpiece") = py::none(), py::arg("bur_clearance_mm") = 0.05, py::arg("handpiece_clearance_mm") = 0.5,
      py::arg("design_tolerance_mm") = 0.05, py::arg("max_points") = std::size_t(1'000'000), py::arg("margin_band_mm") = 0.1,
      py::arg("threads") = 2,
      "The safety verdict of `plan` for the design (V, F): the checks `toothprep plan` gates its robot program on. "
      "`scan`, `original` (the unprepared tooth) and `neighbours` are (V, F) tuples in the scan frame; `target_faces` "
      "lists scan faces of the target tooth; `X_BS` (4x4, mm) places the scan in the UR3e base (default: the CLI's "
      "nominal set-up); `handpiece` is a handpiece JSON file (default: the built-in model). Returns a PlanSafety.");
}

}  // namespace toothprep::python
