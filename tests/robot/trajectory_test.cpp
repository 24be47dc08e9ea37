// Time parametrisation at 500 Hz and the pre-move checks: hand-computed sampling, continuity of the IK
// branch along a path, approach planning, and each refusal (reach, joint limit, speed).
#include <gtest/gtest.h>

#include <numbers>

#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/robot/trajectory.hpp"

using namespace toothprep;
using namespace toothprep::robot;

namespace {
const JointVec q_home_path = (JointVec() << 0.3, -1.4, 1.5, -1.6, -1.5708, 0.2).finished();
Isometry3<double> X_FC_path() {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() = Vec3<double>(0, 0, 120);
  return X;
}
Isometry3<double> home() { return pose::forward(pose::ur3e<double>(), q_home_path) * X_FC_path(); }
}  // namespace

TEST(SamplePath, HandComputedLinearTiming) {
  RobotPath p;
  Isometry3<double> A = Isometry3<double>::Identity(), B = A, C = A;
  B.translation() = Vec3<double>(1, 0, 0);
  C.translation() = Vec3<double>(1, 3, 0);
  p.X_BC = {A, B, B, C};
  p.time_s = {0.0, 0.005, 0.005, 0.011};   // 1 mm in 5 ms, a zero-duration duplicate, 3 mm in 6 ms
  const auto s = sample_path(p, 0.002);
  ASSERT_EQ(s.size(), 7u);   // t = 0, 2, 4, 6, 8, 10, 11 ms (last clamps to the end)
  EXPECT_NEAR(s[1].translation().x(), 0.4, 1e-12);
  EXPECT_NEAR(s[2].translation().x(), 0.8, 1e-12);
  EXPECT_NEAR(s[3].translation().y(), 0.5, 1e-12);
  EXPECT_NEAR(s[5].translation().y(), 2.5, 1e-12);
  EXPECT_NEAR((s[6].translation() - C.translation()).norm(), 0.0, 1e-12);
  p.time_s[2] = 0.004;
  EXPECT_THROW(sample_path(p, 0.002), InputError);   // decreasing time
  EXPECT_THROW(sample_path(RobotPath{}, 0.002), InputError);
}

TEST(SamplePath, SlerpsOrientation) {
  RobotPath p;
  Isometry3<double> A = Isometry3<double>::Identity(), B = A;
  B.linear() = Eigen::AngleAxisd(0.4, Vec3<double>::UnitZ()).toRotationMatrix();
  p.X_BC = {A, B};
  p.time_s = {0, 0.004};
  const auto s = sample_path(p, 0.002);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(Eigen::AngleAxisd(s[1].linear()).angle(), 0.2, 1e-12);
}

TEST(PlanTrajectory, KeepsBranchAndReproducesPoses) {
  const auto ur = pose::ur3e<double>();
  RobotPath p;
  const Isometry3<double> X0 = home();
  for (int i = 0; i <= 40; ++i) {
    Isometry3<double> X = X0;
    X.translation() += Vec3<double>(0.1 * i, 0.05 * i, -0.02 * i);
    X.linear() = X0.linear() * Eigen::AngleAxisd(0.01 * i, Vec3<double>::UnitZ()).toRotationMatrix();
    p.X_BC.push_back(X);
    p.time_s.push_back(0.05 * i);
  }
  const auto t = plan_trajectory(ur, p, X_FC_path(), q_home_path);
  ASSERT_TRUE(t.ok) << t.problem;
  EXPECT_EQ(t.approach_samples, 0u);
  EXPECT_EQ(t.path_samples(), 1001u);   // 2 s at 500 Hz, both ends
  EXPECT_NEAR((t.q.front() - q_home_path).norm(), 0.0, 1e-9);
  const auto b0 = pose::branch_of(ur, t.q.front());
  for (std::size_t k = 0; k < t.q.size(); ++k) {
    EXPECT_EQ(pose::branch_of(ur, t.q[k]), b0) << k;
    if (k) {
      EXPECT_LT((t.q[k] - t.q[k - 1]).cwiseAbs().maxCoeff(), 1e-3) << k;
    }
  }
  EXPECT_GT(t.max_speed_ratio, 0.0);
  EXPECT_LT(t.max_speed_ratio, 0.1);
}

TEST(PlanTrajectory, ApproachFromElsewhereIsSmoothAndBounded) {
  const auto ur = pose::ur3e<double>();
  RobotPath p;
  p.X_BC = {home(), home()};
  p.X_BC[1].translation() += Vec3<double>(1, 0, 0);
  p.time_s = {0, 1};
  JointVec q_now = q_home_path;
  q_now[0] += 0.1;
  q_now[5] -= 0.2;
  TrajectoryOptions o;
  o.approach_joint_speed_rad_s = 0.25;
  const auto t = plan_trajectory(ur, p, X_FC_path(), q_now, o);
  ASSERT_TRUE(t.ok) << t.problem;
  // Quintic: duration ≥ 1.875 · 0.2 / 0.25 = 1.5 s.
  EXPECT_GE(static_cast<double>(t.approach_samples + 1) * 0.002, 1.5 - 1e-9);
  double vmax = 0;
  JointVec prev = q_now;
  for (std::size_t k = 0; k < t.approach_samples; ++k) {
    vmax = std::max(vmax, (t.q[k] - prev).cwiseAbs().maxCoeff() / 0.002);
    prev = t.q[k];
  }
  EXPECT_LE(vmax, 0.25 + 1e-9);
  o.approach_joint_speed_rad_s = 0;
  const auto refused = plan_trajectory(ur, p, X_FC_path(), q_now, o);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.problem.find("not at the path start"), std::string::npos);
}

