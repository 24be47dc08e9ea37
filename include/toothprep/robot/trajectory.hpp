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
#include <cstdint>
#include <numbers>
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
  Vec3<double> tooth_z_B = Vec3<double>::UnitZ();   ///< the tooth's +z in the base
  /// The toolpath point index of each pose (what the run log records and `--resume-from` takes);
  /// −1 for poses that are not plan points (a retract, a transfer, an approach). Empty = 0, 1, 2, ….
  std::vector<std::int64_t> plan_index;

  double duration_s() const { return time_s.empty() ? 0.0 : time_s.back() - time_s.front(); }
  /// The plan index of pose i.
  std::int64_t index_of(std::size_t i) const {
    return plan_index.empty() ? static_cast<std::int64_t>(i) : plan_index[i];
  }
};

/// The robot path of a (yaw-framed) toolpath under the registration X_BS (robot base ← scan).
/// Points with zero yaw get the outward default (pose/yaw_frame.hpp). Times are the toolpath's.
inline RobotPath robot_path(const Toolpath<double>& tp, const Isometry3<double>& X_BS) {
  RobotPath p;
  p.X_BC = pose::tool_poses_B(tp, X_BS);
  p.time_s.reserve(tp.points.size());
  for (const auto& pt : tp.points) p.time_s.push_back(pt.time_s);
  p.tooth_z_B = (X_BS.linear() * tp.X_ST.linear().col(2)).normalized();
  p.plan_index.resize(p.X_BC.size());
  for (std::size_t i = 0; i < p.plan_index.size(); ++i) p.plan_index[i] = static_cast<std::int64_t>(i);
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
  p.plan_index = {-1, -1};
  return p;
}

/// A straight retract of the TCP along its own bur axis (+z of X_BC0: from the tip toward the shank,
/// out of the material) — the direction the bur came in, whatever the plan: every retract uses the
/// measured pose, so it is right after a pause, a stop or a manual move.
inline RobotPath axis_retract_path(const Isometry3<double>& X_BC0, double distance_mm, double speed_mm_s) {
  return retract_path(X_BC0, X_BC0.linear().col(2), distance_mm, speed_mm_s);
}

/// How `resume_path` leaves the measured pose and returns to the plan.
struct ResumeOptions {
  double clearance_mm = 2.0;          ///< above the highest plan point, along the tooth's +z
  double retract_speed_mm_s = 2.0;    ///< along the measured bur axis
  double transfer_speed_mm_s = 5.0;   ///< at the clearance height
  double transfer_rotation_rad_s = 0.2;   ///< orientation change during the transfer
  double approach_speed_mm_s = 1.0;   ///< along the plan's bur axis at the resume point
  double min_axis_cos = 0.17;         ///< the bur axis must be within ~80° of the tooth's +z
};

/// The path that resumes `path` at plan index K from the measured TCP pose X_BC_now:
/// 1. retract along the measured bur axis until the tip is `clearance_mm` above the highest point of
///    the whole path (heights along the tooth's +z, `path.tooth_z_B`);
/// 2. transfer at that height to the point above plan point K on K's bur axis (orientation slerped);
/// 3. approach along K's bur axis down to plan point K;
/// 4. the rest of the path from K, with its planned timing.
/// The bur therefore only moves along its own axis near the material. Steps of zero length are left
/// out (resuming where the bur stands is a retract and a return along the same axis). Plan indices:
/// −1 for steps 1–3, the plan's own for step 4. InputError if K is not a plan index of `path` (beyond
/// its end, or cut off by a window) or a bur axis is too far from the tooth's +z to clear it.
inline RobotPath resume_path(const Isometry3<double>& X_BC_now, const RobotPath& path, std::int64_t K,
                             const ResumeOptions& o = {}) {
  if (path.X_BC.empty()) throw InputError("resume: the path is empty");
  std::size_t j = path.X_BC.size();
  for (std::size_t i = 0; i < path.X_BC.size(); ++i)
    if (path.index_of(i) == K) { j = i; break; }
  if (j == path.X_BC.size()) {
    std::int64_t lo = std::numeric_limits<std::int64_t>::max(), hi = -1;
    for (std::size_t i = 0; i < path.X_BC.size(); ++i)
      if (path.index_of(i) >= 0) { lo = std::min(lo, path.index_of(i)); hi = std::max(hi, path.index_of(i)); }
    throw InputError("resume index " + std::to_string(K) + " is not in the path (plan points " + std::to_string(lo) +
                     ".." + std::to_string(hi) + ")");
  }
  if (!(o.clearance_mm >= 0) || !(o.retract_speed_mm_s > 0) || !(o.transfer_speed_mm_s > 0) ||
      !(o.approach_speed_mm_s > 0) || !(o.transfer_rotation_rad_s > 0))
    throw InputError("resume: clearance must be >= 0 and speeds > 0");
  const Vec3<double> z = path.tooth_z_B.normalized();
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& X : path.X_BC) top = std::max(top, X.translation().dot(z));
  const double H = top + o.clearance_mm;
  auto lift = [&](const Isometry3<double>& X, const char* which) {
    const Vec3<double> a = X.linear().col(2);
    const double c = a.dot(z);
    if (!(c >= o.min_axis_cos))
      throw InputError(std::string("resume: the ") + which + " bur axis is " +
                       std::to_string(std::acos(std::clamp(c, -1.0, 1.0)) * 180 / std::numbers::pi) +
                       "° from the tooth's +z; moving along it would not clear the tooth");
    Isometry3<double> Y = X;
    Y.translation() += std::max(0.0, (H - X.translation().dot(z)) / c) * a;
    return Y;
  };
  const Isometry3<double> X1 = lift(X_BC_now, "measured");
  const Isometry3<double> X2 = lift(path.X_BC[j], "plan's");
  RobotPath r;
  r.tooth_z_B = z;
  auto push = [&](const Isometry3<double>& X, double dt, std::int64_t idx) {
    if (!r.X_BC.empty() && (X.translation() - r.X_BC.back().translation()).norm() < 1e-9 &&
        Eigen::AngleAxisd(X.linear().transpose() * r.X_BC.back().linear()).angle() < 1e-12 && idx < 0)
      return;
    r.X_BC.push_back(X);
    r.time_s.push_back(r.time_s.empty() ? 0.0 : r.time_s.back() + dt);
    r.plan_index.push_back(idx);
  };
  push(X_BC_now, 0, -1);
  push(X1, (X1.translation() - X_BC_now.translation()).norm() / o.retract_speed_mm_s, -1);
  const double ang = Eigen::AngleAxisd(X1.linear().transpose() * X2.linear()).angle();
  push(X2, std::max((X2.translation() - X1.translation()).norm() / o.transfer_speed_mm_s, ang / o.transfer_rotation_rad_s),
       -1);
  // The approach ends on plan point K itself (its index), then the plan continues.
  const double t_app = (path.X_BC[j].translation() - X2.translation()).norm() / o.approach_speed_mm_s;
  r.X_BC.push_back(path.X_BC[j]);
  r.time_s.push_back(r.time_s.back() + t_app);
  r.plan_index.push_back(path.index_of(j));
  for (std::size_t i = j + 1; i < path.X_BC.size(); ++i) {
    r.X_BC.push_back(path.X_BC[i]);
    r.time_s.push_back(r.time_s.back() + (path.time_s[i] - path.time_s[i - 1]));
    r.plan_index.push_back(path.index_of(i));
  }
  return r;
}

