// The dashboard client and the pre-flight against the simulator's dashboard server: remote control,
// power and brakes, protective stop (refused unlock within 5 s, then unlocked), emergency stop,
// a running program — each named in words with what to do on the teach pendant; in Local control the
// controller refuses commands and drops programs, and nothing moves.
#include <gtest/gtest.h>

#include "sim_fixture.hpp"
#include "toothprep/ur/dashboard.hpp"

using namespace ur3e_test;
using namespace toothprep::ur3e::dashboard;

namespace {
UrSimOptions paced() {
  auto o = lockstep_options();
  o.time_scale = 1.0;
  return o;
}

PreflightReport run_preflight(UrSim& sim, const PreflightOptions& po = {}) {
  DashboardClient d;
  d.connect("127.0.0.1", sim.dashboard_port());
  return preflight(d, po);
}
}  // namespace

TEST(Dashboard, GreetingCommandsAndReplies) {
  UrSim sim(paced());
  sim.start();
  DashboardClient d;
  d.connect("127.0.0.1", sim.dashboard_port());
  EXPECT_EQ(d.command("robotmode"), "Robotmode: RUNNING");
  EXPECT_EQ(d.command("safetystatus"), "Safetystatus: NORMAL");
  EXPECT_EQ(d.command("is in remote control"), "true");
  EXPECT_EQ(d.command("programState"), "STOPPED <unnamed>");
  EXPECT_EQ(d.command("get robot model"), "UR3");
  EXPECT_EQ(d.command("no such command"), "could not understand: 'no such command'");
  EXPECT_EQ(d.command("quit"), "Disconnected");
  sim.stop();
  // Not a dashboard server: the RTDE port greets with nothing.
  UrSim sim2(paced());
  sim2.start();
  DashboardClient bad;
  EXPECT_THROW(bad.connect("127.0.0.1", sim2.rtde_port(), 0.3), IoError);
  sim2.stop();
}

TEST(Dashboard, ReadyArmPassesThePreflight) {
  UrSim sim(paced());
  sim.start();
  const auto r = run_preflight(sim);
  sim.stop();
  EXPECT_TRUE(r.ready) << r.problem;
  EXPECT_EQ(r.issue, PreflightIssue::none);
  EXPECT_EQ(r.remote_control, 1);
  EXPECT_EQ(r.robot_mode, "RUNNING");
  EXPECT_NE(r.polyscope_version.find("5.11.6"), std::string::npos);
}

TEST(Dashboard, LocalControlIsRefusedInWordsAndNothingMoves) {
  auto o = lockstep_options();
  o.remote_control = false;
  UrSim sim(o);
  sim.start();
  const auto r = run_preflight(sim, PreflightOptions{.power_on = true});
  EXPECT_FALSE(r.ready);
  EXPECT_EQ(r.issue, PreflightIssue::local_control);
  EXPECT_NE(r.problem.find("Local control"), std::string::npos) << r.problem;
  EXPECT_NE(r.action.find("Remote Control"), std::string::npos) << r.action;
  {
    // The dashboard answers commands that change the arm with "not in remote control".
    DashboardClient d;
    d.connect("127.0.0.1", sim.dashboard_port());
    EXPECT_NE(d.command("power on").find("not in remote control"), std::string::npos);
    EXPECT_NE(d.command("unlock protective stop").find("not in remote control"), std::string::npos);
  }
  // Without a pre-flight, the program sent on the script port is dropped: the executor says so.
  RtdeConnection conn(connection_options(sim));
  auto eo = executor_options();
  eo.ready_timeout_cycles = 200;
  Executor ex(conn, arm_model(sim), test_X_FC(), eo);
  const auto res = ex.run(ring_path(home_tcp(sim, o), 1.0, 2.0));
  sim.stop();
  EXPECT_EQ(res.fault, Fault::program_not_ready);
  EXPECT_EQ(res.stage, Stage::program);
  EXPECT_NE(res.message.find("Local control"), std::string::npos) << res.message;
  const auto ev = sim.events();
  EXPECT_LT(index_of_first(ev, SimEvent::script_refused_local), ev.size());
  EXPECT_EQ(index_of_first(ev, SimEvent::program_started), ev.size());
  EXPECT_EQ(index_of_first(ev, SimEvent::target_received), ev.size());
  // No state-changing command reached the arm.
  EXPECT_EQ(index_of_first(ev, SimEvent::powered_on), ev.size());
}

TEST(Dashboard, PoweredOffArmIsPoweredOnOnlyWhenAsked) {
  auto o = paced();
  o.robot_mode = 3;   // POWER_OFF
  UrSim sim(o);
  sim.start();
  const auto r1 = run_preflight(sim);
  EXPECT_EQ(r1.issue, PreflightIssue::powered_off);
  EXPECT_NE(r1.action.find("--power-on"), std::string::npos) << r1.action;
  EXPECT_EQ(sim.robot_mode(), 3);   // nothing was changed
  const auto r2 = run_preflight(sim, PreflightOptions{.power_on = true});
  EXPECT_TRUE(r2.ready) << r2.problem;
  EXPECT_EQ(sim.robot_mode(), 7);
  sim.stop();
  const auto ev = sim.events();
  EXPECT_LT(index_of_first(ev, SimEvent::powered_on), index_of_first(ev, SimEvent::brakes_released));
}

TEST(Dashboard, ProtectiveStopUnlockRefusedWithinFiveSecondsThenUnlocked) {
  auto o = paced();
  o.safety = 3;
  o.unlock_delay_s = 60;   // the controller refuses the unlock this early
  UrSim sim(o);
  sim.start();
  const auto r1 = run_preflight(sim);
  EXPECT_EQ(r1.issue, PreflightIssue::protective_stop);
  EXPECT_NE(r1.action.find("Enable"), std::string::npos) << r1.action;
  const auto r2 = run_preflight(sim, PreflightOptions{.unlock_protective_stop = true});
  EXPECT_EQ(r2.issue, PreflightIssue::protective_stop);
  EXPECT_NE(r2.problem.find("Cannot unlock protective stop until 5s"), std::string::npos) << r2.problem;
  EXPECT_EQ(sim.safety_status(), 3);
  sim.stop();
  auto o2 = paced();
  o2.safety = 3;
  UrSim sim2(o2);   // unlock_delay_s = 0 in the fixture
  sim2.start();
  const auto r3 = run_preflight(sim2, PreflightOptions{.unlock_protective_stop = true});
  EXPECT_TRUE(r3.ready) << r3.problem;
  EXPECT_EQ(sim2.safety_status(), 1);
  sim2.stop();
}

TEST(Dashboard, EmergencyStopAndRunningProgramAreNamed) {
  auto o = paced();
  o.safety = 7;
  UrSim sim(o);
  sim.start();
  const auto r = run_preflight(sim, PreflightOptions{.power_on = true, .unlock_protective_stop = true});
  sim.stop();
  EXPECT_EQ(r.issue, PreflightIssue::emergency_stop);
  EXPECT_NE(r.problem.find("ROBOT_EMERGENCY_STOP"), std::string::npos);
  EXPECT_NE(r.action.find("emergency-stop button"), std::string::npos);
  auto o2 = paced();
  o2.program_state = "PLAYING";
  UrSim sim2(o2);
  sim2.start();
  const auto r2 = run_preflight(sim2);
  sim2.stop();
  EXPECT_EQ(r2.issue, PreflightIssue::program_running);
  EXPECT_NE(r2.action.find("--stop-running-program"), std::string::npos);
}
