// cutter_overlap_depth: the radial depth of the mesh inside the cutter, on hand-computed placements.
#include <gtest/gtest.h>

#include "contact/test_meshes.hpp"
#include "toothprep/contact.hpp"

using namespace toothprep;
using toothprep::testing::quad;

template <class S>
class OverlapTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(OverlapTyped, Scalars);

TYPED_TEST(OverlapTyped, WallFloorAndVertex) {
  using S = TypeParam;
  const S e = std::numeric_limits<S>::digits > 30 ? S(1e-9) : S(1e-4);
  const FlatEndCutter<S> c(S(0.5), S(4));
  const ContactMesh<S> wall(quad<S>({2, -5, -1}, {2, 5, -1}, {2, 5, 5}, {2, -5, 5}));
  EXPECT_NEAR(cutter_overlap_depth(c, wall, Vec3<S>(S(1.5), 0, 0)), S(0), e);      // touching
  EXPECT_NEAR(cutter_overlap_depth(c, wall, Vec3<S>(S(1.6), 0, 0)), S(0.1), e);    // 0.1 into the wall
  EXPECT_NEAR(cutter_overlap_depth(c, wall, Vec3<S>(S(1.0), 0, 0)), S(0), e);      // clear
  EXPECT_NEAR(cutter_overlap_depth(c, wall, Vec3<S>(S(1.6), 0, S(5))), S(0), e);   // tip above the wall top
  EXPECT_NEAR(cutter_overlap_depth(c, wall, Vec3<S>(S(1.6), 0, S(-4.5))), S(0.1), e);  // flute reaches up into it
  // Floor z = 1: tip on it → 0; tip 0.1 below → the floor is inside at its full radial depth 0.5.
  const ContactMesh<S> floor(quad<S>({-5, -5, 1}, {5, -5, 1}, {5, 5, 1}, {-5, 5, 1}));
  EXPECT_NEAR(cutter_overlap_depth(c, floor, Vec3<S>(0, 0, 1)), S(0), e);
  EXPECT_NEAR(cutter_overlap_depth(c, floor, Vec3<S>(0, 0, S(0.9))), S(0.5), e);
  // Ball over a floor: 0.1 below → the section at h = 0.1 has radius sqrt(0.25 − 0.16) = 0.3.
  const BallEndCutter<S> ball(S(0.5), S(4));
  EXPECT_NEAR(cutter_overlap_depth(ball, floor, Vec3<S>(0, 0, S(0.9))), S(0.3), e);
  // A tilted wall x = 2 + z/4 with the cutter at x = 1.6, z0 = 0: deepest at the bottom rim, 0.1.
  const ContactMesh<S> tilt(quad<S>({1.75, -5, -1}, {1.75, 5, -1}, {3.5, 5, 6}, {3.5, -5, 6}));
  EXPECT_NEAR(cutter_overlap_depth(c, tilt, Vec3<S>(S(1.6), 0, 0)), S(0.1), 10 * e);
}
