// The arm as an integrator runs it, against the loopback simulator in lock-step (controller time):
// calibrated kinematics against nominal ones, TCP and payload declared by the program, a pause that
// holds, a pause that times out, a speed-slider change, a protective stop followed by a resume along
// the measured bur axis, a resume index beyond the path, the 500 Hz run log, and the executor on every
// robot model (UR3e, UR5e, UR10e, a DH arm). Each fault path ends with no motion command after it.
#include <sstream>

#include "sim_fixture.hpp"
#include "toothprep/pose/dh_model.hpp"
#include "toothprep/pose/ur_models.hpp"
#include "toothprep/robot/payload.hpp"
#include "toothprep/robot/run_log.hpp"
#include "toothprep/ur/dashboard.hpp"

using namespace ur3e_test;

namespace {

/// The path part of a run's trace: samples whose applied sequence is a path target of `r`.
std::pair<std::int32_t, std::int32_t> path_seqs(const ExecutionResult& r) {
  return {r.first_seq + static_cast<std::int32_t>(r.plan.approach_samples),
          r.first_seq + static_cast<std::int32_t>(r.plan.q.size()) - 1};
}

std::size_t count_kind(const std::vector<SimEvent>& ev, SimEvent::Kind k) { return count_after(ev, 0, k); }

}  // namespace

// Build 1: with the arm's calibration the bur follows the plan; with nominal kinematics it does not —
// by the amount the calibration corrects — and the model check refuses nominal kinematics before motion.
TEST(SimCalibration, CalibratedKinematicsFollowWithinTenMicronsNominalDoesNot) {
  auto so = lockstep_options();   // serves pose::example_calibration(ur3e): tenths of a mm, mrad
  UrSim sim(so);
  sim.start();
  const auto cal = primary::read_calibration("127.0.0.1", sim.primary_port());
  EXPECT_EQ(cal, sim.served_calibration());
  const auto calibrated = pose::calibrated_model(pose::ur3e<double>(), cal);
  const auto nominal = pose::ur3e<double>();
  const double correction = pose::kinematics_deviation(nominal, calibrated).max_position_mm;
  EXPECT_GT(correction, 0.3);   // realistic: the calibration moves the flange by tenths of a mm or more
  EXPECT_LT(correction, 3.0);
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0, 60);

  // 1. Calibrated: executed (true) TCP on the planned path within 0.01 mm, model error at rounding level.
  ExecutionResult with;
  {
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, calibrated, test_X_FC(), executor_options());
    with = ex.run(path);
  }
  ASSERT_TRUE(with.completed) << to_string(with.fault) << ": " << with.message;
  const auto tr1 = sim.trace();
  const auto [a1, b1] = path_seqs(with);
  const double dev_calibrated = max_path_deviation(tr1, path, a1, b1);
  EXPECT_LE(dev_calibrated, 0.01);
  EXPECT_LE(with.max_model_error_mm, 1e-6);

  // 2. Nominal with the model check off (what a driver without calibration does): the bur misses the
  // plan by the calibration's correction at this pose.
  ExecutionResult without;
  {
    auto eo = executor_options();
    eo.model_tolerance_mm = 0;
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, nominal, test_X_FC(), eo);
    without = ex.run(path);
  }
  ASSERT_TRUE(without.completed) << without.message;
  const auto tr2 = sim.trace();
  const auto [a2, b2] = path_seqs(without);
  const double dev_nominal = max_path_deviation(tr2, path, a2, b2, tr1.size());
  EXPECT_GT(dev_nominal, 0.1) << "nominal kinematics should miss the path by the calibration's correction";
  std::printf("executed TCP vs plan: calibrated %.6f mm, nominal %.3f mm (calibration corrects up to %.3f mm)\n",
              dev_calibrated, dev_nominal, correction);

  // 3. Nominal with the default model check: refused once the program reports ready, before any target.
  const auto before = sim.events().size();
  {
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, nominal, test_X_FC(), executor_options());
    const auto r = ex.run(path);
    EXPECT_EQ(r.fault, Fault::kinematics_mismatch) << r.message;
    EXPECT_EQ(r.stage, Stage::program);
    EXPECT_EQ(r.targets_sent, 0);
    EXPECT_NE(r.message.find("calibrated kinematics"), std::string::npos) << r.message;
  }
  sim.wait_for_event(SimEvent::script_stop, 1.0);
  sim.stop();
  const auto ev = sim.events();
  EXPECT_EQ(count_after(ev, before, SimEvent::target_received), 0u);
}

