// Tests of pose/reachability.hpp on the UR3e: a ring path in front of the robot is reachable and
// continuous; far poses are unreachable; feeds that are too fast, wrist singularities, wrist-3 wrap.
#include "toothprep/pose/reachability.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/yaw_frame.hpp"

using namespace toothprep;
using namespace toothprep::pose;

namespace {

// The tooth 420 mm in front of the base (−y), bur axis up, outward (tooth y) toward the robot (+y_B).
Isometry3<double> tooth_in_base() {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() << 40, -420, 60;
  return X;
}

// A ring of radius 5 mm around the tooth axis at 3 mm height, traversed at feed mm/s.
Toolpath<double> ring_path(int n, double feed_mm_s) {
  Toolpath<double> p;
  double t = 0;
  Vec3<double> prev;
  for (int i = 0; i < n; ++i) {
    ToolpathPoint<double> pt;
    const double a = 2 * std::numbers::pi * i / n;
    pt.p_T << 5 * std::cos(a), 5 * std::sin(a), 3;
    if (i > 0) t += (pt.p_T - prev).norm() / feed_mm_s;
    pt.time_s = t;
    pt.feed_mm_s = feed_mm_s;
    prev = pt.p_T;
    p.points.push_back(pt);
  }
  yaw_frame(p);
  return p;
}

std::vector<double> times(const Toolpath<double>& p) {
  std::vector<double> t;
  for (const auto& q : p.points) t.push_back(q.time_s);
  return t;
}

}  // namespace

TEST(Reachability, RingInFrontOfUr3eReachableAndContinuous) {
  const auto robot = ur3e();
  const auto hp = default_handpiece();
  const auto path = ring_path(720, 1.0);
  const auto XB = tool_poses_B(path, tooth_in_base());
  const auto XF = flange_poses<double>(XB, hp.X_HF);
  const auto t = times(path);
  const auto rep = check_reachability<UrModel<double>>(robot, XF, t);
  ASSERT_TRUE(rep.ok()) << "first problem at " << rep.first_problem << " flags " << rep.poses[rep.first_problem].flags;
  EXPECT_EQ(rep.num_jumps, 0u);
  EXPECT_LT(rep.max_speed_ratio, 0.05);   // 1 mm/s at ~0.3 m lever: milli-rad/s
  EXPECT_GT(rep.min_wrist_sin, 0.05);
  for (std::size_t i = 0; i < XF.size(); ++i) {
    const auto X = forward(robot, rep.poses[i].q) * hp.X_FH();
    ASSERT_LT((X.matrix() - XB[i].matrix()).cwiseAbs().maxCoeff(), 1e-8) << i;
    if (i) {
      ASSERT_LT(rep.poses[i].joint_step_rad, 0.02) << i;
    }
  }
  // Forcing each other branch: the ring stays consistent (same count of poses) and FK holds.
  for (int b = 0; b < 8; ++b) {
    ReachabilityOptions<double> ob;
    ob.start_branch = b;
    const auto r = check_reachability<UrModel<double>>(robot, XF, t, ob);
    ASSERT_EQ(r.poses.size(), XF.size());
    for (std::size_t i = 0; i < XF.size(); i += 97)
      if (!(r.poses[i].flags & pose_unreachable)) {
        EXPECT_LT((forward(robot, r.poses[i].q).matrix() - XF[i].matrix()).cwiseAbs().maxCoeff(), 1e-8);
      }
  }
}

TEST(Reachability, FarPosesUnreachable) {
  const auto robot = ur3e();
  const auto path = ring_path(50, 1.0);
  Isometry3<double> X_BS = tooth_in_base();
  X_BS.translation() << 0, -900, 60;
  const auto XF = flange_poses<double>(tool_poses_B(path, X_BS), default_handpiece().X_HF);
  const auto rep = check_reachability<UrModel<double>>(robot, XF, times(path));
  EXPECT_EQ(rep.num_unreachable, 50u);
  EXPECT_EQ(rep.first_problem, 0u);
  EXPECT_FALSE(rep.ok());
  EXPECT_THROW(check_reachability<UrModel<double>>(robot, XF, std::vector<double>(3)), InputError);
}

// The same ring at 3000 mm/s needs joint speeds beyond π rad/s: flagged, with the ratio reported.
TEST(Reachability, TooFastFeedFlagged) {
  const auto robot = ur3e();
  const auto path = ring_path(360, 3000.0);
  const auto XF = flange_poses<double>(tool_poses_B(path, tooth_in_base()), default_handpiece().X_HF);
  const auto rep = check_reachability<UrModel<double>>(robot, XF, times(path));
  EXPECT_GT(rep.num_speed, 0u);
  EXPECT_GT(rep.max_speed_ratio, 1.0);
  EXPECT_GT(rep.num_acceleration, 0u);
}

