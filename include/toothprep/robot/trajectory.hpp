#pragma once
/// \file
/// From a 6-DOF toolpath to a joint trajectory sampled at the controller's 500 Hz, with the pre-move
/// checks: reachability (inverse kinematics on one branch kept continuous), joint limits, joint speeds
/// and accelerations against the model's limits.
///
/// Frames: B robot base, C the TCP (bur tip centre; the pose engineer's handpiece frame H), F the
/// flange. X_FC is the TCP in the flange (a UR controller's "TCP offset"; `inverse(HandpieceModel::X_HF)`).
/// Millimetres, radians, seconds.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/planning/toolpath.hpp"
#include "toothprep/pose/robot_model.hpp"
#include "toothprep/pose/yaw_frame.hpp"

namespace toothprep::robot {

using JointVec = pose::JointVector<double>;

/// A timed 6-DOF path of the TCP in the robot base.
struct RobotPath {
  std::vector<Isometry3<double>> X_BC;   ///< TCP poses, mm
  std::vector<double> time_s;            ///< planned arrival times, non-decreasing (cumulative)
  Vec3<double> tooth_z_B = Vec3<double>::UnitZ();   ///< the tooth's +z in the base (retract direction)

  double duration_s() const { return time_s.empty() ? 0.0 : time_s.back() - time_s.front(); }
};

/// The robot path of a (yaw-framed) toolpath under the registration X_BS (robot base ← scan).
/// Points with zero yaw get the outward default (pose/yaw_frame.hpp). Times are the toolpath's.
inline RobotPath robot_path(const Toolpath<double>& tp, const Isometry3<double>& X_BS) {
  RobotPath p;
  p.X_BC = pose::tool_poses_B(tp, X_BS);
  p.time_s.reserve(tp.points.size());
  for (const auto& pt : tp.points) p.time_s.push_back(pt.time_s);
  p.tooth_z_B = (X_BS.linear() * tp.X_ST.linear().col(2)).normalized();
  return p;
}

/// A straight retract of the TCP from X_BC0 along `dir_B` (normalised) by `distance_mm` at `speed_mm_s`,
/// orientation kept. InputError on non-positive distance or speed or a zero direction.
inline RobotPath retract_path(const Isometry3<double>& X_BC0, const Vec3<double>& dir_B, double distance_mm,
                              double speed_mm_s) {
  if (!(distance_mm > 0) || !(speed_mm_s > 0) || !(dir_B.norm() > 0))
    throw InputError("retract: distance, speed and direction must be positive/non-zero");
  RobotPath p;
  Isometry3<double> X1 = X_BC0;
  X1.translation() += dir_B.normalized() * distance_mm;
  p.X_BC = {X_BC0, X1};
  p.time_s = {0.0, distance_mm / speed_mm_s};
  p.tooth_z_B = dir_B.normalized();
  return p;
}

/// Samples the path at t0 + k·dt, k = 0..⌈T/dt⌉ (the last sample is the path's end): positions
/// interpolated linearly in time (so each segment runs at its planned feed), orientations by slerp.
/// Segments of zero duration are jumps in the input and are skipped (their end pose is reached at the
/// same time). InputError on an empty path, mismatched sizes, decreasing times or dt ≤ 0.
inline std::vector<Isometry3<double>> sample_path(const RobotPath& path, double dt) {
  if (path.X_BC.empty()) throw InputError("sample_path: empty path");
  if (path.time_s.size() != path.X_BC.size())
    throw InputError("sample_path: " + std::to_string(path.time_s.size()) + " times for " +
                     std::to_string(path.X_BC.size()) + " poses");
  if (!(dt > 0)) throw InputError("sample_path: dt must be > 0");
  for (std::size_t i = 1; i < path.time_s.size(); ++i)
    if (!(path.time_s[i] >= path.time_s[i - 1]))
      throw InputError("sample_path: time decreases at point " + std::to_string(i));
  const double t0 = path.time_s.front(), T = path.duration_s();
  const auto K = static_cast<std::size_t>(std::ceil(T / dt - 1e-9));
  std::vector<Isometry3<double>> out;
  out.reserve(K + 1);
  std::size_t seg = 0;
  for (std::size_t k = 0; k <= K; ++k) {
    const double t = std::min(t0 + static_cast<double>(k) * dt, path.time_s.back());
    while (seg + 1 < path.time_s.size() && path.time_s[seg + 1] < t) ++seg;
    if (seg + 1 >= path.time_s.size()) { out.push_back(path.X_BC.back()); continue; }
    const double ta = path.time_s[seg], tb = path.time_s[seg + 1];
    const double u = tb > ta ? std::clamp((t - ta) / (tb - ta), 0.0, 1.0) : 1.0;
    const auto& A = path.X_BC[seg];
    const auto& B = path.X_BC[seg + 1];
    Isometry3<double> X = Isometry3<double>::Identity();
    const Eigen::Quaterniond qa(A.linear()), qb(B.linear());
    X.linear() = qa.slerp(u, qb).toRotationMatrix();
    X.translation() = (1 - u) * A.translation() + u * B.translation();
    out.push_back(X);
  }
  return out;
}

struct TrajectoryOptions {
  double cycle_s = 0.002;              ///< controller period (UR e-Series 500 Hz)
  double speed_fraction = 0.9;         ///< allowed fraction of each joint's maximum speed
  double acceleration_fraction = 0.9;  ///< allowed fraction of each joint's maximum acceleration
  /// Accelerations are velocity changes over this window (a step of velocity from rest at the path
  /// start or a feed change is smoothed by the controller's servo lookahead, ≥ 0.03 s, over a similar
  /// span); one cycle would flag every feed step as an infinite acceleration.
  double acceleration_window_s = 0.02;
  double joint_limit_margin_rad = 0.0; ///< keep this far inside the position limits
  double start_tolerance_rad = 1e-7;   ///< robot already at the path start if every joint is this close
  double approach_joint_speed_rad_s = 0.25;   ///< peak joint speed of the approach; 0 = no approach allowed
  double ik_check_mm = 1e-6;           ///< FK(IK(X)) must reproduce each sample to this
};

/// The joint trajectory, one sample per control cycle, or the reason it cannot be run.
struct PlannedTrajectory {
  bool ok = false;
  std::string problem;                  ///< why not ok: names the sample, time and joint
  std::size_t problem_sample = 0;
  std::vector<JointVec> q;              ///< rad, approach first, then the path
  std::vector<Vec3<double>> p_BC;       ///< commanded TCP position per sample (mm)
  std::size_t approach_samples = 0;     ///< leading samples that bring the arm to the path start
  std::size_t branch = 0;               ///< index of the IK solution (branch) followed
  double path_time_s = 0;               ///< planned path duration
  double max_speed_ratio = 0;           ///< max over samples and joints of |q̇| / max speed
  double max_acceleration_ratio = 0;    ///< same for |q̈| / max acceleration

