// End to end: plan a phantom molar → yaw framing → registration into the UR3e base → executor →
// RTDE → loopback simulator (lock-step, controller time). Two windows of the plan are run (the entry
// from the safe point and a stretch of the axial stage, ~3 s each, to keep the test short): the
// simulated bur tip follows the planned path within 0.01 mm at the planned feeds and each window takes
// its planned time within 1 % in controller cycles.
#include "sim_fixture.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/yaw_frame.hpp"

using namespace ur3e_test;

namespace {

/// Points [i0, i1] of the toolpath as a robot path with times from 0.
RobotPath window(const RobotPath& full, std::size_t i0, std::size_t i1) {
  RobotPath w;
  w.tooth_z_B = full.tooth_z_B;
  for (std::size_t i = i0; i <= i1 && i < full.X_BC.size(); ++i) {
    w.X_BC.push_back(full.X_BC[i]);
    w.time_s.push_back(full.time_s[i] - full.time_s[i0]);
  }
  return w;
}

std::size_t index_after(const RobotPath& p, std::size_t i0, double seconds) {
  std::size_t i = i0;
  while (i + 1 < p.time_s.size() && p.time_s[i + 1] - p.time_s[i0] <= seconds) ++i;
  return i;
}

}  // namespace

TEST(PhantomEndToEnd, MolarPlanFollowedWithinTenMicronsInPlannedTime) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::molar;
  po.resolution_mm = 0.3;
  const auto pc = phantom::make_phantom(po);
  PlanInputs<double> in;
  in.tooth = ToothKind::molar;
  in.X_ST = pc.X_ST;
  in.finishing_line_S = pc.finishing_line_S;
  in.occlusal_axial_loop_S = pc.occlusal_axial_edge_S;
  PlanOptions<double> opt;
  opt.rays.num_directions = 120;
  opt.axial.max_layer_step_mm = 0.3;
  opt.occlusal.step_over_mm = 0.3;
  opt.prefinishing.depth_per_layer_mm = 1.0;
  auto res = plan_preparation(pc.prepared, in, opt);
  ASSERT_TRUE(res.ok) << res.reason;
  pose::yaw_frame(res.toolpath);
  // The tooth 200 mm out along −x and −y of the base, 150 mm up, upright (tooth +z = base +z).
  Isometry3<double> X_BS = Isometry3<double>::Identity();
  X_BS.translation() = Vec3<double>(-200, -200, 150);
  const RobotPath full = robot_path(res.toolpath, X_BS);
  const Isometry3<double> X_FC = pose::default_handpiece().X_FH();

  std::size_t axial0 = 0;
  while (axial0 < res.toolpath.points.size() && res.toolpath.points[axial0].segment != Segment::axial) ++axial0;
  ASSERT_LT(axial0, res.toolpath.points.size());
  const std::vector<std::pair<std::size_t, std::size_t>> windows = {{0, index_after(full, 0, 3.0)},
                                                                   {axial0, index_after(full, axial0, 3.0)}};
  auto so = lockstep_options();
  so.X_FC = X_FC;
  UrSim sim(so);
  sim.start();
  std::vector<ExecutionResult> results;
  std::vector<RobotPath> paths;
  for (const auto& [i0, i1] : windows) {
    paths.push_back(window(full, i0, i1));
    RtdeConnection conn(connection_options(sim));
    Executor ex(conn, arm_model(sim), X_FC, executor_options());
    results.push_back(ex.run(paths.back()));
    if (!results.back().completed) {
      for (const auto& l : results.back().log) std::printf("  %s\n", l.c_str());
      for (const auto& e : sim.events())
        if ((e.kind != SimEvent::target_received && e.kind != SimEvent::target_applied && e.kind != SimEvent::command_received))
          std::printf("  sim %lld %s %d %s\n", e.cycle, std::string(to_string(e.kind)).c_str(), e.value, e.detail.c_str());
    }
    ASSERT_TRUE(results.back().completed) << "window " << results.size() - 1 << ": " << to_string(results.back().fault)
                                          << ": " << results.back().message;
  }
  sim.stop();
  const auto trace = sim.trace();
  for (std::size_t w = 0; w < windows.size(); ++w) {
    const auto& r = results[w];
    const auto& path = paths[w];
    const double planned = std::ceil(path.duration_s() / ur_control_period_s - 1e-9);
    EXPECT_NEAR(r.path_cycles(), planned, 0.01 * planned) << "window " << w;
    // The simulated TCP during this window's path part (after its approach).
    const std::int32_t first = r.first_seq + static_cast<std::int32_t>(r.plan.approach_samples);
    const std::int32_t last = r.first_seq + static_cast<std::int32_t>(r.plan.q.size()) - 1;
    double max_dev = 0;
    long long c0 = -1, c1 = -1;
    std::size_t n = 0;
    // Sequence numbers restart per run; the windows are separated by program starts in time order,
    // so take the trace samples between this run's first and last applied sequence in order.
    std::size_t start_at = 0;
    if (w > 0) {
      for (std::size_t i = 0; i < trace.size(); ++i)
        if (trace[i].applied_seq == results[w - 1].first_seq + static_cast<std::int32_t>(results[w - 1].plan.q.size()) - 1)
          start_at = i + 1;
    }
    for (std::size_t i = start_at; i < trace.size(); ++i) {
      const auto& t = trace[i];
      if (t.applied_seq < first || t.applied_seq > last) continue;
      if (c0 < 0) c0 = t.cycle;
      c1 = t.cycle;
      ++n;
      max_dev = std::max(max_dev, distance_to_path(path, t.p_BC));
      if (t.applied_seq == last) break;
    }
    EXPECT_EQ(static_cast<double>(n), planned + 1) << "window " << w;
    EXPECT_NEAR(static_cast<double>(c1 - c0), planned, 0.01 * planned) << "window " << w;
    EXPECT_LE(max_dev, 0.01) << "window " << w << ": simulated bur tip left the plan by " << max_dev << " mm";
    EXPECT_LE(r.max_tracking_error_mm, 0.01);
  }
  // The feeds: the entry window runs at the entry feed (1.5 mm/s), the axial one at 1.4 mm/s.
  EXPECT_NEAR(res.toolpath.points[windows[0].second].feed_mm_s, 1.5, 1e-9);
  EXPECT_NEAR(res.toolpath.points[windows[1].second].feed_mm_s, 1.4, 1e-9);
}
