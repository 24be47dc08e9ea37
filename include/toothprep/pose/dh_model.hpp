#pragma once
/// \file
/// A generic six-revolute arm from a standard Denavit–Hartenberg table, with a numerical inverse
/// (damped least squares), behind `RobotModel`. It covers a UR arm with its factory calibration (the
/// per-joint DH values the controller reports, pose/ur_calibration.hpp), an arm read from a DH file
/// (`read_dh_file`), and any other 6R arm.
///
/// Convention: A_i = Rz(q_i + θ_i) Tz(d_i) Tx(a_i) Rx(α_i) — UR's convention (pose/ur_kinematics.hpp)
/// plus a joint zero offset θ_i. X_BF = A_1 ⋯ A_6 is the flange in the base. Millimetres, radians.
///
/// Inverse (`inverse`): damped least squares on the 6-vector error [p* − p; L·rot(R* Rᵀ)] (L =
/// `length_scale_mm` weighs rotation against position), step Δq = Jᵀ(JJᵀ + λ²I)⁻¹e with the geometric
/// Jacobian, each step clamped to `max_step_rad`, λ adapted Levenberg–Marquardt style; it stops when
/// the error is below the tolerances or stops improving. Seeds:
/// - `seed` set (a UR-type arm whose 8 analytic branches approximate this one: the nominal arm of a
///   calibrated UR, or the UR-type approximation `read_dh_file` derives): branch i is refined from the
///   seed's branch i, so solution i keeps `IkBranch::from_id(i)` and the UR branch semantics.
///   Solutions 8..15 stay invalid.
///   Near the seed arm's workspace boundary the seed is clamped onto it (the true arm may reach a
///   little further than its approximation).
/// - no seed (an arm without UR structure): a fixed, deterministic multistart of 64 seeds
///   (q1 ∈ {0, ±π/2, π}, q2 ∈ {±π/4, ±3π/4}, q3 ∈ {±π/2}, q5 ∈ {±π/2}, q4 = q6 = 0), then the wrist
///   flip (q4 + π, −q5, q6 + π) of every solution found; the distinct converged solutions (mod 2π,
///   1e-6 rad) are returned sorted lexicographically, up to 16. Not exhaustive for every 6R arm.
/// A solution is valid when the final error is below the acceptance tolerances; a branch that does not
/// converge (a pose out of reach of that branch, a seed on the wrong side of a singularity) is invalid.
/// `inverse_near(m, X, q_ref)` refines from q_ref alone (continuation along a path: one solve, the
/// solution continuous with q_ref) and falls back to the full inverse if that does not converge.
///
/// Degenerate cases: at a wrist singularity the damping keeps the step bounded and the solver returns
/// one of the equivalent configurations (status `wrist_singular` when |sin q5| < `wrist_singular_sin`);
/// NaN or infinite input gives invalid solutions; never throws (except the file reader).

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Cholesky>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/pose/robot_model.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/ur_models.hpp"

namespace toothprep::pose {

/// One row of a standard DH table.
template <class S>
struct DhJoint {
  S a_mm = 0;        ///< link length along x_i
  S d_mm = 0;        ///< link offset along z_{i−1}
  S alpha_rad = 0;   ///< link twist about x_i
  S theta_rad = 0;   ///< joint zero offset: the rotation about z_{i−1} is q_i + θ_i
  friend bool operator==(const DhJoint&, const DhJoint&) = default;
};

/// Tuning of the numerical inverse. Defaults suit double.
template <class S>
struct DhIkOptions {
  S length_scale_mm = S(100);             ///< L: 1 rad of orientation error weighs as L mm
  S damping_mm = S(1e-3);                 ///< λ (in the scaled units, mm)
  S max_step_rad = S(0.5);                ///< largest joint change per iteration
  int max_iterations = 60;
  S tolerance_mm = S(1e-11);              ///< stop once the position error is below this …
  S tolerance_rad = S(1e-13);             ///< … and the rotation error below this
  S accept_mm = S(1e-7);                  ///< a solution is valid if its final errors are below these
  S accept_rad = S(1e-9);
  S wrist_singular_sin = S(1e-6);         ///< |sin q5| below this: status wrist_singular

