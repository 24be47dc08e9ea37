// Tests of design/outward_suggestion.hpp: the outward (buccal/labial) suggestion from the arch and
// the neighbours' chord — hand-placed centroids around a known arch normal (agreeing cues, a tooth
// standing lingually of its neighbours' chord, a straight stretch, one neighbour, none), and every
// tooth of both real arches (tests/data/real/sjtu-case0-arch; SOURCE.md: x = patient's left, molars
// at −z), where the suggestion must point away from the arch's inside.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <numbers>
#include <string>

#include "toothprep/design/outward_suggestion.hpp"
#include "design/design_test_support.hpp"
#include "toothprep/io/read_mesh.hpp"

namespace tp = toothprep;
using Eigen::Vector3d;


TEST(OutwardSuggestion, ChordAloneNeedsAClearOffset) {
  // Axis +z; neighbours at x = ±8. A tooth 1 mm toward +y of their chord: outward +y, confidence 1/3
  // (one local cue of three), with a caveat. At 0.1 mm the side is uncertain: no suggestion.
  const Vector3d z = Vector3d::UnitZ(), m(-8, 0, 0), d(8, 0, 0);
  const auto r = tp::suggest_design_outward<double>(z, Vector3d(0, 1, 0), {m, d});
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_NEAR((r.outward_S - Vector3d::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.source, "neighbours' chord");
  EXPECT_DOUBLE_EQ(r.confidence, 1.0 / 3);
  EXPECT_NE(r.reason.find("check it"), std::string::npos);
  EXPECT_NEAR(*r.chord_offset_mm, 1.0, 1e-12);
  const auto weak = tp::suggest_design_outward<double>(z, Vector3d(0, 0.1, 0), {m, d});
  EXPECT_FALSE(weak.found);
  EXPECT_NE(weak.reason.find("uncertain"), std::string::npos) << weak.reason;
  const auto one = tp::suggest_design_outward<double>(z, Vector3d(0, 1, 0), {m});
  EXPECT_FALSE(one.found);
  EXPECT_NE(one.reason.find("one neighbour"), std::string::npos);
  EXPECT_THROW(tp::suggest_design_outward<double>(Vector3d::Zero(), Vector3d(0, 1, 0), {m, d}), tp::InputError);
}

TEST(OutwardSuggestion, ArchDecidesAndTheOtherCuesCheckIt) {
  // The real lower arch, tooth 36 (2.3 mm buccal of the 35–37 chord): arch normal, radial
  // direction and chord all agree: confidence 1. Moving the tooth's centroid 2 mm lingual of the
  // chord makes the chord point lingually, ~180° from the arch normal: still the arch's normal (two
  // arch-wide cues against one local one), confidence 2/3, the disagreement reported. With one
  // neighbour (the last molar 37) the arch decides, checked by the radial direction only.
  const auto& a = design_test::real_arch(tp::Jaw::lower);
  const auto& t = a.at(36);
  const auto nb = a.neighbours(36);
  const std::vector<Vector3d> nc{nb[0]->centroid_S, nb[1]->centroid_S};
  const Vector3d z = a.occlusal_S;
  const auto r = tp::suggest_design_outward(z, t.centroid_S, nc, &a, 36);
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_EQ(r.source, "arch");
  EXPECT_LT(*r.cue_angle_deg, 30.0);
  EXPECT_LT(*r.radial_angle_deg, 60.0);
  EXPECT_DOUBLE_EQ(r.confidence, 1.0);
  EXPECT_NEAR((r.outward_S - tp::arch_outward(a, 36, z)).norm(), 0.0, 1e-12);
  const Vector3d mid = (nc[0] + nc[1]) / 2;
  const Vector3d lingual = mid - 2.0 * tp::arch_outward(a, 36, z);
  const auto flipped = tp::suggest_design_outward(z, lingual, nc, &a, 36);
  ASSERT_TRUE(flipped.found);
  EXPECT_GT(*flipped.cue_angle_deg, 150.0);
  EXPECT_DOUBLE_EQ(flipped.confidence, 2.0 / 3);
  EXPECT_NE(flipped.reason.find("the arch decides"), std::string::npos) << flipped.reason;
  EXPECT_NEAR((flipped.outward_S - r.outward_S).norm(), 0.0, 1e-12);
  const auto last = tp::suggest_design_outward(z, a.at(37).centroid_S, {a.at(36).centroid_S}, &a, 37);
  ASSERT_TRUE(last.found);
  EXPECT_EQ(last.source, "arch");
  // No chord to check: the radial cue alone, which leans posteriorly at the last molar (it
  // agrees within 60° or not: confidence 2/3 or 1/3), but never past 90°.
  ASSERT_TRUE(last.radial_angle_deg.has_value());
  EXPECT_LT(*last.radial_angle_deg, 90.0);
  EXPECT_DOUBLE_EQ(last.confidence, (*last.radial_angle_deg <= 60.0 ? 2.0 : 1.0) / 3);
  EXPECT_NE(last.reason.find("one neighbour"), std::string::npos) << last.reason;
}

TEST(OutwardSuggestion, ArchNormalOnTheWrongSideIsRefused) {
  // The lower arch with its anterior direction reversed (a mislabelled arch): at the central
  // incisors its normal points to the tongue while the radial direction points labially: more than
  // 90° apart, so nothing is suggested, and the reason says why.
  auto bad = design_test::real_arch(tp::Jaw::lower);
  bad.anterior_S = -bad.anterior_S;
  for (int fdi : {31, 41}) {
    std::vector<Vector3d> nc;
    for (const auto* n : bad.neighbours(fdi)) nc.push_back(n->centroid_S);
    const auto r = tp::suggest_design_outward(bad.occlusal_S, bad.at(fdi).centroid_S, nc, &bad, fdi);
    EXPECT_FALSE(r.found) << fdi;
    EXPECT_GT(*r.radial_angle_deg, 90.0);
    EXPECT_NE(r.reason.find("give the outward direction"), std::string::npos) << r.reason;
  }
}

TEST(OutwardSuggestion, EveryToothOfBothRealArchesPointsOutOfTheArch) {
  // For every tooth of both arches (insertion axis = the occlusal normal): a suggestion is found
  // (the arch is known) and it points away from the arch's inside (from the mean of all crown
  // centroids, which lies inside the U). A chord offset ≥ 0.3 mm (a "reliable" one) points
  // lingually on exactly 16, 26, 35 and 43: why the chord does not overrule the arch.
  std::vector<int> flipped_chords;
  for (const tp::Jaw jaw : {tp::Jaw::lower, tp::Jaw::upper}) {
    const auto& a = design_test::real_arch(jaw);
    Vector3d inside = Vector3d::Zero();
    for (const auto& t : a.teeth) inside += t.centroid_S;
    inside /= double(a.teeth.size());
    for (const auto& t : a.teeth) {
      SCOPED_TRACE("FDI " + std::to_string(t.fdi));
      std::vector<Vector3d> nc;
      for (const auto* n : a.neighbours(t.fdi)) nc.push_back(n->centroid_S);
      const auto r = tp::suggest_design_outward(a.occlusal_S, t.centroid_S, nc, &a, t.fdi);
      ASSERT_TRUE(r.found) << r.reason;
      EXPECT_GT(r.outward_S.dot(t.centroid_S - inside), 0.0);
      EXPECT_NEAR(r.outward_S.dot(a.occlusal_S), 0.0, 1e-12);
      if (r.chord_S && *r.chord_offset_mm >= 0.3 && r.chord_S->dot(t.centroid_S - inside) < 0) flipped_chords.push_back(t.fdi);
    }
  }
  std::sort(flipped_chords.begin(), flipped_chords.end());
  EXPECT_EQ(flipped_chords, (std::vector<int>{16, 26, 35, 43}));
}
