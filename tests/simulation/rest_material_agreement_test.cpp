// Rest material predicted from the plan's envelope (planning/rest_material.hpp) against the material
// the dexel simulation leaves on the same plan: the same design vertices stand above the tolerance,
// and the largest residual agrees within the dexel resolution.
#include <gtest/gtest.h>

#include <cstdio>

#include "support/coarse_plan.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/planning/rest_material.hpp"
#include "toothprep/simulation.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

TEST(RestMaterialAgreement, PlanTimeResidualMatchesTheSimulatedOne) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::molar;
  po.resolution_mm = 0.3;
  po.tilt_deg = 6;
  const auto pc = phantom::make_phantom(po);
  const auto plan = test::coarse_phantom_plan(pc);
  ASSERT_TRUE(plan.ok) << plan.reason;
  const auto& tp = plan.toolpath;
  const auto rest = rest_material(pc.prepared, tp, pc.unprepared);

  const double res = 0.04;
  const auto sim = simulate_preparation(tp, pc.unprepared, pc.neighbours, SimulationOptions<double>{.resolution_mm = res});
  const AabbTree<double> prepared_T(sim.prepared_T);
  const auto map = deviation_map<double>(pc.prepared, prepared_T, tp.X_ST.inverse());
  ASSERT_EQ(map.vertex_mm.size(), rest.residual_mm.size());

  // Vertices the plan predicts above the tolerance must be above (tolerance − resolution) in the
  // simulation, and the reverse; the largest residuals agree within the resolution.
  const double tol = rest.tolerance_mm;
  std::size_t predicted = 0, confirmed = 0, simulated = 0, foreseen = 0;
  double max_sim = 0;
  for (std::size_t v = 0; v < map.vertex_mm.size(); ++v) {
    const double p = rest.residual_mm[v], s = map.vertex_mm[v];
    max_sim = std::max(max_sim, s);
    if (p > tol) ++predicted, confirmed += s > tol - res;
    if (s > tol + res) ++simulated, foreseen += p > tol;
  }
  std::printf("rest material: %zu vertices predicted above %.2f mm, %zu confirmed; %zu simulated above %.2f mm, %zu foreseen; "
              "max %.4f (plan) vs %.4f (simulation) mm; %zu regions; %.0f ms\n",
              predicted, tol, confirmed, simulated, tol + res, foreseen, rest.max_mm, max_sim, rest.regions.size(), rest.time_ms);
  ASSERT_GT(predicted, 50u) << "the coarse plan should leave rest material to compare";
  EXPECT_GE(double(confirmed), 0.95 * double(predicted)) << confirmed << " of " << predicted;
  EXPECT_GE(double(foreseen), 0.95 * double(simulated)) << foreseen << " of " << simulated;
  EXPECT_NEAR(rest.max_mm, max_sim, res);
  EXPECT_LT(rest.time_ms, 5000);
  for (const auto& r : rest.regions) {
    EXPECT_GT(r.area_mm2, 0);
    EXPECT_FALSE(r.reason.empty());
    EXPECT_GE(r.max_mm, r.mean_mm);
  }
}
