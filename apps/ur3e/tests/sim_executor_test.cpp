// Executor → RTDE → loopback UR3e simulator, end to end, in controller time (lock-step simulator):
// a synthetic ring path is followed within 0.01 mm in the planned number of cycles (±1 %), and every
// injected fault stops motion within 2 control cycles with the fault named and no motion command
// received by the controller after the fault.
#include "sim_fixture.hpp"
#include "toothprep/ur/rtde_client.hpp"

using namespace ur3e_test;

TEST(SimExecutor, FollowsRingWithinTenMicronsInPlannedCycles) {
  auto so = lockstep_options();
  UrSim sim(so);
  sim.start();
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
  // Ring of radius 1 mm at 2 mm/s (≈ 3.1 s, ≈ 1570 cycles), entered 0.2 mm away from the arm's pose
  // so a short approach is planned too.
  Isometry3<double> X0 = home_tcp(sim, so);
  X0.translation() += Vec3<double>(0.2, 0, 0);
  const RobotPath path = ring_path(X0, 1.0, 2.0);
  const ExecutionResult res = ex.run(path);
  ASSERT_TRUE(res.completed) << to_string(res.fault) << ": " << res.message;
  EXPECT_EQ(res.fault, Fault::none);
  EXPECT_GT(res.plan.approach_samples, 0u);
  sim.stop();

  // Planned time vs executed controller cycles.
  const double planned_cycles = std::ceil(path.duration_s() / ur_control_period_s - 1e-9);
  EXPECT_NEAR(res.path_cycles(), planned_cycles, 0.01 * planned_cycles)
      << "executed " << res.path_cycles() << " cycles, planned " << planned_cycles;
  // The simulator's own count: targets applied on consecutive cycles, one per cycle.
  const auto trace = sim.trace();
  const std::int32_t first_path_seq = res.first_seq + static_cast<std::int32_t>(res.plan.approach_samples);
  long long c_first = -1, c_last = -1;
  double max_dev = 0, max_cmd_dev = 0;
  for (const auto& t : trace) {
    if (t.applied_seq >= first_path_seq) {
      if (c_first < 0) c_first = t.cycle;
      c_last = t.cycle;
      max_dev = std::max(max_dev, distance_to_path(path, t.p_BC));
      const auto k = static_cast<std::size_t>(t.applied_seq - res.first_seq);
      max_cmd_dev = std::max(max_cmd_dev, (t.p_BC - res.plan.p_BC[k]).norm());
    }
  }
  ASSERT_GE(c_first, 0);
  EXPECT_NEAR(static_cast<double>(c_last - c_first), planned_cycles, 0.01 * planned_cycles);
  EXPECT_LE(max_dev, 0.01) << "simulated TCP left the path by " << max_dev << " mm";
  EXPECT_LE(max_cmd_dev, 1e-6);
  EXPECT_LE(res.max_tracking_error_mm, 0.01);
  // Feed: TCP speed along the ring ≈ 2 mm/s (chord steps at 500 Hz).
  double len = 0;
  for (std::size_t i = 1; i < trace.size(); ++i)
    if (trace[i].applied_seq >= first_path_seq && trace[i - 1].applied_seq >= first_path_seq)
      len += (trace[i].p_BC - trace[i - 1].p_BC).norm();
  EXPECT_NEAR(len / (static_cast<double>(c_last - c_first) * ur_control_period_s), 2.0, 0.02);
  // The program finished normally and no speed limit was hit.
  const auto ev = sim.events();
  EXPECT_LT(index_of_first(ev, SimEvent::program_finished), ev.size());
  EXPECT_EQ(index_of_first(ev, SimEvent::speed_limited), ev.size());
  EXPECT_EQ(index_of_first(ev, SimEvent::watchdog_stop), ev.size());
}

struct FaultCase {
  SimFault sim_fault;
  Fault expected;
  MalformedKind malformed = MalformedKind::short_payload;
  const char* name;
};

