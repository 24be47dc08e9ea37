// drop_cutter: analytic cases per contact type and cutter, a brute-force oracle on 10^4 seeded queries per
// mesh, the touch/overlap invariant, and batch determinism; typed over float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contact/test_meshes.hpp"
#include "toothprep/contact.hpp"

using namespace toothprep;
using toothprep::testing::from_lists;
using toothprep::testing::quad;

namespace {
template <class S>
S tol_d() {
  return std::numeric_limits<S>::digits > 30 ? S(1e-9) : S(2e-4);
}
}  // namespace

template <class S>
class DropTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(DropTyped, Scalars);

TYPED_TEST(DropTyped, HorizontalPlaneUnderTheAxisIsFacet) {
  using S = TypeParam;
  const ContactMesh<S> cm(quad<S>({-5, -5, 1}, {5, -5, 1}, {5, 5, 1}, {-5, 5, 1}));
  for (const CutterSpec& spec : {parse_cutter_spec("flat:d=1"), parse_cutter_spec("ball:d=1"), parse_cutter_spec("bull:d=1,rc=0.2"),
                                 parse_cutter_spec("taper_flat:d=0.8,angle=5"), parse_cutter_spec("taper_round:d=0.8,angle=5")}) {
    visit_cutter<S>(spec, [&](const auto& c) {
      const auto r = drop_cutter(c, cm, Vec2<S>(S(0.3), S(0.2)));
      ASSERT_TRUE(r) << to_string(spec.kind);
      EXPECT_NEAR(r->cl.z(), S(1), tol_d<S>()) << to_string(spec.kind);
      EXPECT_EQ(r->type, ContactType::facet) << to_string(spec.kind);
      EXPECT_NEAR((r->cc - Vec3<S>(S(0.3), S(0.2), S(1))).norm(), S(0), tol_d<S>()) << to_string(spec.kind);
    });
  }
}

TYPED_TEST(DropTyped, TiltedPlane) {
  using S = TypeParam;
  const S rt2 = std::sqrt(S(2));
  // Plane z = x (45°). Flat r = 0.5 at (0, 0): the rim's highest point x = 0.5 → tip 0.5, CC (0.5, 0, 0.5).
  const ContactMesh<S> cm(quad<S>({-5, -5, -5}, {5, -5, 5}, {5, 5, 5}, {-5, 5, -5}));
  auto r = drop_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(0.5), tol_d<S>());
  EXPECT_NEAR((r->cc - Vec3<S>(S(0.5), 0, S(0.5))).norm(), S(0), tol_d<S>());
  EXPECT_EQ(r->type, ContactType::facet);
  // Ball r = 0.5: centre height 0.5·√2, tip 0.5√2 − 0.5, CC = centre − 0.5·n, n = (−1, 0, 1)/√2.
  r = drop_cutter(BallEndCutter<S>(S(0.5), S(4)), cm, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(0.5) * rt2 - S(0.5), tol_d<S>());
  EXPECT_NEAR((r->cc - Vec3<S>(S(0.5) / rt2, 0, S(0.5) / rt2)).norm(), S(0), tol_d<S>());
  EXPECT_EQ(r->type, ContactType::facet);
  // Bull r = 0.5, rc = 0.2: support point (0.3 + 0.2/√2, 0, 0.2 − 0.2/√2) on the plane.
  r = drop_cutter(BullNoseCutter<S>(S(0.5), S(0.2), S(4)), cm, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(0.3) + S(0.2) / rt2 - (S(0.2) - S(0.2) / rt2), tol_d<S>());
  // Taper, flat tip r = 0.4, α = 10°: the flank (80° from horizontal) is steeper than the 45° plane, so
  // the tip rim touches first, at x = 0.4: tip = 0.4.
  const S a = S(10 * 3.14159265358979323846 / 180);
  r = drop_cutter(TaperedCutter<S>(S(0.4), a, S(4)), cm, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(0.4), tol_d<S>());
}