  std::size_t path_samples() const { return q.size() - approach_samples; }
};

namespace detail {
inline double quintic(double s) { return s * s * s * (10 + s * (-15 + 6 * s)); }
}  // namespace detail

/// Plans the joint trajectory for `path` starting from the arm's current configuration `q_now`:
/// the IK branch whose solution at the first pose is nearest to `q_now` (within the limits) is kept
/// for the whole path, each sample taking the 2π-equivalent nearest to the previous one; an approach
/// (quintic in joint space at `approach_joint_speed_rad_s` peak) is prepended when the arm is not at
/// the start. Fails (ok = false, nothing to execute) on: an unreachable sample, a branch that cannot
/// continue, a joint limit, a joint speed or acceleration over its allowed fraction.
template <pose::RobotModel R>
PlannedTrajectory plan_trajectory(const R& robot, const RobotPath& path, const Isometry3<double>& X_FC,
                                  const JointVec& q_now, const TrajectoryOptions& opt = {}) {
  PlannedTrajectory out;
  const double dt = opt.cycle_s;
  const auto samples = sample_path(path, dt);
  out.path_time_s = path.duration_s();
  auto lim = joint_limits(robot);
  lim.lower.array() += opt.joint_limit_margin_rad;
  lim.upper.array() -= opt.joint_limit_margin_rad;
  const Isometry3<double> X_CF = X_FC.inverse(Eigen::Isometry);
  auto fail = [&](std::size_t k, std::string why) {
    out.ok = false;
    out.problem_sample = k;
    out.problem = "sample " + std::to_string(k) + " (t = " + std::to_string(static_cast<double>(k) * dt) +
                  " s): " + why;
    return out;
  };
  if (!lim.within(q_now)) return fail(0, "the arm's current configuration is outside the joint limits");
  std::vector<JointVec> path_q;
  path_q.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Isometry3<double> X_BF = samples[k] * X_CF;
    const auto sols = inverse(robot, X_BF);
    JointVec q;
    if (k == 0) {
      double best = std::numeric_limits<double>::infinity();
      std::size_t i = 0;
      for (const auto& s : sols) {
        JointVec c;
        if (s.valid && pose::equivalent_nearest<double>(s.q, q_now, lim, c)) {
          const double d = (c - q_now).norm();
          if (d < best) { best = d; q = c; out.branch = i; }
        }
        ++i;
      }
      if (!std::isfinite(best)) return fail(k, "the first pose is unreachable within the joint limits");
    } else {
      std::size_t i = 0;
      bool found = false;
      for (const auto& s : sols) {
        if (i++ != out.branch) continue;
        if (!s.valid) return fail(k, "unreachable on the IK branch chosen at the start");
        if (!pose::equivalent_nearest<double>(s.q, path_q.back(), lim, q))
          return fail(k, "joint limit reached on the chosen branch");
        found = true;
      }
      if (!found) return fail(k, "unreachable");
    }
    const Isometry3<double> X_chk = forward(robot, q) * X_FC;
    if ((X_chk.translation() - samples[k].translation()).norm() > opt.ik_check_mm)
      return fail(k, "inverse kinematics does not reproduce the pose");
    path_q.push_back(q);
  }
  // Approach.
  std::vector<JointVec> approach;
  const JointVec dq = path_q.front() - q_now;
  if (dq.cwiseAbs().maxCoeff() > opt.start_tolerance_rad) {
    if (!(opt.approach_joint_speed_rad_s > 0))
      return fail(0, "the arm is not at the path start and no approach is allowed");
    double D = 0;
    for (int j = 0; j < 6; ++j) {
      const double v = std::min(opt.approach_joint_speed_rad_s, opt.speed_fraction * lim.max_speed[j]);
      D = std::max(D, 1.875 * std::abs(dq[j]) / v);   // quintic peak speed = 1.875 Δ/D
      if (lim.max_acceleration[j] > 0)
        D = std::max(D, std::sqrt(5.7735 * std::abs(dq[j]) / (opt.acceleration_fraction * lim.max_acceleration[j])));
    }
    const auto M = static_cast<std::size_t>(std::ceil(D / dt));
    for (std::size_t k = 1; k < M; ++k)
      approach.push_back(q_now + detail::quintic(static_cast<double>(k) / static_cast<double>(M)) * dq);
  }
  out.approach_samples = approach.size();
  out.q = std::move(approach);
  out.q.insert(out.q.end(), path_q.begin(), path_q.end());
  // Speeds and accelerations (from q_now, which is at rest).
  const auto w = static_cast<std::size_t>(std::max(1.0, std::round(opt.acceleration_window_s / dt)));
  std::vector<JointVec> vel;
  vel.reserve(out.q.size());
  JointVec prev = q_now;
  for (std::size_t k = 0; k < out.q.size(); ++k) {
    const JointVec v = (out.q[k] - prev) / dt;
    vel.push_back(v);
    const JointVec a = (v - (k >= w ? vel[k - w] : JointVec::Zero())) / (static_cast<double>(w) * dt);
    for (int j = 0; j < 6; ++j) {
      const double rs = std::abs(v[j]) / lim.max_speed[j];
      out.max_speed_ratio = std::max(out.max_speed_ratio, rs);
      if (rs > opt.speed_fraction)
        return fail(k, "joint " + std::to_string(j + 1) + " speed " + std::to_string(std::abs(v[j])) +
                           " rad/s exceeds " + std::to_string(opt.speed_fraction) + " × " +
                           std::to_string(lim.max_speed[j]) + " rad/s");
      if (lim.max_acceleration[j] > 0 && k > out.approach_samples) {
        const double ra = std::abs(a[j]) / lim.max_acceleration[j];
        out.max_acceleration_ratio = std::max(out.max_acceleration_ratio, ra);
        if (ra > opt.acceleration_fraction)
          return fail(k, "joint " + std::to_string(j + 1) + " acceleration " + std::to_string(std::abs(a[j])) +
                             " rad/s² exceeds the allowed fraction of its limit");
      }
    }
    prev = out.q[k];
  }
  out.p_BC.reserve(out.q.size());
  for (const auto& q : out.q) out.p_BC.push_back((forward(robot, q) * X_FC).translation());
  out.ok = true;
  return out;
}

}  // namespace toothprep::robot