  static constexpr DhIkOptions for_scalar() {
    if constexpr (std::numeric_limits<S>::digits < 30) {
      DhIkOptions o;
      o.tolerance_mm = S(1e-4);
      o.tolerance_rad = S(1e-6);
      o.accept_mm = S(2e-3);
      o.accept_rad = S(2e-5);
      o.wrist_singular_sin = S(1e-3);
      return o;
    } else {
      return DhIkOptions{};
    }
  }
};

/// A six-revolute arm from a standard DH table (see the file comment).
template <class S>
struct DhModel {
  using Scalar = S;
  std::array<DhJoint<S>, 6> joints{};
  JointLimits<S> limits;
  std::string name = "DH arm";
  /// A UR-type arm whose 8 analytic branches seed the inverse (none: deterministic multistart).
  std::optional<UrModel<S>> seed;
  DhIkOptions<S> ik = DhIkOptions<S>::for_scalar();
};

/// The DH table of a UR-type arm (exact: forward kinematics agree to rounding), seeded by itself.
template <class S>
DhModel<S> dh_model_of(const UrModel<S>& ur) {
  DhModel<S> m;
  const S h = std::numbers::pi_v<S> / 2;
  m.joints = {DhJoint<S>{0, ur.d1_mm, h, 0}, DhJoint<S>{ur.a2_mm, 0, 0, 0}, DhJoint<S>{ur.a3_mm, 0, 0, 0},
              DhJoint<S>{0, ur.d4_mm, h, 0}, DhJoint<S>{0, ur.d5_mm, -h, 0}, DhJoint<S>{0, ur.d6_mm, 0, 0}};
  m.limits = ur.limits;
  m.name = std::string(ur.name);
  m.seed = ur;
  return m;
}

template <class S>
JointLimits<S> joint_limits(const DhModel<S>& m) { return m.limits; }

template <class S>
std::string_view model_name(const DhModel<S>& m) { return m.name; }

/// The link frames A_1, A_1A_2, …, A_1⋯A_6 in the base (mm).
template <class S>
std::array<Isometry3<S>, 6> link_frames(const DhModel<S>& m, const JointVector<S>& q) {
  std::array<Isometry3<S>, 6> out;
  Isometry3<S> T = Isometry3<S>::Identity();
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& j = m.joints[i];
    T = T * detail::dh_link(q[static_cast<int>(i)] + j.theta_rad, j.d_mm, j.a_mm, std::cos(j.alpha_rad),
                            std::sin(j.alpha_rad));
    out[i] = T;
  }
  return out;
}

/// Forward kinematics: X_BF, mm.
template <class S>
Isometry3<S> forward(const DhModel<S>& m, const JointVector<S>& q) {
  return link_frames(m, q)[5];
}

/// The geometric Jacobian of the flange in the base: rows 0..2 linear velocity (mm/rad), rows 3..5
/// angular velocity (rad/rad), column i for joint i.
template <class S>
Eigen::Matrix<S, 6, 6> jacobian(const DhModel<S>& m, const JointVector<S>& q) {
  const auto L = link_frames(m, q);
  const Vec3<S> p_e = L[5].translation();
  Eigen::Matrix<S, 6, 6> J;
  for (int i = 0; i < 6; ++i) {
    const Vec3<S> z = i == 0 ? Vec3<S>::UnitZ() : Vec3<S>(L[static_cast<std::size_t>(i - 1)].linear().col(2));
    const Vec3<S> o = i == 0 ? Vec3<S>::Zero() : Vec3<S>(L[static_cast<std::size_t>(i - 1)].translation());
    J.template block<3, 1>(0, i) = z.cross(p_e - o);
    J.template block<3, 1>(3, i) = z;
  }
  return J;
}

