// Tests of pose/dh_model.hpp: the generic 6R DH arm. Its forward kinematics equal the analytic UR
// ones for a UR table; its numerical inverse, seeded by a UR-type arm that is *not* the arm (lengths
// off by up to 1.5 mm, as the nominal arm is for a calibrated one), reproduces the UR3e analytic IK
// within 1e-9 rad on 10 000 poses, branch by branch; a calibration written with large compensating d
// values (nearly parallel axes) is solved too; a non-UR arm (PUMA-type) is solved by the multistart;
// the DH file reader names every bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <numbers>
#include <random>

#include "toothprep/pose/dh_model.hpp"
#include "toothprep/pose/ur_kinematics.hpp"

using namespace toothprep;
using namespace toothprep::pose;

static_assert(RobotModel<DhModel<double>>);
static_assert(SeededInverse<DhModel<double>>);
static_assert(!SeededInverse<UrModel<double>>);

namespace {
constexpr double pi = std::numbers::pi;

JointVector<double> random_q(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-pi, pi);
  JointVector<double> q;
  for (int j = 0; j < 6; ++j) q[j] = u(rng);
  return q;
}

double joint_gap(const JointVector<double>& a, const JointVector<double>& b) {
  double g = 0;
  for (int j = 0; j < 6; ++j) g = std::max(g, std::abs(wrap_to_pi(a[j] - b[j])));
  return g;
}

/// Away from the UR singularities: wrist (sin q5), elbow (sin q3), shoulder (wrist centre off the
/// base axis cylinder of radius |d4|).
bool regular(const UrModel<double>& ur, const JointVector<double>& q) {
  if (std::abs(std::sin(q[4])) < 0.05 || std::abs(std::sin(q[2])) < 0.05) return false;
  const Isometry3<double> X = forward(ur, q);
  const Vec3<double> p5 = X.translation() - ur.d6_mm * X.linear().col(2);
  return std::hypot(p5.x(), p5.y()) > std::abs(ur.d4_mm) + 20.0;
}
}  // namespace

TEST(DhModel, ForwardEqualsTheAnalyticUrKinematics) {
  const auto ur = ur3e<double>();
  const auto dh = dh_model_of(ur);
  std::mt19937 rng(1);
  for (int k = 0; k < 1000; ++k) {
    const auto q = random_q(rng);
    EXPECT_LE((forward(dh, q).matrix() - forward(ur, q).matrix()).norm(), 1e-10) << q.transpose();
  }
  // The Jacobian against central differences of the forward kinematics.
  const auto q = random_q(rng);
  const auto J = jacobian(dh, q);
  for (int i = 0; i < 6; ++i) {
    JointVector<double> dq = JointVector<double>::Zero();
    dq[i] = 1e-6;
    const Isometry3<double> Xp = forward(dh, JointVector<double>(q + dq)), Xm = forward(dh, JointVector<double>(q - dq));
    const Vec3<double> v = (Xp.translation() - Xm.translation()) / 2e-6;
    EXPECT_LE((v - J.block<3, 1>(0, i)).norm(), 1e-5) << "joint " << i;
    const Vec3<double> w = detail::rotation_vector<double>(Xp.linear() * Xm.linear().transpose()) / 2e-6;
    EXPECT_LE((w - J.block<3, 1>(3, i)).norm(), 1e-6) << "joint " << i;
  }
}

TEST(DhModel, ReproducesTheUr3eAnalyticInverseOn10kPoses) {
  const auto ur = ur3e<double>();
  DhModel<double> generic = dh_model_of(ur);
  // The seed is another arm: every length off by up to 1.5 mm (a nominal table seeding a calibrated
  // arm is off by less), so the solver has to do the work.
  UrModel<double> seed = ur;
  seed.d1_mm += 1.2;
  seed.a2_mm -= 1.5;
  seed.a3_mm += 0.9;
  seed.d4_mm -= 0.7;
  seed.d5_mm += 1.1;
  seed.d6_mm -= 0.8;
  generic.seed = seed;
  std::mt19937 rng(20240517);
  int poses = 0, compared = 0, skipped = 0;
  double worst = 0;
  while (poses < 10000) {
    const auto q = random_q(rng);
    if (!regular(ur, q)) continue;
    ++poses;
    const Isometry3<double> X = forward(ur, q);
    const auto exact = inverse(ur, X);
    const auto num = inverse(generic, X);
    for (std::size_t b = 0; b < 8; ++b) {
      if (!exact[b].valid) {
        // No solution on this branch: a valid numerical one must be another branch's (never a false one).
        if (num[b].valid) {
          bool known = false;
          for (std::size_t c = 0; c < 8; ++c) known = known || (exact[c].valid && joint_gap(exact[c].q, num[b].q) < 1e-7);
          EXPECT_TRUE(known) << "pose " << poses << " branch " << b << ": a solution the analytic inverse does not have";
        }
        continue;
      }
      const auto& e = exact[b].q;
      if (std::abs(std::sin(e[4])) < 0.02 || std::abs(std::sin(e[2])) < 0.02) {
        ++skipped;   // this branch is near a singularity for this pose: not a 1e-9 comparison
        continue;
      }
      EXPECT_TRUE(num[b].valid) << "pose " << poses << " branch " << b << ": q " << q.transpose();
      if (!num[b].valid) continue;
      EXPECT_EQ(num[b].branch, exact[b].branch);
      const double g = joint_gap(num[b].q, e);
      worst = std::max(worst, g);
      ASSERT_LE(g, 1e-9) << "pose " << poses << " branch " << b << "\n analytic  " << e.transpose()
                         << "\n numerical " << num[b].q.transpose();
      ++compared;
    }
  }
  EXPECT_GT(compared, 60000);
  EXPECT_LT(skipped, compared / 20);
  std::printf("10000 poses, %d branches compared, %d near-singular skipped, worst joint gap %.3g rad\n", compared,
              skipped, worst);
}

