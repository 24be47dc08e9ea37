#pragma once
/// \file
/// The `RobotModel` concept: what header-only planning and safety code asks of a 6-axis arm
/// (forward and inverse kinematics, joint position, speed and acceleration limits, the flange).
/// Built-in models: `UrModel` (analytic UR kinematics: pose/ur_kinematics.hpp for the UR3e,
/// pose/ur_models.hpp for the UR5e and UR10e) and `DhModel` (any 6R arm from a DH table with a numerical
/// inverse, including a UR arm's factory calibration: pose/dh_model.hpp, pose/ur_calibration.hpp).
/// Another arm plugs in by providing the same free functions, found by argument-dependent lookup, in
/// its own namespace; pose/robot_spec.hpp picks a built-in one by name.
///
/// Units: millimetres and radians inside, as everywhere in the library; joint speeds in rad/s and
/// accelerations in rad/s². Convert to metres only at the robot boundary (`mm_to_m`).

#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <numbers>

#include "toothprep/core/eigen_types.hpp"

namespace toothprep::pose {

/// Joint positions (rad), speeds (rad/s) or accelerations (rad/s²) of a six-axis arm, base first.
template <class S> using JointVector = Eigen::Matrix<S, 6, 1>;

/// Per-joint limits. A joint whose range is at least 2π wide lets the same physical configuration be
/// commanded with several values q + 2πk; `equivalent_nearest` picks among them.
template <class S>
struct JointLimits {
  JointVector<S> lower = JointVector<S>::Constant(-2 * std::numbers::pi_v<S>);   ///< rad
  JointVector<S> upper = JointVector<S>::Constant(2 * std::numbers::pi_v<S>);    ///< rad
  JointVector<S> max_speed = JointVector<S>::Constant(std::numbers::pi_v<S>);     ///< rad/s
  JointVector<S> max_acceleration = JointVector<S>::Constant(S(10));             ///< rad/s²

