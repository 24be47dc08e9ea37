// URScript generation: the control program's mailbox, watchdogs and stopl; option validation; the
// standalone program's structure, units (m, m/s) and pose literals (round trip through from_ur_pose).
#include <gtest/gtest.h>

#include <regex>

#include "toothprep/robot/urscript.hpp"

using namespace toothprep;
using namespace toothprep::robot;

namespace {
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(ControlProgram, MailboxWatchdogsAndStop) {
  const std::string s = control_program({.register_offset = 24, .watchdog_cycles = 3});
  EXPECT_EQ(s.rfind("def toothprep_control():\n", 0), 0u);
  EXPECT_EQ(s.substr(s.size() - 4), "end\n");
  EXPECT_NE(s.find(control_program_tag), std::string::npos);
  EXPECT_NE(s.find("register_offset=24 watchdog_cycles=3"), std::string::npos);
  EXPECT_NE(s.find("rtde_set_watchdog(\"input_int_register_25\", 10, \"stop\")"), std::string::npos);
  for (int j = 24; j < 30; ++j)
    EXPECT_NE(s.find("read_input_float_register(" + std::to_string(j) + ")"), std::string::npos) << j;
  EXPECT_NE(s.find("servoj(q, 0, 0, 0.002, 0.03, 300)"), std::string::npos);
  EXPECT_NE(s.find("if stale >= 3:"), std::string::npos);
  EXPECT_EQ(count(s, "stopl(1)"), 2u);   // on the stop command and on the watchdog
  EXPECT_EQ(count(s, "halt"), 2u);
  EXPECT_NE(s.find("write_output_integer_register(24, seq)"), std::string::npos);
  // Every `if`/`while`/`def` has its `end`.
  EXPECT_EQ(count(s, "\n  while") + count(s, " if ") + 1, count(s, "end\n"));
  EXPECT_NE(s.find("elif armed and cmd == 2:"), std::string::npos);   // stale finish/follow ignored until idle
  EXPECT_NE(s.find("if armed and cmd == 1 and seq != last:"), std::string::npos);
  const std::string s0 = control_program({.register_offset = 0});
  EXPECT_NE(s0.find("read_input_float_register(5)"), std::string::npos);
  EXPECT_THROW(control_program({.register_offset = 43}), InputError);
  EXPECT_THROW(control_program({.watchdog_cycles = 0}), InputError);
  EXPECT_THROW(control_program({.servo_lookahead_s = 0.01}), InputError);
  EXPECT_THROW(control_program({.servo_gain = 50}), InputError);
  EXPECT_EQ(stop_program(2.0), "def toothprep_stop():\n  stopl(2)\nend\n");
}

TEST(UrPose, LiteralRoundTrip) {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = Eigen::AngleAxisd(2.5, Vec3<double>(1, -2, 0.5).normalized()).toRotationMatrix();
  X.translation() = Vec3<double>(123.456789, -250.5, 80.25);
  const std::string lit = ur_pose_literal(X);
  std::regex num(R"(-?[0-9.]+(e-?[0-9]+)?)");
  std::array<double, 6> v{};
  std::size_t i = 0;
  for (auto it = std::sregex_iterator(lit.begin(), lit.end(), num); it != std::sregex_iterator() && i < 6; ++it)
    v[i++] = std::stod(it->str());
  ASSERT_EQ(i, 6u) << lit;
  EXPECT_NEAR(v[0], 0.123456789, 1e-12);   // metres
  const Isometry3<double> Y = from_ur_pose(v);
  EXPECT_NEAR((Y.translation() - X.translation()).norm(), 0.0, 1e-6);
  EXPECT_NEAR((Y.linear() - X.linear()).norm(), 0.0, 1e-8);
}

TEST(StandaloneProgram, OneMovepPerPoseAtFeedInMetresPerSecond) {
  std::vector<Isometry3<double>> X(4, Isometry3<double>::Identity());
  for (int i = 0; i < 4; ++i) X[static_cast<std::size_t>(i)].translation() = Vec3<double>(300 + i, 0, 100);
  const std::vector<double> feed = {1.5, 1.5, 0.6, 1.4};
  pose::JointVector<double> q0;
  q0 << 0.1, -1.2, 1.3, -1.6, -1.57, 0.0;
  const std::string s = standalone_program(X, feed, q0, {.header_comment = "molar, 3 segments"});
  EXPECT_EQ(s.rfind("def toothprep_path():\n", 0), 0u);
  EXPECT_NE(s.find("# molar, 3 segments"), std::string::npos);
  EXPECT_NE(s.find("set_tcp(p[0, 0, 0, 0, 0, 0])"), std::string::npos);
  EXPECT_NE(s.find("movej([0.1, -1.2, 1.3, -1.6, -1.57, 0]"), std::string::npos);
  EXPECT_EQ(count(s, "movel("), 1u);
  EXPECT_EQ(count(s, "movep("), 3u);
  EXPECT_NE(s.find("v=0.0006, r=1e-05)"), std::string::npos) << s;   // 0.6 mm/s, 0.01 mm blend
  EXPECT_NE(s.find("v=0.0014, r=0)"), std::string::npos) << s;       // last move does not blend
  EXPECT_NE(s.find("# planned path time"), std::string::npos);
  EXPECT_EQ(s.substr(s.size() - 4), "end\n");
  EXPECT_THROW(standalone_program({}, {}, q0), InputError);
  EXPECT_THROW(standalone_program(X, {1, 1}, q0), InputError);
  EXPECT_THROW(standalone_program(X, {1, 1, 0, 1}, q0), InputError);
}

TEST(ControlProgram, DeclaresTcpAndPayloadBeforeMoving) {
  Isometry3<double> X = Isometry3<double>::Identity();
  X.translation() << 1.5, 113.0, 35.4;
  X.linear() = Eigen::AngleAxisd(1.7453292519943295, Vec3<double>::UnitX()).toRotationMatrix();
  ControlProgramOptions o;
  o.X_FC = X;
  o.payload_kg = 0.112;
  o.payload_cog_F_mm = Vec3<double>(0.5, 71.5, 27.8);
  const std::string s = control_program(o);
  // Both statements come before the loop.
  ASSERT_NE(s.find("set_tcp(p["), std::string::npos);
  EXPECT_LT(s.find("set_tcp("), s.find("while True:"));
  EXPECT_LT(s.find("set_payload("), s.find("while True:"));
  EXPECT_NE(s.find("set_payload(0.112, [0.0005, 0.0715, 0.0278])"), std::string::npos) << s;
  // What a controller reads back from the program: the same TCP (m, rotation vector) and payload.
  const auto tcp = parse_set_tcp(s);
  ASSERT_TRUE(tcp);
  const Isometry3<double> Y = from_ur_pose(*tcp);
  EXPECT_LE((Y.translation() - X.translation()).norm(), 1e-6);
  EXPECT_LE(Eigen::AngleAxisd(Y.linear().transpose() * X.linear()).angle(), 1e-8);
  const auto pl = parse_set_payload(s);
  ASSERT_TRUE(pl);
  EXPECT_EQ(pl->first, 0.112);
  EXPECT_NEAR(pl->second[1], 0.0715, 1e-12);
  // Only statements count (a comment mentioning set_tcp( does not).
  EXPECT_FALSE(parse_set_tcp("def x():\n  # set_tcp(p[1,2,3,4,5,6])\nend\n"));
  EXPECT_FALSE(parse_set_payload("set_payload(1, [0, 0])\n"));
  EXPECT_THROW(control_program({.payload_kg = -0.1}), InputError);
  // to_ur_pose / from_ur_pose round trip.
  const auto v = to_ur_pose(X);
  EXPECT_LE((from_ur_pose(v).matrix() - X.matrix()).norm(), 1e-12);
}