TEST(DhModel, CalibrationWithLargeCompensatingOffsetsIsSolved) {
  // Nearly parallel joints 2 and 3 written as a DH table: the common normal lies 50 m away, d2 = +50 m,
  // d3 = −50 m, α2 = 2e-5 rad — a ~1 mm correction of the nominal arm in the form a factory
  // calibration can take. Seeded by the nominal arm.
  const auto ur = ur3e<double>();
  DhModel<double> cal = dh_model_of(ur);
  cal.joints[1].d_mm = 50000.0;
  cal.joints[2].d_mm = -50000.0;
  cal.joints[1].alpha_rad = 2e-5;
  cal.seed = ur;
  std::mt19937 rng(3);
  int solved = 0;
  double moved = 0;
  for (int k = 0; k < 300; ++k) {
    const auto q = random_q(rng);
    if (!regular(ur, q)) continue;
    const Isometry3<double> X = forward(cal, q);
    moved = std::max(moved, (X.translation() - forward(ur, q).translation()).norm());
    bool found = false;
    for (const auto& s : inverse(cal, X)) {
      if (!s.valid) continue;
      const Isometry3<double> Y = forward(cal, s.q);
      EXPECT_LE((Y.translation() - X.translation()).norm(), 1e-7);
      found = found || joint_gap(s.q, q) < 1e-7;
    }
    EXPECT_TRUE(found) << q.transpose();
    ++solved;
  }
  EXPECT_GT(solved, 100);
  EXPECT_GT(moved, 0.5);   // the table really is another arm than the nominal one
  EXPECT_LT(moved, 5.0);
}

TEST(DhModel, NonUrArmIsSolvedByTheMultistart) {
  // A PUMA-560-type table (no UR structure: α = π/2, 0, −π/2, π/2, −π/2, 0; offset shoulder).
  const std::string text =
      "name PUMA-type\nseed auto\n"
      "joint 0 0 1.5707963267948966 0\njoint 431.8 0 0 0\njoint 20.32 150.05 -1.5707963267948966 0\n"
      "joint 0 431.8 1.5707963267948966 0\njoint 0 0 -1.5707963267948966 0\njoint 0 56.25 0 0\n";
  const auto puma = parse_dh<double>(text, "puma");
  EXPECT_FALSE(puma.seed.has_value());
  std::mt19937 rng(5);
  int tried = 0, found_self = 0;
  for (int k = 0; k < 60; ++k) {
    const auto q = random_q(rng);
    if (std::abs(std::sin(q[4])) < 0.1) continue;
    ++tried;
    const Isometry3<double> X = forward(puma, q);
    const auto sols = inverse(puma, X);
    ASSERT_GT(sols.num_valid(), 0u) << q.transpose();
    bool self = false;
    for (const auto& s : sols) {
      if (!s.valid) continue;
      EXPECT_LE((forward(puma, s.q).translation() - X.translation()).norm(), 1e-7);
      EXPECT_LE(Eigen::AngleAxisd(forward(puma, s.q).linear().transpose() * X.linear()).angle(), 1e-9);
      self = self || joint_gap(s.q, q) < 1e-6;
    }
    found_self += self ? 1 : 0;
  }
  EXPECT_GE(found_self, tried * 8 / 10) << found_self << " of " << tried;
}