TEST(PlanTrajectory, RefusesUnreachableLimitsAndSpeed) {
  const auto ur = pose::ur3e<double>();
  RobotPath p;
  p.X_BC = {home(), home()};
  p.time_s = {0, 1};
  p.X_BC[1].translation() += Vec3<double>(1500, 0, 0);
  p.time_s = {0, 1000};
  auto t = plan_trajectory(ur, p, X_FC_path(), q_home_path);
  EXPECT_FALSE(t.ok);
  EXPECT_NE(t.problem.find("unreachable"), std::string::npos) << t.problem;
  EXPECT_GT(t.problem_sample, 0u);

  p.X_BC[1] = home();
  p.X_BC[1].translation() += Vec3<double>(0, 100, 0);
  p.time_s = {0, 0.05};   // 2 m/s
  t = plan_trajectory(ur, p, X_FC_path(), q_home_path);
  EXPECT_FALSE(t.ok);
  EXPECT_NE(t.problem.find("speed"), std::string::npos) << t.problem;

  // A tight joint limit on the base joint: the path rotates the base beyond it.
  auto tight = ur;
  tight.limits.upper[0] = q_home_path[0] + 0.001;
  tight.limits.lower[0] = q_home_path[0] - 0.001;
  p.X_BC[1] = home();
  p.X_BC[1].translation() += Vec3<double>(0, 30, 0);
  p.time_s = {0, 10};
  t = plan_trajectory(tight, p, X_FC_path(), q_home_path);
  EXPECT_FALSE(t.ok);
  EXPECT_NE(t.problem.find("limit"), std::string::npos) << t.problem;
}

