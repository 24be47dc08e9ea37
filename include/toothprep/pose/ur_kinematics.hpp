#pragma once
/// \file
/// Analytic forward and inverse kinematics of Universal Robots arms (UR3e built in), all 8 branches.
///
/// Convention: standard Denavit–Hartenberg as UR publishes it, A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(α_i),
/// with α = (π/2, 0, 0, π/2, −π/2, 0) and zero joint offsets. X_BF = A_1 ⋯ A_6 is the flange (tool0,
/// "TCP with zero offset" on the teach pendant) in the robot base frame B (UR's "base", the frame the
/// controller reports actual_TCP_pose in when the TCP offset is zero). Lengths are stored and returned
/// in millimetres; the RTDE boundary converts with `mm_to_m`.
///
/// Inverse: closed form after Hawkins, "Analytic inverse kinematics for the Universal Robots UR-5/UR-10
/// arms" (2013), re-derived for this file:
/// - wrist centre p_5 = p_F − d6 z_F; q1 from p_5x sin q1 − p_5y cos q1 = d4 (two roots, `shoulder`);
/// - q5 = ±acos((p_Fx sin q1 − p_Fy cos q1 − d4)/d6) (`wrist`);
/// - q6 from the third row of R_1F = R_01ᵀ R_BF: (s5 c6, −s5 s6, c5);
/// - q2, q3, q4 from the planar 3R chain left in T_14 (`elbow` = sign of q3).
/// Degenerate cases: |sin q5| < `wrist_singular_sin` → q6 is not determined; q6 = `q6_reference` is
/// returned and the branch is flagged `wrist_singular` (still valid: FK reproduces the pose).
/// Wrist centre on the base axis (r < d4 within slack) is unreachable for UR geometry (|d4| > 0), so the
/// shoulder singularity cannot occur with d4 ≠ 0; r = |d4| exactly gives a double root (both branches equal).
/// acos/asin arguments beyond ±1 by less than `reach_slack` are clamped (touching the workspace
/// boundary counts as reachable); beyond that the branch is `out_of_reach`.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string_view>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/pose/robot_model.hpp"

namespace toothprep::pose {

/// A UR-type arm (UR3/5/10/16/20/30, e- and CB-series share the structure), DH lengths in mm.
template <class S>
struct UrModel {
  using Scalar = S;
  S d1_mm = 0, a2_mm = 0, a3_mm = 0, d4_mm = 0, d5_mm = 0, d6_mm = 0;
  JointLimits<S> limits;
  std::string_view name = "UR";
};

/// The UR3e: DH from UR's published table (m): d1 0.15185, a2 −0.24355, a3 −0.2132, d4 0.13105,
/// d5 0.08535, d6 0.0921. Limits (UR3e manual via UR's ROS 2 description): every joint ±2π (wrist 3
/// also ±2π on the e-series controller, although the hardware turns further), speeds base/shoulder/elbow
/// π rad/s (180°/s), wrists 2π rad/s (360°/s). Joint accelerations are not published by UR; the default
/// 800°/s² ≈ 13.96 rad/s² is the largest joint acceleration the teach pendant's move dialogs accept and
/// is an assumption for planning checks — override `limits.max_acceleration` for your installation.
template <class S = double>
UrModel<S> ur3e() {
  UrModel<S> m;
  m.d1_mm = S(151.85);
  m.a2_mm = S(-243.55);
  m.a3_mm = S(-213.2);
  m.d4_mm = S(131.05);
  m.d5_mm = S(85.35);
  m.d6_mm = S(92.1);
  const S pi = std::numbers::pi_v<S>;
  m.limits.lower = JointVector<S>::Constant(-2 * pi);
  m.limits.upper = JointVector<S>::Constant(2 * pi);
  m.limits.max_speed << pi, pi, pi, 2 * pi, 2 * pi, 2 * pi;
  m.limits.max_acceleration = JointVector<S>::Constant(S(800) * pi / S(180));
  m.name = "UR3e";
  return m;
}

template <class S>
JointLimits<S> joint_limits(const UrModel<S>& m) { return m.limits; }

template <class S>
std::string_view model_name(const UrModel<S>& m) { return m.name; }

/// Tuning of the inverse. Defaults suit double; `for_scalar<float>()` widens them.
template <class S>
struct UrIkOptions {
  S wrist_singular_sin = S(1e-10);   ///< |sin q5| below this: wrist singular
  S reach_slack = S(1e-10);          ///< acos/asin argument overshoot clamped to ±1
  S q6_reference = 0;                ///< q6 returned at a wrist singularity, rad

