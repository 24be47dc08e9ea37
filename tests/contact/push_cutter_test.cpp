// push_cutter: analytic cases per contact type and cutter, a brute-force oracle on 10^4 seeded queries per
// mesh, the touch/overlap invariant, and batch determinism; typed over float and double.
// Default geometry: flat-end r = 0.5 mm, L = 4 mm, pushed along +x from (0, 0) to (4, 0) at z0 = 0.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contact/test_meshes.hpp"
#include "toothprep/contact.hpp"

using namespace toothprep;
using toothprep::testing::quad;
using toothprep::testing::from_lists;

namespace {
template <class S>
S tol_v() {
  return std::numeric_limits<S>::digits > 30 ? S(1e-9) : S(2e-4);
}
template <class S>
PushQuery<S> along_x(S z0 = 0, S x1 = 4) {
  return {Vec2<S>(0, 0), Vec2<S>(x1, 0), z0};
}
}  // namespace

template <class S>
class PushTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PushTyped, Scalars);

static_assert(Cutter<FlatEndCutter<double>>);
static_assert(Cutter<BallEndCutter<float>>);

TYPED_TEST(PushTyped, VerticalWallIsFacetContactAtItsLowestPoint) {
  using S = TypeParam;
  // Wall x = 2 facing −x, z ∈ [−1, 5]: the cylinder's side touches it along x = 2, z ∈ [0, 4]; CC = lowest.
  const ContactMesh<S> cm(quad<S>({2, -5, -1}, {2, 5, -1}, {2, 5, 5}, {2, -5, 5}));
  const auto r = push_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(0.375), tol_v<S>());
  EXPECT_NEAR(r->cl.x(), S(1.5), tol_v<S>());
  EXPECT_NEAR((r->cc - Vec3<S>(2, 0, 0)).norm(), S(0), tol_v<S>());
  EXPECT_EQ(r->type, ContactType::facet);
}

TYPED_TEST(PushTyped, TiltedPlanesTouchTheBottomOrTopRim) {
  using S = TypeParam;
  const FlatEndCutter<S> c(S(0.5), S(4));
  // x = 3 + z/4 (leaning away, faces up): first touched by the bottom rim at z = 0, x = 3.
  const ContactMesh<S> away(quad<S>({2.75, -5, -1}, {2.75, 5, -1}, {4.5, 5, 6}, {4.5, -5, 6}));
  auto r = push_cutter(c, away, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(2.5 / 4), tol_v<S>());
  EXPECT_NEAR((r->cc - Vec3<S>(3, 0, 0)).norm(), S(0), tol_v<S>());
  EXPECT_EQ(r->type, ContactType::facet);
  // x = 3 − z/4 (overhang, faces down): first touched by the top rim at z = L = 4, x = 2.
  const ContactMesh<S> over(quad<S>({3.25, -5, -1}, {3.25, 5, -1}, {1.5, 5, 6}, {1.5, -5, 6}));
  r = push_cutter(c, over, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(1.5 / 4), tol_v<S>());
  EXPECT_NEAR((r->cc - Vec3<S>(2, 0, 4)).norm(), S(0), tol_v<S>());
  EXPECT_EQ(r->type, ContactType::facet);
}

TYPED_TEST(PushTyped, KnifeEdgeIsEdgeContact) {
  using S = TypeParam;
  // A wedge whose vertical ridge x = 2, y = 0 (z ∈ [−1, 5]) points at the cutter; faces go back to x = 4, y = ±1.
  const ContactMesh<S> cm(from_lists<S>({{2, 0, -1}, {2, 0, 5}, {4, 1, -1}, {4, 1, 5}, {4, -1, -1}, {4, -1, 5}},
                                        {{0, 2, 3}, {0, 3, 1}, {0, 1, 5}, {0, 5, 4}}));
  const auto r = push_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(0.375), tol_v<S>());
  EXPECT_EQ(r->type, ContactType::edge);
  EXPECT_NEAR((r->cc - Vec3<S>(2, 0, 0)).norm(), S(0), tol_v<S>());  // edge parallel to the axis: lowest point
}