TEST(RobotPath, FromToolpathUsesYawFrameAndRegistration) {
  Toolpath<double> tp;
  tp.X_ST.translation() = Vec3<double>(1, 2, 3);
  ToolpathPoint<double> a, b;
  a.p_T = Vec3<double>(0, 0, 5);
  b.p_T = Vec3<double>(1, 0, 5);
  b.time_s = 0.5;
  tp.points = {a, b};
  Isometry3<double> X_BS = Isometry3<double>::Identity();
  X_BS.translation() = Vec3<double>(300, 0, 100);
  X_BS.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3<double>::UnitZ()).toRotationMatrix();
  const auto p = robot_path(tp, X_BS);
  ASSERT_EQ(p.X_BC.size(), 2u);
  EXPECT_NEAR((p.X_BC[0].translation() - X_BS * (tp.X_ST * a.p_T)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((p.X_BC[0].linear().col(2) - Vec3<double>::UnitZ()).norm(), 0.0, 1e-12);   // bur axis = tooth +z
  EXPECT_NEAR((p.tooth_z_B - Vec3<double>::UnitZ()).norm(), 0.0, 1e-12);
  // y of the handpiece = the tooth's outward y, rotated by the registration into the base: −x.
  EXPECT_NEAR((p.X_BC[0].linear().col(1) - Vec3<double>(-1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.duration_s(), 0.5);
  const auto r = retract_path(p.X_BC[1], p.tooth_z_B, 5.0, 2.0);
  EXPECT_NEAR((r.X_BC[1].translation() - r.X_BC[0].translation() - Vec3<double>(0, 0, 5)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.duration_s(), 2.5);
  EXPECT_THROW(retract_path(p.X_BC[1], Vec3<double>::Zero(), 5.0, 2.0), InputError);
}

TEST(ResumePath, RetractTransferApproachGeometry) {
  // A plan of 5 points 1 mm apart along base x at height 0 (tooth +z = base z), bur axis tilted 20°
  // about y at every point; the bur stands 0.3 mm below plan point 1 with its axis tilted 30°.
  const Vec3<double> z(0, 0, 1);
  auto tilted = [](double deg) {
    Isometry3<double> X = Isometry3<double>::Identity();
    X.linear() = Eigen::AngleAxisd(deg * std::numbers::pi / 180, Vec3<double>::UnitY()).toRotationMatrix();
    return X;
  };
  RobotPath p;
  for (int i = 0; i < 5; ++i) {
    Isometry3<double> X = tilted(20);
    X.translation() = Vec3<double>(i, 0, 0.1 * i);   // the highest plan point is the last, at 0.4 mm
    p.X_BC.push_back(X);
    p.time_s.push_back(i);
    p.plan_index.push_back(10 + i);
  }
  p.tooth_z_B = z;
  Isometry3<double> now = tilted(30);
  now.translation() = Vec3<double>(1, 0, -0.3);
  ResumeOptions o;
  o.clearance_mm = 2.0;
  const RobotPath r = resume_path(now, p, 12, o);
  ASSERT_EQ(r.X_BC.size(), 4u + 2u);   // now, lifted, above K, K, then plan points 13, 14
  const double H = 0.4 + 2.0;
  // 1. Lifted along the measured axis to height H.
  const Vec3<double> a_now = now.linear().col(2);
  const Vec3<double> d1 = r.X_BC[1].translation() - now.translation();
  EXPECT_NEAR(r.X_BC[1].translation().z(), H, 1e-12);
  EXPECT_LE((d1 - d1.dot(a_now) * a_now).norm(), 1e-12);
  EXPECT_NEAR(d1.norm(), (H + 0.3) / std::cos(30 * std::numbers::pi / 180), 1e-12);
  // 2. Above K on K's axis, same height.
  const Vec3<double> a_K = p.X_BC[2].linear().col(2);
  const Vec3<double> d3 = r.X_BC[2].translation() - p.X_BC[2].translation();
  EXPECT_NEAR(r.X_BC[2].translation().z(), H, 1e-12);
  EXPECT_LE((d3 - d3.dot(a_K) * a_K).norm(), 1e-12);
  // 3. K itself, then the rest with the plan's timing and indices.
  EXPECT_LE((r.X_BC[3].matrix() - p.X_BC[2].matrix()).norm(), 1e-15);
  EXPECT_EQ(r.plan_index, (std::vector<std::int64_t>{-1, -1, -1, 12, 13, 14}));
  EXPECT_NEAR(r.time_s[1], d1.norm() / o.retract_speed_mm_s, 1e-12);
  EXPECT_NEAR(r.time_s[3] - r.time_s[2], d3.norm() / o.approach_speed_mm_s, 1e-12);
  EXPECT_NEAR(r.time_s[5] - r.time_s[3], 2.0, 1e-12);
  // Resuming where the bur stands: a retract and a return along the same axis, no transfer.
  const RobotPath same = resume_path(p.X_BC[2], p, 12, o);
  ASSERT_EQ(same.X_BC.size(), 5u);
  EXPECT_LE((same.X_BC[1].translation() - same.X_BC[2].translation() -
             (same.X_BC[1].translation() - same.X_BC[2].translation()).dot(a_K) * a_K).norm(), 1e-12);
  // Refusals: an index not in the plan, an axis at right angles to the tooth's +z.
  EXPECT_THROW(resume_path(now, p, 15, o), InputError);
  EXPECT_THROW(resume_path(now, p, 9, o), InputError);
  EXPECT_THROW(resume_path(tilted(90), p, 12, o), InputError);
  try {
    resume_path(now, p, 99, o);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plan points 10..14"), std::string::npos) << e.what();
  }
}

TEST(AxisRetract, AlongTheTcpZ) {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = Eigen::AngleAxisd(0.4, Vec3<double>(1, 1, 0).normalized()).toRotationMatrix();
  X.translation() << 1, 2, 3;
  const RobotPath r = axis_retract_path(X, 2.0, 4.0);
  EXPECT_LE((r.X_BC[1].translation() - X.translation() - 2.0 * X.linear().col(2)).norm(), 1e-12);
  EXPECT_EQ(r.time_s[1], 0.5);
  EXPECT_EQ(r.plan_index, (std::vector<std::int64_t>{-1, -1}));
  EXPECT_THROW(axis_retract_path(X, 0.0, 4.0), InputError);
}

TEST(PlanTrajectory, PlanIndexPerSampleAndInterpolation) {
  const auto ur = pose::ur3e<double>();
  RobotPath p;
  p.X_BC = {home(), home(), home()};
  p.X_BC[1].translation() += Vec3<double>(0, 0.01, 0);
  p.X_BC[2].translation() += Vec3<double>(0, 0.02, 0);
  p.time_s = {0, 0.011, 0.021};   // samples at 0, 2, …, 20 ms and the end at 21 ms
  p.plan_index = {7, 8, 9};
  const auto t = plan_trajectory(ur, p, X_FC_path(), q_home_path);
  ASSERT_TRUE(t.ok) << t.problem;
  EXPECT_EQ(t.plan_index, (std::vector<std::int64_t>{7, 7, 7, 7, 7, 7, 8, 8, 8, 8, 8, 9}));
  // τ = 2.5: halfway between samples 2 and 3.
  EXPECT_LE((interpolate(t, 2.5) - 0.5 * (t.q[2] + t.q[3])).norm(), 1e-15);
  EXPECT_EQ(interpolate(t, -1.0), t.q.front());
  EXPECT_EQ(interpolate(t, 99.0), t.q.back());
}
