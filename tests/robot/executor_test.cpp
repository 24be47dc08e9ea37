// The executor's logic over an ideal fake controller (no sockets): a path runs to completion in the
// planned number of cycles; every fault class visible in the state aborts with that fault, stop is
// called, and no target is ever sent after the abort (the latch in the single sending function).
#include <gtest/gtest.h>

#include "robot/fake_connection.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/robot/executor.hpp"

using namespace robot_test;

namespace {
const pose::JointVector<double> q_home = (pose::JointVector<double>() << 0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0).finished();

Isometry3<double> X_FC() {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() = Vec3<double>(0, 0, 120);
  return X;
}

/// A straight 2 mm line from the home TCP along base +y at 2 mm/s (1 s, 500 cycles).
RobotPath line_path() {
  const Isometry3<double> X0 = pose::forward(pose::ur3e<double>(), q_home) * X_FC();
  RobotPath p;
  p.X_BC = {X0, X0};
  p.X_BC[1].translation() += Vec3<double>(0, 2, 0);
  p.time_s = {0, 1.0};
  return p;
}
}  // namespace

TEST(Executor, CompletesInPlannedCycles) {
  FakeConnection c(q_home);
  Executor ex(c, pose::ur3e<double>(), X_FC());
  const auto res = ex.run(line_path());
  ASSERT_TRUE(res.completed) << res.message;
  EXPECT_EQ(res.plan.approach_samples, 0u);
  EXPECT_EQ(res.targets_sent, 501);
  EXPECT_EQ(res.path_cycles(), 500.0);
  EXPECT_LE(res.max_tracking_error_mm, 1e-9);
  EXPECT_EQ(c.count(FakeConnection::Call::stop), 0u);
  EXPECT_EQ(c.calls.back().kind, FakeConnection::Call::close);
}

struct StateFault {
  const char* name;
  std::function<void(RobotState&)> apply;
  Fault expected;
};

class ExecutorFaults : public ::testing::TestWithParam<StateFault> {};

TEST_P(ExecutorFaults, AbortLatchesAndNoTargetAfterStop) {
  const auto& sf = GetParam();
  FakeConnection c(q_home);
  long long fault_cycle = -1;
  c.hook = [&](RobotState& s, long long cycle) {
    if (s.ack_seq >= 100 && fault_cycle < 0) fault_cycle = cycle;
    if (fault_cycle >= 0) sf.apply(s);
  };
  Executor ex(c, pose::ur3e<double>(), X_FC());
  const auto res = ex.run(line_path());
  EXPECT_FALSE(res.completed);
  EXPECT_EQ(res.fault, sf.expected) << res.message;
  EXPECT_EQ(ex.fault(), sf.expected);
  const std::size_t stop_at = c.first_stop();
  ASSERT_LT(stop_at, c.calls.size()) << "stop never called";
  EXPECT_EQ(c.calls[stop_at].cycle, fault_cycle) << "stop must follow the first state showing the fault";
  for (std::size_t i = stop_at; i < c.calls.size(); ++i) EXPECT_NE(c.calls[i].kind, FakeConnection::Call::target);
  // A later run (or retract) on the same executor is refused without touching the connection.
  const std::size_t n = c.calls.size();
  EXPECT_EQ(ex.run(line_path()).targets_sent, 0);
  EXPECT_EQ(ex.retract(Vec3<double>::UnitZ(), 5, 1).targets_sent, 0);
  EXPECT_EQ(c.calls.size(), n);
}

