// Tests of planning/linking.hpp: the step bound, and the guard's checks — a link through a forbidden
// region is lifted over it, a link with no clear way is a failure (the path is still completed),
// a retract steps around an obstacle leaning over it, interpolated cutting points go where the guard
// puts them and stay the step apart.
#include <gtest/gtest.h>

#include "toothprep/planning/linking.hpp"

namespace {

using namespace toothprep;
using V3 = Vec3<double>;

// A "stump": the bur may not be where |x| < 1 and z < 2 (the design), nor anywhere at x > 3 above
// z = 1 (an obstacle).
bool free_of_stump(const V3& p) { return !(std::abs(p.x()) < 1 && p.z() < 2) && !(p.x() > 3 && p.z() > 1); }

TEST(Linking, StraightWhenClearLiftedOverTheStumpOtherwise) {
  PathGuard<double> g;
  g.move_clear = free_of_stump;
  PathBuilder<double> b(0.05, &g);
  b.add(V3(-2, 0, 0), Segment::prefinishing);
  b.link(V3(-1.5, 0, 0.5), Segment::link, MatX3<double>(), 3.0);   // clear: straight
  b.add(V3(-1.5, 0, 0.5), Segment::prefinishing);
  b.link(V3(2, 0, 0), Segment::link, MatX3<double>(), 3.0);        // through the stump: lifted to z = 3
  b.add(V3(2, 0, 0), Segment::axial);
  EXPECT_TRUE(b.ok()) << b.failure();
  EXPECT_EQ(b.straight_links(), 1);
  EXPECT_EQ(b.lifted_links(), 1);
  Toolpath<double> tp;
  b.finish(tp);
  double top = -1;
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    EXPECT_TRUE(free_of_stump(tp.points[i].p_T)) << i << ": " << tp.points[i].p_T.transpose();
    if (i > 0) {
      EXPECT_LE((tp.points[i].p_T - tp.points[i - 1].p_T).norm(), 0.05 + 1e-12) << i;
    }
    top = std::max(top, tp.points[i].p_T.z());
  }
  EXPECT_DOUBLE_EQ(top, 3.0);
  EXPECT_EQ(tp.points.back().segment, Segment::axial);   // the stage's first point keeps its segment
}

TEST(Linking, NoClearWayIsAFailureAndThePathIsCompleted) {
  PathGuard<double> g;
  g.move_clear = [](const V3& p) { return p.z() < 1; };   // a ceiling at z = 1: nothing can be lifted
  PathBuilder<double> b(0.05, &g);
  b.add(V3(-2, 0, 0), Segment::prefinishing);
  b.link(V3(2, 0, 5), Segment::link, MatX3<double>(), 3.0);
  b.add(V3(2, 0, 5), Segment::axial);
  EXPECT_FALSE(b.ok());
  EXPECT_NE(b.failure().find("no clear link"), std::string::npos) << b.failure();
  EXPECT_EQ(b.last(), V3(2, 0, 5));
}

TEST(Linking, ARetractClimbsAroundAnObstacleLeaningOverIt) {
  // An obstacle leaning over x > 1 − z/4: a straight retract from (1, 0, 0) meets it at once; the
  // guard's climb steps inward as it rises.
  PathGuard<double> g;
  g.move_clear = [](const V3& p) { return p.x() <= 1.0 - p.z() / 4 + 1e-12 && p.x() > -0.9; };
  g.climb = [&](const V3& p, double z) -> std::optional<std::vector<V3>> {
    std::vector<V3> out;
    for (double h = p.z() + 0.03; h < z + 0.03; h += 0.03) {
      const V3 x(std::min(p.x(), 1.0 - std::min(h, z) / 4), 0, std::min(h, z));
      if (!g.move_clear(x)) return std::nullopt;
      out.push_back(x);
    }
    return out;
  };
  PathBuilder<double> b(0.05, &g);
  b.add(V3(1, 0, 0), Segment::axial);
  b.retract(2.0, Segment::exit);
  EXPECT_TRUE(b.ok()) << b.failure();
  EXPECT_NEAR(b.last().z(), 2.0, 1e-12);
  EXPECT_NEAR(b.last().x(), 0.5, 1e-12);
  // Without the climb the straight retract is not clear: a failure.
  g.climb = nullptr;
  PathBuilder<double> c(0.05, &g);
  c.add(V3(1, 0, 0), Segment::axial);
  c.retract(2.0, Segment::exit);
  EXPECT_FALSE(c.ok());
}

TEST(Linking, InterpolatedCuttingPointsGoWhereTheGuardPutsThem) {
  // The guard pushes every inserted point with y > 0.2 back to y = 0.2 (a wall), recording a depth.
  PathGuard<double> g;
  g.cut = [](const V3& x, bool) -> std::optional<PlannedPoint<double>> {
    PlannedPoint<double> q{x, -1, false, 0.0};
    if (x.y() > 0.2) {
      q.p.y() = 0.2;
      q.penetration_mm = x.y() - 0.2;
      q.cause = ProtectionCause::neighbour;
    }
    return q;
  };
  PathBuilder<double> b(0.05, &g);
  b.add(V3(0, 0, 0), Segment::axial);
  b.add(V3(1, 0.4, 0), Segment::axial);   // inserted points above y = 0.2 are moved
  EXPECT_TRUE(b.ok());
  EXPECT_GT(b.guarded_points(), 0);
  Toolpath<double> tp;
  b.finish(tp);
  for (std::size_t i = 1; i + 1 < tp.points.size(); ++i) {
    EXPECT_LE(tp.points[i].p_T.y(), 0.2 + 1e-12) << i;
    EXPECT_LE((tp.points[i].p_T - tp.points[i - 1].p_T).norm(), 0.05 * (1 + 1e-9)) << i;
  }
  ASSERT_FALSE(tp.protection_points.empty());
  for (const auto& p : tp.protection_points) EXPECT_EQ(p.cause, ProtectionCause::neighbour);
}

}  // namespace
