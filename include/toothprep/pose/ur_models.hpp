#pragma once
/// \file
/// The UR5e and UR10e as `UrModel`s (same analytic kinematics as the UR3e, pose/ur_kinematics.hpp),
/// and a lookup by name.
///
/// DH values are UR's published table ("DH parameters for calculations of kinematics and dynamics",
/// nominal, metres in the source, millimetres here). Joint limits as UR's ROS 2 description gives them
/// (config/<model>/joint_limits.yaml, citing the e-Series manuals): every joint ±2π; speeds UR5e all
/// joints π rad/s (180°/s); UR10e base and shoulder 2π/3 rad/s (120°/s), elbow and wrists π rad/s.
/// Joint accelerations are not published; 800°/s² is assumed as for the UR3e (override
/// `limits.max_acceleration` for your installation).

#include <numbers>
#include <optional>
#include <string_view>

#include "toothprep/pose/ur_kinematics.hpp"

namespace toothprep::pose {

/// UR5e: d1 0.1625, a2 −0.425, a3 −0.3922, d4 0.1333, d5 0.0997, d6 0.0996 (m).
template <class S = double>
UrModel<S> ur5e() {
  UrModel<S> m;
  m.d1_mm = S(162.5);
  m.a2_mm = S(-425.0);
  m.a3_mm = S(-392.2);
  m.d4_mm = S(133.3);
  m.d5_mm = S(99.7);
  m.d6_mm = S(99.6);
  const S pi = std::numbers::pi_v<S>;
  m.limits.lower = JointVector<S>::Constant(-2 * pi);
  m.limits.upper = JointVector<S>::Constant(2 * pi);
  m.limits.max_speed = JointVector<S>::Constant(pi);
  m.limits.max_acceleration = JointVector<S>::Constant(S(800) * pi / S(180));
  m.name = "UR5e";
  return m;
}

/// UR10e: d1 0.1807, a2 −0.6127, a3 −0.57155, d4 0.17415, d5 0.11985, d6 0.11655 (m).
template <class S = double>
UrModel<S> ur10e() {
  UrModel<S> m;
  m.d1_mm = S(180.7);
  m.a2_mm = S(-612.7);
  m.a3_mm = S(-571.55);
  m.d4_mm = S(174.15);
  m.d5_mm = S(119.85);
  m.d6_mm = S(116.55);
  const S pi = std::numbers::pi_v<S>;
  m.limits.lower = JointVector<S>::Constant(-2 * pi);
  m.limits.upper = JointVector<S>::Constant(2 * pi);
  m.limits.max_speed << 2 * pi / 3, 2 * pi / 3, pi, pi, pi, pi;
  m.limits.max_acceleration = JointVector<S>::Constant(S(800) * pi / S(180));
  m.name = "UR10e";
  return m;
}

/// "ur3e", "ur5e" or "ur10e" (lower case); nullopt for anything else.
template <class S = double>
std::optional<UrModel<S>> ur_model_by_name(std::string_view name) {
  if (name == "ur3e") return ur3e<S>();
  if (name == "ur5e") return ur5e<S>();
  if (name == "ur10e") return ur10e<S>();
  return std::nullopt;
}

}  // namespace toothprep::pose