TEST(DhModel, InverseNearContinuesAndDegenerateInputIsInvalid) {
  const auto ur = ur3e<double>();
  const auto dh = dh_model_of(ur);
  const JointVector<double> q0 = (JointVector<double>() << 0.3, -1.2, 1.4, -1.9, -1.4, 6.0).finished();
  Isometry3<double> X = forward(dh, q0);
  X.translation() += Vec3<double>(0.01, 0, 0);
  const auto s = inverse_near(dh, X, q0);
  ASSERT_TRUE(s.valid);
  EXPECT_LT((s.q - q0).cwiseAbs().maxCoeff(), 1e-3);   // continuous: q6 stays near 6.0, not wrapped
  EXPECT_LE((forward(dh, s.q).translation() - X.translation()).norm(), 1e-9);
  Isometry3<double> bad = X;
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(inverse(dh, bad).num_valid(), 0u);
  EXPECT_FALSE(inverse_near(dh, bad, q0).valid);
  Isometry3<double> far = X;
  far.translation() = Vec3<double>(2000, 0, 0);
  EXPECT_EQ(inverse(dh, far).num_valid(), 0u);
}

TEST(DhFile, ParsesRoundTripsAndNamesBadInput) {
  const auto ur = ur3e<double>();
  std::array<std::uint32_t, 6> ck{1, 2, 3, 4, 5, 4294967295u};
  const std::string text = format_dh(dh_model_of(ur), "ur3e", &ck);
  std::array<std::uint32_t, 6> back{};
  bool has = false;
  const auto m = parse_dh<double>(text, "t.dh", &back, &has);
  EXPECT_TRUE(has);
  EXPECT_EQ(back, ck);
  ASSERT_TRUE(m.seed);
  EXPECT_EQ(m.name, "UR3e");
  const JointVector<double> q = (JointVector<double>() << 0.1, -1, 1, -1, -1, 0.5).finished();
  EXPECT_LE((forward(m, q).matrix() - forward(ur, q).matrix()).norm(), 1e-10);
  EXPECT_EQ(m.limits.max_speed, ur.limits.max_speed);
  // Metres.
  const auto mm = parse_dh<double>("units m\njoint 0 0.15185 1.5707963267948966 0\njoint -0.24355 0 0 0\n"
                                   "joint -0.2132 0 0 0\njoint 0 0.13105 1.5707963267948966 0\n"
                                   "joint 0 0.08535 -1.5707963267948966 0\njoint 0 0.0921 0 0\n",
                                   "m.dh");
  EXPECT_LE((forward(mm, q).matrix() - forward(ur, q).matrix()).norm(), 1e-9);
  ASSERT_TRUE(mm.seed);   // auto: UR structure recognised
  auto error = [](const std::string& t) {
    try {
      parse_dh<double>(t, "arm.dh");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string five = "joint 0 151.85 1.5707963 0\njoint -243.55 0 0 0\njoint -213.2 0 0 0\n"
                           "joint 0 131.05 1.5707963 0\njoint 0 85.35 -1.5707963 0\n";
  EXPECT_EQ(error(five), "arm.dh: 5 joint lines, a 6-R arm needs exactly six ('joint a d alpha theta')");
  EXPECT_EQ(error(five + "joint 0 92.1 nan 0\n"), "arm.dh:6: joint 6 alpha is not a finite number (nan)");
  EXPECT_EQ(error(five + "joint 0 92.1 0 abc\n"), "arm.dh:6: joint 6 theta 'abc' is not a number");
  EXPECT_EQ(error(five + "joint 0 92.1 0\n"),
            "arm.dh:6: joint 6: expected 4 values (a d alpha theta) or 8 (… q_min q_max max_speed max_acceleration), got 3");
  EXPECT_EQ(error("frobnicate 1\n"), "arm.dh:1: unknown statement 'frobnicate' (name, units, seed, checksum, joint)");
  EXPECT_EQ(error("seed kuka\n"), "arm.dh:1: unknown seed 'kuka' (auto, none, ur3e, ur5e, ur10e)");
  EXPECT_EQ(error("checksum 1 2 3\n"), "arm.dh:1: checksum needs 6 unsigned 32-bit numbers, got 3");
  EXPECT_EQ(error("checksum 1 2 3 4 5 -6\n"), "arm.dh:1: checksum 6 '-6' is not an unsigned 32-bit number");
  EXPECT_EQ(error(five + "joint 0 92.1 0 0 1 -1 3 3\n"), "arm.dh:6: joint 6: q_min must be below q_max");
  EXPECT_EQ(error("units inch\n"), "arm.dh:1: units must be 'mm' or 'm'");
  EXPECT_THROW(read_dh_file<double>("no/such/file.dh"), IoError);
}