TYPED_TEST(PushTyped, LoneVertexAtHorizontalOffset) {
  using S = TypeParam;
  // Horizontal triangle with its tip (2, 0.3, 1) towards the cutter: s = 2 − sqrt(0.25 − 0.09) = 1.6.
  const ContactMesh<S> cm(from_lists<S>({{2, 0.3, 1}, {5, -3, 1}, {5, 3, 1}}, {{0, 1, 2}}));
  const auto r = push_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(0.4), tol_v<S>());
  EXPECT_EQ(r->type, ContactType::vertex);
  EXPECT_NEAR((r->cc - Vec3<S>(S(2), S(0.3), S(1))).norm(), S(0), tol_v<S>());
  EXPECT_EQ(r->face, 0);
}

TYPED_TEST(PushTyped, EdgeParallelToThePushTouchesAtItsFrontEnd) {
  using S = TypeParam;
  // (see below)
  // Horizontal triangle whose edge (2, 0.3, 1)–(6, 0.3, 1) runs along the push, 0.3 off the axis: s is
  // least at the edge's front end, so the contact is that vertex (an edge reports only interior minima).
  const ContactMesh<S> cm(from_lists<S>({{2, 0.3, 1}, {6, 0.3, 1}, {6, 2, 1}}, {{0, 1, 2}}));
  const auto r = push_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(0.4), tol_v<S>());
  EXPECT_EQ(r->type, ContactType::vertex);
  EXPECT_NEAR((r->cc - Vec3<S>(S(2), S(0.3), S(1))).norm(), S(0), tol_v<S>());
}

TYPED_TEST(PushTyped, FacetParallelToAxisAndPushGivesItsEdge) {
  using S = TypeParam;
  // Vertical triangle in the plane y = 0.3 (contains the push direction and the axis); its front edge is
  // vertical at x = 2: edge contact at s = 1.6, lowest point in the flute span z = 0.
  const ContactMesh<S> cm(from_lists<S>({{2, 0.3, -1}, {6, 0.3, -1}, {2, 0.3, 5}}, {{0, 1, 2}}));
  const auto r = push_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(0.4), tol_v<S>());
  EXPECT_EQ(r->type, ContactType::edge);
  EXPECT_NEAR((r->cc - Vec3<S>(S(2), S(0.3), S(0))).norm(), S(0), tol_v<S>());
}

TYPED_TEST(PushTyped, ContactExactlyAtLambdaZeroAndOne) {
  using S = TypeParam;
  const FlatEndCutter<S> c(S(0.5), S(4));
  // Wall at x = 0.5: touching at the start, moving into it → λ = 0. Moving away → no contact.
  const ContactMesh<S> start(quad<S>({0.5, -5, -1}, {0.5, 5, -1}, {0.5, 5, 5}, {0.5, -5, 5}));
  auto r = push_cutter(c, start, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->lambda, S(0));
  EXPECT_FALSE(push_cutter(c, start, PushQuery<S>{Vec2<S>(0, 0), Vec2<S>(-4, 0), S(0)}));
  // Wall at x = 4.5: touched exactly at the end, λ = 1; a wall 1e-3 farther is missed.
  const ContactMesh<S> end(quad<S>({4.5, -5, -1}, {4.5, 5, -1}, {4.5, 5, 5}, {4.5, -5, 5}));
  r = push_cutter(c, end, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(1), tol_v<S>());
  const ContactMesh<S> beyond(quad<S>({4.501, -5, -1}, {4.501, 5, -1}, {4.501, 5, 5}, {4.501, -5, 5}));
  EXPECT_FALSE(push_cutter(c, beyond, along_x<S>()));
}