namespace detail {

/// Rotation vector of R (angle·axis), accurate near the identity.
template <class S>
Vec3<S> rotation_vector(const Mat3<S>& R) {
  const Eigen::Quaternion<S> qt(R);
  const Vec3<S> v = qt.vec();
  const S n = v.norm();
  if (!(n > 0)) return Vec3<S>::Zero();
  S ang = 2 * std::atan2(n, std::abs(qt.w()));
  if (qt.w() < 0) return -(ang / n) * v;
  return (ang / n) * v;
}

template <class S>
struct DlsResult {
  JointVector<S> q = JointVector<S>::Zero();
  S err_mm = std::numeric_limits<S>::infinity();
  S err_rad = std::numeric_limits<S>::infinity();
  int iterations = 0;
};

/// Damped least squares from q0 toward X_BF* (see the file comment), with Levenberg–Marquardt
/// control of the damping: a step that does not lower the error is undone and retried with 10× the
/// damping; an accepted one divides it by 10 (down to `damping_mm`). The error therefore never grows,
/// a far seed still converges, and a seed without a solution stops once the damping exceeds 10⁶ mm
/// (the step has shrunk to nothing) or the error has not halved over 4 iterations.
template <class S>
DlsResult<S> dls_solve(const DhModel<S>& m, const Isometry3<S>& X_target, JointVector<S> q) {
  const auto& o = m.ik;
  S ca[6], sa[6];
  for (std::size_t i = 0; i < 6; ++i) {
    ca[i] = std::cos(m.joints[i].alpha_rad);
    sa[i] = std::sin(m.joints[i].alpha_rad);
  }
  auto frames = [&](const JointVector<S>& qq) {
    std::array<Isometry3<S>, 6> L;
    Isometry3<S> T = Isometry3<S>::Identity();
    for (std::size_t i = 0; i < 6; ++i) {
      const auto& j = m.joints[i];
      T = T * dh_link(qq[static_cast<int>(i)] + j.theta_rad, j.d_mm, j.a_mm, ca[i], sa[i]);
      L[i] = T;
    }
    return L;
  };
  const Vec3<S> p_t = X_target.translation();
  const Mat3<S> R_t = X_target.linear();
  DlsResult<S> best;
  S best_cost = std::numeric_limits<S>::infinity();
  S lambda = o.damping_mm;
  S checkpoint = std::numeric_limits<S>::infinity();
  Eigen::Matrix<S, 6, 6> J;
  Eigen::Matrix<S, 6, 1> e;
  for (int it = 0; it <= o.max_iterations; ++it) {
    // Every 4 iterations: a solve that has not at least halved its error is not converging (a
    // converging one gains orders of magnitude); give up rather than wander.
    if (it > 0 && it % 4 == 0) {
      if (best_cost > S(0.5) * checkpoint) break;
      checkpoint = best_cost;
    }
    const auto Lk = frames(q);
    const Vec3<S> p = Lk[5].translation();
    const Vec3<S> e_p = p_t - p;
    const Vec3<S> e_r = rotation_vector<S>(R_t * Lk[5].linear().transpose());
    const S ep = e_p.norm(), er = e_r.norm();
    const S cost = ep + o.length_scale_mm * er;
    if (std::isfinite(cost) && cost < best_cost) {
      best_cost = cost;
      best.q = q;
      best.err_mm = ep;
      best.err_rad = er;
      best.iterations = it;
      lambda = std::max(o.damping_mm, lambda / S(10));
      if (ep <= o.tolerance_mm && er <= o.tolerance_rad) break;
      for (int i = 0; i < 6; ++i) {
        const Vec3<S> z = i == 0 ? Vec3<S>::UnitZ() : Vec3<S>(Lk[static_cast<std::size_t>(i - 1)].linear().col(2));
        const Vec3<S> org = i == 0 ? Vec3<S>::Zero() : Vec3<S>(Lk[static_cast<std::size_t>(i - 1)].translation());
        J.template block<3, 1>(0, i) = z.cross(p - org);
        J.template block<3, 1>(3, i) = o.length_scale_mm * z;
      }
      e << e_p, o.length_scale_mm * e_r;
    } else {
      // Not better (or at rounding level): back to the best point with more damping.
      if (best_cost < S(1e3) * o.tolerance_mm && best.err_rad < S(1e3) * o.tolerance_rad) break;
      lambda *= S(10);
      if (lambda > S(1e6)) break;
    }
    if (it == o.max_iterations || !std::isfinite(best_cost)) break;
    Eigen::Matrix<S, 6, 6> A = J * J.transpose();
    A.diagonal().array() += lambda * lambda;
    const Eigen::Matrix<S, 6, 1> y = A.ldlt().solve(e);
    JointVector<S> dq = J.transpose() * y;
    const S mx = dq.cwiseAbs().maxCoeff();
    if (!std::isfinite(mx)) break;
    if (mx > o.max_step_rad) dq *= o.max_step_rad / mx;
    q = best.q + dq;
  }
  return best;
}

template <class S>
bool same_configuration(const JointVector<S>& a, const JointVector<S>& b, S tol) {
  for (int j = 0; j < 6; ++j)
    if (std::abs(wrap_to_pi(a[j] - b[j])) > tol) return false;
  return true;
}

template <class S>
IkSolution<S> to_solution(const DhModel<S>& m, const DlsResult<S>& r, IkBranch b, bool wrap) {
  IkSolution<S> s;
  s.branch = b;
  s.valid = r.err_mm <= m.ik.accept_mm && r.err_rad <= m.ik.accept_rad;
  s.q = r.q;
  if (wrap)
    for (int j = 0; j < 6; ++j) s.q[j] = wrap_to_pi(s.q[j]);
  s.status = !s.valid ? IkStatus::out_of_reach
                      : (std::abs(std::sin(s.q[4])) < m.ik.wrist_singular_sin ? IkStatus::wrist_singular : IkStatus::ok);
  return s;
}

}  // namespace detail

