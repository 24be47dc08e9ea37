// Tests of pose/registration.hpp: reading the tracker's 4×4 X_BS and refusing non-rigid matrices.
#include "toothprep/pose/registration.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace toothprep;
using namespace toothprep::pose;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::path(testing::TempDir()) / ("toothprep_pose_" + name);
  std::ofstream(p) << text;
  return p.string();
}
// Expect InputError whose message contains the file path and `what`.
void expect_error(const std::string& name, const std::string& text, const std::string& what) {
  const std::string path = write_temp(name, text);
  try {
    (void)read_registration(path);
    ADD_FAILURE() << name << ": no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}
}  // namespace

// A rotation of 90° about z and a translation (mm), written with comments, commas and brackets.
TEST(Registration, ReadsMillimetresByDefault) {
  const auto X = read_registration(write_temp("ok_mm.txt",
                                              "# tracker export\n[[0, -1, 0, 350.5],\n [1, 0, 0, -20],\n"
                                              " [0, 0, 1, 80.25],  # z row\n [0, 0, 0, 1]]\n"));
  EXPECT_NEAR((X * Vec3<double>(1, 0, 0) - Vec3<double>(350.5, -19, 80.25)).norm(), 0.0, 1e-12);
}

TEST(Registration, MetresHeaderConverts) {
  const auto X = read_registration(write_temp("ok_m.txt", "# Units: m\n1 0 0 0.35\n0 1 0 -0.02\n0 0 1 0.08\n0 0 0 1\n"));
  EXPECT_NEAR((X.translation() - Vec3<double>(350, -20, 80)).norm(), 0.0, 1e-9);
}

// Round trip through write_registration with full precision; tiny rounding (1e-9) is re-orthonormalised.
TEST(Registration, WriteReadRoundTrip) {
  Isometry3<double> X = Isometry3<double>(Eigen::AngleAxisd(0.7, Vec3<double>(1, -2, 0.5).normalized()));
  X.translation() << 310.25, -45.5, 120.125;
  const auto p = write_temp("rt.txt", "");
  write_registration(p, X);
  const auto Y = read_registration(p);
  EXPECT_LT((X.matrix() - Y.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  Eigen::Matrix4d M = X.matrix();
  M(0, 0) += 5e-8;
  const auto Z = rigid_from_matrix(M, "perturbed");
  EXPECT_LT((Z.linear().transpose() * Z.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

TEST(Registration, NonRigidMatricesAreClearErrors) {
  expect_error("scaled.txt", "1.01 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "not orthonormal");
  expect_error("shear.txt", "1 0.01 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "not orthonormal");
  expect_error("mirror.txt", "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "determinant");
  expect_error("bottom.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0.5 0 1\n", "bottom row");
  expect_error("nan.txt", "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "NaN");
  expect_error("short.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n", "found 12");
  expect_error("long.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1 7\n", "found 17");
  expect_error("word.txt", "1 0 0 x0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "'x0' is not a number");
  expect_error("units.txt", "# units: inch\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "unknown units");
  EXPECT_THROW(read_registration("/nonexistent/reg.txt"), IoError);
}