TYPED_TEST(PushTyped, TrianglesOutsideTheFluteSpanAreIgnored) {
  using S = TypeParam;
  const FlatEndCutter<S> c(S(0.5), S(4));
  // Wholly above the flute (z ∈ [4.1, 6]) and wholly below the tip (z ∈ [−2, −0.1]): no contact.
  EXPECT_FALSE(push_cutter(c, ContactMesh<S>(quad<S>({2, -5, 4.1}, {2, 5, 4.1}, {2, 5, 6}, {2, -5, 6})), along_x<S>()));
  EXPECT_FALSE(push_cutter(c, ContactMesh<S>(quad<S>({2, -5, -2}, {2, 5, -2}, {2, 5, -0.1}, {2, -5, -0.1})), along_x<S>()));
  // Just touching the span at z = L = 4 counts (edge at the flute top).
  const auto r = push_cutter(c, ContactMesh<S>(quad<S>({2, -5, 4}, {2, 5, 4}, {2, 5, 6}, {2, -5, 6})), along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->lambda, S(0.375), tol_v<S>());
  EXPECT_NEAR(r->cc.z(), S(4), tol_v<S>());
}

TYPED_TEST(PushTyped, PushThatMissesAndDegeneratePush) {
  using S = TypeParam;
  const FlatEndCutter<S> c(S(0.5), S(4));
  // Wall strip y ∈ [0.6, 5] at x = 2: the cutter (|y| ≤ 0.5) passes beside it.
  const ContactMesh<S> cm(quad<S>({2, 0.6, -1}, {2, 5, -1}, {2, 5, 5}, {2, 0.6, 5}));
  EXPECT_FALSE(push_cutter(c, cm, along_x<S>()));
  EXPECT_FALSE(push_cutter(c, cm, PushQuery<S>{Vec2<S>(1, 1), Vec2<S>(1, 1), S(0)}));  // p1 = p2
}

TYPED_TEST(PushTyped, AnyDirectionRadialPushOntoCone) {
  using S = TypeParam;
  // Cone: apex (0, 0, 3), base radius 2 at z = 0, 64 generators (one at every azimuth 2πi/64). Pushing
  // radially towards the axis at z0 = 1 from azimuth φ_i (a generator), the bottom rim meets that generator
  // where the cone radius is 4/3: CL at distance 4/3 + 0.5 from the axis.
  std::vector<std::array<double, 3>> V{{0, 0, 3}, {0, 0, 0}};
  std::vector<std::array<int, 3>> F;
  const int n = 64;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < n; ++i) V.push_back({2 * std::cos(2 * pi * i / n), 2 * std::sin(2 * pi * i / n), 0});
  for (int i = 0; i < n; ++i) {
    F.push_back({0, 2 + i, 2 + (i + 1) % n});
    F.push_back({1, 2 + (i + 1) % n, 2 + i});
  }
  const ContactMesh<S> cm(from_lists<S>(V, F));
  const FlatEndCutter<S> c(S(0.5), S(4));
  for (int i = 0; i < n; i += 7) {
    const double ph = 2 * pi * i / n;
    const Vec2<S> dir(S(std::cos(ph)), S(std::sin(ph)));
    const auto r = push_cutter(c, cm, PushQuery<S>{S(6) * dir, Vec2<S>(0, 0), S(1)});
    ASSERT_TRUE(r) << "azimuth " << i;
    EXPECT_NEAR(r->cl.template head<2>().norm(), S(4.0 / 3 + 0.5), 10 * tol_v<S>()) << "azimuth " << i;
    EXPECT_NEAR(r->cc.z(), S(1), 10 * tol_v<S>());
    EXPECT_EQ(r->type, ContactType::edge);
  }
}

TYPED_TEST(PushTyped, SphereTargetWithinTessellationError) {
  using S = TypeParam;
  // Sphere radius 3 at (5, 0, 0), 256 × 128; z0 = 1: the slab's widest circle has radius √8, touched by
  // the bottom rim: s = 5 − √8 − 0.5 up to the chordal error 3·(1 − cos(π/128)) < 1e-3.
  const ContactMesh<S> cm(toothprep::testing::sphere<S>(3, {5, 0, 0}, 256, 128));
  const auto r = push_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, PushQuery<S>{Vec2<S>(0, 0), Vec2<S>(4, 0), S(1)});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(5 - std::sqrt(8.0) - 0.5), S(1e-3));
  EXPECT_NEAR(r->cc.z(), S(1), S(1e-3));
}

