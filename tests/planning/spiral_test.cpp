// Tests of planning/spiral.hpp: joining layers by angular spiral interpolation, and the outside-in
// spiral guide path.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "toothprep/planning/spiral.hpp"

namespace {

using toothprep::MatX3;
using toothprep::Vec3;
using namespace toothprep;

constexpr double kPi = std::numbers::pi;

MatX3<double> circle(int n, double r, double z, double cx = 0, double cy = 0, double ry = -1) {
  if (ry < 0) ry = r;
  MatX3<double> P(n, 3);
  for (int j = 0; j < n; ++j) {
    const double t = 2 * kPi * j / n;
    P.row(j) << cx + r * std::cos(t), cy + ry * std::sin(t), z;
  }
  return P;
}

TEST(SpiralJoin, HeightAndRadiusBlendLinearlyInAngleOverOneTurn) {
  // Three concentric circular layers (r = 3, 2.9, 2.8 at z = 0, 0.1, 0.2) on 100 common rays.
  const int N = 100;
  std::vector<MatX3<double>> L{circle(N, 3.0, 0.0), circle(N, 2.9, 0.1), circle(N, 2.8, 0.2)};
  const auto sp = spiral_join_layers(L);
  // first loop (N) + two turns (2N) + the end of the last turn (1) + closing last loop (N).
  ASSERT_EQ(sp.size(), std::size_t(4 * N + 1));
  for (int j = 0; j < N; ++j) EXPECT_EQ(sp[std::size_t(j)].p, Vec3<double>(L[0].row(j).transpose()));
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < N; ++j) {
      const auto& q = sp[std::size_t(N + k * N + j)];
      const double t = double(j) / N;
      EXPECT_EQ(q.layer, k);
      EXPECT_EQ(q.ray, j);
      EXPECT_NEAR(q.p.z(), 0.1 * (k + t), 1e-12);
      EXPECT_NEAR(q.p.head<2>().norm(), 3.0 - 0.1 * (k + t), 1e-12);
      EXPECT_NEAR(std::atan2(q.p.y(), q.p.x()), std::atan2(L[0](j, 1), L[0](j, 0)), 1e-12);
    }
  EXPECT_EQ(sp[std::size_t(3 * N)].p, Vec3<double>(L[2].row(0).transpose()));
  EXPECT_EQ(sp.back().p, Vec3<double>(L[2].row(0).transpose()));
  // No jump anywhere: every move is at most one chord of the outer layer plus one turn's rise share.
  const double chord = 2 * 3.0 * std::sin(kPi / N);
  for (std::size_t i = 1; i < sp.size(); ++i) EXPECT_LE((sp[i].p - sp[i - 1].p).norm(), chord + 0.2 / N + 1e-12) << i;
  // A single layer is one closed loop.
  const auto one = spiral_join_layers(std::vector<MatX3<double>>{L[1]});
  ASSERT_EQ(one.size(), std::size_t(N + 1));
  EXPECT_EQ(one.front().p, one.back().p);
  // Mismatched ray counts are a caller error.
  EXPECT_THROW(spiral_join_layers(std::vector<MatX3<double>>{L[0], circle(N + 1, 2, 0)}), toothprep::InputError);
}

TEST(SpiralGuide, CircleTurnsStepOverSpacingAndCoverage) {
  // Disc of radius 4 (a 360-gon) about the origin, step-over 0.1 mm, spacing 0.05 mm.
  const auto B = circle(360, 4.0, 0.0);
  const auto g = spiral_guide_path(B, SpiralGuideOptions<double>{});
  ASSERT_TRUE(g.ok) << g.reason;
  EXPECT_EQ(g.turns, 40);
  EXPECT_LE(g.max_step_over_mm, 0.1 + 1e-12);
  // Outer loop lies on the boundary.
  for (const auto& q : g.points)
    if (q.ring == 0) {
      EXPECT_LT(std::abs(q.xy.norm() - 4.0), 4.0 * (1 - std::cos(kPi / 360)) + 1e-9);
    }
  EXPECT_NEAR(g.points.back().xy.norm(), 0.0, 1e-12);
  for (std::size_t i = 1; i < g.points.size(); ++i) {
    EXPECT_LE((g.points[i].xy - g.points[i - 1].xy).norm(), 0.05 + 1e-9) << i;
    EXPECT_LE(g.points[i].scale, g.points[i - 1].scale + 1e-12);   // strictly outside-in
  }
  // Coverage (brute force): every point of a grid in the disc lies within half a step-over (plus
  // half a spacing) of the guide.
  for (double x = -3.9; x <= 3.9; x += 0.37)
    for (double y = -3.9; y <= 3.9; y += 0.41) {
      if (std::hypot(x, y) > 3.95) continue;
      double best = 1e9;
      for (const auto& q : g.points) best = std::min(best, (q.xy - Eigen::Vector2d(x, y)).norm());
      EXPECT_LE(best, 0.05 + 0.025 + 1e-9) << "(" << x << ", " << y << ")";
    }
}