TEST(SimCalibration, ServedKinematicsInfoParsesAndACorruptChecksumIsNamed) {
  auto so = lockstep_options();
  so.corrupt_checksum = true;
  UrSim sim(so);
  sim.start();
  const auto live = primary::read_calibration("127.0.0.1", sim.primary_port());
  sim.stop();
  const auto recorded = pose::example_calibration(pose::ur3e<double>());
  const std::string diff = pose::compare_calibration(live, recorded);
  EXPECT_NE(diff.find("joint 3 checksum"), std::string::npos) << diff;
  EXPECT_EQ(diff.find("joint 1"), std::string::npos) << diff;   // only what differs is named
  EXPECT_EQ(pose::compare_calibration(recorded, recorded), "");
  // The DH values themselves are the arm's.
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(live.d_m[i], recorded.d_m[i]);
}

// Build 2: the program declares the handpiece's TCP and payload; the controller holds them.
TEST(SimTcpPayload, ProgramSetsTcpAndPayloadFromTheHandpiece) {
  const auto hp = pose::default_handpiece();
  const Payload pl = estimate_payload(hp);
  EXPECT_GT(pl.mass_kg, 0.05);
  EXPECT_LT(pl.mass_kg, 0.3);
  auto so = lockstep_options();
  so.X_FC = Isometry3<double>::Identity();   // the controller starts with a bare flange
  UrSim sim(so);
  sim.start();
  auto eo = executor_options();
  eo.program.payload_kg = pl.mass_kg;
  eo.program.payload_cog_F_mm = pl.cog_F_mm;
  const Isometry3<double> X_FC = hp.X_FH();
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), X_FC, eo);
  const auto res = ex.retract(0.5, 2.0);
  ASSERT_TRUE(res.completed) << to_string(res.fault) << ": " << res.message;
  sim.stop();
  EXPECT_LE((sim.tcp().translation() - X_FC.translation()).norm(), 1e-6);
  EXPECT_LE(Eigen::AngleAxisd(sim.tcp().linear().transpose() * X_FC.linear()).angle(), 1e-8);
  EXPECT_NEAR(sim.payload_kg(), pl.mass_kg, 1e-9);
  EXPECT_LE((sim.payload_cog_mm() - pl.cog_F_mm).norm(), 1e-6);
  EXPECT_LE(res.max_model_error_mm, 1e-6);   // actual_TCP_pose is computed with that TCP
}

// Build 5: a pause holds (the arm stands, no targets), then the run continues on the path.
TEST(SimOperation, PauseHoldsAndContinues) {
  auto so = lockstep_options();
  so.fault = SimFault::program_pause;
  so.fault_at_target = 300;
  so.resume_after_cycles = 500;   // 1 s
  UrSim sim(so);
  sim.start();
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0);
  const auto res = ex.run(path);
  sim.stop();
  ASSERT_TRUE(res.completed) << to_string(res.fault) << ": " << res.message;
  EXPECT_EQ(res.holds, 1);
  EXPECT_NEAR(res.hold_time_s, 1.0, 0.02);
  const double planned = std::ceil(path.duration_s() / ur_control_period_s - 1e-9);
  EXPECT_NEAR(res.path_cycles(), planned + 500, 5);
  const auto tr = sim.trace();
  const auto [a, b] = path_seqs(res);
  EXPECT_LE(max_path_deviation(tr, path, a, b), 0.01);
  // While paused the arm stood still and no target arrived.
  const auto ev = sim.events();
  const std::size_t p0 = index_of_first(ev, SimEvent::program_paused), p1 = index_of_first(ev, SimEvent::program_resumed);
  ASSERT_LT(p0, p1);
  ASSERT_LT(p1, ev.size());
  for (std::size_t i = p0; i < p1; ++i) EXPECT_NE(ev[i].kind, SimEvent::target_received) << "target while paused";
  for (const auto& t : tr)
    if (t.cycle > ev[p0].cycle && t.cycle < ev[p1].cycle) {
      EXPECT_EQ(t.applied_seq, 0);
    }
}

