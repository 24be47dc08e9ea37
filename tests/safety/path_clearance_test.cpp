// Tests of safety/path_clearance.hpp: the skipping path check against a brute-force oracle (an exact
// query at every pose for every part).
#include "toothprep/safety/path_clearance.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "safety/safety_test_util.hpp"
#include "toothprep/pose/handpiece.hpp"

using namespace toothprep;
using namespace toothprep::safety;

namespace {
// A wavy descent over a sheet: the tip circles (radius 8) while sinking from 3 mm to −0.5 mm, the bur
// axis tilted 20° and the yaw turning, so every part's clearance changes along the path and the flute
// ends up piercing the sheet.
std::vector<Isometry3<double>> descent(int n) {
  std::vector<Isometry3<double>> X(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double u = double(i) / (n - 1), a = 4 * std::numbers::pi * u;
    Isometry3<double> P = Isometry3<double>::Identity();
    P.linear() = (Eigen::AngleAxisd(a, Vec3<double>::UnitZ()) * Eigen::AngleAxisd(0.35, Vec3<double>::UnitX())).toRotationMatrix();
    P.translation() << 8 * std::cos(a), 8 * std::sin(a), 3.0 - 3.5 * u;
    X[static_cast<std::size_t>(i)] = P;
  }
  return X;
}
}  // namespace

TEST(PathClearance, LowerBoundsAndFlagsMatchBruteForce) {
  const CollisionWorld w(safety_test::sheet(60, 60), pose::default_handpiece());
  const auto X = descent(3000);
  PathCheckOptions opt;
  opt.clearance_mm = 0.5;
  const auto r = check_path(w, X, opt);
  ASSERT_EQ(r.num_poses, X.size());
  EXPECT_GT(r.num_skipped, 0u);
  std::size_t collisions = 0;
  for (std::size_t i = 0; i < X.size(); i += 7) {
    for (std::size_t p = 0; p < w.num_parts(); ++p) {
      const auto oracle = w.part_clearance(p, X[i]);
      const auto& got = r.at(i, p);
      ASSERT_EQ(got.collision, oracle.collision) << "pose " << i << " part " << w.solid(p).name;
      // Reported distances are certified lower bounds …
      ASSERT_LE(got.distance_mm, oracle.distance_mm + 1e-9) << "pose " << i << " part " << w.solid(p).name;
      // … equal to the oracle where sampled …
      if (got.exact) {
        ASSERT_NEAR(got.distance_mm, oracle.distance_mm, 1e-9) << "pose " << i << " part " << w.solid(p).name;
      }
      // … and the clearance flag never misses a pose closer than the clearance (up to the oracle's
      // tessellation error); it may flag poses up to √2·clearance away (the grown solid's rims).
      if (oracle.distance_mm < opt.clearance_mm - w.tessellation_error_mm(p) - 1e-9 || oracle.collision) {
        ASSERT_TRUE(got.below_clearance) << "pose " << i << " part " << w.solid(p).name;
      }
      if (oracle.distance_mm > std::sqrt(2.0) * opt.clearance_mm + 1e-9) {
        ASSERT_FALSE(got.below_clearance) << "pose " << i << " part " << w.solid(p).name;
      }
      collisions += oracle.collision ? 1 : 0;
    }
  }
  EXPECT_GT(collisions, 0u);
  EXPECT_FALSE(r.collision_free());
  const auto flute = std::size_t(w.part_index("flute"));
  EXPECT_GT(r.parts[flute].num_collisions, 0u);
  EXPECT_EQ(r.parts[flute].min_distance_mm, 0.0);
  // The profile is the minimum over parts.
  for (std::size_t i = 0; i < X.size(); i += 101) {
    double m = 1e300;
    for (std::size_t p = 0; p < w.num_parts(); ++p) m = std::min(m, r.at(i, p).distance_mm);
    EXPECT_EQ(r.profile_mm[i], m);
  }
  // Violations: one run per part entering the clearance band, ordered, with its minimum.
  ASSERT_FALSE(r.violations.empty());
  for (const auto& v : r.violations) {
    EXPECT_LE(v.first, v.at);
    EXPECT_LE(v.at, v.last);
    EXPECT_LT(v.min_distance_mm, opt.clearance_mm + 1e-9);
  }
}

TEST(PathClearance, ThreadCountDoesNotChangeFlags) {
  const CollisionWorld w(safety_test::sheet(60, 40), pose::default_handpiece());
  const auto X = descent(2000);
  PathCheckOptions one;
  one.threads = 1;
  PathCheckOptions two;
  two.threads = 2;
  const auto a = check_path(w, X, one), b = check_path(w, X, two);
  for (std::size_t i = 0; i < X.size(); ++i)
    for (std::size_t p = 0; p < w.num_parts(); ++p) ASSERT_EQ(a.at(i, p).collision, b.at(i, p).collision) << i << " " << p;
  for (std::size_t p = 0; p < w.num_parts(); ++p) EXPECT_EQ(a.parts[p].num_collisions, b.parts[p].num_collisions);
}

// Part mask: unchecked parts stay at +inf and are not in the profile.
TEST(PathClearance, UncheckedPartsIgnored) {
  const CollisionWorld w(safety_test::sheet(60, 20), pose::default_handpiece());
  const auto X = descent(200);
  PathCheckOptions opt;
  opt.check_part.assign(w.num_parts(), 0);
  opt.check_part[std::size_t(w.part_index("body"))] = 1;
  const auto r = check_path(w, X, opt);
  for (std::size_t i = 0; i < X.size(); ++i) {
    EXPECT_TRUE(std::isinf(r.at(i, std::size_t(w.part_index("flute"))).distance_mm));
    EXPECT_EQ(r.profile_part[i], w.part_index("body"));
  }
}

// Tunnelling: a pose sequence that jumps the flute through the sheet between samples is reported as a gap.
TEST(PathClearance, JumpThroughSheetReportedAsGap) {
  const CollisionWorld w(safety_test::sheet(20, 10), pose::default_handpiece());
  std::vector<Isometry3<double>> X(2, Isometry3<double>::Identity());
  X[0].translation() << 0, 0, 0.5;
  X[1].translation() << 0, 0, -5.5;   // below the sheet; the whole flute+shank passed through
  X[1].linear() = Eigen::AngleAxisd(std::numbers::pi, Vec3<double>::UnitX()).toRotationMatrix();   // pointing down
  const auto r = check_path(w, X);
  EXPECT_GT(r.num_gaps(), 0u);
}
