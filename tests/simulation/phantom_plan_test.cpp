// The planner's molar plan on the phantom, simulated: the prepared tooth matches the design away from
// the protection points, and the swept bur never enters the neighbours.
#include <gtest/gtest.h>

#include "toothprep/phantom/make_phantom.hpp"
#include "support/coarse_plan.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/simulation.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

// The planning tests' coarse density (120 directions, 0.3 mm layers and step-over) keeps the plan near
// 20k points; the simulation runs at 0.04 mm.
TEST(PhantomPlan, MolarSimulatedMatchesDesign) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::molar;
  po.resolution_mm = 0.3;
  const auto pc = phantom::make_phantom(po);
  const auto plan = test::coarse_phantom_plan(pc);
  ASSERT_TRUE(plan.ok) << plan.reason;
  const auto& tp = plan.toolpath;
  const auto sim = simulate_preparation(tp, pc.unprepared, pc.neighbours, SimulationOptions<double>{.resolution_mm = 0.04});
  EXPECT_EQ(sim.volume.inconsistent_rows, 0u);
  EXPECT_TRUE(sim.removal.neighbours_checked);
  EXPECT_EQ(sim.removal.neighbour_intersection_mm3, 0.0);
  EXPECT_TRUE(sim.removal.neighbour_contact_points.empty());
  EXPECT_NEAR(sim.stock_volume_mm3 - sim.prepared_volume_mm3, sim.removal.removed_total_mm3, 1e-6);
  EXPECT_GT(sim.removal.removed_by_segment_mm3[static_cast<int>(Segment::prefinishing)], 0);
  EXPECT_GT(sim.removal.removed_by_segment_mm3[static_cast<int>(Segment::occlusal)], 0);
  // The entry's last step ends on the first layer's first cutting point, inside the stock: at most a
  // sliver of stock (never the design, which the gate checks) is removed on the way in.
  EXPECT_LT(sim.removal.removed_by_segment_mm3[static_cast<int>(Segment::entry)], 0.01);
  // Deviation of the design from the simulated prepared tooth, away from protection points (within
  // r + 0.3 mm of their tool axis positions the plan trades conformity for protection).
  EvaluationOptions<double> eo;
  eo.sampling.samples = 8000;
  for (const auto& p : tp.protection_points) eo.deviation.exclude_points.push_back(tp.X_ST * tp.points[p.index].p_T);
  eo.deviation.exclude_radius_mm = tp.cutter.radius_mm + 0.3;
  const auto rep = evaluate_deviation<double>(pc.prepared, sim.prepared_T, tp.X_ST.inverse(), eo);
  EXPECT_LE(rep.in_situ.stats.rmse_mm, 0.03);
  EXPECT_LE(rep.in_situ.stats.p90_abs_mm, 0.05);
  EXPECT_LE(rep.best_fit.stats.rmse_mm, rep.in_situ.stats.rmse_mm + 1e-4);
  // Feed scheduling on the simulated engagement: the rate limit holds wherever the floor does not.
  const auto fs = schedule_feeds(tp, sim.removal);
  EXPECT_GT(fs.rate_limit_mm3_s, 0);
  EXPECT_LE(fs.scheduled_max_rate_mm3_s, fs.rate_limit_mm3_s * (1 + 1e-9) + (fs.floored_points ? 1e9 : 0.0));
  EXPECT_GT(fs.scheduled_time_s, 0);
}