class SimFaults : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SimFaults, StopsWithinTwoCyclesAndNoMotionCommandAfter) {
  const FaultCase fc = GetParam();
  auto so = lockstep_options();
  so.fault = fc.sim_fault;
  so.fault_at_target = 300;   // 0.6 s into the motion
  so.malformed_kind = fc.malformed;
  so.latency_s = 2.5;         // > the executor's 1 s stale timeout
  UrSim sim(so);
  sim.start();
  RtdeConnection conn(connection_options(sim));
  auto eo = executor_options();
  eo.pause_timeout_s = 0.5;   // a pause holds, then stops: here after 0.5 s
  Executor ex(conn, arm_model(sim), test_X_FC(), eo);
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0);
  const ExecutionResult res = ex.run(path);
  EXPECT_FALSE(res.completed);
  EXPECT_EQ(res.fault, fc.expected) << to_string(res.fault) << ": " << res.message;
  EXPECT_EQ(ex.fault(), fc.expected);
  // Let the simulator apply whatever the executor sent last (lock-step cycles are fast).
  sim.wait_for_event(SimEvent::program_finished, 0.3);
  const long long fault_cycle = sim.fault_cycle();
  ASSERT_GE(fault_cycle, 0);
  // Refused afterwards: the latch holds for any later run.
  const ExecutionResult again = ex.run(path);
  EXPECT_EQ(again.fault, fc.expected);
  EXPECT_EQ(again.targets_sent, 0);
  sim.stop();
  EXPECT_FALSE(sim.program_running());
  EXPECT_LE(sim.last_motion_cycle() - fault_cycle, 2)
      << "motion until cycle " << sim.last_motion_cycle() << ", fault at " << fault_cycle;
  const auto ev = sim.events();
  const std::size_t fi = index_of_first(ev, SimEvent::fault_injected);
  ASSERT_LT(fi, ev.size());
  EXPECT_EQ(count_after(ev, fi, SimEvent::target_received), 0u) << "motion command after the fault";
  // A target sent before the fault (received before it) may still be applied in the fault's own cycle.
  for (std::size_t i = fi; i < ev.size(); ++i) {
    if (ev[i].kind == SimEvent::target_applied) {
      EXPECT_LE(ev[i].cycle, fault_cycle) << "target applied after the fault";
    }
  }
  EXPECT_FALSE(res.message.empty());
}