TYPED_TEST(DropTyped, KnifeEdgeLoneVertexAndCone) {
  using S = TypeParam;
  // Roof with horizontal ridge x = 0.2, z = 1 along y; faces slope down to z = 0 at x = −0.8 and 1.2.
  const ContactMesh<S> roof(from_lists<S>({{0.2, -5, 1}, {0.2, 5, 1}, {-0.8, -5, 0}, {-0.8, 5, 0}, {1.2, -5, 0}, {1.2, 5, 0}},
                                          {{0, 2, 3}, {0, 3, 1}, {0, 1, 5}, {0, 5, 4}}));
  auto r = drop_cutter(FlatEndCutter<S>(S(0.5), S(4)), roof, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(1), tol_d<S>());
  EXPECT_EQ(r->type, ContactType::edge);
  r = drop_cutter(BallEndCutter<S>(S(0.5), S(4)), roof, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(1) - (S(0.5) - std::sqrt(S(0.25) - S(0.04))), tol_d<S>());  // ridge at ρ = 0.2
  EXPECT_EQ(r->type, ContactType::edge);
  EXPECT_NEAR((r->cc - Vec3<S>(S(0.2), 0, S(1))).norm(), S(0), tol_d<S>());
  // Lone vertex: apex (0.3, 0, 2) of a steep four-sided spike (slopes ≥ 4): flat → 2, ball → 2 − (0.5 − 0.4).
  const ContactMesh<S> spike(from_lists<S>({{0.3, 0, 2}, {-0.2, -0.5, 0}, {0.8, -0.5, 0}, {0.8, 0.5, 0}, {-0.2, 0.5, 0}},
                                           {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}}));
  r = drop_cutter(FlatEndCutter<S>(S(0.5), S(4)), spike, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(2), tol_d<S>());
  EXPECT_EQ(r->type, ContactType::vertex);
  r = drop_cutter(BallEndCutter<S>(S(0.5), S(4)), spike, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(1.9), tol_d<S>());
  EXPECT_EQ(r->type, ContactType::vertex);
  // Vertical edge (parallel to the axis) x = 0.3, z ∈ [0, 2] of a vertical facet: its top decides.
  const ContactMesh<S> fin(from_lists<S>({{0.3, 0, 0}, {0.3, 0, 2}, {3, 0, 0}}, {{0, 1, 2}}));
  r = drop_cutter(FlatEndCutter<S>(S(0.5), S(4)), fin, Vec2<S>(0, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(2), tol_d<S>());
  EXPECT_EQ(r->type, ContactType::vertex);
}

TYPED_TEST(DropTyped, SphereTargetAndMiss) {
  using S = TypeParam;
  // Sphere radius 3 at the origin (256 × 128): a ball r = 0.5 dropped at (1, 0) rests with its centre on
  // the radius-3.5 sphere, tip sqrt(3.5² − 1) − 0.5, within the chordal error.
  const ContactMesh<S> cm(toothprep::testing::sphere<S>(3, {0, 0, 0}, 256, 128));
  const auto r = drop_cutter(BallEndCutter<S>(S(0.5), S(4)), cm, Vec2<S>(1, 0));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.z(), S(std::sqrt(3.5 * 3.5 - 1) - 0.5), S(1e-3));
  EXPECT_FALSE(drop_cutter(BallEndCutter<S>(S(0.5), S(4)), cm, Vec2<S>(4, 0)));  // 4 > 3 + 0.5: misses
  EXPECT_TRUE(drop_cutter(BallEndCutter<S>(S(0.5), S(4)), cm, Vec2<S>(S(3.49), 0)));
}

TYPED_TEST(DropTyped, SingleFeatureFunctions) {
  using S = TypeParam;
  const FlatEndCutter<S> c(S(0.5), S(4));
  const auto f = drop_facet(c, Vec3<S>(-5, -5, -5), Vec3<S>(5, -5, 5), Vec3<S>(5, 5, 5), Vec3<S>(-1, 0, 1).normalized(), Vec2<S>(0, 0));
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->cl.z(), S(0.5), tol_d<S>());
  const auto e = drop_edge(c, Vec3<S>(S(0.2), -5, 1), Vec3<S>(S(0.2), 5, 1), Vec2<S>(0, 0));
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->cl.z(), S(1), tol_d<S>());
  const auto v = drop_vertex(c, Vec3<S>(S(0.3), 0, 2), Vec2<S>(0, 0));
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->cl.z(), S(2), tol_d<S>());
  EXPECT_FALSE(drop_vertex(c, Vec3<S>(S(0.6), 0, 2), Vec2<S>(0, 0)));
}

