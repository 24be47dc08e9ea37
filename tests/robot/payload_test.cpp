// Tests of robot/payload.hpp: the estimate from the handpiece solids (mass and centre of gravity by
// hand for a single solid), the payload block of a handpiece file, and its errors.
#include <gtest/gtest.h>

#include <numbers>

#include "toothprep/robot/payload.hpp"

using namespace toothprep;
using namespace toothprep::robot;

TEST(Payload, EstimateOfOneCylinderByHand) {
  // Only the adapter box matters if every handpiece part is weightless: a 30 × 30 × 18.28 mm box.
  auto hp = pose::default_handpiece();
  const auto solids = pose::handpiece_solids(hp);
  const auto& box = solids.back();
  ASSERT_EQ(box.name, "adapter");
  PayloadEstimateOptions o;
  o.handpiece_density_g_cm3 = 0;
  o.extras_density_g_cm3 = 2.7;
  const Payload p = estimate_payload(hp, o);
  const double v_cm3 = box.width_mm * box.height_mm * box.length_mm / 1000.0;
  EXPECT_NEAR(p.mass_kg, 2.7 * v_cm3 / 1000.0, 1e-12);
  // Its centre of gravity is the box centre, expressed in the flange.
  EXPECT_LE((p.cog_F_mm - hp.X_FH() * box.X_HP.translation()).norm(), 1e-9);
}

TEST(Payload, DefaultHandpieceWeighsAboutATenthOfAKilogram) {
  const Payload p = estimate_payload(pose::default_handpiece());
  EXPECT_GT(p.mass_kg, 0.08);
  EXPECT_LT(p.mass_kg, 0.15);
  EXPECT_TRUE(p.cog_F_mm.allFinite());
  EXPECT_LT(p.cog_F_mm.norm(), 120.0);   // within the handpiece's reach from the flange
}

TEST(Payload, BlockInTheHandpieceFileWinsAndIsChecked) {
  const auto hp = pose::default_handpiece();
  const auto p = parse_payload_block(R"({"payload": {"mass_kg": 0.2, "cog_mm": [0, 60, 20]}})", hp, "hp.json");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->mass_kg, 0.2);
  EXPECT_LE((p->cog_F_mm - hp.X_FH() * Vec3<double>(0, 60, 20)).norm(), 1e-12);
  EXPECT_FALSE(parse_payload_block(R"({"name": "x"})", hp, "hp.json"));
  auto msg = [&](const std::string& text) {
    try {
      parse_payload_block(text, hp, "hp.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg(R"({"payload": {"mass_kg": -1, "cog_mm": [0,0,0]}})").find("hp.json: payload.mass_kg must be in (0, 5]"),
            std::string::npos);
  EXPECT_NE(msg(R"({"payload": {"mass_kg": 0.1, "cog_mm": [0,0]}})").find("cog_mm"), std::string::npos);
  EXPECT_NE(msg(R"({"payload": {"cog_mm": [0,0,0]}})").find("mass_kg"), std::string::npos);
  EXPECT_NE(msg("{nope").find("not valid JSON"), std::string::npos);
}