TYPED_TEST(PushTyped, OtherCuttersAnalytic) {
  using S = TypeParam;
  const S rt2 = std::sqrt(S(2));
  // Plane x − z = 3 (45°, facing −x and up).
  const ContactMesh<S> plane(quad<S>({2, -5, -1}, {2, 5, -1}, {9, 5, 6}, {9, -5, 6}));
  // Ball r = 0.5: centre (s, 0, 0.5) at distance 0.5 from the plane → s = 3.5 − 0.5√2.
  auto r = push_cutter(BallEndCutter<S>(S(0.5), S(4)), plane, PushQuery<S>{Vec2<S>(0, 0), Vec2<S>(4, 0), S(0)});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(3.5) - S(0.5) * rt2, 10 * tol_v<S>());
  EXPECT_NEAR((r->cc - Vec3<S>(r->cl.x() + S(0.5) / rt2, 0, S(0.5) - S(0.5) / rt2)).norm(), S(0), 10 * tol_v<S>());
  EXPECT_EQ(r->type, ContactType::facet);
  // Bull r = 0.5, rc = 0.2: torus support point (0.3 + 0.2/√2, 0, 0.2 − 0.2/√2) → s = 2.9 − 0.4/√2.
  r = push_cutter(BullNoseCutter<S>(S(0.5), S(0.2), S(4)), plane, PushQuery<S>{Vec2<S>(0, 0), Vec2<S>(4, 0), S(0)});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(2.9) - S(0.4) / rt2, 10 * tol_v<S>());
  EXPECT_EQ(r->type, ContactType::facet);
  // Tapers against the wall x = 2: widest at the flute top.
  const ContactMesh<S> wall(quad<S>({2, -5, -1}, {2, 5, -1}, {2, 5, 5}, {2, -5, 5}));
  const S a = S(10 * 3.14159265358979323846 / 180);
  r = push_cutter(TaperedCutter<S>(S(0.4), a, S(4)), wall, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(2) - (S(0.4) + S(4) * std::tan(a)), 10 * tol_v<S>());
  EXPECT_NEAR(r->cc.z(), S(4), 10 * tol_v<S>());
  r = push_cutter(TaperedBallCutter<S>(S(0.4), a, S(4)), wall, along_x<S>());
  ASSERT_TRUE(r);
  const S ht = S(0.4) * (1 - std::sin(a)), rtip = S(0.4) * std::cos(a);
  EXPECT_NEAR(r->cl.x(), S(2) - (rtip + (S(4) - ht) * std::tan(a)), 10 * tol_v<S>());
  // Ball against a lone vertex at (2, 0.3, 0.2) (lower hemisphere): centre height 0.5, so
  // s = 2 − sqrt(0.25 − 0.09 − 0.09).
  const ContactMesh<S> vtx(from_lists<S>({{2, 0.3, 0.2}, {5, 0.5, 0.2}, {5, 3, 0.2}}, {{0, 1, 2}}));
  r = push_cutter(BallEndCutter<S>(S(0.5), S(4)), vtx, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(2) - std::sqrt(S(0.07)), 10 * tol_v<S>());
  EXPECT_EQ(r->type, ContactType::vertex);
  // Ball against a horizontal edge across the push at height 0.2: y from −3 to 3 at x = 2 → its nearest point
  // (2, 0, 0.2) is reached at s = 2 − sqrt(0.25 − 0.09).
  const ContactMesh<S> edge(from_lists<S>({{2, -3, 0.2}, {2, 3, 0.2}, {5, 0, 0.2}}, {{0, 1, 2}}));
  r = push_cutter(BallEndCutter<S>(S(0.5), S(4)), edge, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(2) - S(0.4), 10 * tol_v<S>());
  EXPECT_EQ(r->type, ContactType::edge);
  // Bull against the same edge: torus radius at h = 0.2 is 0.3 + 0.2 = 0.5 → s = 1.5 (numerical torus edge).
  r = push_cutter(BullNoseCutter<S>(S(0.5), S(0.2), S(4)), edge, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(1.5), 10 * tol_v<S>());
  // Bull against the edge at height 0.1: R(0.1) = 0.3 + sqrt(0.04 − 0.01).
  const ContactMesh<S> edge01(from_lists<S>({{2, -3, 0.1}, {2, 3, 0.1}, {5, 0, 0.1}}, {{0, 1, 2}}));
  r = push_cutter(BullNoseCutter<S>(S(0.5), S(0.2), S(4)), edge01, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(2) - S(0.3) - std::sqrt(S(0.03)), 10 * tol_v<S>());
}