/// All inverse solutions for the flange pose X_BF (mm): with a seed, solution i refines the seed's
/// branch i (joint values in (−π, π]); without, the multistart's distinct solutions. Never throws.
template <class S>
IkSolutions<S, 16> inverse(const DhModel<S>& m, const Isometry3<S>& X_BF) {
  IkSolutions<S, 16> out;
  for (std::size_t i = 0; i < 16; ++i) out[i].branch = IkBranch::from_id(static_cast<int>(i % 8));
  if (!X_BF.matrix().allFinite()) return out;
  if (m.seed) {
    // Seeds: the seed arm's analytic branches; near its workspace boundary (where the true arm may
    // still reach) the analytic arguments are clamped onto the boundary (`near`) instead of giving up.
    const auto seeds = inverse(*m.seed, X_BF);
    UrIkOptions<S> so = UrIkOptions<S>::for_scalar();
    so.reach_slack = S(0.05);
    const auto near = inverse(*m.seed, X_BF, so);
    std::optional<IkSolutions<S>> far;
    const S pi = std::numbers::pi_v<S>;
    const S a2 = m.seed->a2_mm, a3 = m.seed->a3_mm;
    auto side_ok = [&](const JointVector<S>& q, IkBranch b) {
      return std::sin(q[2]) * S(b.elbow) >= 0 && std::sin(q[4]) * S(b.wrist) >= 0 &&
             branch_of(*m.seed, q).shoulder == b.shoulder;
    };
    // Moves a configuration onto branch `to`'s side: the elbow mirrored about the shoulder–wrist line
    // (q3 → −q3, q2 → q2 + 2φ, q2 + q3 + q4 kept), the wrist flipped (q4 + π, −q5, q6 + π); then q3
    // and q5 bent slightly off 0 and π toward `to` (a seed on a boundary starts on its own side).
    auto onto = [&](JointVector<S> q, IkBranch to) {
      if (std::sin(q[2]) * S(to.elbow) < 0) {
        const S phi = std::atan2(a3 * std::sin(q[2]), a2 + a3 * std::cos(q[2]));
        q[1] += 2 * phi;
        q[3] += 2 * q[2] - 2 * phi;
        q[2] = -q[2];
      }
      if (std::sin(q[4]) * S(to.wrist) < 0) {
        q[3] += pi;
        q[4] = -q[4];
        q[5] += pi;
      }
      for (int j : {2, 4}) {
        const S sgn = S(j == 2 ? to.elbow : to.wrist);
        const S w = wrap_to_pi(q[j]);
        if (std::abs(w) < S(0.05)) q[j] = S(0.05) * sgn;
        else if (std::abs(w) > pi - S(0.05)) q[j] = (pi - S(0.05)) * sgn;
      }
      return q;
    };
    auto converged = [&](const detail::DlsResult<S>& r) { return r.err_mm <= m.ik.accept_mm && r.err_rad <= m.ik.accept_rad; };
    // Solves branch b from q0; a result on the neighbouring branch (the solver crossed a singularity)
    // is restarted from its mirror image on b's side.
    auto solve = [&](const JointVector<S>& q0, IkBranch b) {
      auto r = detail::dls_solve(m, X_BF, onto(q0, b));
      if (converged(r) && !side_ok(r.q, b)) r = detail::dls_solve(m, X_BF, onto(r.q, b));
      return r;
    };
    for (std::size_t i = 0; i < 8; ++i) {
      const IkBranch b = IkBranch::from_id(static_cast<int>(i));
      detail::DlsResult<S> r;
      bool done = false;
      if (seeds[i].valid || near[i].valid) {
        r = solve(JointVector<S>(seeds[i].valid ? seeds[i].q : near[i].q), b);
        done = converged(r) && side_ok(r.q, b);
      }
      // Near the seed arm's workspace boundary (its analytic arguments within 5 % of ±1), this branch
      // may have no seed of its own or one that does not converge: start from the near seeds of the
      // same shoulder moved onto this branch's side. Far outside, the branch has no solution.
      // Candidates: the wrist-flipped, elbow-mirrored, then both-changed neighbour of this branch.
      for (std::size_t j : {i ^ 2u, i ^ 1u, i ^ 3u}) {
        if (done) break;
        if (!near[j].valid) continue;
        const auto rj = solve(JointVector<S>(near[j].q), b);
        if (converged(rj) && side_ok(rj.q, b)) {
          r = rj;
          done = true;
        }
      }
      // Then, when this shoulder's seeds did not converge (a pose close to the wrist singularity, where
      // the seed arm's wrist centre and the true arm's differ most): seeds clamped from much further
      // out. Poor seeds, but the damping makes them converge when a solution exists.
      if (!done) {
        if (!far) {
          UrIkOptions<S> fo = UrIkOptions<S>::for_scalar();
          fo.reach_slack = S(0.5);
          far = inverse(*m.seed, X_BF, fo);
        }
        for (std::size_t j : {i, i ^ 2u, i ^ 1u, i ^ 3u}) {
          if (done) break;
          if (!(*far)[j].valid) continue;
          const auto rj = solve(JointVector<S>((*far)[j].q), b);
          if (converged(rj) && side_ok(rj.q, b)) {
            r = rj;
            done = true;
          }
        }
      }
      if (done) out[i] = detail::to_solution(m, r, b, true);
    }
    // Finally, a branch still without a solution starts from a solved neighbour of the same shoulder
    // moved onto its side: a solution of the true arm, so the mirror image is nearly one too.
    for (std::size_t i = 0; i < 8; ++i) {
      if (out[i].valid) continue;
      const IkBranch b = IkBranch::from_id(static_cast<int>(i));
      for (std::size_t j : {i ^ 2u, i ^ 1u, i ^ 3u}) {
        if (!out[j].valid) continue;
        const auto rj = solve(JointVector<S>(out[j].q), b);
        if (converged(rj) && side_ok(rj.q, b)) {
          out[i] = detail::to_solution(m, rj, b, true);
          break;
        }
      }
    }
    return out;
  }
  const S pi = std::numbers::pi_v<S>;
  std::vector<IkSolution<S>> found;
  auto add = [&](const JointVector<S>& q0) {
    const auto s = detail::to_solution(m, detail::dls_solve(m, X_BF, q0), IkBranch{}, true);
    if (!s.valid) return;
    for (const auto& f : found)
      if (detail::same_configuration<S>(f.q, s.q, S(1e-6))) return;
    found.push_back(s);
  };
  for (S q1 : {S(0), pi / 2, pi, -pi / 2})
    for (S q2 : {-3 * pi / 4, -pi / 4, pi / 4, 3 * pi / 4})
      for (S q3 : {pi / 2, -pi / 2})
        for (S q5 : {pi / 2, -pi / 2}) {
          JointVector<S> q0;
          q0 << q1, q2, q3, S(0), q5, S(0);
          add(q0);
        }
  // The wrist flip of every solution found (exact for a spherical wrist, a good seed otherwise).
  for (std::size_t k = 0, n = found.size(); k < n; ++k) {
    JointVector<S> f = found[k].q;
    f[3] += pi;
    f[4] = -f[4];
    f[5] += pi;
    add(f);
  }
  std::sort(found.begin(), found.end(), [](const IkSolution<S>& a, const IkSolution<S>& b) {
    for (int j = 0; j < 6; ++j)
      if (a.q[j] != b.q[j]) return a.q[j] < b.q[j];
    return false;
  });
  for (std::size_t i = 0; i < found.size() && i < 16; ++i) {
    out[i] = found[i];
    out[i].branch = IkBranch::from_id(static_cast<int>(i % 8));
  }
  return out;
}

