// Tests of pose/robot_spec.hpp: `--robot ur3e|ur5e|ur10e|dh:FILE` parsed into a model, bad specs
// named, and the reachability check over whichever model the spec holds.
#include "toothprep/pose/robot_spec.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "toothprep/pose/ur_calibration.hpp"

using namespace toothprep;
using namespace toothprep::pose;

namespace {
/// A 20 mm straight line at 2 mm/s, 400 mm in front of the base at the arm's height, bur axis down.
std::pair<std::vector<Isometry3<double>>, std::vector<double>> line_in_front(double reach_mm) {
  std::vector<Isometry3<double>> X;
  std::vector<double> t;
  for (int i = 0; i <= 20; ++i) {
    Isometry3<double> Y = Isometry3<double>::Identity();
    Y.linear() = Eigen::AngleAxisd(std::numbers::pi, Vec3<double>::UnitX()).toRotationMatrix();
    Y.translation() << -10.0 + i, -reach_mm, 150.0;
    X.push_back(Y);
    t.push_back(0.5 * i);
  }
  return {X, t};
}
}  // namespace

TEST(RobotSpec, NamesAndFiles) {
  EXPECT_EQ(model_name(parse_robot_spec("ur3e")), "UR3e");
  EXPECT_EQ(model_name(parse_robot_spec("UR5e")), "UR5e");
  EXPECT_EQ(model_name(parse_robot_spec("ur10e")), "UR10e");
  {
    std::ofstream f("robot_spec_test.dh");
    f << format_dh(calibrated_model(ur3e<double>(), example_calibration(ur3e<double>())), "ur3e");
  }
  const auto dh = parse_robot_spec("dh:robot_spec_test.dh");
  ASSERT_TRUE(std::holds_alternative<DhModel<double>>(dh));
  EXPECT_EQ(model_name(dh), "UR3e (calibrated)");
  EXPECT_TRUE(std::get<DhModel<double>>(dh).seed.has_value());
  try {
    parse_robot_spec("kuka");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--robot 'kuka': expected ur3e, ur5e, ur10e or dh:FILE");
  }
  EXPECT_THROW(parse_robot_spec("dh:"), InputError);
  EXPECT_THROW(parse_robot_spec("dh:no/such.dh"), IoError);
}

TEST(RobotSpec, ReachabilityForEveryModel) {
  {
    std::ofstream f("robot_spec_reach.dh");
    f << format_dh(calibrated_model(ur3e<double>(), example_calibration(ur3e<double>())), "ur3e");
  }
  struct Case {
    const char* spec;
    double reach_ok_mm, reach_far_mm;
  };
  for (const Case c : {Case{"ur3e", 350, 700}, Case{"ur5e", 600, 1100}, Case{"ur10e", 900, 1600},
                       Case{"dh:robot_spec_reach.dh", 350, 700}}) {
    const auto robot = parse_robot_spec(c.spec);
    auto [X, t] = line_in_front(c.reach_ok_mm);
    const auto ok = check_reachability(robot, X, t);
    EXPECT_TRUE(ok.ok()) << c.spec << ": first problem at " << ok.first_problem;
    for (std::size_t i = 0; i < X.size(); ++i)
      ASSERT_LT((forward(robot, ok.poses[i].q).matrix() - X[i].matrix()).cwiseAbs().maxCoeff(), 1e-7) << c.spec;
    auto [Xf, tf] = line_in_front(c.reach_far_mm);
    const auto far = check_reachability(robot, Xf, tf);
    EXPECT_EQ(far.num_unreachable, Xf.size()) << c.spec;
  }
}
