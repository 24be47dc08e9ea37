#pragma once
/// \file
/// Reachability of a 6-DOF handpiece path by an arm (any `RobotModel`: the UR3e, UR5e, UR10e, a DH
/// or calibrated arm — pose/robot_spec.hpp checks a model chosen by name): one IK branch
/// followed continuously along the path, joint limits, joint speeds and accelerations at the planned
/// time stamps against the arm's limits, and a wrist-singularity margin; a report per pose and a summary.
///
/// Continuity: the path starts on one branch (given; else the solution nearest `q_start`, the robot's
/// current configuration; else the best of all branches tried); at every next
/// pose the solution nearest to the previous configuration is taken among all valid solutions
/// (joint by joint modulo 2π within the limits, so wrist 3 — or any joint — wraps instead of spinning
/// back), which keeps the motion continuous across the places where the analytic branch tags swap
/// (q5 through 0). A model with a seeded inverse (`SeededInverse`, e.g. `DhModel`) instead refines the
/// previous configuration (the continuous solution by construction; the full inverse only where that
/// fails). A step larger than `max_joint_step_rad` is a discontinuity (`jump`).
///
/// Finite differences: qd_i = (q_i − q_{i−1})/(t_i − t_{i−1}) (backward; 0 at the first pose),
/// qdd_i = (qd_{i+1} − qd_i)/((t_{i+1} − t_{i−1})/2) (central; 0 at the ends). Steps with
/// t_i ≤ t_{i−1} (a stop or a duplicate point) have zero speed if the configuration does not change and
/// are flagged `speed` otherwise (an instantaneous jump).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/pose/robot_model.hpp"

