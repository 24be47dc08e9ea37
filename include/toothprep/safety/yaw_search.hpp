#pragma once
/// \file
/// Free-yaw search: where the path's yaw (the outward rule, pose/yaw_frame.hpp) makes the handpiece
/// collide or come closer than the required clearance, or makes a pose unreachable for the arm, turn
/// the handpiece about the bur axis to the nearest collision-free, reachable yaw, varying smoothly along
/// the path, and report where and by how much the yaw departs from the rule. `fixed_yaw = true` keeps the
/// path's yaw (the baseline the paper's Fig. 10 compares against) and only reports.
///
/// Method: (1) check the whole path at its own yaw (check_path, and reachability if a robot is given);
/// (2) poses where a yaw-dependent solid (neck, body, extras; the bur and head are symmetric about the
/// bur axis, so yaw cannot help them) violates the clearance, or the arm flags the pose (unreachable,
/// joint limit, wrist singularity), form windows, widened by `ramp_mm` of tip travel on both sides;
/// (3) in each window, keyframes every `keyframe_spacing_mm` of tip travel; at each keyframe a grid of
/// yaw offsets g ∈ [−max_yaw, max_yaw] (step `yaw_step_deg`) is tested: feasible if every yaw-dependent
/// solid grown by the clearance does not overlap the scan (FCL) and the arm has an IK solution within
/// the limits outside the wrist margin; (4) dynamic programming over the keyframes minimises
/// Σ w_dev·g² + Σ w_smooth·(Δg/Δs)²·Δs with |Δg| ≤ max_rate·Δs + one grid step between keyframes and
/// g = 0 at window ends inside the path (so the yaw ramps away from and back to the rule); infeasible
/// nodes cost `infeasible_cost` (the search still returns the least-bad path and counts them);
/// (5) offsets are interpolated linearly in tip travel between keyframes and the final path is checked
/// again in full (clearance and reachability), so the report never relies on the grid.
/// Ties break toward the smaller |g|, then toward negative g (deterministic).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <type_traits>
#include <vector>

#include "toothprep/planning/toolpath.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/safety/collision_world.hpp"
#include "toothprep/safety/path_clearance.hpp"

