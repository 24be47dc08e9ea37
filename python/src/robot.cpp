// The robot side of a plan: UR3e reachability along the path and the URScript program of a safe plan.
#include "bindings.hpp"
#include "planning_types.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/robot/urscript.hpp"
#include "toothprep/safety/obstacles.hpp"
#include "toothprep/safety/plan_safety.hpp"

namespace toothprep::python {

namespace {

struct RobotSetUp {
  Isometry3<double> X_BS;
  pose::HandpieceModel hp;
  bool nominal = true;
};

RobotSetUp set_up(const PyPlan& plan, const std::optional<DArray>& X_BS, const std::optional<std::filesystem::path>& handpiece) {
  RobotSetUp s;
  s.nominal = !X_BS;
  s.X_BS = X_BS ? iso_of(*X_BS, "X_BS") : safety::nominal_X_BS(plan.toolpath.X_ST);
  s.hp = handpiece ? pose::read_handpiece(handpiece->string()) : pose::default_handpiece();
  return s;
}

pose::ReachabilityReport<double> reach_of(const PyPlan& plan, const RobotSetUp& s, std::vector<Isometry3<double>>* X_BH_out = nullptr) {
  std::vector<double> t;
  for (const auto& p : plan.toolpath.points) t.push_back(p.time_s);
  auto X_BH = pose::tool_poses_B(plan.toolpath, s.X_BS);
  const auto X_BF = pose::flange_poses<double>(X_BH, s.hp.X_HF);
  auto r = pose::check_reachability(pose::ur3e<double>(), std::span<const Isometry3<double>>(X_BF), std::span<const double>(t));
  if (X_BH_out) *X_BH_out = std::move(X_BH);
  return r;
}

template <class Get>
py::array joints(const pose::ReachabilityReport<double>& r, Get get) {
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> Q(static_cast<Eigen::Index>(r.poses.size()), 6);
  for (std::size_t i = 0; i < r.poses.size(); ++i) Q.row(static_cast<Eigen::Index>(i)) = get(r.poses[i]).transpose();
  return to_numpy(std::move(Q));
}

}  // namespace

void bind_robot(py::module_& m) {
  m.def(
      "reachability",
      [](const PyPlan& plan, std::optional<DArray> X_BS, std::optional<std::filesystem::path> handpiece) {
        const RobotSetUp s = set_up(plan, X_BS, handpiece);
        pose::ReachabilityReport<double> r;
        {
          py::gil_scoped_release release;
          r = reach_of(plan, s);
        }
        py::dict d;
        d["ok"] = r.ok();
        d["nominal_set_up"] = s.nominal;
        d["first_problem"] = r.ok() ? py::object(py::none()) : py::object(py::int_(r.first_problem));
        d["start_solution"] = r.start_solution;
        d["num_unreachable"] = r.num_unreachable;
        d["num_joint_limit"] = r.num_joint_limit;
        d["num_wrist_singular"] = r.num_wrist_singular;
        d["num_speed"] = r.num_speed;
        d["num_acceleration"] = r.num_acceleration;
        d["num_jumps"] = r.num_jumps;
        d["num_solution_changes"] = r.num_solution_changes;
        d["max_speed_ratio"] = r.max_speed_ratio;
        d["max_acceleration_ratio"] = r.max_acceleration_ratio;
        d["min_wrist_sin"] = r.min_wrist_sin;
        d["q"] = joints(r, [](const auto& p) { return p.q; });
        d["qd"] = joints(r, [](const auto& p) { return p.qd; });
        d["qdd"] = joints(r, [](const auto& p) { return p.qdd; });
        std::vector<int> sol;
        std::vector<double> wrist, speed;
        for (const auto& p : r.poses) sol.push_back(p.solution), wrist.push_back(p.wrist_sin), speed.push_back(p.speed_ratio);
        d["solution"] = vec_to_numpy(std::move(sol));
        d["wrist_sin"] = vec_to_numpy(std::move(wrist));
        d["speed_ratio"] = vec_to_numpy(std::move(speed));
        return d;
      },
      py::arg("plan"), py::kw_only(), py::arg("X_BS") = py::none(), py::arg("handpiece") = py::none(),
      "UR3e reachability along the plan: one continuous inverse-kinematics branch, joint limits, wrist singularity, "
      "joint speeds and accelerations at the plan's feeds. `X_BS` (4x4, mm) places the scan in the robot base "
      "(default: the nominal set-up, tooth 400 mm in front of the base, for the simulator only); `handpiece` a handpiece "
      "JSON file (str or os.PathLike; default: the built-in model). Returns a dict: ok, first_problem (index or None), "
      "counts per problem kind, max_speed_ratio, max_acceleration_ratio, min_wrist_sin, and per pose q, qd, qdd (n, 6; "
      "rad, rad/s, rad/s^2), solution (n,) branch id, wrist_sin (n,) and speed_ratio (n,).");
  m.def(
      "urscript",
      [](const PyPlan& plan, const safety::PlanSafety& verdict, std::optional<DArray> X_BS, std::optional<std::filesystem::path> handpiece) {
        // No robot program for a plan that fails a safety check: the verdict must be this plan's and safe.
        if (!verdict.safe()) {
          std::string ids;
          for (const auto* c : verdict.blocking()) ids += (ids.empty() ? "" : ", ") + c->id;
          throw InputError("urscript: the plan fails the safety gate (" + ids + "); no robot program is written for it");
        }
        const auto* size = verdict.find("plan_size");
        if (!size || std::lround(size->value) != static_cast<long>(plan.toolpath.points.size()))
          throw InputError("urscript: the verdict is not this plan's (check_plan(plan, ...) gives it)");
        const RobotSetUp s = set_up(plan, X_BS, handpiece);
        std::string text;
        {
          py::gil_scoped_release release;
          std::vector<Isometry3<double>> X_BH;
          const auto r = reach_of(plan, s, &X_BH);
          if (!r.ok()) throw InputError("urscript: the plan is not reachable by the UR3e from pose " + std::to_string(r.first_problem));
          std::vector<double> feeds;
          for (const auto& p : plan.toolpath.points) feeds.push_back(p.feed_mm_s);
          robot::StandaloneProgramOptions so;
          so.X_FC = s.hp.X_FH();
          so.header_comment = s.nominal ? "NOMINAL registration (tooth 400 mm in front of the base): for the simulator only"
                                        : "registration: given X_BS";
          text = robot::standalone_program(X_BH, feeds, r.poses.front().q, so);
        }
        return text;
      },
      py::arg("plan"), py::arg("verdict"), py::kw_only(), py::arg("X_BS") = py::none(), py::arg("handpiece") = py::none(),
      "The standalone URScript program of a plan (set_tcp, a movej to the first configuration, one movep per pose at its "
      "feed; base frame, m, rad) as a str. `verdict` is check_plan's PlanSafety for this plan with the same X_BS and "
      "handpiece: a plan that fails any check gets no program (InputError naming the failed checks), nor does one the "
      "UR3e cannot follow.");
}

}  // namespace toothprep::python
