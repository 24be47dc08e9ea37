#pragma once
// Shared test rig: the loopback simulator in lock-step on free ports, an RTDE connection to it, and a
// synthetic 6-DOF path (a small ring of TCP poses in front of the UR3e) until a planned one is used.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/robot/executor.hpp"
#include "ur3e/rtde_connection.hpp"
#include "ur3e/ursim.hpp"

namespace ur3e_test {

using namespace toothprep;
using namespace toothprep::robot;
using namespace toothprep::ur3e;

/// TCP 120 mm along the flange z (a straight handpiece stand-in), mm.
inline Isometry3<double> test_X_FC() {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() = Vec3<double>(0, 0, 120);
  return X;
}

inline UrSimOptions lockstep_options() {
  UrSimOptions o;
  o.rtde_port = 0;
  o.script_port = 0;
  o.time_scale = 0;   // lock-step: deterministic in controller cycles on a loaded machine
  o.X_FC = test_X_FC();
  return o;
}

inline RtdeConnectionOptions connection_options(const UrSim& sim) {
  RtdeConnectionOptions o;
  o.host = "127.0.0.1";
  o.rtde_port = sim.rtde_port();
  o.script_port = sim.script_port();
  return o;
}

inline ExecutorOptions executor_options() {
  ExecutorOptions o;
  o.stale_timeout_s = 1.0;   // wall clock; generous for a loaded CI machine (see docs/ur3e.md)
  return o;
}

/// The TCP pose at the simulator's initial joints.
inline Isometry3<double> home_tcp(const UrSimOptions& o) {
  return pose::forward(pose::ur3e<double>(), o.q_initial) * o.X_FC;
}

/// A ring of `n` poses of radius r_mm in the base XY plane through `centre` (orientation of X0 with a
/// yaw oscillation of ±0.05 rad so the wrist also moves), entered radially from X0's position, at feed
/// `feed_mm_s`. Times are cumulative length / feed.
inline RobotPath ring_path(const Isometry3<double>& X0, double r_mm, double feed_mm_s, int n = 90) {
  RobotPath p;
  const Vec3<double> c = X0.translation() - Vec3<double>(r_mm, 0, 0);
  p.X_BC.push_back(X0);
  p.time_s.push_back(0);
  for (int i = 1; i <= n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    Isometry3<double> X = X0;
    X.translation() = c + r_mm * Vec3<double>(std::cos(a), std::sin(a), 0);
    X.linear() = X0.linear() * Eigen::AngleAxisd(0.05 * std::sin(a), Vec3<double>::UnitZ()).toRotationMatrix();
    const double len = (X.translation() - p.X_BC.back().translation()).norm();
    p.time_s.push_back(p.time_s.back() + len / feed_mm_s);
    p.X_BC.push_back(X);
  }
  return p;
}

/// Distance from a point to the polyline through the path's positions, mm.
inline double distance_to_path(const RobotPath& path, const Vec3<double>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.X_BC.size(); ++i) {
    const Vec3<double> a = path.X_BC[i].translation(), b = path.X_BC[i + 1].translation();
    const Vec3<double> ab = b - a;
    const double L2 = ab.squaredNorm();
    const double u = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + u * ab - p).norm());
  }
  return best;
}

inline std::size_t index_of_first(const std::vector<SimEvent>& ev, SimEvent::Kind k) {
  for (std::size_t i = 0; i < ev.size(); ++i)
    if (ev[i].kind == k) return i;
  return ev.size();
}

inline std::size_t count_after(const std::vector<SimEvent>& ev, std::size_t from, SimEvent::Kind k) {
  std::size_t n = 0;
  for (std::size_t i = from; i < ev.size(); ++i) n += ev[i].kind == k ? 1 : 0;
  return n;
}

}  // namespace ur3e_test
