// Tests of pose/ur_calibration.hpp: a UR's factory calibration as a DH model seeded by the nominal
// arm — the nominal table reproduces the analytic arm, the example calibration moves the flange by
// tenths of a millimetre to a millimetre, the IK of the calibrated arm reproduces its poses, the check
// refuses what is not a calibration, and the comparison names every difference.
#include "toothprep/pose/ur_calibration.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "toothprep/pose/ur_models.hpp"

using namespace toothprep;
using namespace toothprep::pose;

TEST(UrCalibration, NominalTableIsTheAnalyticArm) {
  for (const auto& ur : {ur3e<double>(), ur5e<double>(), ur10e<double>()}) {
    const auto m = calibrated_model(ur, nominal_calibration(ur));
    EXPECT_EQ(m.name, std::string(ur.name) + " (calibrated)");
    const auto d = kinematics_deviation(ur, m);
    EXPECT_LE(d.max_position_mm, 1e-9) << ur.name;
    EXPECT_LE(d.max_rotation_rad, 1e-12) << ur.name;
  }
}

TEST(UrCalibration, ExampleCalibrationIsRealisticAndItsInverseExact) {
  const auto ur = ur3e<double>();
  const auto c = example_calibration(ur);
  KinematicsDeviation d;
  EXPECT_EQ(check_calibration(ur, c, {}, &d), "");
  EXPECT_GT(d.max_position_mm, 0.3);
  EXPECT_LT(d.max_position_mm, 3.0);
  EXPECT_GT(d.max_rotation_rad, 1e-3);
  const auto m = calibrated_model(ur, c);
  ASSERT_TRUE(m.seed);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  int n = 0;
  while (n < 500) {
    JointVector<double> q;
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    if (std::abs(std::sin(q[4])) < 0.05 || std::abs(std::sin(q[2])) < 0.05) continue;
    const Isometry3<double> X = forward(m, q);
    // Not at the shoulder singularity (wrist centre on the cylinder of radius d4 about the base axis).
    const Vec3<double> p5 = X.translation() - ur.d6_mm * X.linear().col(2);
    if (std::hypot(p5.x(), p5.y()) < ur.d4_mm + 20) continue;
    ++n;
    bool self = false;
    for (const auto& s : inverse(m, X)) {
      if (!s.valid) continue;
      EXPECT_LE((forward(m, s.q).translation() - X.translation()).norm(), 1e-9);
      double g = 0;
      for (int j = 0; j < 6; ++j) g = std::max(g, std::abs(wrap_to_pi(s.q[j] - q[j])));
      self = self || g < 1e-8;
    }
    EXPECT_TRUE(self) << q.transpose();
  }
  // Round trip through the controller's units.
  EXPECT_EQ(compare_calibration(calibration_of(m, c.checksum), c), "");
}

TEST(UrCalibration, CheckRefusesWhatIsNotACalibration) {
  const auto ur = ur3e<double>();
  auto c = example_calibration(ur, 20.0);   // 20 × the corrections: centimetres
  const std::string far = check_calibration(ur, c);
  EXPECT_NE(far.find("differ from a nominal UR3e by up to"), std::string::npos) << far;
  EXPECT_NE(far.find("another arm model"), std::string::npos) << far;
  // A UR5e's table is not a UR3e.
  EXPECT_NE(check_calibration(ur, nominal_calibration(ur5e<double>())), "");
  c = example_calibration(ur);
  c.d_m[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check_calibration(ur, c), "joint 4 d is not a finite number");
}

TEST(UrCalibration, ComparisonNamesEachDifference) {
  const auto ur = ur3e<double>();
  const auto rec = example_calibration(ur);
  auto live = rec;
  EXPECT_EQ(compare_calibration(live, rec), "");
  live.checksum[2] ^= 1u;
  live.alpha_rad[4] += 1e-6;
  const std::string d = compare_calibration(live, rec);
  EXPECT_NE(d.find("joint 3 checksum " + std::to_string(live.checksum[2]) + ", recorded " + std::to_string(rec.checksum[2])),
            std::string::npos) << d;
  EXPECT_NE(d.find("joint 5 alpha"), std::string::npos) << d;
  EXPECT_EQ(d.find("joint 1"), std::string::npos) << d;
}
