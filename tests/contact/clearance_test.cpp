// cutter_clear: hand-computed distances to walls, floors and ceilings for the flute and the shank, the
// brute-force oracle, and a sampled distance oracle (every point of every face against the exact bur
// solid) on seeded placements around a synthetic tooth; typed over float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contact/test_meshes.hpp"
#include "toothprep/contact.hpp"

using namespace toothprep;
using toothprep::testing::quad;

template <class S>
class ClearanceTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ClearanceTyped, Scalars);

namespace {

/// Exact distance from point q (tool frame) to the bur with its tip at cl: the union of its parts'
/// bounding cylinders (exact for the flat flute and the shank, which are cylinders).
template <class S, class C>
double distance_to_bur(const C& bur, const Vec3<S>& cl, const Vec3<double>& q) {
  double best = 1e300;
  for (const auto& p : bur.parts()) {
    const double R = double(std::max(p.radius(p.h0), p.radius(p.h1)));
    const double h = q.z() - double(cl.z());
    const double rho = std::hypot(q.x() - double(cl.x()), q.y() - double(cl.y()));
    const double dz = std::max({0.0, double(p.h0) - h, h - double(p.h1)});
    const double dr = std::max(0.0, rho - R);
    best = std::min(best, std::hypot(dz, dr));
  }
  return best;
}

/// Smallest distance from the bur to points of the mesh sampled `n` per edge of every face.
template <class S, class C>
double sampled_distance(const C& bur, const Vec3<S>& cl, const TriMesh<S>& m, int n) {
  double best = 1e300;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec3<double> a = m.V.row(m.F(f, 0)).transpose().template cast<double>();
    const Vec3<double> b = m.V.row(m.F(f, 1)).transpose().template cast<double>();
    const Vec3<double> c = m.V.row(m.F(f, 2)).transpose().template cast<double>();
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        best = std::min(best, distance_to_bur<S>(bur, cl, a + u * (b - a) + v * (c - a)));
      }
  }
  return best;
}

}  // namespace

// A wall x = 2 from z = −1 to 20: the 0.8 mm shank keeps g = 0.05 up to x = 1.15, the 0.5 mm flute
// alone up to 1.45. A floor 1 mm under the tip and a ceiling above the shank's top bound the stack
// g below the tip and g above the top.
TYPED_TEST(ClearanceTyped, WallFloorAndCeiling) {
  using S = TypeParam;
  const S d = std::numeric_limits<S>::digits > 30 ? S(1e-6) : S(1e-3);
  const ContactMesh<S> wall(quad<S>({2, -5, -1}, {2, 5, -1}, {2, 5, 20}, {2, -5, 20}));
  const FlatEndCutter<S> flute(S(0.5), S(4));
  const auto bur = with_shank(flute, BurShank{0.8, 5.0});
  const S g = S(0.05);
  EXPECT_TRUE(cutter_clear(bur, wall, Vec3<S>(S(1.15) - d, 0, 0), g));
  EXPECT_FALSE(cutter_clear(bur, wall, Vec3<S>(S(1.15) + d, 0, 0), g));
  EXPECT_TRUE(cutter_clear(flute, wall, Vec3<S>(S(1.45) - d, 0, 0), g));
  EXPECT_FALSE(cutter_clear(flute, wall, Vec3<S>(S(1.45) + d, 0, 0), g));
  // The wall only above z = 4.5: the flute (up to 4) never reaches it, the shank does.
  const ContactMesh<S> high(quad<S>({2, -5, 4.5}, {2, 5, 4.5}, {2, 5, 20}, {2, -5, 20}));
  EXPECT_TRUE(cutter_clear(flute, high, Vec3<S>(S(1.8), 0, 0), g));
  EXPECT_FALSE(cutter_clear(bur, high, Vec3<S>(S(1.8), 0, 0), g));
  const ContactMesh<S> floor(quad<S>({-5, -5, -1}, {5, -5, -1}, {5, 5, -1}, {-5, 5, -1}));
  EXPECT_TRUE(cutter_clear(bur, floor, Vec3<S>(0, 0, S(-0.95) + d), g));
  EXPECT_FALSE(cutter_clear(bur, floor, Vec3<S>(0, 0, S(-0.95) - d), g));
  const ContactMesh<S> ceiling(quad<S>({-5, -5, 9}, {5, -5, 9}, {5, 5, 9}, {-5, 5, 9}));
  EXPECT_TRUE(cutter_clear(bur, ceiling, Vec3<S>(0, 0, S(-0.05) - d), g));
  EXPECT_FALSE(cutter_clear(bur, ceiling, Vec3<S>(0, 0, S(-0.05) + d), g));
  EXPECT_TRUE(cutter_clear(bur, ContactMesh<S>(), Vec3<S>(0, 0, 0), g));   // nothing to hit
  // A vertical sliver (a degenerate face seen from above) crossing the axis is hit.
  const ContactMesh<S> sliver(toothprep::testing::from_lists<S>({{-1, 0, 2}, {1, 0, 2}, {0, 0, 3}}, {{0, 1, 2}}));
  EXPECT_FALSE(cutter_clear(bur, sliver, Vec3<S>(0, 0, 0), g));
}

// The tree walk equals the brute force, and every answer is right against the exact distance from the
// bur solid to points sampled on every face: "clear" means no sample comes within g; "not clear"
// means some sample lies within g√2 (the stack's rims) plus the sampling error.
TYPED_TEST(ClearanceTyped, AgreesWithBruteForceAndTheSampledDistance) {
  using S = TypeParam;
  const TriMesh<S> m = toothprep::testing::synthetic_tooth<S>(24, 12);
  const ContactMesh<S> cm(m);
  const auto bur = with_shank(FlatEndCutter<S>(S(0.5), S(4)), BurShank{0.8, 5.0});
  const S g = S(0.1);
  std::mt19937 rng(41u);
  std::uniform_real_distribution<double> xy(-7, 7), z(-4, 10);
  int clear = 0, blocked = 0;
  const double slack = std::numeric_limits<S>::digits > 30 ? 1e-9 : 1e-4;
  for (int i = 0; i < 400; ++i) {
    const Vec3<S> cl(S(xy(rng)), S(xy(rng)), S(z(rng)));
    const bool c = cutter_clear(bur, cm, cl, g);
    ASSERT_EQ(c, cutter_clear_brute_force(bur, cm, cl, g)) << "placement " << i << " at " << cl.transpose();
    const double dmin = sampled_distance<S>(bur, cl, m, 12);
    if (c) {
      ++clear;
      EXPECT_GE(dmin, double(g) - slack) << "placement " << i << " at " << cl.transpose();
    } else {
      ++blocked;
      EXPECT_LE(dmin, double(g) * std::sqrt(2.0) + 0.1) << "placement " << i << " at " << cl.transpose();
    }
  }
  EXPECT_GT(clear, 50);
  EXPECT_GT(blocked, 50);
}
