// Cutter geometry: the concept, each cutter's exact profile R(h) at hand-computed heights, and
// visit_cutter's mapping of run-time specs (including rejected dimensions).
#include <gtest/gtest.h>

#include <cmath>

#include "toothprep/contact.hpp"

using namespace toothprep;

static_assert(Cutter<FlatEndCutter<double>>);
static_assert(Cutter<BallEndCutter<double>>);
static_assert(Cutter<BullNoseCutter<float>>);
static_assert(Cutter<TaperedCutter<double>>);
static_assert(Cutter<TaperedBallCutter<float>>);
static_assert(!Cutter<CutterSpec>);
static_assert(!Cutter<double>);

template <class S>
class CutterTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(CutterTyped, Scalars);

TYPED_TEST(CutterTyped, ProfilesAtHandComputedHeights) {
  using S = TypeParam;
  const S e = std::numeric_limits<S>::digits > 30 ? S(1e-12) : S(1e-6);
  const FlatEndCutter<S> flat(S(0.5), S(4));
  EXPECT_NEAR(flat.radius_at_height(0), S(0.5), e);
  EXPECT_NEAR(flat.radius_at_height(4), S(0.5), e);
  EXPECT_EQ(flat.radius_at_height(S(4.01)), S(0));  // above the flute: not part of the cutter
  EXPECT_EQ(flat.radius_at_height(S(-0.01)), S(0));
  EXPECT_EQ(flat.parts().size(), 1u);
  const BallEndCutter<S> ball(S(0.5), S(4));
  EXPECT_NEAR(ball.radius_at_height(0), S(0), e);
  EXPECT_NEAR(ball.radius_at_height(S(0.1)), std::sqrt(S(0.25) - S(0.16)), e);
  EXPECT_NEAR(ball.radius_at_height(S(2)), S(0.5), e);
  const BullNoseCutter<S> bull(S(0.5), S(0.2), S(4));
  EXPECT_NEAR(bull.radius_at_height(0), S(0.3), e);
  EXPECT_NEAR(bull.radius_at_height(S(0.1)), S(0.3) + std::sqrt(S(0.04) - S(0.01)), e);
  EXPECT_NEAR(bull.radius_at_height(S(1)), S(0.5), e);
  const S a = S(0.1);
  const TaperedCutter<S> taper(S(0.4), a, S(4));
  EXPECT_NEAR(taper.radius_at_height(S(2)), S(0.4) + S(2) * std::tan(a), e);
  EXPECT_NEAR(taper.max_radius(), S(0.4) + S(4) * std::tan(a), e);
  const TaperedBallCutter<S> tb(S(0.4), a, S(4));
  const S ht = S(0.4) * (1 - std::sin(a));
  EXPECT_NEAR(tb.radius_at_height(ht), S(0.4) * std::cos(a), e);  // tangent joint: continuous
  EXPECT_NEAR(tb.radius_at_height(S(3)), S(0.4) * std::cos(a) + (S(3) - ht) * std::tan(a), e);
  EXPECT_NEAR(tb.radius_at_height(S(0)), S(0), e);
}

TEST(Cutters, VisitCutterMapsSpecs) {
  EXPECT_EQ(visit_cutter(parse_cutter_spec("flat:d=1.0,l=4"), [](const auto& c) { return c.parts().size(); }), 1u);
  EXPECT_DOUBLE_EQ(visit_cutter(parse_cutter_spec("ball:d=1.2"), [](const auto& c) { return c.radius_at_height(0.6); }), 0.6);
  EXPECT_DOUBLE_EQ(visit_cutter(parse_cutter_spec("bull:d=1.0,rc=0.2"), [](const auto& c) { return c.radius_at_height(0.0); }), 0.3);
  EXPECT_NEAR(visit_cutter(parse_cutter_spec("taper_flat:d=0.8,angle=3,l=4"), [](const auto& c) { return c.max_radius(); }),
              0.4 + 4 * std::tan(3 * 3.14159265358979323846 / 180), 1e-12);
  EXPECT_NEAR(visit_cutter<float>(parse_cutter_spec("taper_round:d=0.8,angle=3"), [](const auto& c) { return c.radius_at_height(0.0f); }),
              0.0f, 1e-6f);
  CutterSpec bad;
  bad.radius_mm = -1;
  EXPECT_THROW(visit_cutter(bad, [](const auto&) { return 0; }), InputError);
  bad = CutterSpec{};
  bad.kind = CutterKind::bull;
  bad.corner_radius_mm = 0.9;  // > radius
  EXPECT_THROW(visit_cutter(bad, [](const auto&) { return 0; }), InputError);
}

