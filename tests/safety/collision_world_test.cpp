// Tests of safety/collision_world.hpp: FCL distances and collision flags of the handpiece solids
// against hand-computable obstacles.
#include "toothprep/safety/collision_world.hpp"

#include <gtest/gtest.h>

#include "safety/safety_test_util.hpp"
#include "toothprep/pose/handpiece.hpp"

using namespace toothprep;
using namespace toothprep::safety;

namespace {
// Handpiece pointing straight down at a sheet: H z = −z_S would put the bur into the sheet, so use the
// natural orientation: the bur axis +z, tip at height h above the sheet z = 0 → the flute's lowest
// point is the tip: distance = h.
Isometry3<double> tip_at(double x, double y, double z) {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() << x, y, z;
  return X;
}
}  // namespace

// Sheet z = 0 (40 × 40 mm); the tip at height h: the flute's distance is h (flat end parallel to the
// sheet), the shank's is h + flute length, the head's h + exposed bur length.
TEST(CollisionWorld, DistancesAboveASheetByHand) {
  const auto hp = pose::default_handpiece();
  const CollisionWorld w(safety_test::sheet(40, 40), hp);
  ASSERT_EQ(w.num_parts(), 6u);
  const int flute = w.part_index("flute"), shank = w.part_index("shank"), head = w.part_index("head");
  ASSERT_GE(flute, 0);
  for (double h : {0.3, 1.0, 2.5}) {
    const auto X = tip_at(1.3, -2.1, h);
    const auto cf = w.part_clearance(std::size_t(flute), X);
    EXPECT_FALSE(cf.collision);
    EXPECT_NEAR(cf.distance_mm, h, 1e-6) << h;
    EXPECT_NEAR(cf.p_part_S.z(), h, 1e-6);
    EXPECT_NEAR(cf.p_scan_S.z(), 0.0, 1e-9);
    EXPECT_NEAR(w.part_clearance(std::size_t(shank), X).distance_mm, h + 4.0, 1e-6);
    EXPECT_NEAR(w.part_clearance(std::size_t(head), X).distance_mm, h + 9.0, 1e-6);
  }
  // Tip below the sheet: the flute pierces it.
  const auto c = w.part_clearance(std::size_t(flute), tip_at(0, 0, -1.0));
  EXPECT_TRUE(c.collision);
  EXPECT_EQ(c.distance_mm, 0.0);
  EXPECT_TRUE(w.part_collides(std::size_t(flute), tip_at(0, 0, -1.0)));
  EXPECT_FALSE(w.part_collides(std::size_t(flute), tip_at(0, 0, 0.01)));
}

// A cylinder's side toward a sheet: the tessellated distance is low by at most the documented error.
TEST(CollisionWorld, SideOnCylinderWithinTessellationError) {
  const auto hp = pose::default_handpiece();
  const CollisionWorld w(safety_test::sheet(60, 30, 0.0), hp);
  const auto head = std::size_t(w.part_index("head"));
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3<double>::UnitX()).toRotationMatrix();   // bur axis −y
  for (double gap : {0.2, 1.0}) {
    X.translation() << 0, 0, 5.25 + gap;   // head radius 5.25 above the sheet
    const auto c = w.part_clearance(head, X);
    EXPECT_LE(c.distance_mm, gap + 1e-9);
    EXPECT_GE(c.distance_mm, gap - w.tessellation_error_mm(head) - 1e-9);
  }
}

// A single small triangle wholly inside the head cylinder touches none of the tessellation's faces:
// the exact primitive test still reports the collision.
TEST(CollisionWorld, ObstacleEnclosedBySolidIsACollision) {
  TriMesh<double> tri;
  tri.V.resize(3, 3);
  tri.V << 0, 0, 15, 0.5, 0, 15, 0, 0.5, 15.2;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  const CollisionWorld w(tri, pose::default_handpiece());
  const auto head = std::size_t(w.part_index("head"));
  const auto c = w.part_clearance(head, Isometry3<double>::Identity());
  EXPECT_TRUE(c.collision);
  EXPECT_FALSE(w.part_clearance(std::size_t(w.part_index("flute")), Isometry3<double>::Identity()).collision);
}

// Motion bound: a pure translation moves every point by |Δt|; a rotation by θ about the tip moves the
// farthest point of the body (reach r) by ≤ θ·r, and the bound is that.
TEST(CollisionWorld, MotionBoundByHand) {
  const CollisionWorld w(safety_test::sheet(10, 2), pose::default_handpiece());
  const auto body = std::size_t(w.part_index("body"));
  Isometry3<double> A = Isometry3<double>::Identity(), B = A;
  B.translation() << 0.3, 0.4, 0;
  EXPECT_NEAR(w.motion_bound(body, A, B), 0.5, 1e-12);
  B = A;
  B.linear() = Eigen::AngleAxisd(0.01, Vec3<double>::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(w.motion_bound(body, A, B), 0.01 * w.solid(body).max_radius_from_tip_mm, 1e-12);
  EXPECT_THROW(CollisionWorld(TriMesh<double>{}, pose::default_handpiece()), InputError);
}