/// The solution continuous with q_ref (a configuration a path step ago): refined from q_ref; if that
/// does not converge, the full inverse's solution nearest to q_ref (joint by joint modulo 2π, moved
/// next to q_ref). `valid` false if neither converges. Joint values are not wrapped: each is within π
/// of q_ref when the fallback is used, and wherever the continuation took it otherwise.
template <class S>
IkSolution<S> inverse_near(const DhModel<S>& m, const Isometry3<S>& X_BF, const JointVector<S>& q_ref) {
  if (X_BF.matrix().allFinite() && q_ref.allFinite()) {
    const auto r = detail::dls_solve(m, X_BF, q_ref);
    auto s = detail::to_solution(m, r, IkBranch{}, false);
    if (s.valid && (s.q - q_ref).cwiseAbs().maxCoeff() < std::numbers::pi_v<S> / 2) {
      if (m.seed) s.branch = branch_of(*m.seed, JointVector<S>(s.q));
      return s;
    }
  }
  IkSolution<S> best;
  S best_d = std::numeric_limits<S>::infinity();
  for (const auto& s : inverse(m, X_BF)) {
    if (!s.valid) continue;
    JointVector<S> q;
    for (int j = 0; j < 6; ++j) q[j] = q_ref[j] + wrap_to_pi(s.q[j] - q_ref[j]);
    const S d = (q - q_ref).cwiseAbs().maxCoeff();
    if (d < best_d) {
      best_d = d;
      best = s;
      best.q = q;
    }
  }
  return best;
}