namespace {
std::vector<CutterSpec> all_specs() {
  return {parse_cutter_spec("flat:d=1.0,l=4"), parse_cutter_spec("ball:d=1.0,l=4"), parse_cutter_spec("bull:d=1.0,rc=0.2,l=4"),
          parse_cutter_spec("taper_flat:d=0.8,angle=6,l=4"), parse_cutter_spec("taper_round:d=0.8,angle=6,l=4")};
}

template <class S>
std::vector<PushQuery<S>> random_pushes(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ang(0, 2 * 3.14159265358979323846), rad(6, 9), z(-1, 9), off(-4, 4), len(1, 10);
  std::vector<PushQuery<S>> q;
  for (int i = 0; i < n; ++i) {
    const double a = ang(rng), r = rad(rng), b = ang(rng), o = off(rng), l = len(rng);
    // Start outside-ish, head roughly towards the centre with a random lateral offset.
    const Vec2<S> p1(S(r * std::cos(a)), S(r * std::sin(a)));
    const Vec2<S> target(S(o * std::cos(b)), S(o * std::sin(b)));
    Vec2<S> d = target - p1;
    d.normalize();
    q.push_back({p1, Vec2<S>(p1 + S(l) * d), S(z(rng))});
  }
  return q;
}

template <class S>
void expect_same(const std::optional<Contact<S>>& a, const std::optional<Contact<S>>& b, const std::string& what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (!a) return;
  ASSERT_EQ(a->lambda, b->lambda) << what;
  ASSERT_EQ(a->face, b->face) << what;
  ASSERT_EQ(a->type, b->type) << what;
  ASSERT_EQ(a->cc, b->cc) << what;
  ASSERT_EQ(a->cl, b->cl) << what;
}
}  // namespace

TYPED_TEST(PushTyped, TreeEqualsBruteForceOnSeededQueries) {
  using S = TypeParam;
  const std::vector<TriMesh<S>> meshes{toothprep::testing::synthetic_tooth<S>(24, 14), toothprep::testing::sphere<S>(4, {0, 0, 4}, 20, 10),
                                       toothprep::testing::soup<S>(300, 5u)};
  for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
    const ContactMesh<S> cm(meshes[mi]);
    const auto qs = random_pushes<S>(10000, 100u + static_cast<unsigned>(mi));
    int hits = 0;
    const FlatEndCutter<S> flat(S(0.5), S(4));
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const auto a = push_cutter(flat, cm, qs[i]);
      const auto b = push_cutter_brute_force(flat, cm, qs[i]);
      expect_same(a, b, "flat mesh " + std::to_string(mi) + " query " + std::to_string(i));
      hits += a.has_value();
    }
    EXPECT_GT(hits, 1000) << "mesh " << mi;
    // The other cutters on fewer queries each.
    for (const auto& spec : all_specs()) {
      visit_cutter<S>(spec, [&](const auto& c) {
        for (std::size_t i = 0; i < 600; ++i)
          expect_same(push_cutter(c, cm, qs[i]), push_cutter_brute_force(c, cm, qs[i]),
                      std::string(to_string(spec.kind)) + " mesh " + std::to_string(mi) + " query " + std::to_string(i));
      });
    }
  }
}