/// Samples the path at t0 + k·dt, k = 0..⌈T/dt⌉ (the last sample is the path's end): positions
/// interpolated linearly in time (so each segment runs at its planned feed), orientations by slerp.
/// Segments of zero duration are jumps in the input and are skipped (their end pose is reached at the
/// same time). `sample_index`, if given, receives each sample's plan index (that of the segment's start
/// point; the last point's for the last sample). InputError on an empty path, mismatched sizes,
/// decreasing times or dt ≤ 0.
inline std::vector<Isometry3<double>> sample_path(const RobotPath& path, double dt,
                                                  std::vector<std::int64_t>* sample_index = nullptr) {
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
  if (sample_index) sample_index->clear();
  std::size_t seg = 0;
  for (std::size_t k = 0; k <= K; ++k) {
    const double t = std::min(t0 + static_cast<double>(k) * dt, path.time_s.back());
    while (seg + 1 < path.time_s.size() && path.time_s[seg + 1] < t) ++seg;
    if (sample_index) {
      // The plan point this sample has reached (the segment's start, or the end point itself).
      const bool at_end = seg + 1 >= path.time_s.size() || (k == K);
      sample_index->push_back(path.index_of(at_end ? path.X_BC.size() - 1 : seg));
    }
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
  std::vector<std::int64_t> plan_index; ///< plan index per sample (−1: approach, retract, transfer)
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
  std::vector<std::int64_t> sample_index;
  const auto samples = sample_path(path, dt, &sample_index);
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
    const bool full = k == 0 || !pose::SeededInverse<R>;
    const auto sols = full ? inverse(robot, X_BF) : decltype(inverse(robot, X_BF)){};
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
    } else if constexpr (pose::SeededInverse<R>) {
      // A numerical model: continue from the previous sample (the continuous solution).
      const auto s = inverse_near(robot, X_BF, path_q.back());
      if (!s.valid) return fail(k, "unreachable (the inverse does not converge next to the previous sample)");
      q = s.q;
      if (!lim.within(q)) return fail(k, "joint limit reached");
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
  out.plan_index.assign(approach.size(), -1);
  out.plan_index.insert(out.plan_index.end(), sample_index.begin(), sample_index.end());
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

/// The joint target at fractional sample τ (0 ≤ τ ≤ size − 1): linear between the 2 ms samples
/// (their step is microradians, so the TCP deviates from the sampled chord by far less than a
/// micrometre). Used to stream at a controller speed scaling below 1: τ advances by the scaling per
/// cycle. τ outside the range is clamped.
inline JointVec interpolate(const PlannedTrajectory& t, double tau) {
  if (t.q.empty()) return JointVec::Zero();
  const double hi = static_cast<double>(t.q.size() - 1);
  tau = std::clamp(tau, 0.0, hi);
  const auto k = static_cast<std::size_t>(std::floor(tau));
  const double u = tau - static_cast<double>(k);
  if (k + 1 >= t.q.size() || u <= 0) return t.q[k];
  return (1 - u) * t.q[k] + u * t.q[k + 1];
}

}  // namespace toothprep::robot
