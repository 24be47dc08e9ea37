// Tests of pose/handpiece.hpp: JSON model, the shipped default, the solids in the handpiece frame.
#include "toothprep/pose/handpiece.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace toothprep;
using namespace toothprep::pose;

namespace {
const std::string kDefault = std::string(TOOTHPREP_TEST_DATA) + "/../../data/handpiece/default.json";

void expect_same(const HandpieceModel& a, const HandpieceModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.bur.tip_text, b.bur.tip_text);
  EXPECT_EQ(a.bur.tip.kind, b.bur.tip.kind);
  EXPECT_EQ(a.bur.tip.radius_mm, b.bur.tip.radius_mm);
  EXPECT_EQ(a.bur.tip.flute_length_mm, b.bur.tip.flute_length_mm);
  EXPECT_EQ(a.bur.shank_diameter_mm, b.bur.shank_diameter_mm);
  EXPECT_EQ(a.bur.shank_exposed_length_mm, b.bur.shank_exposed_length_mm);
  EXPECT_EQ(a.head.diameter_mm, b.head.diameter_mm);
  EXPECT_EQ(a.head.height_mm, b.head.height_mm);
  EXPECT_EQ(a.neck, b.neck);
  EXPECT_EQ(a.body, b.body);
  EXPECT_EQ(a.extras, b.extras);
  EXPECT_LT((a.X_HF.matrix() - b.X_HF.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}
}  // namespace

TEST(Handpiece, ShippedDefaultEqualsBuiltIn) {
  ASSERT_TRUE(std::filesystem::exists(kDefault)) << kDefault;
  expect_same(read_handpiece(kDefault), default_handpiece());
}

// The default's frame conventions: the flange's z points back along the body toward the tip (R_HF =
// Rx(100°)), the flange lies toward +y_H (the paper's y: toward the flange), and the TCP offset X_FH
// puts the tip 118.4 mm from the flange.
TEST(Handpiece, DefaultFrameConventions) {
  const auto m = default_handpiece();
  const Vec3<double> zF = m.X_HF.linear().col(2);
  const Vec3<double> to_tip = -m.X_HF.translation().normalized();
  EXPECT_GT(zF.dot(to_tip), 0.99);
  EXPECT_GT(m.X_HF.translation().y(), 100.0);
  EXPECT_NEAR(m.X_FH().translation().norm(), std::hypot(113.0, 35.4), 1e-12);
  EXPECT_NEAR((m.X_FH() * m.X_HF).matrix().trace(), 4.0, 1e-12);
}

// Solids: the bur, the head coaxial (yaw invariant) in order along z; cylinder axes along from→to.
TEST(Handpiece, SolidsPlacedAlongTheBurAndBody) {
  const auto s = handpiece_solids(default_handpiece());
  ASSERT_EQ(s.size(), 6u);
  EXPECT_EQ(s[0].name, "flute");
  EXPECT_NEAR(s[0].radius_mm, 0.5, 1e-15);
  EXPECT_NEAR(s[0].X_HP.translation().z(), 2.0, 1e-15);
  EXPECT_EQ(s[1].name, "shank");
  EXPECT_NEAR(s[1].X_HP.translation().z(), 6.5, 1e-15);
  EXPECT_NEAR(s[1].length_mm, 5.0, 1e-15);
  EXPECT_EQ(s[2].name, "head");
  EXPECT_NEAR(s[2].X_HP.translation().z(), 15.5, 1e-15);
  EXPECT_TRUE(s[0].yaw_invariant && s[1].yaw_invariant && s[2].yaw_invariant);
  EXPECT_FALSE(s[3].yaw_invariant || s[4].yaw_invariant || s[5].yaw_invariant);
  EXPECT_EQ(s[5].shape, PartShape::box);
  const Vec3<double> axis = s[4].X_HP.linear().col(2);
  EXPECT_NEAR((axis - Vec3<double>(0, 75, 13.2).normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(s[4].length_mm, std::hypot(75.0, 13.2), 1e-12);
  for (const auto& p : s) EXPECT_NEAR(p.X_HP.linear().determinant(), 1.0, 1e-12) << p.name;
}

TEST(Handpiece, BadJsonNamesSourceAndKey) {
  auto expect_error = [](const std::string& text, const std::string& what) {
    try {
      (void)parse_handpiece(text, "hp.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("hp.json"), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  };
  const std::string ok_parts =
      R"("neck": {"radius_mm": 4, "from_mm": [0,0,15], "to_mm": [0,25,19]},
         "body": {"shape": "box", "width_mm": 13, "height_mm": 12, "from_mm": [0,25,19], "to_mm": [0,100,33]})";
  expect_error("{", "not valid JSON");
  expect_error(R"({"head": {"diameter_mm": 10, "height_mm": 13}})", "bur is missing");
  expect_error(R"({"bur": {"tip": "cone:d=1", "shank_diameter_mm": 1.6, "shank_exposed_length_mm": 5},
                  "head": {"diameter_mm": 10, "height_mm": 13}, )" + ok_parts + R"(, "X_HF": {"translation_mm": [0,1,2]}})",
               "bur.tip");
  expect_error(R"({"bur": {"shank_diameter_mm": 1.6, "shank_exposed_length_mm": 5},
                  "head": {"diameter_mm": -10, "height_mm": 13}, )" + ok_parts + R"(, "X_HF": {"translation_mm": [0,1,2]}})",
               "head.diameter_mm must be positive");
  expect_error(R"({"bur": {"shank_diameter_mm": 1.6, "shank_exposed_length_mm": 5},
                  "head": {"diameter_mm": 10, "height_mm": 13}, )" + ok_parts + "}",
               "exactly one of X_HF");
  expect_error(R"({"bur": {"shank_diameter_mm": 1.6, "shank_exposed_length_mm": 5},
                  "head": {"diameter_mm": 10, "height_mm": 13}, )" + ok_parts +
                   R"(, "X_FH": {"matrix": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})",
               "not orthonormal");
  // X_FH given instead of X_HF: inverted on reading; boxes parsed.
  const auto m = parse_handpiece(R"({"bur": {"shank_diameter_mm": 1.6, "shank_exposed_length_mm": 5},
                  "head": {"diameter_mm": 10, "height_mm": 13}, )" + ok_parts +
                                     R"(, "X_FH": {"translation_mm": [0,0,118], "rpy_deg": [0,0,90]}})",
                                 "hp.json");
  EXPECT_NEAR((m.X_FH().translation() - Vec3<double>(0, 0, 118)).norm(), 0.0, 1e-12);
  EXPECT_EQ(m.body.shape, PartShape::box);
  EXPECT_EQ(m.neck.shape, PartShape::cylinder);
}