// Joint-space path through q5 = 0 (the UR wrist singularity): flagged within the margin, and the
// continuous solution crosses without a jump although the analytic branch tag flips.
TEST(Reachability, WristSingularityCrossedContinuously) {
  const auto robot = ur3e();
  std::vector<Isometry3<double>> XF;
  std::vector<double> t;
  for (int i = 0; i <= 200; ++i) {
    JointVector<double> q;
    const double s = -0.3 + 0.6 * i / 200.0;
    q << 0.4, -1.3, 1.2, -0.9, s, 0.5 + s;
    XF.push_back(forward(robot, q));
    t.push_back(0.05 * i);
  }
  ReachabilityOptions<double> opt;
  JointVector<double> q0;
  q0 << 0.4, -1.3, 1.2, -0.9, -0.3, 0.2;
  opt.q_start = q0;
  const auto rep = check_reachability<UrModel<double>>(robot, XF, t, opt);
  EXPECT_GT(rep.num_wrist_singular, 0u);
  EXPECT_LT(rep.min_wrist_sin, 0.01);
  EXPECT_EQ(rep.num_unreachable, 0u);
  for (std::size_t i = 0; i < XF.size(); ++i)
    EXPECT_LT((forward(robot, rep.poses[i].q).matrix() - XF[i].matrix()).cwiseAbs().maxCoeff(), 1e-6) << i;
}

// Wrist 3 wrap: the flange spins 1.8 turns about its own axis (q6 from 0 to 3.6π, the other joints
// fixed). The continuous solution winds q6 past ±π and +2π instead of jumping back, without a jump,
// and the poses beyond the +2π limit are flagged `joint_limit`.
TEST(Reachability, WristThreeWrapsContinuously) {
  const auto robot = ur3e();
  std::vector<Isometry3<double>> XF;
  std::vector<double> t;
  JointVector<double> q;
  q << 0.4, -1.3, 1.2, -0.9, 1.1, 0.0;
  for (int i = 0; i <= 720; ++i) {
    q[5] = 3.6 * std::numbers::pi * i / 720.0;
    XF.push_back(forward(robot, q));
    t.push_back(0.1 * i);
  }
  q[5] = 0;
  ReachabilityOptions<double> opt;
  opt.q_start = q;
  const auto rep = check_reachability<UrModel<double>>(robot, XF, t, opt);
  EXPECT_EQ(rep.num_jumps, 0u);
  EXPECT_EQ(rep.num_unreachable, 0u);
  for (std::size_t i = 0; i < rep.poses.size(); ++i) {
    const double q6 = 3.6 * std::numbers::pi * double(i) / 720.0;
    ASSERT_NEAR(rep.poses[i].q[5], q6, 1e-8) << i;
    EXPECT_EQ(bool(rep.poses[i].flags & pose_joint_limit), q6 > 2 * std::numbers::pi + 1e-9) << i;
  }
  EXPECT_GT(rep.num_joint_limit, 100u);
}

// A 20° corner in the tool path at 1.4 mm/s, once as 0.1 µm steps around the corner (what push
// contacts give in a concave corner of a real tooth) and once as plain 0.05 mm steps: joint
// accelerations are differenced over at least one 2 ms control cycle, so the sub-cycle steps read
// as the same physical corner, not as a spike 100× above the limit. Far too fast (3000 mm/s) stays
// flagged either way.
TEST(Reachability, SubCycleStepsAroundACornerAreNotAnAccelerationSpike) {
  const auto robot = ur3e();
  JointVector<double> q0;
  q0 << 0.4, -1.3, 1.2, -0.9, -1.2, 0.2;
  const Isometry3<double> X0 = forward(robot, q0);
  auto corner = [&](double step_mm, double feed, double tiny_mm) {
    std::vector<Isometry3<double>> XF;
    std::vector<double> t;
    const Vec3<double> d1(1, 0, 0), d2 = Vec3<double>(std::cos(0.349), std::sin(0.349), 0);
    Vec3<double> p = Vec3<double>::Zero();
    double time = 0;
    for (int i = 0; i < 400; ++i) {
      const double s = (i >= 190 && i < 210) ? tiny_mm : step_mm;
      p += s * (i < 200 ? d1 : d2);
      time += s / feed;
      Isometry3<double> X = X0;
      X.translation() += p;
      XF.push_back(X);
      t.push_back(time);
    }
    return check_reachability<UrModel<double>>(robot, XF, t);
  };
  const auto fine = corner(0.05, 1.4, 1e-4), plain = corner(0.05, 1.4, 0.05);
  EXPECT_TRUE(fine.ok()) << fine.num_acceleration << " acceleration flags, max ratio " << fine.max_acceleration_ratio;
  EXPECT_LT(fine.max_acceleration_ratio, 0.05);
  EXPECT_NEAR(fine.max_speed_ratio, plain.max_speed_ratio, 0.01);
  ReachabilityOptions<double> raw;
  raw.control_period_s = 0;  // every segment on its own: the old reading
  {
    std::vector<Isometry3<double>> XF;
    std::vector<double> t;
    Vec3<double> p = Vec3<double>::Zero();
    double time = 0;
    for (int i = 0; i < 40; ++i) {
      const Vec3<double> d = i < 20 ? Vec3<double>(1, 0, 0) : Vec3<double>(0, 1, 0);
      p += 1e-4 * d;
      time += 1e-4 / 1.4;
      Isometry3<double> X = X0;
      X.translation() += p;
      XF.push_back(X);
      t.push_back(time);
    }
    EXPECT_GT(check_reachability<UrModel<double>>(robot, XF, t, raw).num_acceleration, 0u);
    EXPECT_EQ(check_reachability<UrModel<double>>(robot, XF, t).num_acceleration, 0u);
  }
  EXPECT_TRUE(plain.ok());
  EXPECT_FALSE(corner(0.05, 3000.0, 1e-4).ok());
}