INSTANTIATE_TEST_SUITE_P(
    AllFaults, SimFaults,
    ::testing::Values(FaultCase{SimFault::protective_stop, Fault::protective_stop, {}, "protective_stop"},
                      FaultCase{SimFault::safety_status_change, Fault::safety_status_changed, {}, "safety"},
                      FaultCase{SimFault::program_pause, Fault::pause_timeout, {}, "pause"},
                      FaultCase{SimFault::disconnect, Fault::connection_lost, {}, "disconnect"},
                      FaultCase{SimFault::freeze, Fault::stale_data, {}, "freeze"},
                      FaultCase{SimFault::latency, Fault::stale_data, {}, "latency"},
                      FaultCase{SimFault::joint_offset, Fault::tracking_error, {}, "tracking"},
                      FaultCase{SimFault::malformed, Fault::protocol_error, MalformedKind::short_length, "short_length"},
                      FaultCase{SimFault::malformed, Fault::protocol_error, MalformedKind::unknown_type, "unknown_type"},
                      FaultCase{SimFault::malformed, Fault::protocol_error, MalformedKind::short_payload, "short_payload"},
                      FaultCase{SimFault::malformed, Fault::protocol_error, MalformedKind::oversize, "oversize"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(SimExecutor, InUseRegisterIsRejectedBeforeAnyMotion) {
  auto so = lockstep_options();
  so.in_use_field = "input_double_register_27";
  UrSim sim(so);
  sim.start();
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
  const ExecutionResult res = ex.run(ring_path(home_tcp(sim, so), 1.0, 2.0));
  sim.stop();
  EXPECT_EQ(res.fault, Fault::setup_rejected);
  EXPECT_NE(res.message.find("IN_USE"), std::string::npos) << res.message;
  EXPECT_NE(res.message.find("input_double_register_27"), std::string::npos) << res.message;
  const auto ev = sim.events();
  EXPECT_EQ(index_of_first(ev, SimEvent::program_started), ev.size());
  EXPECT_EQ(index_of_first(ev, SimEvent::target_received), ev.size());
}

TEST(SimExecutor, UnreachableOrTooFastPathIsRefusedBeforeMoving) {
  auto so = lockstep_options();
  UrSim sim(so);
  sim.start();
  {
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
    RobotPath far = ring_path(home_tcp(sim, so), 1.0, 2.0);
    far.X_BC.back().translation() += Vec3<double>(800, 0, 0);   // beyond the 500 mm reach
    const auto res = ex.run(far);
    EXPECT_EQ(res.fault, Fault::precheck_failed);
    EXPECT_NE(res.message.find("sample"), std::string::npos) << res.message;
  }
  {
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
    const auto res = ex.run(ring_path(home_tcp(sim, so), 50.0, 2000.0));   // 2 m/s: joint speed limits
    EXPECT_EQ(res.fault, Fault::precheck_failed);
    EXPECT_NE(res.message.find("speed"), std::string::npos) << res.message;
  }
  sim.stop();
  const auto ev = sim.events();
  EXPECT_EQ(index_of_first(ev, SimEvent::program_started), ev.size());
  EXPECT_EQ(index_of_first(ev, SimEvent::target_received), ev.size());
}

TEST(SimExecutor, RetractFollowsTheMeasuredBurAxisOnlyWhenAsked) {
  // The arm stands tilted (wrist 2 turned by 0.3 rad), so the bur axis is not the base z: the retract
  // must go along the measured TCP z, 2 mm, whatever the plan says.
  auto so = lockstep_options();
  so.q_initial[4] += 0.3;
  UrSim sim(so);
  sim.start();
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
  const Isometry3<double> X0 = home_tcp(sim, so);
  const Vec3<double> axis = X0.linear().col(2);
  ASSERT_LT(std::abs(axis.z()), 0.99);   // really tilted away from the base z
  const auto res = ex.retract(2.0, 5.0);
  ASSERT_TRUE(res.completed) << res.message;
  // Refused without a distance, before anything connects.
  RtdeConnection conn2(connection_options(sim));
  Executor ex2(conn2, arm_model(sim), test_X_FC(), executor_options());
  EXPECT_EQ(ex2.retract(0.0, 5.0).fault, Fault::precheck_failed);
  sim.stop();
  const Isometry3<double> X1 = pose::forward(sim.true_model(), sim.actual_q()) * test_X_FC();
  EXPECT_NEAR((X1.translation() - X0.translation() - 2.0 * axis).norm(), 0.0, 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(X1.linear().transpose() * X0.linear()).angle(), 0.0, 1e-9);
  // Every sample on the way lies on the axis line (no sideways motion in the material).
  for (const auto& t : sim.trace()) {
    const Vec3<double> d = t.p_BC - X0.translation();
    EXPECT_LE((d - d.dot(axis) * axis).norm(), 1e-6);
  }
  EXPECT_NEAR(res.path_cycles(), std::ceil(0.4 / ur_control_period_s), 1.0);
}

TEST(SimExecutor, ConsecutiveSessionsIgnoreLeftoverCommands) {
  auto so = lockstep_options();
  UrSim sim(so);
  sim.start();
  for (int session = 0; session < 3; ++session) {
    if (session == 2) {
      // Leave "stop" in the command register, as an aborted session does.
      toothprep::ur3e::rtde::RtdeClient c;
      c.connect("127.0.0.1", sim.rtde_port());
      c.negotiate_protocol();
      const auto r = c.setup_inputs({"input_int_register_25"});
      c.start();
      c.send(r, {std::int32_t{3}});
      c.setup_outputs({"input_int_register_25"}, 125);
      toothprep::ur3e::rtde::DataPackage p;
      for (int k = 0; k < 100; ++k)
        if (c.receive(p, 1.0) == toothprep::ur3e::rtde::RtdeClient::Status::data && std::get<std::int32_t>(p.values[0]) == 3) break;
      c.close();
    }
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
    Isometry3<double> X0 = pose::forward(sim.true_model(), sim.actual_q()) * test_X_FC();
    const auto res = ex.run(ring_path(X0, 0.5, 2.0, 20));
    ASSERT_TRUE(res.completed) << "session " << session << ": " << to_string(res.fault) << ": " << res.message;
  }
  sim.stop();
}