TEST(SpiralGuide, OffCentreEllipseAndCentreOutside) {
  // An ellipse 5 × 3 centred at (0.5, -0.2): the pole is inside, every turn stays inside.
  const auto B = circle(400, 5.0, 1.0, 0.5, -0.2, 3.0);
  const auto g = spiral_guide_path(B, SpiralGuideOptions<double>{.step_over_mm = 0.2});
  ASSERT_TRUE(g.ok);
  EXPECT_LE(g.max_step_over_mm, 0.2 + 1e-12);
  for (const auto& q : g.points) {
    const double u = (q.xy.x() - 0.5) / 5.0, v = (q.xy.y() + 0.2) / 3.0;
    EXPECT_LE(u * u + v * v, 1.0 + 1e-9);
  }
  // Pole outside the region: reported, not thrown.
  const auto h = spiral_guide_path(B, SpiralGuideOptions<double>{.centre = Eigen::Vector2d(9, 0)});
  EXPECT_FALSE(h.ok);
  EXPECT_FALSE(h.reason.empty());
  EXPECT_THROW(spiral_guide_path(B, SpiralGuideOptions<double>{.step_over_mm = 0}), toothprep::InputError);
}

// The spiral's pole: the tooth axis when the occlusal loop holds it; otherwise a point of the loop's
// own region, from which the spiral covers it. A circle of radius 2 about (4, 0) does not hold the
// axis (0, 0): its centroid (4, 0) is taken. A C-shaped loop (an annulus of radii 2 and 3 about the
// origin, open 60° on +x) holds neither the axis nor its centroid (both in the hole): the pole is a
// point of the C itself, about 0.5 mm from its walls, and the spiral about it is planned.
TEST(SpiralGuide, PoleInsideTheLoopWhenTheAxisIsNot) {
  const auto disc = circle(200, 2.0, 1.0, 4.0, 0.0);
  const auto c0 = spiral_centre(disc, Eigen::Vector2d(0, 0));
  ASSERT_TRUE(c0);
  EXPECT_NEAR((*c0 - Eigen::Vector2d(4, 0)).norm(), 0.0, 1e-3);
  const auto kept = spiral_centre(disc, Eigen::Vector2d(4.5, 0.5));
  ASSERT_TRUE(kept);
  EXPECT_EQ(*kept, Eigen::Vector2d(4.5, 0.5)) << "an axis inside the loop stays the pole";
  const int n = 300;
  MatX3<double> C(2 * n, 3);
  for (int j = 0; j < n; ++j) {
    const double t = kPi / 6 + (2 * kPi - kPi / 3) * j / (n - 1);
    C.row(j) << 3 * std::cos(t), 3 * std::sin(t), 1;
    const double u = kPi / 6 + (2 * kPi - kPi / 3) * (n - 1 - j) / (n - 1);
    C.row(n + j) << 2 * std::cos(u), 2 * std::sin(u), 1;
  }
  const auto c1 = spiral_centre(C, Eigen::Vector2d(0, 0));
  ASSERT_TRUE(c1);
  const double r = c1->norm();
  EXPECT_GT(r, 2.0);
  EXPECT_LT(r, 3.0);
  EXPECT_GT(std::abs(std::atan2(c1->y(), c1->x())), kPi / 6) << "the pole lies in the opening";
  EXPECT_GT(planning::detail::distance_xy(C, *c1), 0.4);
  const auto g = spiral_guide_path(C, SpiralGuideOptions<double>{.step_over_mm = 0.2, .centre = *c1});
  EXPECT_TRUE(g.ok) << g.reason;
  EXPECT_FALSE(spiral_centre(MatX3<double>(circle(2, 1.0, 0.0)), Eigen::Vector2d(0, 0))) << "no area";
}

TEST(SpiralGuide, Float) {
  MatX3<float> B = circle(120, 2.0, 0.0).cast<float>();
  const auto g = spiral_guide_path(B, SpiralGuideOptions<float>{});
  ASSERT_TRUE(g.ok);
  EXPECT_EQ(g.turns, 20);
  for (const auto& q : g.points) EXPECT_LE(q.xy.norm(), 2.0f + 1e-5f);
}

}  // namespace
