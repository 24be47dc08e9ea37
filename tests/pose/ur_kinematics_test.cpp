// Tests of pose/ur_kinematics.hpp: the UR3e's analytic forward and inverse kinematics.
#include "toothprep/pose/ur_kinematics.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

using namespace toothprep;
using namespace toothprep::pose;

namespace {

template <class S>
S pose_error(const Isometry3<S>& A, const Isometry3<S>& B, S& rot_err) {
  rot_err = (A.linear() - B.linear()).norm();
  return (A.translation() - B.translation()).norm();
}

template <class S>
JointVector<S> random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  JointVector<S> q;
  for (int j = 0; j < 6; ++j) q[j] = S(u(rng));
  return q;
}

}  // namespace

static_assert(RobotModel<UrModel<double>>);
static_assert(!RobotModel<int>);

// Zero configuration, computed by hand from the DH table: x = a2 + a3, y = −(d4 + d6), z = d1 − d5,
// flange z axis along −y of the base.
TEST(UrKinematics, ZeroConfigurationByHand) {
  const auto m = ur3e();
  const auto X = forward(m, JointVector<double>::Zero().eval());
  EXPECT_NEAR(X.translation().x(), -243.55 - 213.2, 1e-12);
  EXPECT_NEAR(X.translation().y(), -(131.05 + 92.1), 1e-12);
  EXPECT_NEAR(X.translation().z(), 151.85 - 85.35, 1e-12);
  EXPECT_NEAR(X.linear().col(2).y(), -1.0, 1e-12);
  EXPECT_NEAR(X.linear().col(0).x(), 1.0, 1e-12);
}

// Shoulder up, elbow straight: q2 = −π/2 points the upper arm up (a2 < 0), so the flange is at height
// d1 − a2 − a3 − d5 … computed: q = (0, −π/2, 0, −π/2, 0, 0) is UR's "upright" pose, flange at
// (0, −(d4 + d6), d1 − a2 − a3 + d5).
TEST(UrKinematics, UprightByHand) {
  const auto m = ur3e();
  JointVector<double> q;
  q << 0, -std::numbers::pi / 2, 0, -std::numbers::pi / 2, 0, 0;
  const auto X = forward(m, q);
  EXPECT_NEAR(X.translation().x(), 0.0, 1e-9);
  EXPECT_NEAR(X.translation().y(), -(131.05 + 92.1), 1e-9);
  EXPECT_NEAR(X.translation().z(), 151.85 + 243.55 + 213.2 + 85.35, 1e-9);
}

// FK(IK(X)) = X on every valid branch for 2·10⁴ random reachable poses X = FK(q), and the generating q
// is among the solutions (modulo 2π) with the branch branch_of(q) names.
template <class S>
void fk_ik_round_trip(int n, S tol_mm, S tol_rot, S min_sin) {
  const auto m = ur3e<S>();
  std::mt19937_64 rng(20261213);
  int valid_total = 0, singular = 0;
  for (int k = 0; k < n; ++k) {
    const JointVector<S> q = random_q<S>(rng);
    // Near the wrist (q5 ≈ 0) and elbow (q3 ≈ 0) singularities q6 and q2 are ill-conditioned: the error
    // grows like eps/|sin q|. Single precision skips configurations within min_sin of them.
    if (std::abs(std::sin(q[4])) < min_sin || std::abs(std::sin(q[2])) < min_sin) continue;
    const Isometry3<S> X = forward(m, q);
    const auto sols = inverse(m, X);
    ASSERT_GE(sols.num_valid(), 1u) << "case " << k << " q=" << q.transpose();
    S best = std::numeric_limits<S>::infinity(), second = best;
    IkBranch best_branch;
    for (const auto& s : sols) {
      if (!s.valid) {
        EXPECT_EQ(s.status, IkStatus::out_of_reach);
        continue;
      }
      ++valid_total;
      if (s.status == IkStatus::wrist_singular) ++singular;
      S rerr;
      const S terr = pose_error(forward(m, s.q), X, rerr);
      ASSERT_LT(terr, tol_mm) << "case " << k << " branch " << s.branch.id() << " q=" << q.transpose()
                              << " sol=" << s.q.transpose();
      ASSERT_LT(rerr, tol_rot) << "case " << k << " branch " << s.branch.id();
      JointVector<S> d;
      for (int j = 0; j < 6; ++j) d[j] = wrap_to_pi(s.q[j] - q[j]);
      const S dist = d.cwiseAbs().maxCoeff();
      if (dist < best) { second = best; best = dist; best_branch = s.branch; }
      else if (dist < second) second = dist;
    }
    const bool found = best < S(1e3) * tol_rot;
    // The branch tag must name the generating configuration's branch (unless two branches coincide
    // within rounding, at the shoulder's double root).
    if (found && second > S(10) * best + S(1e3) * tol_rot) {
      EXPECT_EQ(best_branch, branch_of(m, q)) << "case " << k << " q=" << q.transpose();
    }
    EXPECT_TRUE(found) << "case " << k << " q=" << q.transpose();
  }
  EXPECT_GT(valid_total, 3 * n);   // random poses are mostly reachable on all 8 branches or 4 of them
  EXPECT_EQ(singular, 0);
}

