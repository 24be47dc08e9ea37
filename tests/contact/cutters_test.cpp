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