/// The UR-type arm that approximates a DH table, if the table has UR structure: α within
/// `alpha_tol_rad` of (π/2, 0, 0, π/2, −π/2, 0), |θ_i| ≤ `theta_tol_rad`, and a1, a4, a5, a6, d2, d3
/// within `length_tol_mm` of 0. The approximation keeps d1, a2, a3, d5, d6 and folds d2 + d3 into d4.
template <class S>
std::optional<UrModel<S>> ur_approximation(const std::array<DhJoint<S>, 6>& J, S alpha_tol_rad = S(0.05),
                                           S theta_tol_rad = S(0.1), S length_tol_mm = S(10)) {
  const S h = std::numbers::pi_v<S> / 2;
  const S alpha[6] = {h, 0, 0, h, -h, 0};
  for (std::size_t i = 0; i < 6; ++i) {
    if (!(std::abs(J[i].alpha_rad - alpha[i]) <= alpha_tol_rad)) return std::nullopt;
    if (!(std::abs(J[i].theta_rad) <= theta_tol_rad)) return std::nullopt;
  }
  for (S v : {J[0].a_mm, J[3].a_mm, J[4].a_mm, J[5].a_mm, J[1].d_mm, J[2].d_mm})
    if (!(std::abs(v) <= length_tol_mm)) return std::nullopt;
  UrModel<S> u;
  u.d1_mm = J[0].d_mm;
  u.a2_mm = J[1].a_mm;
  u.a3_mm = J[2].a_mm;
  u.d4_mm = J[1].d_mm + J[2].d_mm + J[3].d_mm;
  u.d5_mm = J[4].d_mm;
  u.d6_mm = J[5].d_mm;
  u.name = "UR-type approximation";
  return u;
}

// ---- DH files -------------------------------------------------------------------------------------