  bool within(const JointVector<S>& q, S slack = 0) const {
    for (int j = 0; j < 6; ++j)
      if (!(q[j] >= lower[j] - slack && q[j] <= upper[j] + slack)) return false;
    return true;
  }
};

/// The configuration branch of an analytic 6R solution, one sign per choice.
/// For UR arms: shoulder = which of the two q1 roots (+1: q1 = ψ + asin(d4/r), -1: q1 = ψ + π − asin(d4/r),
/// ψ the azimuth of the wrist centre), wrist = sign of q5 (= sign of sin q5), elbow = sign of q3.
/// Ids 0..7 = (shoulder<0)*4 + (wrist<0)*2 + (elbow<0).
struct IkBranch {
  int shoulder = 1;
  int wrist = 1;
  int elbow = 1;
  constexpr int id() const { return (shoulder < 0 ? 4 : 0) + (wrist < 0 ? 2 : 0) + (elbow < 0 ? 1 : 0); }
  static constexpr IkBranch from_id(int id) {
    return IkBranch{(id & 4) ? -1 : 1, (id & 2) ? -1 : 1, (id & 1) ? -1 : 1};
  }
  friend constexpr bool operator==(const IkBranch&, const IkBranch&) = default;
};

/// Why a branch has no solution (or a solution with a caveat).
enum class IkStatus {
  ok,                 ///< valid solution
  out_of_reach,       ///< the wrist centre or the flange is outside the branch's workspace
  wrist_singular,     ///< |sin q5| below tolerance: q6 (and q4) not unique; a representative is returned
  shoulder_singular,  ///< wrist centre on the base axis: q1 not unique; q1 = reference returned
};

/// One branch of the inverse kinematics. `q` in (-π, π] per joint (use `equivalent_nearest` to move
/// it within the limits near a reference configuration). `valid` is true for ok and the two singular
/// statuses (a usable, if non-unique, solution); false for out_of_reach, where `q` is unspecified.
template <class S>
struct IkSolution {
  JointVector<S> q = JointVector<S>::Zero();
  IkBranch branch;
  IkStatus status = IkStatus::out_of_reach;
  bool valid = false;
};

/// All branches of an analytic inverse (8 for a UR arm), in branch id order; invalid ones flagged.
template <class S, std::size_t N = 8>
struct IkSolutions {
  std::array<IkSolution<S>, N> solutions{};
  static constexpr std::size_t size() { return N; }
  const IkSolution<S>& operator[](std::size_t i) const { return solutions[i]; }
  IkSolution<S>& operator[](std::size_t i) { return solutions[i]; }
  auto begin() const { return solutions.begin(); }
  auto end() const { return solutions.end(); }
  std::size_t num_valid() const {
    std::size_t n = 0;
    for (const auto& s : solutions) n += s.valid ? 1 : 0;
    return n;
  }
  bool any_valid() const { return num_valid() > 0; }
};

/// A six-axis arm as the library uses it. Required free functions (ADL):
/// - `forward(r, q) -> Isometry3<S>`: X_BF, flange in robot base, mm.
/// - `inverse(r, X_BF) -> range of IkSolution<S>` with `.q`, `.valid`, `.branch`.
/// - `joint_limits(r) -> JointLimits<S>` (positions, speeds, accelerations).
/// - `model_name(r)` for reports.
template <class R>
concept RobotModel = requires(const R& r, const JointVector<typename R::Scalar>& q,
                              const Isometry3<typename R::Scalar>& X_BF) {
  typename R::Scalar;
  requires std::floating_point<typename R::Scalar>;
  { forward(r, q) } -> std::convertible_to<Isometry3<typename R::Scalar>>;
  { inverse(r, X_BF).begin()->q } -> std::convertible_to<JointVector<typename R::Scalar>>;
  { inverse(r, X_BF).begin()->valid } -> std::convertible_to<bool>;
  { joint_limits(r) } -> std::convertible_to<JointLimits<typename R::Scalar>>;
};

/// A model that can also solve the inverse continuously from a nearby configuration:
/// `inverse_near(r, X_BF, q_ref) -> IkSolution<S>` (the solution continuous with q_ref, joint values
/// not wrapped). Path followers (reachability, trajectory) use it instead of picking among all
/// branches when it is available — one refinement per pose instead of a full solve for a numerical model.
template <class R>
concept SeededInverse = RobotModel<R> && requires(const R& r, const JointVector<typename R::Scalar>& q,
                                                  const Isometry3<typename R::Scalar>& X_BF) {
  { inverse_near(r, X_BF, q).q } -> std::convertible_to<JointVector<typename R::Scalar>>;
  { inverse_near(r, X_BF, q).valid } -> std::convertible_to<bool>;
};

template <class S>
constexpr S wrap_to_pi(S a) {
  const S two_pi = 2 * std::numbers::pi_v<S>;
  a = std::remainder(a, two_pi);   // in [-π, π]
  if (a <= -std::numbers::pi_v<S>) a += two_pi;
  return a;
}

/// The joint vector equivalent to `q` (each joint shifted by multiples of 2π) that lies within
/// `limits` and is nearest to `q_ref` joint by joint. Returns false (and leaves `out` = nearest
/// unconstrained equivalent) if some joint has no equivalent within the limits.
template <class S>
bool equivalent_nearest(const JointVector<S>& q, const JointVector<S>& q_ref, const JointLimits<S>& limits,
                        JointVector<S>& out) {
  const S two_pi = 2 * std::numbers::pi_v<S>;
  bool ok = true;
  for (int j = 0; j < 6; ++j) {
    const S base = q_ref[j] + wrap_to_pi(q[j] - q_ref[j]);   // nearest to the reference
    S best = base;
    bool found = false;
    S best_d = std::numeric_limits<S>::infinity();
    for (int k = -2; k <= 2; ++k) {
      const S c = base + S(k) * two_pi;
      if (c < limits.lower[j] || c > limits.upper[j]) continue;
      const S d = std::abs(c - q_ref[j]);
      if (d < best_d) { best_d = d; best = c; found = true; }
    }
    out[j] = best;
    ok = ok && found;
  }
  return ok;
}

/// Millimetres ↔ metres at the robot boundary.
template <class S> constexpr S mm_to_m(S v_mm) { return v_mm / S(1000); }
template <class S> constexpr S m_to_mm(S v_m) { return v_m * S(1000); }

}  // namespace toothprep::pose