static_assert(Cutter<BoundingCylinders<double>>);

// The FG shank (r = 0.8 mm, 5 mm exposed) on the 1 mm flat bur: one more part above the flute, wider
// than it, so the largest radius and the length are the shank's; the flute length is unchanged.
TYPED_TEST(CutterTyped, ShankAboveTheFlute) {
  using S = TypeParam;
  const S e = std::numeric_limits<S>::digits > 30 ? S(1e-12) : S(1e-6);
  const auto bur = with_shank(FlatEndCutter<S>(S(0.5), S(4)), BurShank{0.8, 5.0});
  EXPECT_EQ(bur.parts().size(), 2u);
  EXPECT_TRUE(bur.has_shank());
  EXPECT_NEAR(bur.flute_length(), S(4), e);
  EXPECT_NEAR(bur.length(), S(9), e);
  EXPECT_NEAR(bur.max_radius(), S(0.8), e);
  EXPECT_NEAR(bur.radius_at_height(S(3.9)), S(0.5), e);
  EXPECT_NEAR(bur.radius_at_height(S(4)), S(0.8), e);   // the shank's lower face is part of the solid
  EXPECT_NEAR(bur.radius_at_height(S(8.9)), S(0.8), e);
  EXPECT_EQ(bur.radius_at_height(S(9.1)), S(0));
  // No shank: zero length or radius; a second shank or a negative one is bad input.
  EXPECT_FALSE(with_shank(FlatEndCutter<S>(S(0.5), S(4)), BurShank{0.8, 0.0}).has_shank());
  EXPECT_THROW(with_shank(bur, BurShank{}), InputError);
  EXPECT_THROW(with_shank(FlatEndCutter<S>(S(0.5), S(4)), BurShank{-1, 5}), InputError);
  // A tapered flute whose top is wider than a thin shank: the flute's top stays the largest radius.
  const auto thin = with_shank(TaperedCutter<S>(S(0.4), S(0.1), S(4)), BurShank{0.3, 5.0});
  EXPECT_NEAR(thin.max_radius(), S(0.4) + S(4) * std::tan(S(0.1)), e);
}

// The grown bounding cylinders: each part's bounding cylinder grown by g radially and by g down and
// up, placed g below the real tip.
TYPED_TEST(CutterTyped, BoundingCylindersGrowEveryPart) {
  using S = TypeParam;
  const S e = std::numeric_limits<S>::digits > 30 ? S(1e-12) : S(1e-6);
  const auto bur = with_shank(BallEndCutter<S>(S(0.5), S(4)), BurShank{0.8, 5.0});
  const BoundingCylinders<S> cyl(bur, S(0.05));
  ASSERT_EQ(cyl.parts().size(), 3u);   // ball, cylinder, shank
  EXPECT_NEAR(cyl.parts()[0].r0, S(0.55), e);   // the ball's bounding cylinder
  EXPECT_NEAR(cyl.parts()[0].h0, S(0), e);
  EXPECT_NEAR(cyl.parts()[2].r0, S(0.85), e);
  EXPECT_NEAR(cyl.parts()[2].h0, S(4), e);      // the shank grown down by g: 3.95 above the real tip
  EXPECT_NEAR(cyl.length(), S(9.1), e);
  EXPECT_NEAR(cyl.tip_for(Vec3<S>(1, 2, 3)).z(), S(2.95), e);
  EXPECT_THROW(BoundingCylinders<S>(bur, S(-1)), InputError);
}

TEST(Cutters, VisitCutterWithShank) {
  const auto parts = visit_cutter(parse_cutter_spec("bull:d=1.0,rc=0.2"), BurShank{}, [](const auto& c) { return c.parts().size(); });
  EXPECT_EQ(parts, 3u);
  EXPECT_DOUBLE_EQ(visit_cutter(parse_cutter_spec("flat:d=1.0,l=4"), BurShank{0.8, 5}, [](const auto& c) { return c.length(); }), 9.0);
}