namespace toothprep::safety {

struct YawSearchOptions {
  bool fixed_yaw = false;                 ///< baseline: keep the path's yaw, only check and report
  double clearance_mm = 0.5;              ///< required clearance of the yaw-dependent solids
  double yaw_step_deg = 5.0;              ///< grid step
  double max_yaw_deg = 150.0;             ///< search range ± around the path's yaw
  double keyframe_spacing_mm = 0.5;       ///< tip travel between keyframes
  double ramp_mm = 3.0;                   ///< widen each problem window by this much tip travel per side
  double max_yaw_rate_deg_per_mm = 30.0;  ///< largest yaw change per mm of tip travel
  double deviation_weight = 1.0;          ///< per rad² of offset, per keyframe
  double smoothness_weight = 1.0;         ///< per (rad/mm)² × mm
  double infeasible_cost = 1e6;           ///< per infeasible keyframe node
  PathCheckOptions check{};               ///< for the full checks (its clearance_mm is overridden)
  pose::YawFrameOptions<double> frame{};  ///< outward direction of the path's tooth frame
};

/// The arm for reachability-aware search (optional): flange poses X_BF = X_BS · X_SH · X_HF.
/// R must model pose::RobotModel (checked where it is used).
template <class R>
struct RobotCheck {
  const R* robot = nullptr;
  Isometry3<double> X_BS = Isometry3<double>::Identity();   ///< registration: robot base ← scan
  Isometry3<double> X_HF = Isometry3<double>::Identity();   ///< flange in the handpiece frame
  pose::ReachabilityOptions<double> options{};
};

/// A run of poses whose yaw departs from the path's own yaw.
struct YawDeparture {
  std::size_t first = 0, last = 0;   ///< pose indices, inclusive
  double max_abs_offset_deg = 0;
  std::size_t at = 0;                ///< pose of the largest offset
  double length_mm = 0;              ///< tip travel over the run
};

struct YawPlan {
  std::vector<double> yaw_rad;                 ///< final yaw per pose, relative to the outward default
  std::vector<double> offset_rad;              ///< final yaw − the path's yaw, per pose
  std::vector<YawDeparture> departures;
  std::size_t num_windows = 0, num_keyframes = 0, num_infeasible_keyframes = 0;
  PathClearance baseline;                      ///< at the path's own yaw
  PathClearance clearance;                     ///< at the final yaw (= baseline with fixed_yaw)
  std::optional<pose::ReachabilityReport<double>> baseline_reach, reach;
  /// Poses still in violation at the final yaw (any solid below the clearance or colliding, or flagged
  /// by the arm).
  std::size_t num_problem_poses = 0;
};

/// Poses X_SH of a path with per-pose yaw (relative to the outward default).
inline std::vector<Isometry3<double>> poses_with_yaw(const Toolpath<double>& path, const std::vector<double>& yaw,
                                                     const pose::YawFrameOptions<double>& frame) {
  const Mat3<double> R0 = pose::handpiece_axes<double>(Vec3<double>::UnitZ(), frame.outward_T, frame.tol).R;
  std::vector<Isometry3<double>> X(path.points.size());
  for (std::size_t i = 0; i < X.size(); ++i) {
    Isometry3<double> X_TH = Isometry3<double>::Identity();
    X_TH.linear() = pose::with_yaw(R0, yaw[i]);
    X_TH.translation() = path.points[i].p_T;
    X[i] = path.X_ST * X_TH;
  }
  return X;
}

namespace detail {

struct NoRobot {
  using Scalar = double;
};

template <class R>
std::optional<pose::ReachabilityReport<double>> reach_report(const RobotCheck<R>* rc, const std::vector<Isometry3<double>>& X_SH,
                                                             const std::vector<double>& t) {
  if (!rc || !rc->robot) return std::nullopt;
  std::vector<Isometry3<double>> XF(X_SH.size());
  for (std::size_t i = 0; i < XF.size(); ++i) XF[i] = rc->X_BS * X_SH[i] * rc->X_HF;
  return pose::check_reachability<R>(*rc->robot, XF, t, rc->options);
}

inline bool yaw_dependent_bad(const CollisionWorld& w, const PathClearance& c, std::size_t i, double clearance) {
  for (std::size_t p = 0; p < w.num_parts(); ++p) {
    if (w.solid(p).yaw_invariant) continue;
    const auto& e = c.at(i, p);
    if (e.collision || e.distance_mm < clearance) return true;
  }
  return false;
}

inline bool any_bad(const PathClearance& c, std::size_t i, double clearance) {
  for (std::size_t p = 0; p < c.num_parts; ++p) {
    const auto& e = c.at(i, p);
    if (e.collision || e.distance_mm < clearance) return true;
  }
  return false;
}

constexpr std::uint32_t kReachFlags = pose::pose_unreachable | pose::pose_joint_limit | pose::pose_wrist_singular;

}  // namespace detail

/// Plans the yaw along `path` (its points' yaw_T give the starting yaw; zero = outward) against the
/// world's obstacles, optionally for an arm. See the file comment for the method.
template <class R = detail::NoRobot>
YawPlan plan_yaw(const CollisionWorld& world, const Toolpath<double>& path, const YawSearchOptions& opt = {},
                 const RobotCheck<R>* robot = nullptr) {
  YawPlan plan;
  const std::size_t n = path.points.size();
  const std::vector<double> yaw0 = pose::yaw_angles(path, opt.frame);
  PathCheckOptions copt = opt.check;
  copt.clearance_mm = opt.clearance_mm;
  std::vector<double> t(n), s(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = path.points[i].time_s;
    if (i) s[i] = s[i - 1] + (path.points[i].p_T - path.points[i - 1].p_T).norm();
  }
  const auto X0 = poses_with_yaw(path, yaw0, opt.frame);
  plan.baseline = check_path(world, X0, copt);
  if constexpr (!std::is_same_v<R, detail::NoRobot>) plan.baseline_reach = detail::reach_report(robot, X0, t);
  plan.yaw_rad = yaw0;
  plan.offset_rad.assign(n, 0.0);
  auto count_problems = [&](const PathClearance& c, const std::optional<pose::ReachabilityReport<double>>& r) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i)
      k += (detail::any_bad(c, i, opt.clearance_mm) || (r && (r->poses[i].flags & detail::kReachFlags))) ? 1 : 0;
    return k;
  };
  if (opt.fixed_yaw || n == 0) {
    plan.clearance = plan.baseline;
    plan.reach = plan.baseline_reach;
    plan.num_problem_poses = count_problems(plan.clearance, plan.reach);
    return plan;
  }
  // (2) problem poses and windows.
  std::vector<char> bad(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    bad[i] = detail::yaw_dependent_bad(world, plan.baseline, i, opt.clearance_mm);
    if (plan.baseline_reach && (plan.baseline_reach->poses[i].flags & detail::kReachFlags)) bad[i] = 1;
  }
  std::vector<std::pair<std::size_t, std::size_t>> windows;
  for (std::size_t i = 0; i < n;) {
    if (!bad[i]) { ++i; continue; }
    std::size_t j = i;
    while (j + 1 < n && bad[j + 1]) ++j;
    std::size_t a = i, b = j;
    while (a > 0 && s[i] - s[a - 1] <= opt.ramp_mm) --a;
    while (b + 1 < n && s[b + 1] - s[j] <= opt.ramp_mm) ++b;
    if (!windows.empty() && a <= windows.back().second + 1) windows.back().second = std::max(windows.back().second, b);
    else windows.emplace_back(a, b);
    i = j + 1;
  }
  plan.num_windows = windows.size();
  // Yaw grid, ordered by |g| then sign (for deterministic ties).
  const double step = opt.yaw_step_deg * std::numbers::pi / 180.0;
  const int half = std::max(0, static_cast<int>(std::floor(opt.max_yaw_deg / opt.yaw_step_deg + 1e-9)));
  std::vector<double> grid;
  for (int k = -half; k <= half; ++k) grid.push_back(k * step);
  const std::size_t G = grid.size();
  const std::size_t g_zero = static_cast<std::size_t>(half);
  std::vector<std::size_t> dep_parts;
  for (std::size_t p = 0; p < world.num_parts(); ++p)
    if (!world.solid(p).yaw_invariant && (copt.check_part.empty() || copt.check_part[p])) dep_parts.push_back(p);
  const Mat3<double> R0 = pose::handpiece_axes<double>(Vec3<double>::UnitZ(), opt.frame.outward_T, opt.frame.tol).R;
  auto pose_at = [&](std::size_t i, double yaw) {
    Isometry3<double> X_TH = Isometry3<double>::Identity();
    X_TH.linear() = pose::with_yaw(R0, yaw);
    X_TH.translation() = path.points[i].p_T;
    return Isometry3<double>(path.X_ST * X_TH);
  };
  const double max_rate = opt.max_yaw_rate_deg_per_mm * std::numbers::pi / 180.0;
  for (const auto& [a, b] : windows) {
    // (3) keyframes.
    std::vector<std::size_t> keys{a};
    for (std::size_t i = a + 1; i < b; ++i)
      if (s[i] - s[keys.back()] >= opt.keyframe_spacing_mm) keys.push_back(i);
    if (b != keys.back()) keys.push_back(b);
    const std::size_t K = keys.size();
    plan.num_keyframes += K;
    std::vector<double> node(K * G, 0.0);
    std::vector<char> feasible(K * G, 1);
    for (std::size_t k = 0; k < K; ++k) {
      const std::size_t i = keys[k];
      const bool pinned = (k == 0 && a > 0) || (k + 1 == K && b + 1 < n);
      for (std::size_t g = 0; g < G; ++g) {
        double& c = node[k * G + g];
        if (pinned && g != g_zero) { c = std::numeric_limits<double>::infinity(); continue; }
        const Isometry3<double> X = pose_at(i, yaw0[i] + grid[g]);
        bool ok = true;
        for (std::size_t p : dep_parts)
          if (world.collides_grown(p, X, opt.clearance_mm)) { ok = false; break; }
        if constexpr (!std::is_same_v<R, detail::NoRobot>) {
          if (ok && robot && robot->robot)
            ok = pose::reachable_near<R>(*robot->robot, robot->X_BS * X * robot->X_HF, std::nullopt, robot->options,
                                         std::numeric_limits<double>::infinity())
                     .has_value();
        }
        feasible[k * G + g] = ok;
        c = opt.deviation_weight * grid[g] * grid[g] + (ok ? 0.0 : opt.infeasible_cost);
      }
    }
    // (4) DP.
    std::vector<double> cost(K * G, std::numeric_limits<double>::infinity());
    std::vector<int> from(K * G, -1);
    for (std::size_t g = 0; g < G; ++g) cost[g] = node[g];
    for (std::size_t k = 1; k < K; ++k) {
      const double ds = std::max(s[keys[k]] - s[keys[k - 1]], 1e-9);
      const double lim = max_rate * ds + step * (1 + 1e-9);
      for (std::size_t g = 0; g < G; ++g) {
        if (!std::isfinite(node[k * G + g])) continue;
        double best = std::numeric_limits<double>::infinity();
        int arg = -1;
        for (std::size_t h = 0; h < G; ++h) {
          const double prev = cost[(k - 1) * G + h];
          if (!std::isfinite(prev)) continue;
          const double dg = grid[g] - grid[h];
          if (std::abs(dg) > lim) continue;
          const double c = prev + opt.smoothness_weight * dg * dg / ds;
          if (c < best) { best = c; arg = static_cast<int>(h); }
        }
        if (arg >= 0) { cost[k * G + g] = best + node[k * G + g]; from[k * G + g] = arg; }
      }
    }
    std::size_t gbest = g_zero;
    double cbest = std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < G; ++g) {
      const double c = cost[(K - 1) * G + g];
      const double ag = std::abs(grid[g]), abest = std::abs(grid[gbest]);
      if (c < cbest || (c == cbest && (ag < abest || (ag == abest && grid[g] < grid[gbest])))) { cbest = c; gbest = g; }
    }
    std::vector<std::size_t> choice(K, g_zero);
    if (std::isfinite(cbest)) {
      std::size_t g = gbest;
      for (std::size_t k = K; k-- > 0;) {
        choice[k] = g;
        if (k > 0) g = static_cast<std::size_t>(from[k * G + g]);
      }
    }
    for (std::size_t k = 0; k < K; ++k) plan.num_infeasible_keyframes += feasible[k * G + choice[k]] ? 0 : 1;
    // (5) interpolate offsets in tip travel.
    for (std::size_t k = 0; k + 1 < K; ++k) {
      const std::size_t i0 = keys[k], i1 = keys[k + 1];
      const double g0 = grid[choice[k]], g1 = grid[choice[k + 1]];
      const double L = s[i1] - s[i0];
      for (std::size_t i = i0; i <= i1; ++i) {
        const double u = L > 0 ? (s[i] - s[i0]) / L : double(i - i0) / double(std::max<std::size_t>(1, i1 - i0));
        plan.offset_rad[i] = g0 + u * (g1 - g0);
      }
    }
    if (K == 1) plan.offset_rad[keys[0]] = grid[choice[0]];
  }
  for (std::size_t i = 0; i < n; ++i) plan.yaw_rad[i] = yaw0[i] + plan.offset_rad[i];
  const auto X1 = poses_with_yaw(path, plan.yaw_rad, opt.frame);
  plan.clearance = check_path(world, X1, copt);
  if constexpr (!std::is_same_v<R, detail::NoRobot>) plan.reach = detail::reach_report(robot, X1, t);
  plan.num_problem_poses = count_problems(plan.clearance, plan.reach);
  // Departures.
  for (std::size_t i = 0; i < n;) {
    if (std::abs(plan.offset_rad[i]) <= 1e-12) { ++i; continue; }
    YawDeparture d{i, i, 0, i, 0};
    std::size_t j = i;
    while (j < n && std::abs(plan.offset_rad[j]) > 1e-12) {
      const double deg = std::abs(plan.offset_rad[j]) * 180.0 / std::numbers::pi;
      if (deg > d.max_abs_offset_deg) { d.max_abs_offset_deg = deg; d.at = j; }
      ++j;
    }
    d.last = j - 1;
    d.length_mm = s[d.last] - s[d.first];
    plan.departures.push_back(d);
    i = j;
  }
  return plan;
}

}  // namespace toothprep::safety