/// Parses a DH table from text; `source` names it in messages. Format (one statement per line, `#`
/// starts a comment, blank lines ignored):
/// \code
/// name My UR3e, calibrated 2024-05-02     # free text (optional)
/// units mm                                # lengths in mm (default) or m; angles always rad
/// seed ur3e                               # auto (default) | ur3e | ur5e | ur10e | none
/// checksum 1 2 3 4 5 6                    # optional: the controller's per-joint calibration checksums
/// #     a         d          alpha        theta   [q_min  q_max  max_speed  max_acceleration]
/// joint 0         151.85     1.570796327  0
/// joint -243.55   0          0            0
/// …                                       # exactly six joint lines
/// \endcode
/// Optional limits per joint in rad, rad/s, rad/s² (defaults: ±2π, π rad/s, 800°/s²). `seed auto` uses
/// `ur_approximation` when the table has UR structure and the multistart otherwise. Throws InputError
/// naming the source, the line and the problem: a count of joints other than six, a non-finite or
/// non-numeric value, an unknown statement, a bad seed, q_min ≥ q_max, non-positive speed limits.
template <class S = double>
DhModel<S> parse_dh(const std::string& text, const std::string& source = "DH table",
                    std::array<std::uint32_t, 6>* checksum = nullptr, bool* has_checksum = nullptr) {
  DhModel<S> m;
  m.name = "DH arm";
  std::vector<DhJoint<S>> joints;
  std::vector<std::optional<std::array<S, 4>>> lims;
  S unit = 1;
  std::string seed = "auto";
  bool units_seen = false;
  if (has_checksum) *has_checksum = false;
  std::istringstream in(text);
  std::string line;
  int ln = 0;
  auto fail = [&](const std::string& what) -> void { throw InputError(source + ":" + std::to_string(ln) + ": " + what); };
  auto number = [&](const std::string& tok, const std::string& what) -> S {
    const char* b = tok.c_str();
    char* e = nullptr;
    const double v = std::strtod(b, &e);
    if (e == b || *e != '\0') fail(what + " '" + tok + "' is not a number");
    if (!std::isfinite(v)) fail(what + " is not a finite number (" + tok + ")");
    return static_cast<S>(v);
  };
  while (std::getline(in, line)) {
    ++ln;
    if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key)) continue;
    std::vector<std::string> toks;
    for (std::string t; ls >> t;) toks.push_back(t);
    if (key == "name") {
      const auto p = line.find("name");
      std::string rest = line.substr(p + 4);
      const auto b = rest.find_first_not_of(" \t");
      const auto e = rest.find_last_not_of(" \t\r");
      m.name = b == std::string::npos ? std::string("DH arm") : rest.substr(b, e - b + 1);
    } else if (key == "units") {
      if (joints.size()) fail("'units' must come before the joint lines");
      if (toks.size() != 1 || (toks[0] != "mm" && toks[0] != "m")) fail("units must be 'mm' or 'm'");
      unit = toks[0] == "m" ? S(1000) : S(1);
      units_seen = true;
    } else if (key == "seed") {
      if (toks.size() != 1) fail("seed takes one word (auto, none, ur3e, ur5e, ur10e)");
      seed = toks[0];
      if (seed != "auto" && seed != "none" && !ur_model_by_name<S>(seed))
        fail("unknown seed '" + seed + "' (auto, none, ur3e, ur5e, ur10e)");
    } else if (key == "checksum") {
      if (toks.size() != 6) fail("checksum needs 6 unsigned 32-bit numbers, got " + std::to_string(toks.size()));
      std::array<std::uint32_t, 6> c{};
      for (std::size_t i = 0; i < 6; ++i) {
        const char* b = toks[i].c_str();
        char* e = nullptr;
        const unsigned long long v = std::strtoull(b, &e, 0);
        if (e == b || *e != '\0' || v > 0xFFFFFFFFull || toks[i][0] == '-')
          fail("checksum " + std::to_string(i + 1) + " '" + toks[i] + "' is not an unsigned 32-bit number");
        c[i] = static_cast<std::uint32_t>(v);
      }
      if (checksum) *checksum = c;
      if (has_checksum) *has_checksum = true;
    } else if (key == "joint") {
      const std::string j = "joint " + std::to_string(joints.size() + 1);
      if (toks.size() != 4 && toks.size() != 8)
        fail(j + ": expected 4 values (a d alpha theta) or 8 (… q_min q_max max_speed max_acceleration), got " +
             std::to_string(toks.size()));
      DhJoint<S> dj;
      dj.a_mm = number(toks[0], j + " a") * unit;
      dj.d_mm = number(toks[1], j + " d") * unit;
      dj.alpha_rad = number(toks[2], j + " alpha");
      dj.theta_rad = number(toks[3], j + " theta");
      joints.push_back(dj);
      if (toks.size() == 8) {
        std::array<S, 4> l{number(toks[4], j + " q_min"), number(toks[5], j + " q_max"),
                           number(toks[6], j + " max_speed"), number(toks[7], j + " max_acceleration")};
        if (!(l[0] < l[1])) fail(j + ": q_min must be below q_max");
        if (!(l[2] > 0) || !(l[3] > 0)) fail(j + ": max_speed and max_acceleration must be positive");
        lims.push_back(l);
      } else {
        lims.push_back(std::nullopt);
      }
    } else {
      fail("unknown statement '" + key + "' (name, units, seed, checksum, joint)");
    }
  }
  (void)units_seen;
  if (joints.size() != 6) {
    ln = 0;
    throw InputError(source + ": " + std::to_string(joints.size()) +
                     " joint lines, a 6-R arm needs exactly six ('joint a d alpha theta')");
  }
  const S pi = std::numbers::pi_v<S>;
  for (std::size_t i = 0; i < 6; ++i) {
    m.joints[i] = joints[i];
    const int k = static_cast<int>(i);
    if (lims[i]) {
      m.limits.lower[k] = (*lims[i])[0];
      m.limits.upper[k] = (*lims[i])[1];
      m.limits.max_speed[k] = (*lims[i])[2];
      m.limits.max_acceleration[k] = (*lims[i])[3];
    } else {
      m.limits.lower[k] = -2 * pi;
      m.limits.upper[k] = 2 * pi;
      m.limits.max_speed[k] = pi;
      m.limits.max_acceleration[k] = S(800) * pi / S(180);
    }
  }
  if (seed == "auto") m.seed = ur_approximation(m.joints);
  else if (seed != "none") m.seed = ur_model_by_name<S>(seed);
  return m;
}