TEST(SimOperation, PauseLongerThanTheTimeoutStopsWithNoMotionAfter) {
  auto so = lockstep_options();
  so.fault = SimFault::program_pause;
  so.fault_at_target = 300;   // never resumed
  UrSim sim(so);
  sim.start();
  auto eo = executor_options();
  eo.pause_timeout_s = 0.5;
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), test_X_FC(), eo);
  const auto res = ex.run(ring_path(home_tcp(sim, so), 1.0, 2.0));
  sim.wait_for_event(SimEvent::script_stop, 1.0);
  sim.stop();
  EXPECT_EQ(res.fault, Fault::pause_timeout) << res.message;
  EXPECT_EQ(res.stage, Stage::motion);
  EXPECT_NE(res.message.find("PAUSED (4)"), std::string::npos) << res.message;   // modes by name
  EXPECT_NE(res.message.find("last plan point acknowledged"), std::string::npos) << res.message;
  EXPECT_GE(res.last_plan_index, 0);
  EXPECT_NEAR(res.fault_time_s - static_cast<double>(sim.fault_cycle()) * ur_control_period_s, 0.5, 0.01);
  const auto ev = sim.events();
  const std::size_t fi = index_of_first(ev, SimEvent::fault_injected);
  EXPECT_EQ(count_after(ev, fi, SimEvent::target_received), 0u);
  EXPECT_FALSE(sim.program_running());
  EXPECT_EQ(ex.run(ring_path(home_tcp(sim, so), 1.0, 2.0)).targets_sent, 0);   // latched
}

TEST(SimOperation, SpeedSliderSlowsThePathInsteadOfAborting) {
  auto so = lockstep_options();
  so.fault = SimFault::speed_slider;
  so.fault_at_target = 300;
  so.fault_speed_scaling = 0.5;
  UrSim sim(so);
  sim.start();
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), test_X_FC(), executor_options());
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0);
  const auto res = ex.run(path);
  sim.stop();
  ASSERT_TRUE(res.completed) << to_string(res.fault) << ": " << res.message;
  EXPECT_NEAR(res.min_speed_scaling, 0.5, 1e-12);
  const double planned = std::ceil(path.duration_s() / ur_control_period_s - 1e-9);
  // 300 cycles at full speed, the rest at half speed: about twice as many cycles for it.
  const double expected = 300 + 2 * (planned - 300);
  EXPECT_NEAR(res.path_cycles(), expected, 0.01 * expected);
  const auto tr = sim.trace();
  const auto [a, b] = path_seqs(res);
  EXPECT_LE(max_path_deviation(tr, path, a, b), 0.01);
  // The TCP speed after the change: half the feed (2 mm/s -> 1 mm/s), over whole seconds of trace.
  double len = 0, t0 = -1, t1 = -1;
  for (std::size_t i = 1; i < tr.size(); ++i)
    if (tr[i].speed_scaling == 0.5 && tr[i - 1].speed_scaling == 0.5 && tr[i].applied_seq >= a && tr[i].applied_seq <= b - 2) {
      len += (tr[i].p_BC - tr[i - 1].p_BC).norm();
      if (t0 < 0) t0 = static_cast<double>(tr[i - 1].cycle) * ur_control_period_s;
      t1 = static_cast<double>(tr[i].cycle) * ur_control_period_s;
    }
  ASSERT_GT(t1 - t0, 1.0);
  EXPECT_NEAR(len / (t1 - t0), 1.0, 0.02);
}

