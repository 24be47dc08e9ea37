// Tests of planning/offset.hpp: Clipper inward offsets of closed loops with heights re-attached.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "toothprep/planning/offset.hpp"

namespace {

using toothprep::MatX3;
using toothprep::offset_loop_inward;
using toothprep::OffsetOptions;

// Brute-force XY distance from q to the closed polygon P.
template <class S>
double dist_to_polygon(const MatX3<S>& P, double x, double y) {
  double best = 1e300;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Index j = (i + 1) % P.rows();
    const double ax = double(P(i, 0)), ay = double(P(i, 1)), bx = double(P(j, 0)), by = double(P(j, 1));
    const double ex = bx - ax, ey = by - ay, ee = ex * ex + ey * ey;
    double t = ee > 0 ? ((x - ax) * ex + (y - ay) * ey) / ee : 0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, std::hypot(ax + t * ex - x, ay + t * ey - y));
  }
  return best;
}
template <class S>
bool inside(const MatX3<S>& P, double x, double y) {
  bool in = false;
  for (Eigen::Index i = 0, j = P.rows() - 1; i < P.rows(); j = i++) {
    const double xi = double(P(i, 0)), yi = double(P(i, 1)), xj = double(P(j, 0)), yj = double(P(j, 1));
    if ((yi > y) != (yj > y) && x < xj + (y - yj) * (xi - xj) / (yi - yj)) in = !in;
  }
  return in;
}

MatX3<double> polygon(const std::vector<std::array<double, 2>>& xy, double z = 0) {
  MatX3<double> P(static_cast<Eigen::Index>(xy.size()), 3);
  for (std::size_t i = 0; i < xy.size(); ++i) P.row(static_cast<Eigen::Index>(i)) << xy[i][0], xy[i][1], z;
  return P;
}

// Every vertex of the offset lies inside the input and no closer to it than the distance (minus the
// integer rounding and the arc tolerance); the offset is counter-clockwise.
template <class S>
void expect_clean_offset(const MatX3<S>& P, const MatX3<S>& Q, double r, double tol) {
  ASSERT_GE(Q.rows(), 3);
  double area = 0;
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    const Eigen::Index j = (i + 1) % Q.rows();
    area += double(Q(i, 0)) * double(Q(j, 1)) - double(Q(j, 0)) * double(Q(i, 1));
    const double d = dist_to_polygon(P, double(Q(i, 0)), double(Q(i, 1)));
    EXPECT_TRUE(inside(P, double(Q(i, 0)), double(Q(i, 1)))) << "vertex " << i << " outside the input";
    EXPECT_GE(d, r - tol) << "vertex " << i << " at (" << Q(i, 0) << ", " << Q(i, 1) << ") is " << d << " from the input";
  }
  EXPECT_GT(area, 0) << "offset is not counter-clockwise";
}

TEST(Offset, CircleShrinksByExactlyTheDistanceWithHeightsAlongTheRay) {
  // A 720-gon of radius 5 with height z = 0.5 sin 2θ; offset 0.5 inward.
  const int n = 720;
  MatX3<double> P(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    P.row(i) << 5 * std::cos(t), 5 * std::sin(t), 0.5 * std::sin(2 * t);
  }
  const auto res = offset_loop_inward<double>(P, 0.5);
  ASSERT_TRUE(res.ok) << res.reason;
  EXPECT_EQ(res.pieces, 1);
  expect_clean_offset(P, res.loop, 0.5, 2e-6);
  for (Eigen::Index i = 0; i < res.loop.rows(); ++i) {
    const double x = res.loop(i, 0), y = res.loop(i, 1);
    // The input's vertices are convex, so every offset vertex is exactly 0.5 from it (±rounding).
    EXPECT_NEAR(dist_to_polygon(P, x, y), 0.5, 2e-6);
    // Height: the input's height where the ray through the vertex crosses it (within the chord error
    // of interpolating sin 2θ linearly over a 0.5° edge).
    EXPECT_NEAR(res.loop(i, 2), 0.5 * std::sin(2 * std::atan2(y, x)), 1e-4);
  }
  // Enclosed area of the 720-gon with inradius 5 cos(π/720) − 0.5.
  const double R = 5.0 - 0.5 / std::cos(std::numbers::pi / n);
  EXPECT_NEAR(res.area_mm2, 0.5 * n * R * R * std::sin(2 * std::numbers::pi / n), 1e-4);
}

TEST(Offset, ConcaveCornerBecomesAnArcWithinTheArcTolerance) {
  // An L-shape: its reflex corner at (2, 2) turns into an arc of radius 0.5 about it.
  const auto P = polygon({{0, 0}, {6, 0}, {6, 2}, {2, 2}, {2, 6}, {0, 6}});
  OffsetOptions<double> opt;
  opt.arc_tolerance_mm = 1e-5;
  const auto res = offset_loop_inward<double>(P, 0.5, opt);
  ASSERT_TRUE(res.ok);
  expect_clean_offset(P, res.loop, 0.5, 2e-6);
  int on_arc = 0;
  for (Eigen::Index i = 0; i < res.loop.rows(); ++i) {
    const double d = std::hypot(res.loop(i, 0) - 2, res.loop(i, 1) - 2);
    if (d < 0.6) {
      ++on_arc;
      EXPECT_NEAR(d, 0.5, 2e-6);
    }
  }
  EXPECT_GT(on_arc, 10);  // the arc is drawn, not mitred
}

