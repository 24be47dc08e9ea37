// Tests of pose/ur_models.hpp: the UR5e and UR10e from UR's published DH table — the zero
// configuration by hand, FK/IK round trips on every branch, the published joint speed limits.
#include "toothprep/pose/ur_models.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

using namespace toothprep;
using namespace toothprep::pose;

namespace {
void zero_by_hand(const UrModel<double>& m, double d1, double a2, double a3, double d4, double d5, double d6) {
  // x = a2 + a3, y = −(d4 + d6), z = d1 − d5 (as for the UR3e, pose/ur_kinematics.hpp's test).
  const auto X = forward(m, JointVector<double>::Zero().eval());
  EXPECT_NEAR(X.translation().x(), a2 + a3, 1e-9) << m.name;
  EXPECT_NEAR(X.translation().y(), -(d4 + d6), 1e-9) << m.name;
  EXPECT_NEAR(X.translation().z(), d1 - d5, 1e-9) << m.name;
}

void round_trip(const UrModel<double>& m) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    JointVector<double> q;
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    if (std::abs(std::sin(q[4])) < 0.01 || std::abs(std::sin(q[2])) < 0.01) continue;
    const Isometry3<double> X = forward(m, q);
    bool self = false;
    for (const auto& s : inverse(m, X)) {
      if (!s.valid) continue;
      ASSERT_LT((forward(m, s.q).matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-7) << m.name;
      double g = 0;
      for (int j = 0; j < 6; ++j) g = std::max(g, std::abs(wrap_to_pi(s.q[j] - q[j])));
      self = self || g < 1e-6;
    }
    EXPECT_TRUE(self) << m.name << " q " << q.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 1900);
}
}  // namespace

static_assert(RobotModel<UrModel<double>>);

TEST(UrModels, Ur5eFromUrsTable) {
  const auto m = ur5e();
  EXPECT_EQ(m.name, "UR5e");
  zero_by_hand(m, 162.5, -425.0, -392.2, 133.3, 99.7, 99.6);
  EXPECT_EQ(m.limits.max_speed, JointVector<double>::Constant(std::numbers::pi));
  round_trip(m);
}

TEST(UrModels, Ur10eFromUrsTable) {
  const auto m = ur10e();
  EXPECT_EQ(m.name, "UR10e");
  zero_by_hand(m, 180.7, -612.7, -571.55, 174.15, 119.85, 116.55);
  EXPECT_NEAR(m.limits.max_speed[0], 2 * std::numbers::pi / 3, 1e-15);   // 120°/s
  EXPECT_NEAR(m.limits.max_speed[2], std::numbers::pi, 1e-15);           // 180°/s
  round_trip(m);
}

TEST(UrModels, ByName) {
  EXPECT_EQ(ur_model_by_name("ur3e")->name, "UR3e");
  EXPECT_EQ(ur_model_by_name("ur5e")->name, "UR5e");
  EXPECT_EQ(ur_model_by_name("ur10e")->name, "UR10e");
  EXPECT_FALSE(ur_model_by_name("ur16e"));
  EXPECT_FALSE(ur_model_by_name("UR3e"));   // lower case here; pose/robot_spec.hpp folds case
}