namespace toothprep::pose {

template <class S>
struct ReachabilityOptions {
  S wrist_singularity_sin = S(0.05);     ///< |sin q5| below this is flagged `wrist_singular` (UR wrist)
  S joint_limit_margin_rad = S(0);       ///< keep this far inside the position limits
  S speed_fraction = S(1);               ///< allowed fraction of each joint's maximum speed
  S acceleration_fraction = S(1);        ///< allowed fraction of each joint's maximum acceleration
  S max_joint_step_rad = S(0.25);        ///< larger change between consecutive poses = discontinuity
  /// Joint speeds and accelerations are differences over at least this long (the UR e-Series control
  /// cycle): the controller cannot follow sub-cycle segments one by one, so a planner's 0.1 µm steps
  /// around a concave corner must not read as a 10⁴ mm/s² spike. Segments longer than a cycle are
  /// differenced exactly as before. 0 = every segment on its own.
  S control_period_s = S(0.002);
  std::optional<int> start_branch;       ///< force the starting solution index (UR: IkBranch::id())
  std::optional<JointVector<S>> q_start; ///< current robot configuration: start nearest to it
  int wrist_joint = 4;                   ///< index of the joint whose sine measures the wrist singularity
};

/// What went wrong at a pose (bit flags).
enum PoseFlag : std::uint32_t {
  pose_ok = 0,
  pose_unreachable = 1u << 0,      ///< no valid IK solution (or none within the joint limits)
  pose_joint_limit = 1u << 1,      ///< the continuous solution leaves the joint limits (minus margin)
  pose_wrist_singular = 1u << 2,   ///< |sin q_wrist| below the margin
  pose_speed = 1u << 3,            ///< a joint speed above its limit × speed_fraction
  pose_acceleration = 1u << 4,     ///< a joint acceleration above its limit × acceleration_fraction
  pose_jump = 1u << 5,             ///< joint step above max_joint_step_rad (branch discontinuity)
};

template <class S>
struct PoseReach {
  JointVector<S> q = JointVector<S>::Zero();     ///< continuous joint solution, rad (previous one if unreachable)
  JointVector<S> qd = JointVector<S>::Zero();    ///< rad/s
  JointVector<S> qdd = JointVector<S>::Zero();   ///< rad/s²
  int solution = -1;                             ///< index of the IK solution used (UR: branch id), -1 none
  S wrist_sin = 0;                               ///< |sin q_wrist|
  S speed_ratio = 0;                             ///< max_j |qd_j| / max_speed_j
  S acceleration_ratio = 0;                      ///< max_j |qdd_j| / max_acceleration_j
  S joint_step_rad = 0;                          ///< max_j |q_j − q_j(previous)|
  std::uint32_t flags = pose_ok;
  bool ok() const { return flags == pose_ok; }
};

template <class S>
struct ReachabilityReport {
  std::vector<PoseReach<S>> poses;
  int start_solution = -1;                 ///< branch the path starts on
  std::size_t num_unreachable = 0, num_joint_limit = 0, num_wrist_singular = 0, num_speed = 0,
              num_acceleration = 0, num_jumps = 0, num_solution_changes = 0;
  S max_speed_ratio = 0, max_acceleration_ratio = 0;
  S min_wrist_sin = std::numeric_limits<S>::infinity();
  std::size_t first_problem = std::numeric_limits<std::size_t>::max();   ///< index of the first flagged pose
  bool ok() const { return first_problem == std::numeric_limits<std::size_t>::max(); }
};

namespace detail {

template <class S>
S joint_distance(const JointVector<S>& a, const JointVector<S>& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

/// Follows the path from one starting solution. Returns the per-pose q and solution index.
template <RobotModel R>
void follow_path(const R& robot, std::span<const Isometry3<typename R::Scalar>> X_BF, int start,
                 const ReachabilityOptions<typename R::Scalar>& opt,
                 std::vector<PoseReach<typename R::Scalar>>& out) {
  using S = typename R::Scalar;
  const JointLimits<S> lim = joint_limits(robot);
  JointLimits<S> inner = lim;
  inner.lower.array() += opt.joint_limit_margin_rad;
  inner.upper.array() -= opt.joint_limit_margin_rad;
  out.assign(X_BF.size(), PoseReach<S>{});
  std::optional<JointVector<S>> prev;
  for (std::size_t i = 0; i < X_BF.size(); ++i) {
    auto& pr = out[i];
    int best = -1;
    S best_d = std::numeric_limits<S>::infinity();
    JointVector<S> best_q = JointVector<S>::Zero();
    bool best_in = false;
    if constexpr (SeededInverse<R>) {
      // A numerical model continues from the previous configuration (the continuous solution).
      if (prev) {
        const auto s = inverse_near(robot, X_BF[i], *prev);
        if (s.valid) {
          best = s.branch.id();
          best_q = s.q;
          best_in = inner.within(best_q);
          best_d = joint_distance(best_q, *prev);
        }
      }
    }
    const bool continued = best >= 0;
    const auto sols = continued ? decltype(inverse(robot, X_BF[i])){} : inverse(robot, X_BF[i]);
    int k = 0;
    for (auto it = sols.begin(); it != sols.end() && !continued; ++it, ++k) {
      if (!it->valid) continue;
      if (!prev && k != start) continue;
      const JointVector<S> ref = prev ? *prev : (opt.q_start ? *opt.q_start : JointVector<S>::Zero());
      JointVector<S> q;
      bool in;
      if (prev) {
        // The continuous continuation: each joint within π of the previous value (wraps, never spins back).
        for (int j = 0; j < 6; ++j) q[j] = ref[j] + wrap_to_pi(it->q[j] - ref[j]);
        in = inner.within(q);
      } else {
        in = equivalent_nearest(JointVector<S>(it->q), ref, inner, q);
      }
      const S d = joint_distance(q, ref);
      // Continuity first: the nearest solution (a continuous motion that leaves the limits is flagged,
      // not replaced by a jump to another branch); at the first pose, solutions within the limits first.
      const bool better = prev ? (d < best_d || (d == best_d && in && !best_in))
                               : ((in && !best_in) || (in == best_in && d < best_d));
      if (best < 0 || better) {
        best = k; best_d = d; best_q = q; best_in = in;
      }
    }
    if (best < 0) {
      pr.flags |= pose_unreachable;
      pr.q = prev ? *prev : JointVector<S>::Zero();
      continue;
    }
    pr.solution = best;
    pr.q = best_q;
    if (!best_in) pr.flags |= pose_joint_limit;
    if (prev) {
      pr.joint_step_rad = joint_distance(best_q, *prev);
      if (pr.joint_step_rad > opt.max_joint_step_rad) pr.flags |= pose_jump;
    }
    pr.wrist_sin = std::abs(std::sin(best_q[opt.wrist_joint]));
    if (pr.wrist_sin < opt.wrist_singularity_sin) pr.flags |= pose_wrist_singular;
    prev = best_q;
  }
}

}  // namespace detail

/// Checks flange poses X_BF (mm, robot base) at time stamps `time_s` (same length, non-decreasing
/// expected). Throws InputError if the lengths differ.
template <RobotModel R>
ReachabilityReport<typename R::Scalar> check_reachability(
    const R& robot, std::span<const Isometry3<typename R::Scalar>> X_BF, std::span<const typename R::Scalar> time_s,
    const ReachabilityOptions<typename R::Scalar>& opt = {}) {
  using S = typename R::Scalar;
  if (X_BF.size() != time_s.size())
    throw InputError("check_reachability: " + std::to_string(X_BF.size()) + " poses but " +
                     std::to_string(time_s.size()) + " time stamps");
  ReachabilityReport<S> rep;
  if (X_BF.empty()) return rep;
  // Choose the start branch: the given one, else the one whose continuous path has the fewest
  // flagged poses (ties: the smallest largest joint step, then the lowest index).
  std::vector<int> starts;
  if (opt.start_branch) {
    starts.push_back(*opt.start_branch);
  } else if (opt.q_start) {
    // Start on the solution nearest to the robot's current configuration.
    const auto s0 = inverse(robot, X_BF[0]);
    int k = 0, best = 0;
    S best_d = std::numeric_limits<S>::infinity();
    for (auto it = s0.begin(); it != s0.end(); ++it, ++k) {
      if (!it->valid) continue;
      JointVector<S> q;
      equivalent_nearest(JointVector<S>(it->q), *opt.q_start, joint_limits(robot), q);
      const S d = detail::joint_distance(q, *opt.q_start);
      if (d < best_d) { best_d = d; best = k; }
    }
    starts.push_back(best);
  } else {
    const auto s0 = inverse(robot, X_BF[0]);
    int k = 0;
    for (auto it = s0.begin(); it != s0.end(); ++it, ++k)
      if (it->valid) starts.push_back(k);
    if (starts.empty()) starts.push_back(0);
  }
  std::size_t best_bad = std::numeric_limits<std::size_t>::max();
  S best_step = std::numeric_limits<S>::infinity();
  std::vector<PoseReach<S>> trial;
  for (int s : starts) {
    detail::follow_path(robot, X_BF, s, opt, trial);
    std::size_t bad = 0;
    S step = 0;
    for (const auto& p : trial) {
      bad += p.flags != pose_ok ? 1 : 0;
      step = std::max(step, p.joint_step_rad);
    }
    if (bad < best_bad || (bad == best_bad && step < best_step)) {
      best_bad = bad; best_step = step; rep.poses = trial; rep.start_solution = s;
    }
  }
  const JointLimits<S> lim = joint_limits(robot);
  auto& P = rep.poses;
  const std::size_t n = P.size();
  // qd[i]: backward difference from the latest pose at least one control period before i (or i − 1
  // when that segment is longer). A jump in zero time stays infinite speed.
  const S h = std::max(S(0), opt.control_period_s);
  std::vector<S> t_qd(n, S(0));  // time at which qd[i] applies: the middle of its window
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    while (j + 1 < i && time_s[i] - time_s[j + 1] >= h) ++j;
    const std::size_t a = std::min(j, i - 1);
    const S dt = time_s[i] - time_s[a];
    const JointVector<S> dq = P[i].q - P[a].q;
    if (dt > 0) {
      P[i].qd = dq / dt;
    } else if ((P[i].q - P[i - 1].q).cwiseAbs().maxCoeff() > 0) {
      P[i].qd.setConstant(std::numeric_limits<S>::infinity());
    }
    t_qd[i] = (time_s[i] + time_s[a]) / 2;
  }
  // qdd[i]: difference of qd between i and the first later pose whose window centre is at least a
  // control period on (or i + 1).
  for (std::size_t i = 1, k = 2; i + 1 < n; ++i) {
    k = std::max(k, i + 1);
    while (k + 1 < n && t_qd[k] - t_qd[i] < h) ++k;
    const S dt = t_qd[k] - t_qd[i];
    if (dt > 0 && P[k].qd.allFinite() && P[i].qd.allFinite()) P[i].qdd = (P[k].qd - P[i].qd) / dt;
  }
  for (std::size_t i = 0; i < n; ++i) {
    auto& p = P[i];
    p.speed_ratio = (p.qd.cwiseAbs().array() / lim.max_speed.array()).maxCoeff();
    p.acceleration_ratio = (p.qdd.cwiseAbs().array() / lim.max_acceleration.array()).maxCoeff();
    if (!(p.speed_ratio <= opt.speed_fraction)) p.flags |= pose_speed;
    if (!(p.acceleration_ratio <= opt.acceleration_fraction)) p.flags |= pose_acceleration;
    if (p.flags & pose_unreachable) ++rep.num_unreachable;
    if (p.flags & pose_joint_limit) ++rep.num_joint_limit;
    if (p.flags & pose_wrist_singular) ++rep.num_wrist_singular;
    if (p.flags & pose_speed) ++rep.num_speed;
    if (p.flags & pose_acceleration) ++rep.num_acceleration;
    if (p.flags & pose_jump) ++rep.num_jumps;
    if (i > 0 && p.solution >= 0 && P[i - 1].solution >= 0 && p.solution != P[i - 1].solution) ++rep.num_solution_changes;
    if (std::isfinite(p.speed_ratio)) rep.max_speed_ratio = std::max(rep.max_speed_ratio, p.speed_ratio);
    else rep.max_speed_ratio = std::numeric_limits<S>::infinity();
    if (std::isfinite(p.acceleration_ratio)) rep.max_acceleration_ratio = std::max(rep.max_acceleration_ratio, p.acceleration_ratio);
    if (!(p.flags & pose_unreachable)) rep.min_wrist_sin = std::min(rep.min_wrist_sin, p.wrist_sin);
    if (p.flags != pose_ok && rep.first_problem == std::numeric_limits<std::size_t>::max()) rep.first_problem = i;
  }
  return rep;
}

/// Handpiece (TCP) poses X_BH → flange poses X_BF = X_BH · X_HF (X_HF: flange in the handpiece frame,
/// `HandpieceModel::X_HF`).
template <class S>
std::vector<Isometry3<S>> flange_poses(std::span<const Isometry3<S>> X_BH, const Isometry3<S>& X_HF) {
  std::vector<Isometry3<S>> out(X_BH.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = X_BH[i] * X_HF;
  return out;
}

/// Quick single-pose test used by the yaw search: is there a valid solution within the limits whose
/// wrist is outside the singularity margin and which lies within `max_step_rad` of `q_ref` (any
/// solution if q_ref is empty)? Returns the nearest such configuration.
template <RobotModel R>
std::optional<JointVector<typename R::Scalar>> reachable_near(
    const R& robot, const Isometry3<typename R::Scalar>& X_BF, const std::optional<JointVector<typename R::Scalar>>& q_ref,
    const ReachabilityOptions<typename R::Scalar>& opt, typename R::Scalar max_step_rad) {
  using S = typename R::Scalar;
  JointLimits<S> inner = joint_limits(robot);
  inner.lower.array() += opt.joint_limit_margin_rad;
  inner.upper.array() -= opt.joint_limit_margin_rad;
  const auto sols = inverse(robot, X_BF);
  std::optional<JointVector<S>> best;
  S best_d = std::numeric_limits<S>::infinity();
  for (auto it = sols.begin(); it != sols.end(); ++it) {
    if (!it->valid) continue;
    JointVector<S> q;
    const JointVector<S> ref = q_ref ? *q_ref : JointVector<S>::Zero();
    if (q_ref) {
      for (int j = 0; j < 6; ++j) q[j] = ref[j] + wrap_to_pi(it->q[j] - ref[j]);   // continuous continuation
      if (!inner.within(q)) continue;
    } else if (!equivalent_nearest(JointVector<S>(it->q), ref, inner, q)) {
      continue;
    }
    if (std::abs(std::sin(q[opt.wrist_joint])) < opt.wrist_singularity_sin) continue;
    const S d = detail::joint_distance(q, ref);
    if (q_ref && d > max_step_rad) continue;
    if (d < best_d) { best_d = d; best = q; }
  }
  return best;
}

}  // namespace toothprep::pose