/// Reads a DH file (see `parse_dh`). IoError if it cannot be opened; InputError for bad content.
template <class S = double>
DhModel<S> read_dh_file(const std::string& path, std::array<std::uint32_t, 6>* checksum = nullptr,
                        bool* has_checksum = nullptr) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(path + ": cannot open DH file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_dh<S>(ss.str(), path, checksum, has_checksum);
}

/// The DH file text of a model (round-trips through `parse_dh` to the printed precision, 17 digits).
/// `seed_name` is written as the seed statement ("none" if empty and the model has no seed).
template <class S>
std::string format_dh(const DhModel<S>& m, const std::string& seed_name,
                      const std::array<std::uint32_t, 6>* checksum = nullptr) {
  std::ostringstream s;
  s.precision(17);
  s << "# toothprep DH table: A_i = Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); mm, rad\n"
    << "name " << m.name << "\n"
    << "units mm\n"
    << "seed " << (seed_name.empty() ? std::string(m.seed ? "auto" : "none") : seed_name) << "\n";
  if (checksum) {
    s << "checksum";
    for (auto c : *checksum) s << " " << c;
    s << "\n";
  }
  s << "#     a  d  alpha  theta  q_min  q_max  max_speed  max_acceleration\n";
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& j = m.joints[i];
    const int k = static_cast<int>(i);
    s << "joint " << j.a_mm << " " << j.d_mm << " " << j.alpha_rad << " " << j.theta_rad << " " << m.limits.lower[k]
      << " " << m.limits.upper[k] << " " << m.limits.max_speed[k] << " " << m.limits.max_acceleration[k] << "\n";
  }
  return s.str();
}

static_assert(RobotModel<DhModel<double>>);
static_assert(RobotModel<DhModel<float>>);

}  // namespace toothprep::pose