TYPED_TEST(PushTyped, TouchesWithoutOverlapAndOverlapsJustBeyond) {
  using S = TypeParam;
  // At the returned CL the mesh enters the cutter by ≤ 1e-9 mm (double; 2e-4 float); 1e-6 mm further
  // along the push (1e-2 in float) it overlaps. Queries whose start already overlaps are skipped.
  const bool dbl = std::numeric_limits<S>::digits > 30;
  const S at_most = dbl ? S(1e-9) : S(2e-4), further = dbl ? S(1e-6) : S(1e-2);
  const ContactMesh<S> cm(toothprep::testing::synthetic_tooth<S>(40, 20));
  const auto qs = random_pushes<S>(1500, 7u);
  for (const auto& spec : all_specs()) {
    visit_cutter<S>(spec, [&](const auto& c) {
      int checked = 0;
      for (std::size_t i = 0; i < qs.size(); ++i) {
        const auto& q = qs[i];
        if (cutter_overlap_depth(c, cm, Vec3<S>(q.p1.x(), q.p1.y(), q.z0)) > S(0)) continue;
        const auto r = push_cutter(c, cm, q);
        if (!r || r->lambda <= S(0)) continue;
        ++checked;
        const S depth = cutter_overlap_depth(c, cm, r->cl);
        ASSERT_LE(depth, at_most) << to_string(spec.kind) << " query " << i << " CL " << r->cl.transpose() << " type "
                                  << to_string(r->type);
        const Vec2<S> d = (q.p2 - q.p1).normalized();
        const Vec3<S> beyond = r->cl + further * Vec3<S>(d.x(), d.y(), 0);
        ASSERT_GT(cutter_overlap_depth(c, cm, beyond), S(0))
            << to_string(spec.kind) << " query " << i << " CL " << r->cl.transpose() << " CC " << r->cc.transpose() << " type "
            << to_string(r->type);
      }
      EXPECT_GT(checked, 200) << to_string(spec.kind);
    });
  }
}

TYPED_TEST(PushTyped, BatchIsIdenticalForAnyThreadCount) {
  using S = TypeParam;
  const ContactMesh<S> cm(toothprep::testing::synthetic_tooth<S>(30, 16));
  const auto qs = random_pushes<S>(777, 9u);
  const FlatEndCutter<S> c(S(0.5), S(4));
  const auto one = push_cutter_batch(c, cm, std::span<const PushQuery<S>>(qs), 1);
  const auto two = push_cutter_batch(c, cm, std::span<const PushQuery<S>>(qs), 2);
  const auto three = push_cutter_batch(c, cm, std::span<const PushQuery<S>>(qs), 3);
  ASSERT_EQ(one.size(), qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) {
    expect_same(one[i], two[i], "2 threads, query " + std::to_string(i));
    expect_same(one[i], three[i], "3 threads, query " + std::to_string(i));
    expect_same(one[i], push_cutter(c, cm, qs[i]), "single, query " + std::to_string(i));
  }
}

TYPED_TEST(PushTyped, SingleFeatureFunctions) {
  using S = TypeParam;
  const FlatEndCutter<S> c(S(0.5), S(4));
  const auto q = along_x<S>();
  const auto f = push_facet(c, Vec3<S>(2, -5, -1), Vec3<S>(2, 5, -1), Vec3<S>(2, 5, 5), Vec3<S>(-1, 0, 0), q);
  ASSERT_TRUE(f);
  EXPECT_NEAR(f->lambda, S(0.375), tol_v<S>());
  const auto e = push_edge(c, Vec3<S>(2, -1, 1), Vec3<S>(2, 1, 1), q);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->lambda, S(0.375), tol_v<S>());
  const auto v = push_vertex(c, Vec3<S>(S(2), S(0.3), S(1)), q);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->lambda, S(0.4), tol_v<S>());
  EXPECT_FALSE(push_vertex(c, Vec3<S>(S(2), S(0.6), S(1)), q));
}

