#pragma once
// Shared test rig: the loopback simulator in lock-step on free ports, an RTDE connection to it, the
// arm's calibrated kinematics read from the simulator's primary interface (as the reference executable
// does), and a synthetic 6-DOF path (a small ring of TCP poses in front of the arm).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "toothprep/pose/ur_calibration.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/robot/executor.hpp"
#include "toothprep/ur/primary_protocol.hpp"
#include "toothprep/ur/rtde_connection.hpp"
#include "toothprep/ur/ursim.hpp"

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
  o.primary_port = 0;
  o.dashboard_port = 0;
  o.time_scale = 0;   // lock-step: deterministic in controller cycles on a loaded machine
  o.X_FC = test_X_FC();
  o.unlock_delay_s = 0;
  o.power_on_delay_s = 0.02;
  o.brake_release_delay_s = 0.02;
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

/// The arm's calibrated kinematics as the executable gets them: read from the primary interface,
/// checked against the nominal arm.
inline pose::DhModel<double> arm_model(const UrSim& sim, const pose::UrModel<double>& nominal = pose::ur3e<double>()) {
  const auto c = primary::read_calibration("127.0.0.1", sim.primary_port());
  EXPECT_EQ(pose::check_calibration(nominal, c), "");
  return pose::calibrated_model(nominal, c);
}

/// The TCP pose at the simulator's initial joints (the arm's true kinematics).
inline Isometry3<double> home_tcp(const UrSim& sim, const UrSimOptions& o) {
  return pose::forward(sim.true_model(), o.q_initial) * test_X_FC();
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
  p.tooth_z_B = X0.linear().col(2);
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

inline std::size_t index_of_first(const std::vector<SimEvent>& ev, SimEvent::Kind k, std::size_t from = 0) {
  for (std::size_t i = from; i < ev.size(); ++i)
    if (ev[i].kind == k) return i;
  return ev.size();
}

inline std::size_t count_after(const std::vector<SimEvent>& ev, std::size_t from, SimEvent::Kind k) {
  std::size_t n = 0;
  for (std::size_t i = from; i < ev.size(); ++i) n += ev[i].kind == k ? 1 : 0;
  return n;
}

/// The largest distance of the simulated TCP from `path` over the trace samples with applied_seq in
/// [first_seq, last_seq] (the path part of a run).
inline double max_path_deviation(const std::vector<TraceSample>& trace, const RobotPath& path, std::int32_t first_seq,
                                 std::int32_t last_seq, std::size_t from = 0) {
  double d = 0;
  for (std::size_t i = from; i < trace.size(); ++i)
    if (trace[i].applied_seq >= first_seq && trace[i].applied_seq <= last_seq)
      d = std::max(d, distance_to_path(path, trace[i].p_BC));
  return d;
}

}  // namespace ur3e_test