TEST(Offset, NarrowSlotDoesNotLeakAndNarrowNeckSplitsKeepingTheLargestPiece) {
  // A 10×6 rectangle with a slot 0.6 wide (< 2r) cut 4 mm deep from the top: a naive offset
  // self-intersects there; the offset must stay out of the slot entirely.
  const auto slot = polygon({{0, 0}, {10, 0}, {10, 6}, {5.3, 6}, {5.3, 2}, {4.7, 2}, {4.7, 6}, {0, 6}});
  const auto a = offset_loop_inward<double>(slot, 0.5);
  ASSERT_TRUE(a.ok);
  expect_clean_offset(slot, a.loop, 0.5, 2e-6);
  EXPECT_EQ(a.pieces, 1);
  // A dumbbell: two squares (4×4 and 3×3) joined by a neck 0.6 wide.
  const auto bell = polygon({{0, 0}, {4, 0}, {4, 1.7}, {6, 1.7}, {6, 0.5}, {9, 0.5}, {9, 3.5}, {6, 3.5}, {6, 2.3}, {4, 2.3}, {4, 4}, {0, 4}});
  const auto b = offset_loop_inward<double>(bell, 0.5);
  ASSERT_TRUE(b.ok);
  EXPECT_EQ(b.pieces, 2);
  // The two arcs about the neck's corners meet in a cusp; there the chords of the arcs may come
  // within the arc tolerance (1e-5 mm) of the corners.
  expect_clean_offset(bell, b.loop, 0.5, 1e-5 + 2e-6);
  // The larger square, 4 − 2·0.5 on a side, plus the sliver between the two arcs at the neck mouth.
  EXPECT_GT(b.area_mm2, 9.0);
  EXPECT_LT(b.area_mm2, 9.05);
  for (Eigen::Index i = 0; i < b.loop.rows(); ++i) EXPECT_LT(b.loop(i, 0), 3.5 + 0.11);
}

TEST(Offset, ClockwiseAndSelfOverlappingInputAndVanishingOffset) {
  // Clockwise square: result still counter-clockwise.
  const auto cw = polygon({{0, 0}, {0, 4}, {4, 4}, {4, 0}});
  const auto a = offset_loop_inward<double>(cw, 0.5);
  ASSERT_TRUE(a.ok);
  expect_clean_offset(cw, a.loop, 0.5, 2e-6);
  EXPECT_NEAR(a.area_mm2, 9.0, 1e-6);
  // A loop whose XY projection doubles back on itself (a tight curl, as a tilted finishing line can
  // project): the footprint is the non-zero union, whose outline is known here; the offset stays
  // 0.5 inside that outline.
  const auto curl = polygon({{0, 0}, {6, 0}, {6, 4}, {3.2, 4}, {3.2, 3.0}, {3.6, 3.0}, {3.6, 5}, {0, 5}});
  const auto outline = polygon({{0, 0}, {6, 0}, {6, 4}, {3.6, 4}, {3.6, 5}, {0, 5}});
  const auto b = offset_loop_inward<double>(curl, 0.5);
  ASSERT_TRUE(b.ok);
  expect_clean_offset(outline, b.loop, 0.5, 2e-6);
  // A 0.8 mm wide strip cannot hold a 1 mm cutter.
  const auto strip = polygon({{0, 0}, {10, 0}, {10, 0.8}, {0, 0.8}});
  const auto c = offset_loop_inward<double>(strip, 0.5);
  EXPECT_FALSE(c.ok);
  EXPECT_FALSE(c.reason.empty());
  EXPECT_THROW(offset_loop_inward<double>(strip, -1.0), toothprep::InputError);
  EXPECT_THROW(offset_loop_inward<double>(MatX3<double>(2, 3), 0.5), toothprep::InputError);
}

TEST(Offset, FloatInput) {
  MatX3<float> P(4, 3);
  P << 0, 0, 1, 4, 0, 1, 4, 4, 2, 0, 4, 2;
  const auto res = offset_loop_inward<float>(P, 0.5f);
  ASSERT_TRUE(res.ok);
  expect_clean_offset(P, res.loop, 0.5, 1e-5);
  EXPECT_NEAR(res.area_mm2, 9.0, 1e-5);
  for (Eigen::Index i = 0; i < res.loop.rows(); ++i) {
    EXPECT_GE(res.loop(i, 2), 1.0f - 1e-6f);
    EXPECT_LE(res.loop(i, 2), 2.0f + 1e-6f);
  }
}

}  // namespace