  static constexpr UrIkOptions for_scalar() {
    if constexpr (std::numeric_limits<S>::digits < 30) return UrIkOptions{S(1e-5), S(1e-5), S(0)};
    else return UrIkOptions{};
  }
};

namespace detail {

/// One DH link transform Rz(q) Tz(d) Tx(a) Rx(alpha), given cos/sin of alpha.
template <class S>
Isometry3<S> dh_link(S q, S d, S a, S ca, S sa) {
  const S c = std::cos(q), s = std::sin(q);
  Isometry3<S> T = Isometry3<S>::Identity();
  auto& M = T.matrix();
  M(0, 0) = c; M(0, 1) = -s * ca; M(0, 2) = s * sa;  M(0, 3) = a * c;
  M(1, 0) = s; M(1, 1) = c * ca;  M(1, 2) = -c * sa; M(1, 3) = a * s;
  M(2, 0) = 0; M(2, 1) = sa;      M(2, 2) = ca;      M(2, 3) = d;
  return T;
}

template <class S>
S clamp_unit(S x, S slack, bool& ok) {
  if (!(std::abs(x) <= S(1) + slack)) { ok = false; return x; }
  return std::clamp(x, S(-1), S(1));
}

}  // namespace detail

/// The six link frames' poses A_1, A_1A_2, …, A_1⋯A_6 in the base (mm), for drawing and for the
/// arm's own collision model.
template <class S>
std::array<Isometry3<S>, 6> link_frames(const UrModel<S>& m, const JointVector<S>& q) {
  const S d[6] = {m.d1_mm, 0, 0, m.d4_mm, m.d5_mm, m.d6_mm};
  const S a[6] = {0, m.a2_mm, m.a3_mm, 0, 0, 0};
  const S ca[6] = {0, 1, 1, 0, 0, 1};
  const S sa[6] = {1, 0, 0, 1, -1, 0};
  std::array<Isometry3<S>, 6> out;
  Isometry3<S> T = Isometry3<S>::Identity();
  for (int i = 0; i < 6; ++i) {
    T = T * detail::dh_link(q[i], d[i], a[i], ca[i], sa[i]);
    out[static_cast<std::size_t>(i)] = T;
  }
  return out;
}

/// Forward kinematics: X_BF, the flange in the base, mm. Joint values may be any reals.
template <class S>
Isometry3<S> forward(const UrModel<S>& m, const JointVector<S>& q) {
  return link_frames(m, q)[5];
}

/// All 8 analytic inverse solutions for the flange pose X_BF (mm), in branch id order
/// (`IkBranch::from_id(i)`); joint values in (−π, π]. Unreachable branches have `valid == false` and
/// status `out_of_reach`. Never throws; NaN input yields eight invalid branches.
template <class S>
IkSolutions<S> inverse(const UrModel<S>& m, const Isometry3<S>& X_BF,
                       const UrIkOptions<S>& opt = UrIkOptions<S>::for_scalar()) {
  IkSolutions<S> out;
  for (int i = 0; i < 8; ++i) out[static_cast<std::size_t>(i)].branch = IkBranch::from_id(i);
  const Mat3<S> R = X_BF.linear();
  const Vec3<S> p = X_BF.translation();
  if (!R.allFinite() || !p.allFinite()) return out;
  const Vec3<S> p5 = p - m.d6_mm * R.col(2);
  const S r = std::hypot(p5.x(), p5.y());
  const S psi = std::atan2(p5.y(), p5.x());
  bool ok1 = r > 0;
  const S as = ok1 ? detail::clamp_unit(m.d4_mm / r, opt.reach_slack, ok1) : S(0);
  if (!ok1) return out;
  const S phi = std::asin(as);
  const S pi = std::numbers::pi_v<S>;

  for (int si = 0; si < 2; ++si) {
    const S q1 = wrap_to_pi(si == 0 ? psi + phi : psi + pi - phi);
    const S s1 = std::sin(q1), c1 = std::cos(q1);
    bool ok5 = true;
    const S c5 = detail::clamp_unit((p.x() * s1 - p.y() * c1 - m.d4_mm) / m.d6_mm, opt.reach_slack, ok5);
    if (!ok5) continue;
    const S q5abs = std::acos(c5);
    // R_1F = R_01^T R_BF; R_01 = Rz(q1) Rx(pi/2), so with the base z up its third row is (s1,-c1,0)·R.
    const Vec3<S> z1(s1, -c1, S(0));
    const Vec3<S> row2 = R.transpose() * z1;   // (s5 c6, -s5 s6, c5)
    for (int wi = 0; wi < 2; ++wi) {
      const S q5 = wi == 0 ? q5abs : -q5abs;
      const S s5 = std::sin(q5);
      IkStatus status = IkStatus::ok;
      S q6;
      if (std::abs(s5) < opt.wrist_singular_sin) {
        status = IkStatus::wrist_singular;
        q6 = opt.q6_reference;
      } else {
        q6 = std::atan2(-row2.y() / s5, row2.x() / s5);
      }
      // T_14 = A1^-1 X_BF (A5 A6)^-1
      const Isometry3<S> A1 = detail::dh_link(q1, m.d1_mm, S(0), S(0), S(1));
      const Isometry3<S> A5 = detail::dh_link(q5, m.d5_mm, S(0), S(0), S(-1));
      const Isometry3<S> A6 = detail::dh_link(q6, m.d6_mm, S(0), S(1), S(0));
      const Isometry3<S> T14 = A1.inverse(Eigen::Isometry) * X_BF * (A5 * A6).inverse(Eigen::Isometry);
      const S px = T14.translation().x(), py = T14.translation().y();
      const S q234 = std::atan2(T14.linear()(1, 0), T14.linear()(0, 0));
      bool ok3 = true;
      const S c3 = detail::clamp_unit(
          (px * px + py * py - m.a2_mm * m.a2_mm - m.a3_mm * m.a3_mm) / (2 * m.a2_mm * m.a3_mm), opt.reach_slack,
          ok3);
      if (!ok3) continue;
      const S q3abs = std::acos(c3);
      for (int ei = 0; ei < 2; ++ei) {
        const S q3 = ei == 0 ? q3abs : -q3abs;
        const S q2 = std::atan2(py, px) - std::atan2(m.a3_mm * std::sin(q3), m.a2_mm + m.a3_mm * std::cos(q3));
        const S q4 = q234 - q2 - q3;
        const int id = (si ? 4 : 0) + (wi ? 2 : 0) + (ei ? 1 : 0);
        auto& sol = out[static_cast<std::size_t>(id)];
        sol.q << q1, wrap_to_pi(q2), q3, wrap_to_pi(q4), q5, wrap_to_pi(q6);
        sol.status = status;
        sol.valid = true;
      }
    }
  }
  return out;
}

/// Which branch a configuration q lies on (the inverse of the tagging in `inverse`): shoulder from
/// the q1 root, wrist from the sign of sin q5, elbow from the sign of sin q3.
template <class S>
IkBranch branch_of(const UrModel<S>& m, const JointVector<S>& q) {
  const Isometry3<S> X = forward(m, q);
  const Vec3<S> p5 = X.translation() - m.d6_mm * X.linear().col(2);
  const S psi = std::atan2(p5.y(), p5.x());
  // q1 - psi = asin(d4/r) (shoulder +) or pi - asin(d4/r) (shoulder -): cos(q1 - psi) > 0 for the first.
  IkBranch b;
  b.shoulder = std::cos(q[0] - psi) >= 0 ? 1 : -1;
  b.wrist = std::sin(q[4]) >= 0 ? 1 : -1;
  b.elbow = std::sin(q[2]) >= 0 ? 1 : -1;
  return b;
}

static_assert(RobotModel<UrModel<double>>);
static_assert(RobotModel<UrModel<float>>);

}  // namespace toothprep::pose