// Build 5: after a protective stop the run resumes at the plan point it stopped at: retract along the
// measured bur axis, transfer, approach along the plan's axis, then the plan on its path.
TEST(SimOperation, ProtectiveStopThenResumeAlongTheBurAxis) {
  auto so = lockstep_options();
  so.fault = SimFault::protective_stop;
  so.fault_at_target = 300;
  UrSim sim(so);
  sim.start();
  const auto model = arm_model(sim);
  RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0);
  ExecutionResult first;
  {
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, model, test_X_FC(), executor_options());
    first = ex.run(path);
  }
  EXPECT_EQ(first.fault, Fault::protective_stop);
  EXPECT_NE(first.message.find("PROTECTIVE_STOP (3)"), std::string::npos) << first.message;
  ASSERT_GE(first.last_plan_index, 1);
  sim.wait_for_event(SimEvent::script_stop, 1.0);
  {
    const auto ev = sim.events();
    EXPECT_EQ(count_after(ev, index_of_first(ev, SimEvent::fault_injected), SimEvent::target_received), 0u);
  }
  // The operator inspects, then unlocks through the dashboard.
  {
    dashboard::DashboardClient d;
    d.connect("127.0.0.1", sim.dashboard_port());
    dashboard::PreflightOptions po;
    po.unlock_protective_stop = true;
    const auto pr = dashboard::preflight(d, po);
    ASSERT_TRUE(pr.ready) << pr.problem;
  }
  const std::size_t trace_from = sim.trace().size();
  const Isometry3<double> X_stop = pose::forward(model, sim.actual_q()) * test_X_FC();
  const std::int64_t K = first.last_plan_index;
  ExecutionResult again;
  {
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, model, test_X_FC(), executor_options());
    again = ex.resume(path, K);
  }
  sim.stop();
  ASSERT_TRUE(again.completed) << to_string(again.fault) << ": " << again.message;
  const auto tr = sim.trace();
  // (a) It first moves along the measured bur axis, out of the material.
  const Vec3<double> axis = X_stop.linear().col(2);
  bool moved = false;
  for (std::size_t i = trace_from; i < tr.size() && !moved; ++i) {
    const Vec3<double> d = tr[i].p_BC - X_stop.translation();
    if (d.norm() < 1e-6) continue;
    moved = true;
    EXPECT_GT(d.dot(axis), 0.0);
    EXPECT_LE((d - d.dot(axis) * axis).norm(), 1e-6) << "the first motion is not along the bur axis";
  }
  EXPECT_TRUE(moved);
  // (b) From plan point K on, the bur is on the planned path; the resumed part covers K..end.
  std::size_t k_sample = 0;
  while (k_sample < again.plan.plan_index.size() && again.plan.plan_index[k_sample] != K) ++k_sample;
  ASSERT_LT(k_sample, again.plan.plan_index.size());
  const std::int32_t seq_K = again.first_seq + static_cast<std::int32_t>(k_sample);
  const std::int32_t seq_end = again.first_seq + static_cast<std::int32_t>(again.plan.q.size()) - 1;
  EXPECT_LE(max_path_deviation(tr, path, seq_K, seq_end, trace_from), 0.01);
  EXPECT_EQ(again.plan.plan_index.back(), path.index_of(path.X_BC.size() - 1));
  EXPECT_EQ(again.last_plan_index, path.index_of(path.X_BC.size() - 1));
}

TEST(SimOperation, ResumeIndexBeyondThePathIsRefusedBeforeConnecting) {
  auto so = lockstep_options();
  UrSim sim(so);
  sim.start();
  const auto model = arm_model(sim);
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0);
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, model, test_X_FC(), executor_options());
  const auto res = ex.resume(path, 5000);
  sim.stop();
  EXPECT_EQ(res.fault, Fault::precheck_failed);
  EXPECT_EQ(res.stage, Stage::plan);
  EXPECT_NE(res.message.find("beyond the path"), std::string::npos) << res.message;
  const auto ev = sim.events();
  EXPECT_EQ(count_kind(ev, SimEvent::rtde_connected), 0u);
  EXPECT_EQ(count_kind(ev, SimEvent::program_started), 0u);
}

TEST(SimOperation, RunLogHasOneRowPerStateWithPlanIndexAndModes) {
  auto so = lockstep_options();
  UrSim sim(so);
  sim.start();
  std::ostringstream csv;
  CsvRunLog log(csv);
  auto eo = executor_options();
  eo.run_log = &log;
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm_model(sim), test_X_FC(), eo);
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0, 30);
  const auto res = ex.run(path);
  sim.stop();
  ASSERT_TRUE(res.completed) << res.message;
  EXPECT_FALSE(log.failed());
  // One row per state while streaming: at least one per target.
  EXPECT_GE(log.rows(), static_cast<std::size_t>(res.targets_sent));
  EXPECT_LE(log.rows(), static_cast<std::size_t>(res.targets_sent) + 10);
  std::istringstream in(csv.str());
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(std::count(header.begin(), header.end(), ',') + 1, 5 + 12 + 12 + 6);
  double t_prev = -1;
  long long idx_prev = -1, idx_last = -1, rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 35u) << line;
    const double t = std::stod(f[0]);
    EXPECT_GT(t, t_prev);   // 500 Hz, strictly increasing controller time
    t_prev = t;
    const long long idx = std::stoll(f[2]);
    if (f[1] == std::string("path")) {
      EXPECT_GE(idx, idx_prev);
      idx_prev = idx;
    }
    idx_last = idx;
    EXPECT_EQ(f[29], "1.0000");   // speed scaling
    EXPECT_EQ(f[30], "7");        // robot mode RUNNING
    EXPECT_EQ(f[32], "1");        // safety status NORMAL
    EXPECT_EQ(f[33], "2");        // runtime state PLAYING
    // Target and actual TCP agree to the tracking figure.
    const Vec3<double> pt(std::stod(f[17]), std::stod(f[18]), std::stod(f[19]));
    const Vec3<double> pa(std::stod(f[23]), std::stod(f[24]), std::stod(f[25]));
    EXPECT_LE((pt - pa).norm(), 0.01);
    ++rows;
  }
  EXPECT_EQ(static_cast<std::size_t>(rows), log.rows());
  EXPECT_EQ(idx_last, 30);   // the last plan point
}