namespace {
template <class S>
void expect_same_drop(const std::optional<Contact<S>>& a, const std::optional<Contact<S>>& b, const std::string& what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (!a) return;
  ASSERT_EQ(a->cl, b->cl) << what;
  ASSERT_EQ(a->face, b->face) << what;
  ASSERT_EQ(a->type, b->type) << what;
  ASSERT_EQ(a->cc, b->cc) << what;
}
template <class S>
std::vector<Vec2<S>> random_xy(int n, unsigned seed, double half = 6.5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  std::vector<Vec2<S>> xy;
  for (int i = 0; i < n; ++i) xy.emplace_back(S(u(rng)), S(u(rng)));
  return xy;
}
}  // namespace

TYPED_TEST(DropTyped, TreeEqualsBruteForceOnSeededQueries) {
  using S = TypeParam;
  const std::vector<TriMesh<S>> meshes{toothprep::testing::synthetic_tooth<S>(24, 14), toothprep::testing::sphere<S>(4, {0, 0, 4}, 20, 10),
                                       toothprep::testing::soup<S>(300, 5u)};
  const std::vector<CutterSpec> specs{parse_cutter_spec("ball:d=1.0,l=4"), parse_cutter_spec("bull:d=1.0,rc=0.2,l=4"),
                                      parse_cutter_spec("taper_flat:d=0.8,angle=6,l=4"), parse_cutter_spec("taper_round:d=0.8,angle=6,l=4")};
  for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
    const ContactMesh<S> cm(meshes[mi]);
    const auto xy = random_xy<S>(10000, 200u + static_cast<unsigned>(mi));
    const FlatEndCutter<S> flat(S(0.5), S(4));
    int hits = 0;
    for (std::size_t i = 0; i < xy.size(); ++i) {
      const auto a = drop_cutter(flat, cm, xy[i]);
      expect_same_drop(a, drop_cutter_brute_force(flat, cm, xy[i]), "flat mesh " + std::to_string(mi) + " query " + std::to_string(i));
      hits += a.has_value();
    }
    EXPECT_GT(hits, 3000);
    for (const auto& spec : specs)
      visit_cutter<S>(spec, [&](const auto& c) {
        for (std::size_t i = 0; i < 600; ++i)
          expect_same_drop(drop_cutter(c, cm, xy[i]), drop_cutter_brute_force(c, cm, xy[i]),
                           std::string(to_string(spec.kind)) + " mesh " + std::to_string(mi) + " query " + std::to_string(i));
      });
  }
}

TYPED_TEST(DropTyped, TouchesWithoutOverlapAndOverlapsJustBelow) {
  using S = TypeParam;
  // At the dropped CL the mesh enters the cutter by ≤ 1e-9 mm (double; 2e-4 float); 1e-6 mm lower
  // (1e-2 in float) it overlaps.
  const bool dbl = std::numeric_limits<S>::digits > 30;
  const S at_most = dbl ? S(1e-9) : S(2e-4), further = dbl ? S(1e-6) : S(1e-2);
  const ContactMesh<S> cm(toothprep::testing::synthetic_tooth<S>(40, 20));
  const auto xy = random_xy<S>(1500, 17u, 5.0);
  for (const CutterSpec& spec : {parse_cutter_spec("flat:d=1"), parse_cutter_spec("ball:d=1"), parse_cutter_spec("bull:d=1,rc=0.2"),
                                 parse_cutter_spec("taper_flat:d=0.8,angle=6"), parse_cutter_spec("taper_round:d=0.8,angle=6")}) {
    visit_cutter<S>(spec, [&](const auto& c) {
      int checked = 0;
      for (std::size_t i = 0; i < xy.size(); ++i) {
        const auto r = drop_cutter(c, cm, xy[i]);
        if (!r) continue;
        // A contact on the flute's top rim (taper: the widest circle) is only grazed; lowering further
        // moves the material above the flute, which is not modelled, so it cannot overlap the flute.
        if (r->cc.z() - r->cl.z() >= c.flute_length() - S(10) * at_most) continue;
        ++checked;
        ASSERT_LE(cutter_overlap_depth(c, cm, r->cl), at_most) << to_string(spec.kind) << " query " << i << " CL " << r->cl.transpose();
        ASSERT_GT(cutter_overlap_depth(c, cm, Vec3<S>(r->cl - Vec3<S>(0, 0, further))), S(0))
            << to_string(spec.kind) << " query " << i << " CL " << r->cl.transpose() << " CC " << r->cc.transpose() << " "
            << to_string(r->type);
      }
      EXPECT_GT(checked, 1000);
    });
  }
}