// The shank decides: a wall x = 2 that only starts at z = 4.5 (above the 4 mm flute) is reached by the
// 0.8 mm shank at x = 1.2, so the push stops there with the flute 0.7 mm off anything; without the
// shank the push passes under the wall.
TYPED_TEST(PushTyped, TheShankStopsThePushBeforeTheFluteReachesAWallAbove) {
  using S = TypeParam;
  const ContactMesh<S> cm(quad<S>({2, -5, 4.5}, {2, 5, 4.5}, {2, 5, 9}, {2, -5, 9}));
  const FlatEndCutter<S> flute(S(0.5), S(4));
  EXPECT_FALSE(push_cutter(flute, cm, along_x<S>()));
  const auto bur = with_shank(flute, BurShank{0.8, 5.0});
  const auto r = push_cutter(bur, cm, along_x<S>());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(1.2), tol_v<S>());
  EXPECT_NEAR(r->cc.z(), S(4.5), tol_v<S>());
  expect_same(r, push_cutter_brute_force(bur, cm, along_x<S>()), "shank wall");
  // The overlap there is zero; 0.1 further the shank is 0.1 inside the wall.
  EXPECT_NEAR(cutter_overlap_depth(bur, cm, r->cl), S(0), tol_v<S>());
  EXPECT_NEAR(cutter_overlap_depth(bur, cm, Vec3<S>(S(1.3), 0, 0)), S(0.1), 10 * tol_v<S>());
  EXPECT_NEAR(cutter_overlap_depth(flute, cm, Vec3<S>(S(1.3), 0, 0)), S(0), tol_v<S>());
}

TYPED_TEST(PushTyped, ShankedBurTreeEqualsBruteForce) {
  using S = TypeParam;
  const std::vector<TriMesh<S>> meshes{toothprep::testing::synthetic_tooth<S>(24, 14), toothprep::testing::soup<S>(300, 5u)};
  for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
    const ContactMesh<S> cm(meshes[mi]);
    const auto qs = random_pushes<S>(1500, 300u + static_cast<unsigned>(mi));
    for (const auto& spec : {parse_cutter_spec("flat:d=1.0,l=4"), parse_cutter_spec("bull:d=1.0,rc=0.2,l=4")})
      visit_cutter<S>(spec, BurShank{0.8, 5.0}, [&](const auto& c) {
        int hits = 0;
        for (std::size_t i = 0; i < qs.size(); ++i) {
          const auto a = push_cutter(c, cm, qs[i]);
          expect_same(a, push_cutter_brute_force(c, cm, qs[i]),
                      std::string(to_string(spec.kind)) + "+shank mesh " + std::to_string(mi) + " query " + std::to_string(i));
          hits += a.has_value();
        }
        EXPECT_GT(hits, 100);
      });
  }
}

// Touching without overlap at the contact and overlap just beyond it, for the whole bur.
TYPED_TEST(PushTyped, ShankedBurTouchesWithoutOverlap) {
  using S = TypeParam;
  const bool dbl = std::numeric_limits<S>::digits > 30;
  const S at_most = dbl ? S(1e-9) : S(2e-4), further = dbl ? S(1e-6) : S(1e-2);
  const ContactMesh<S> cm(toothprep::testing::synthetic_tooth<S>(40, 20));
  const auto qs = random_pushes<S>(1500, 8u);
  const auto c = with_shank(FlatEndCutter<S>(S(0.5), S(4)), BurShank{0.8, 5.0});
  int checked = 0;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const auto& q = qs[i];
    if (cutter_overlap_depth(c, cm, Vec3<S>(q.p1.x(), q.p1.y(), q.z0)) > S(0)) continue;
    const auto r = push_cutter(c, cm, q);
    if (!r || r->lambda <= S(0)) continue;
    ++checked;
    ASSERT_LE(cutter_overlap_depth(c, cm, r->cl), at_most) << "query " << i << " CL " << r->cl.transpose();
    const Vec2<S> d = (q.p2 - q.p1).normalized();
    ASSERT_GT(cutter_overlap_depth(c, cm, Vec3<S>(r->cl + further * Vec3<S>(d.x(), d.y(), 0))), S(0)) << "query " << i;
  }
  EXPECT_GT(checked, 200);
}
