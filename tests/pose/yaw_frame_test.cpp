// Tests of pose/yaw_frame.hpp: the outward yaw rule and the 6-DOF poses it yields.
#include "toothprep/pose/yaw_frame.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

using namespace toothprep;
using namespace toothprep::pose;

namespace {
template <class S>
Vec3<S> random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Vec3<double> v(n(rng), n(rng), n(rng));
  return v.normalized().cast<S>();
}
}  // namespace

// Hand case: bur axis tilted 30° about x from +z, outward +y. Projection of y onto the plane ⟂ z is
// (0, cos30, −sin30)·cos30 normalised = (0, cos30, −sin30).
TEST(YawFrame, HandComputedTiltedAxis) {
  const double a = std::numbers::pi / 6;
  const Vec3<double> z(0, -std::sin(a), std::cos(a));
  const auto H = handpiece_axes<double>(z, Vec3<double>::UnitY());
  EXPECT_FALSE(H.degenerate);
  EXPECT_NEAR((H.R.col(1) - Vec3<double>(0, std::cos(a), std::sin(a))).norm(), 0.0, 1e-15);
  EXPECT_NEAR((H.R.col(0) - Vec3<double>(1, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(H.R.determinant(), 1.0, 1e-15);
}

// Random axes and outward directions: y ⟂ z to 1e-12 (double) and y is the closest unit vector to
// outward among 3600 sampled unit vectors in the plane ⟂ z (brute-force oracle), and R is a rotation.
template <class S>
void yaw_invariants(S orth_tol) {
  std::mt19937_64 rng(6);
  for (int k = 0; k < 2000; ++k) {
    const Vec3<S> z = random_unit<S>(rng), out = random_unit<S>(rng) * S(3);
    const auto H = handpiece_axes<S>(z, out);
    if (H.degenerate) continue;
    const Vec3<S> y = H.R.col(1);
    ASSERT_LT(std::abs(y.dot(z)), orth_tol) << "case " << k << " z=" << z.transpose() << " out=" << out.transpose();
    ASSERT_NEAR(y.norm(), S(1), orth_tol);
    ASSERT_LT((H.R.transpose() * H.R - Mat3<S>::Identity()).norm(), S(10) * orth_tol);
    ASSERT_NEAR(H.R.determinant(), S(1), S(10) * orth_tol);
    const S best = y.dot(out.normalized());
    const Vec3<S> x = H.R.col(0);
    for (int j = 0; j < 3600; j += 7) {
      const S t = S(2) * std::numbers::pi_v<S> * S(j) / S(3600);
      const Vec3<S> c = std::cos(t) * x + std::sin(t) * y;
      ASSERT_LE(c.dot(out.normalized()), best + orth_tol) << "case " << k << " sample " << j;
    }
  }
}
TEST(YawFrame, RandomInvariantsDouble) { yaw_invariants<double>(1e-12); }
TEST(YawFrame, RandomInvariantsFloat) { yaw_invariants<float>(2e-6f); }

// Named degenerate case: outward parallel to the bur axis: fallback, flagged, still orthonormal.
TEST(YawFrame, OutwardParallelToAxisFallsBack) {
  const auto H = handpiece_axes<double>(Vec3<double>::UnitZ(), Vec3<double>(0, 0, -2));
  EXPECT_TRUE(H.degenerate);
  EXPECT_NEAR(H.R.col(1).dot(Vec3<double>::UnitZ()), 0.0, 1e-15);
  EXPECT_NEAR(H.R.determinant(), 1.0, 1e-15);
  EXPECT_THROW(handpiece_axes<double>(Vec3<double>::Zero(), Vec3<double>::UnitY()), InputError);
}

// Whole toolpath: yaw_T filled, poses X_SH = X_ST X_TH and X_BH = X_BS X_SH, tip at p_S, z along axis_S;
// apply_yaw / yaw_angles round-trip.
TEST(YawFrame, ToolpathPosesAndYawRoundTrip) {
  Toolpath<double> path;
  path.X_ST = Isometry3<double>(Eigen::AngleAxisd(0.4, Vec3<double>(1, 2, 3).normalized()));
  path.X_ST.translation() << 5, -3, 12;
  for (int i = 0; i < 36; ++i) {
    ToolpathPoint<double> p;
    const double t = 2 * std::numbers::pi * i / 36;
    p.p_T << 4 * std::cos(t), 4 * std::sin(t), 2.0;
    path.points.push_back(p);
  }
  YawFrameOptions<double> opt{.outward_T = Vec3<double>(0.3, 1.0, 0.5)};   // not orthogonal to z: projected
  yaw_frame(path, opt);
  for (const auto& p : path.points) {
    EXPECT_NEAR(p.yaw_T.z(), 0.0, 1e-15);
    EXPECT_NEAR((p.yaw_T - Vec3<double>(0.3, 1.0, 0).normalized()).norm(), 0.0, 1e-15);
  }
  Isometry3<double> X_BS = Isometry3<double>::Identity();
  X_BS.translation() << 300, 100, 50;
  X_BS.linear() = Eigen::AngleAxisd(1.0, Vec3<double>::UnitZ()).toRotationMatrix();
  const auto XS = tool_poses_S(path, opt);
  const auto XB = tool_poses_B(path, X_BS, opt);
  for (std::size_t i = 0; i < XS.size(); ++i) {
    EXPECT_NEAR((XS[i].translation() - path.p_S(i)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((XS[i].linear().col(2) - path.axis_S()).norm(), 0.0, 1e-12);
    EXPECT_NEAR((XB[i].matrix() - (X_BS * XS[i]).matrix()).norm(), 0.0, 1e-12);
  }
  std::vector<double> yaw(path.points.size());
  for (std::size_t i = 0; i < yaw.size(); ++i) yaw[i] = -2.5 + 0.14 * double(i);
  apply_yaw<double>(path, yaw, opt);
  const auto back = yaw_angles(path, opt);
  for (std::size_t i = 0; i < yaw.size(); ++i) EXPECT_NEAR(back[i], yaw[i], 1e-12) << i;
  // y(ψ) = cos ψ y0 − sin ψ x0
  const auto H0 = handpiece_axes<double>(Vec3<double>::UnitZ(), opt.outward_T);
  const Vec3<double> expect = std::cos(yaw[3]) * H0.R.col(1) - std::sin(yaw[3]) * H0.R.col(0);
  EXPECT_NEAR((path.points[3].yaw_T - expect).norm(), 0.0, 1e-12);
  std::vector<double> wrong(3);
  EXPECT_THROW(apply_yaw<double>(path, wrong, opt), InputError);
}