TYPED_TEST(DropTyped, BatchIsIdenticalForAnyThreadCount) {
  using S = TypeParam;
  const ContactMesh<S> cm(toothprep::testing::synthetic_tooth<S>(30, 16));
  const auto xy = random_xy<S>(901, 3u);
  const BallEndCutter<S> c(S(0.5), S(4));
  const auto one = drop_cutter_batch(c, cm, std::span<const Vec2<S>>(xy), 1);
  const auto two = drop_cutter_batch(c, cm, std::span<const Vec2<S>>(xy), 2);
  for (std::size_t i = 0; i < xy.size(); ++i) {
    expect_same_drop(one[i], two[i], "query " + std::to_string(i));
    expect_same_drop(one[i], drop_cutter(c, cm, xy[i]), "single query " + std::to_string(i));
  }
}

// The shank decides a drop: a block top at z = 3 lying 0.6 … 1.0 mm from the axis (beyond the 0.5 mm
// flute, within the 0.8 mm shank) stops the bur with its tip at 3 − 4 = −1 (the shank's lower face on
// the block); without the shank the flute falls past it onto the floor at z = −2.
TYPED_TEST(DropTyped, TheShankLandsOnABlockBesideTheFlute) {
  using S = TypeParam;
  const S e = std::numeric_limits<S>::digits > 30 ? S(1e-9) : S(2e-4);
  TriMesh<S> m = toothprep::testing::quad<S>({0.6, -0.2, 3}, {1.0, -0.2, 3}, {1.0, 0.2, 3}, {0.6, 0.2, 3});
  const TriMesh<S> floor = toothprep::testing::quad<S>({-5, -5, -2}, {5, -5, -2}, {5, 5, -2}, {-5, 5, -2});
  m = concatenate(m, floor);
  const ContactMesh<S> cm(m);
  const FlatEndCutter<S> flute(S(0.5), S(4));
  const auto a = drop_cutter(flute, cm, Vec2<S>(0, 0));
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->cl.z(), S(-2), e);
  const auto bur = with_shank(flute, BurShank{0.8, 5.0});
  const auto b = drop_cutter(bur, cm, Vec2<S>(0, 0));
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->cl.z(), S(-1), e);
  expect_same_drop(b, drop_cutter_brute_force(bur, cm, Vec2<S>(0, 0)), "shank block");
  // There the block only touches the shank's lower face; 0.01 lower it is 0.8 − 0.6 = 0.2 inside.
  EXPECT_NEAR(cutter_overlap_depth(bur, cm, b->cl), S(0), e);
  EXPECT_NEAR(cutter_overlap_depth(bur, cm, Vec3<S>(0, 0, S(-1.01))), S(0.2), 10 * e);
}

TYPED_TEST(DropTyped, ShankedBurTreeEqualsBruteForceAndTouches) {
  using S = TypeParam;
  const bool dbl = std::numeric_limits<S>::digits > 30;
  const S at_most = dbl ? S(1e-9) : S(2e-4), further = dbl ? S(1e-6) : S(1e-2);
  const ContactMesh<S> cm(toothprep::testing::synthetic_tooth<S>(40, 20));
  const auto xy = random_xy<S>(1500, 23u, 5.0);
  for (const auto& spec : {parse_cutter_spec("flat:d=1.0,l=4"), parse_cutter_spec("ball:d=1.0,l=4")})
    visit_cutter<S>(spec, BurShank{0.8, 5.0}, [&](const auto& c) {
      int checked = 0;
      for (std::size_t i = 0; i < xy.size(); ++i) {
        const auto r = drop_cutter(c, cm, xy[i]);
        expect_same_drop(r, drop_cutter_brute_force(c, cm, xy[i]), std::string(to_string(spec.kind)) + "+shank query " + std::to_string(i));
        if (!r || r->cc.z() - r->cl.z() >= c.length() - S(10) * at_most) continue;
        ++checked;
        ASSERT_LE(cutter_overlap_depth(c, cm, r->cl), at_most) << "query " << i;
        ASSERT_GT(cutter_overlap_depth(c, cm, Vec3<S>(r->cl - Vec3<S>(0, 0, further))), S(0)) << "query " << i;
      }
      EXPECT_GT(checked, 1000);
    });
}