INSTANTIATE_TEST_SUITE_P(
    StateFaults, ExecutorFaults,
    ::testing::Values(
        StateFault{"protective_stop", [](RobotState& s) { s.safety_mode = 3; s.safety_status = 3; }, Fault::protective_stop},
        StateFault{"reduced", [](RobotState& s) { s.safety_status = 2; }, Fault::safety_status_changed},
        StateFault{"safeguard", [](RobotState& s) { s.safety_mode = 5; }, Fault::safety_status_changed},
        StateFault{"paused", [](RobotState& s) { s.runtime_state = ur::runtime_paused; }, Fault::runtime_state_changed},
        StateFault{"robot_mode", [](RobotState& s) { s.robot_mode = 5; }, Fault::robot_mode_changed},
        StateFault{"watchdog", [](RobotState& s) { s.program_status = ProgramStatus::watchdog_stop; }, Fault::program_stopped},
        StateFault{"tracking", [](RobotState& s) { s.actual_q[0] += 0.005; }, Fault::tracking_error},
        StateFault{"frozen_timestamp", [](RobotState& s) { s.timestamp_s = 1.0; }, Fault::stale_data},
        StateFault{"gap", [](RobotState& s) { s.timestamp_s += 1.0; }, Fault::stale_data},
        StateFault{"lagging_ack", [](RobotState& s) { s.ack_seq = 90; }, Fault::stale_data}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Executor, TrackingToleranceIsTheOption) {
  // 0.005 rad on the base joint moves the TCP by r·0.005 (r ≈ 0.2–0.3 m): ≈ 1.2 mm. With a 5 mm
  // tolerance it is accepted, with the default 0.2 mm it aborts (previous test).
  FakeConnection c(q_home);
  c.hook = [](RobotState& s, long long) { if (s.ack_seq >= 100) s.actual_q[0] += 0.005; };
  ExecutorOptions o;
  o.tracking_tolerance_mm = 5.0;
  Executor ex(c, pose::ur3e<double>(), X_FC(), o);
  const auto res = ex.run(line_path());
  EXPECT_TRUE(res.completed) << res.message;
  EXPECT_GT(res.max_tracking_error_mm, 0.2);
}

TEST(Executor, LostConnectionAndRefusedSetup) {
  {
    FakeConnection c(q_home);
    c.hook = [&](RobotState& s, long long) { if (s.ack_seq >= 50) c.drop(); };
    Executor ex(c, pose::ur3e<double>(), X_FC());
    const auto res = ex.run(line_path());
    EXPECT_EQ(res.fault, Fault::connection_lost);
    const std::size_t stop_at = c.first_stop();
    ASSERT_LT(stop_at, c.calls.size());
    for (std::size_t i = stop_at; i < c.calls.size(); ++i) EXPECT_NE(c.calls[i].kind, FakeConnection::Call::target);
  }
  {
    FakeConnection c(q_home);
    c.refuse_connect = true;
    Executor ex(c, pose::ur3e<double>(), X_FC());
    const auto res = ex.run(line_path());
    EXPECT_EQ(res.fault, Fault::setup_rejected);
    EXPECT_NE(res.message.find("input_int_register_25"), std::string::npos) << res.message;
    EXPECT_EQ(c.count(FakeConnection::Call::program), 0u);
    EXPECT_EQ(c.count(FakeConnection::Call::target), 0u);
  }
}

TEST(Executor, NotReadyRobotIsNotMoved) {
  for (int variant = 0; variant < 3; ++variant) {
    FakeConnection c(q_home);
    if (variant == 0) c.state().robot_mode = 5;          // IDLE: brakes released, not running
    if (variant == 1) c.state().safety_mode = 3;         // protective stop before starting
    if (variant == 2) c.state().speed_scaling = 0.5;     // speed slider at 50 %
    Executor ex(c, pose::ur3e<double>(), X_FC());
    const auto res = ex.run(line_path());
    EXPECT_EQ(res.fault, Fault::precheck_failed) << variant;
    EXPECT_EQ(c.count(FakeConnection::Call::program), 0u);
    EXPECT_EQ(c.count(FakeConnection::Call::target), 0u);
    // Nothing moved, nothing latched: a fresh decision may try again.
    EXPECT_EQ(ex.fault(), Fault::none);
  }
}

TEST(Executor, CheckStateOrderAndBaseline) {
  RobotState base{.robot_mode = 7, .safety_mode = 1, .safety_status = 1, .runtime_state = 2, .speed_scaling = 1};
  EXPECT_FALSE(check_state(base, base, true));
  RobotState s = base;
  s.runtime_state = ur::runtime_stopped;
  EXPECT_FALSE(check_state(s, base, false));   // while starting or finishing, STOPPED is expected
  EXPECT_EQ(check_state(s, base, true)->first, Fault::runtime_state_changed);
  s = base;
  s.safety_mode = 3;
  s.runtime_state = ur::runtime_paused;   // both change at a protective stop: the stop is reported
  EXPECT_EQ(check_state(s, base, true)->first, Fault::protective_stop);
}