// Build 6: the executor on every model, against a simulated arm of that model.
struct ModelCase {
  const char* name;
  pose::UrModel<double> (*nominal)();
  bool calibrated;   // calibrated DhModel from the primary interface, else the analytic UrModel (nominal arm)
};

class SimModels : public ::testing::TestWithParam<ModelCase> {};

TEST_P(SimModels, RingFollowedWithinTenMicrons) {
  const auto mc = GetParam();
  auto so = lockstep_options();
  so.nominal = mc.nominal();
  if (!mc.calibrated) so.calibration = pose::nominal_calibration(so.nominal);
  UrSim sim(so);
  sim.start();
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0, 40);
  ExecutionResult res;
  RtdeConnection conn(connection_options(sim));
  if (mc.calibrated) {
    Executor ex(conn, arm_model(sim, so.nominal), test_X_FC(), executor_options());
    res = ex.run(path);
  } else {
    Executor ex(conn, so.nominal, test_X_FC(), executor_options());
    res = ex.run(path);
  }
  sim.stop();
  ASSERT_TRUE(res.completed) << mc.name << ": " << to_string(res.fault) << ": " << res.message;
  const auto [a, b] = path_seqs(res);
  EXPECT_LE(max_path_deviation(sim.trace(), path, a, b), 0.01) << mc.name;
  EXPECT_LE(res.max_model_error_mm, 1e-6) << mc.name;
}

INSTANTIATE_TEST_SUITE_P(Arms, SimModels,
                         ::testing::Values(ModelCase{"ur3e_nominal", &pose::ur3e<double>, false},
                                           ModelCase{"ur5e_nominal", &pose::ur5e<double>, false},
                                           ModelCase{"ur10e_nominal", &pose::ur10e<double>, false},
                                           ModelCase{"ur5e_calibrated", &pose::ur5e<double>, true},
                                           ModelCase{"ur10e_calibrated", &pose::ur10e<double>, true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(SimModels, DhArmFromAFileDrivesTheSimulatedArm) {
  // A DH table (UR3e structure with its own offsets, θ offsets included) as the arm; the executor
  // instantiated with DhModel from the same text, seeded by its UR-type approximation.
  const std::string text =
      "name test arm\nseed auto\n"
      "joint 0.2 151.5 1.5712 0.002\njoint -243.1 0.3 0.001 -0.003\njoint -213.6 -0.2 -0.0008 0.004\n"
      "joint 0.1 131.4 1.5700 0.001\njoint -0.2 85.2 -1.5715 -0.002\njoint 0 92.3 0.0005 0.003\n";
  const auto arm = pose::parse_dh<double>(text, "test arm");
  ASSERT_TRUE(arm.seed.has_value());
  auto so = lockstep_options();
  so.arm = arm;
  UrSim sim(so);
  sim.start();
  const RobotPath path = ring_path(home_tcp(sim, so), 1.0, 2.0, 40);
  RtdeConnection conn(connection_options(sim));
  Executor ex(conn, arm, test_X_FC(), executor_options());
  const auto res = ex.run(path);
  sim.stop();
  ASSERT_TRUE(res.completed) << to_string(res.fault) << ": " << res.message;
  const auto [a, b] = path_seqs(res);
  EXPECT_LE(max_path_deviation(sim.trace(), path, a, b), 0.01);
}
