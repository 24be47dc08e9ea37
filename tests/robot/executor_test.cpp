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
  EXPECT_EQ(ex.retract(5, 1).targets_sent, 0);
  EXPECT_EQ(c.calls.size(), n);
}

INSTANTIATE_TEST_SUITE_P(
    StateFaults, ExecutorFaults,
    ::testing::Values(
        StateFault{"protective_stop", [](RobotState& s) { s.safety_mode = 3; s.safety_status = 3; }, Fault::protective_stop},
        StateFault{"reduced", [](RobotState& s) { s.safety_status = 2; }, Fault::safety_status_changed},
        StateFault{"safeguard", [](RobotState& s) { s.safety_mode = 5; }, Fault::safety_status_changed},
        StateFault{"stopped", [](RobotState& s) { s.runtime_state = ur::runtime_stopped; }, Fault::runtime_state_changed},
        StateFault{"estop_bits", [](RobotState& s) { s.safety_status_bits = 1u << 6 | 1u << 7 | 1u << 10; }, Fault::safety_status_changed},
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
    if (variant == 2) c.hook = [](RobotState& s, long long cycle) { if (cycle <= 1) s.runtime_state = ur::runtime_paused; };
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

TEST(Executor, TcpNotAppliedIsRefusedBeforeAnyMotion) {
  FakeConnection c(q_home);
  c.ignore_set_tcp = true;   // the controller keeps a bare flange
  Executor ex(c, pose::ur3e<double>(), X_FC());
  const auto res = ex.run(line_path());
  EXPECT_EQ(res.fault, Fault::tcp_payload_mismatch) << res.message;
  EXPECT_EQ(res.stage, Stage::program);
  EXPECT_NE(res.message.find("set_tcp"), std::string::npos) << res.message;
  EXPECT_EQ(c.count(FakeConnection::Call::target), 0u);
  EXPECT_EQ(c.count(FakeConnection::Call::stop), 1u);
}

TEST(Executor, PayloadIsDeclaredAndChecked) {
  FakeConnection c(q_home);
  ExecutorOptions o;
  o.program.payload_kg = 0.12;
  o.program.payload_cog_F_mm = Vec3<double>(1, 2, 60);
  Executor ex(c, pose::ur3e<double>(), X_FC(), o);
  const auto res = ex.run(line_path());
  ASSERT_TRUE(res.completed) << res.message;
  EXPECT_NEAR(c.state().payload_kg, 0.12, 1e-12);
  EXPECT_NEAR(c.state().payload_cog_m[2], 0.060, 1e-12);
  // A controller whose payload differs from the declared one (another program set it) is refused.
  FakeConnection c2(q_home);
  c2.hook = [](RobotState& s, long long) { s.payload_kg = 1.0; };
  Executor ex2(c2, pose::ur3e<double>(), X_FC(), o);
  const auto r2 = ex2.run(line_path());
  EXPECT_EQ(r2.fault, Fault::tcp_payload_mismatch);
  EXPECT_NE(r2.message.find("set_payload"), std::string::npos) << r2.message;
  EXPECT_EQ(c2.count(FakeConnection::Call::target), 0u);
}

TEST(Executor, ModelThatIsNotTheControllersIsRefusedBeforeMotion) {
  // The controller computes actual_TCP_pose with UR3e kinematics; an executor given other kinematics
  // (here the UR3e with a 1 mm longer forearm) sees the disagreement when the program is ready.
  FakeConnection c(q_home);
  auto other = pose::ur3e<double>();
  other.a3_mm -= 1.0;
  Executor ex(c, other, X_FC());
  const auto res = ex.run(line_path());
  EXPECT_EQ(res.fault, Fault::kinematics_mismatch) << res.message;
  EXPECT_GT(res.max_model_error_mm, 0.5);
  EXPECT_EQ(c.count(FakeConnection::Call::target), 0u);
}

TEST(Executor, SpeedScalingSlowsThePlanTime) {
  // From the 100th target on the controller runs at 50 %: the remaining 400 cycles of path take 800.
  FakeConnection c(q_home);
  c.hook = [](RobotState& s, long long) { if (s.ack_seq >= 100) s.speed_scaling = 0.5; };
  Executor ex(c, pose::ur3e<double>(), X_FC());
  const auto res = ex.run(line_path());
  ASSERT_TRUE(res.completed) << res.message;
  EXPECT_NEAR(res.path_cycles(), 100 + 2 * 400, 3);
  EXPECT_EQ(res.min_speed_scaling, 0.5);
  EXPECT_LE(res.max_tracking_error_mm, 1e-6);
}

TEST(Executor, PauseHoldsWithoutTargetsThenContinues) {
  FakeConnection c(q_home);
  long long pause_from = -1;
  c.hook = [&](RobotState& s, long long cycle) {
    if (s.ack_seq >= 200 && pause_from < 0) pause_from = cycle;
    if (pause_from >= 0 && cycle < pause_from + 250) s.runtime_state = ur::runtime_paused;
  };
  Executor ex(c, pose::ur3e<double>(), X_FC());
  const auto res = ex.run(line_path());
  ASSERT_TRUE(res.completed) << res.message;
  EXPECT_EQ(res.holds, 1);
  EXPECT_NEAR(res.hold_time_s, 0.5, 0.01);
  EXPECT_NEAR(res.path_cycles(), 500 + 250, 3);
  for (const auto& k : c.calls)
    if (k.kind == FakeConnection::Call::target) {
      EXPECT_FALSE(k.cycle > pause_from && k.cycle < pause_from + 249);
    }
}

TEST(Executor, PauseLongerThanTheTimeoutAborts) {
  FakeConnection c(q_home);
  long long pause_from = -1;
  c.hook = [&](RobotState& s, long long cycle) {
    if (s.ack_seq >= 200 && pause_from < 0) pause_from = cycle;
    if (pause_from >= 0) s.runtime_state = ur::runtime_paused;
  };
  ExecutorOptions o;
  o.pause_timeout_s = 0.2;
  Executor ex(c, pose::ur3e<double>(), X_FC(), o);
  const auto res = ex.run(line_path());
  EXPECT_EQ(res.fault, Fault::pause_timeout);
  EXPECT_EQ(res.stage, Stage::motion);
  EXPECT_GE(res.last_plan_index, 0);
  for (const auto& k : c.calls)
    if (k.kind == FakeConnection::Call::target) {
      EXPECT_LE(k.cycle, pause_from);
    }
  EXPECT_EQ(c.count(FakeConnection::Call::stop), 1u);
}

TEST(Executor, ResumeRetractsAlongTheBurAxisAndRefusesABadIndex) {
  // An 11-point line with plan indices 0..10, resumed at point 6 from where the arm stands (point 0).
  const Isometry3<double> X0 = pose::forward(pose::ur3e<double>(), q_home) * X_FC();
  RobotPath p;
  for (int i = 0; i <= 10; ++i) {
    Isometry3<double> X = X0;
    X.translation() += Vec3<double>(0, 0.2 * i, 0);
    p.X_BC.push_back(X);
    p.time_s.push_back(0.1 * i);
    p.plan_index.push_back(i);
  }
  p.tooth_z_B = X0.linear().col(2);
  {
    FakeConnection c(q_home);
    Executor ex(c, pose::ur3e<double>(), X_FC());
    const auto bad = ex.resume(p, 11);
    EXPECT_EQ(bad.fault, Fault::precheck_failed);
    EXPECT_NE(bad.message.find("beyond the path"), std::string::npos) << bad.message;
    EXPECT_EQ(c.count(FakeConnection::Call::connect), 0u);
  }
  FakeConnection c(q_home);
  ExecutorOptions o;
  o.resume.clearance_mm = 1.0;
  Executor ex(c, pose::ur3e<double>(), X_FC(), o);
  const auto res = ex.resume(p, 6);
  ASSERT_TRUE(res.completed) << res.message;
  EXPECT_EQ(res.plan.plan_index.front(), -1);
  EXPECT_EQ(res.plan.plan_index.back(), 10);
  EXPECT_EQ(res.last_plan_index, 10);
  // The first targets move the TCP along its own axis by the clearance.
  const Vec3<double> a = X0.linear().col(2);
  const Vec3<double> d = res.plan.p_BC[static_cast<std::size_t>(0.5 / ur_control_period_s)] - X0.translation();
  EXPECT_LE((d - d.dot(a) * a).norm(), 1e-6);
  EXPECT_NEAR(d.dot(a), 1.0, 1e-6);   // at 2 mm/s, the 1 mm retract is done after 0.5 s
}
