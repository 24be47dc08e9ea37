// Every phantom kind at every tilt, planned and simulated: molar, premolar, canine and incisor with the
// crown tipped 0, 12 and 25° against its neighbours (mesiodistally), planned on the true design through
// the analysis (tool axis, finishing line, tooth frame; the true outward direction given) and swept
// through the unprepared tooth. The swept bur must leave the neighbours untouched (0 mm³), and the
// simulated prepared tooth must match the design within the bounds below, away from the protection
// points, for every kind: an anterior plan whose links cut the stump, or a tilted case whose bur
// enters a neighbour, fails here.
#include <gtest/gtest.h>

#include <string>

#include "toothprep/phantom/make_phantom.hpp"
#include "support/coarse_plan.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/simulation.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

namespace {

struct KindTilt {
  ToothKind kind;
  double tilt_deg;
};

std::vector<KindTilt> all_cases() {
  std::vector<KindTilt> v;
  for (ToothKind k : {ToothKind::molar, ToothKind::premolar, ToothKind::canine, ToothKind::incisor})
    for (double t : {0.0, 12.0, 25.0}) v.push_back({k, t});
  return v;
}

// Bounds on the in-situ deviation of the simulated prepared tooth from the design (mm), samples within
// r + 0.3 mm of a protection point's tip left out: RMSE ≤ 0.03 and 90th percentile of |error| ≤ 0.05
// (what the molar and premolar plans meet at this density: RMSE 0.019 / 0.023, P90 0.030 / 0.037),
// and no over-reduction deeper than 0.1 mm (molar −0.072, premolar −0.096 mm: the 0.3 mm layers and
// 0.04 mm dexels). The tilt tips the tooth against its neighbours, so in the tooth frame the tooth and
// its plan are the same at every tilt; what changes is whether the bur stays out of the neighbours.
constexpr double kRmseMm = 0.03, kP90Mm = 0.05, kOverReductionMm = 0.1;
// Canines and incisors: the narrow incisal edge and the steep lingual wall leave more cusp at this
// coarse density (canine RMSE 0.032–0.037, incisor 0.035–0.045, P90 up to 0.064 measured).
constexpr double kAnteriorRmseMm = 0.05, kAnteriorP90Mm = 0.07;
// At 25° the neighbour overhangs the footprint: the layers are pulled inward there (protection points)
// and the wall near them keeps more material (molar RMSE 0.033 measured).
constexpr double kTiltedRmseMm = 0.035;

class PhantomKindTilt : public testing::TestWithParam<KindTilt> {};

TEST_P(PhantomKindTilt, SimulatedMatchesDesignAndSparesTheNeighbours) {
  const KindTilt& kt = GetParam();
  phantom::PhantomOptions po;
  po.kind = kt.kind;
  po.tilt_deg = kt.tilt_deg;
  po.resolution_mm = 0.3;
  const auto pc = phantom::make_phantom(po);

  // The planning tests' coarse density (120 directions, 0.3 mm layers and step-over).
  AnalysisInputs<double> ai;
  ai.tooth = kt.kind;
  ai.outward_S = pc.outward_S;
  ai.unprepared_S = &pc.unprepared;
  // What the bur must not touch besides the design, as `toothprep plan` hands it to the planner.
  TriMesh<double> obstacles;
  for (const auto& n : pc.neighbours) obstacles = obstacles.F.rows() ? concatenate(obstacles, n) : n;
  if (pc.gingiva) obstacles = concatenate(obstacles, *pc.gingiva);
  ai.obstacles_S = &obstacles;
  PlanOptions<double> o = test::coarse_plan_options();
  const auto pp = plan_preparation(pc.prepared, ai, o);
  ASSERT_TRUE(pp.plan.ok) << pp.plan.reason;
  const auto& tp = pp.plan.toolpath;

  const auto sim = simulate_preparation(tp, pc.unprepared, pc.neighbours, SimulationOptions<double>{.resolution_mm = 0.04});
  EXPECT_EQ(sim.volume.inconsistent_rows, 0u);
  ASSERT_TRUE(sim.removal.neighbours_checked);
  EXPECT_EQ(sim.removal.neighbour_intersection_mm3, 0.0) << sim.removal.neighbour_contact_points.size() << " points enter a neighbour";
  EXPECT_GT(sim.removal.removed_total_mm3, 20.0);

  EvaluationOptions<double> eo;
  eo.sampling.samples = 8000;
  for (const auto& p : tp.protection_points) eo.deviation.exclude_points.push_back(tp.p_S(p.index));
  eo.deviation.exclude_radius_mm = tp.cutter.radius_mm + 0.3;
  const auto rep = evaluate_deviation<double>(pc.prepared, sim.prepared_T, tp.X_ST.inverse(), eo);
  const auto& st = rep.in_situ.stats;
  std::cout << to_string(kt.kind) << " tilt " << kt.tilt_deg << ": " << tp.points.size() << " points, " << tp.protection_points.size()
            << " protection points; in situ RMSE " << st.rmse_mm << " P90 " << st.p90_abs_mm << " min " << st.min_mm << " max "
            << st.max_mm << "; best fit RMSE " << rep.best_fit.stats.rmse_mm << "; neighbours "
            << sim.removal.neighbour_intersection_mm3 << " mm3" << std::endl;
  EXPECT_GT(st.count, 4000u) << "most samples away from protection points";
  const bool anterior = kt.kind == ToothKind::canine || kt.kind == ToothKind::incisor;
  EXPECT_LE(st.rmse_mm, anterior ? kAnteriorRmseMm : (kt.tilt_deg >= 25 ? kTiltedRmseMm : kRmseMm));
  EXPECT_LE(st.p90_abs_mm, anterior ? kAnteriorP90Mm : kP90Mm);
  EXPECT_GE(st.min_mm, -kOverReductionMm) << "over-reduction: the bur cut the design";
  EXPECT_LE(rep.best_fit.stats.rmse_mm, st.rmse_mm + 1e-4);
}

INSTANTIATE_TEST_SUITE_P(KindsAndTilts, PhantomKindTilt, testing::ValuesIn(all_cases()), [](const testing::TestParamInfo<KindTilt>& i) {
  return std::string(to_string(i.param.kind)) + "_tilt" + std::to_string(int(i.param.tilt_deg));
});

}  // namespace