TEST(UrKinematics, FkIkRoundTripDouble) { fk_ik_round_trip<double>(20000, 1e-7, 1e-9, 0.0); }
TEST(UrKinematics, FkIkRoundTripFloat) { fk_ik_round_trip<float>(4000, 5e-3f, 5e-5f, 0.05f); }

// Unreachable poses: far outside the 500 mm reach; and a flange whose wrist centre lies inside the
// cylinder of radius d4 around the base axis (no q1 solves p5x sin q1 − p5y cos q1 = d4).
TEST(UrKinematics, UnreachableReported) {
  const auto m = ur3e();
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() << 900, 0, 200;
  auto s = inverse(m, X);
  EXPECT_EQ(s.num_valid(), 0u);
  for (const auto& b : s) EXPECT_EQ(b.status, IkStatus::out_of_reach);
  X.translation() << 10, 5, 300;   // wrist centre 10 mm from the base axis, z down: p5 = p + d6 ez
  s = inverse(m, X);
  EXPECT_EQ(s.num_valid(), 0u);
  X.translation() << std::numeric_limits<double>::quiet_NaN(), 0, 0;
  EXPECT_EQ(inverse(m, X).num_valid(), 0u);
}

// Wrist singular: q5 = 0 aligns joints 4 and 6; the branch is flagged and still reproduces the pose.
TEST(UrKinematics, WristSingularFlaggedAndValid) {
  const auto m = ur3e();
  JointVector<double> q;
  q << 0.3, -1.2, 1.1, -0.5, 0.0, 0.7;
  const auto X = forward(m, q);
  const auto sols = inverse(m, X);
  int flagged = 0;
  for (const auto& s : sols) {
    if (!s.valid) continue;
    if (s.status == IkStatus::wrist_singular) ++flagged;
    double rerr;
    EXPECT_LT(pose_error(forward(m, s.q), X, rerr), 1e-6);
    EXPECT_LT(rerr, 1e-8);
  }
  EXPECT_GE(flagged, 2);
}

TEST(UrKinematics, EquivalentNearestWrapsWithinLimits) {
  const auto lim = ur3e().limits;
  JointVector<double> q = JointVector<double>::Constant(3.0), ref = JointVector<double>::Constant(-3.0), out;
  ASSERT_TRUE(equivalent_nearest(q, ref, lim, out));
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(out[j], 3.0 - 2 * std::numbers::pi, 1e-12);
  ref = JointVector<double>::Constant(6.2);
  ASSERT_TRUE(equivalent_nearest(q, ref, lim, out));
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(out[j], 3.0, 1e-12);   // 3 + 2π exceeds the +2π limit
}
