// Tests of robot/ur_state.hpp: UR modes in words and the RTDE status bits, both directions.
#include <gtest/gtest.h>

#include "toothprep/robot/ur_state.hpp"

using namespace toothprep::robot;

TEST(UrState, ModesByNameWithTheirCode) {
  EXPECT_EQ(robot_mode_text(7), "RUNNING (7)");
  EXPECT_EQ(robot_mode_text(3), "POWER_OFF (3)");
  EXPECT_EQ(robot_mode_text(-1), "NO_CONTROLLER (-1)");
  EXPECT_EQ(robot_mode_text(42), "UNKNOWN_ROBOT_MODE (42)");
  EXPECT_EQ(safety_mode_text(3), "PROTECTIVE_STOP (3)");
  EXPECT_EQ(safety_mode_text(7), "ROBOT_EMERGENCY_STOP (7)");
  EXPECT_EQ(safety_mode_text(13), "SYSTEM_THREE_POSITION_ENABLING_STOP (13)");
  EXPECT_EQ(runtime_state_text(4), "PAUSED (4)");
  EXPECT_EQ(runtime_state_text(2), "PLAYING (2)");
  EXPECT_EQ(program_status_name(ProgramStatus::watchdog_stop), "stopped by its watchdog");
}

TEST(UrState, StatusBitsDecodeEncodeAndDescribe) {
  // robot_status_bits: power on + program running.
  const auto r = RobotStatusBits::decode(0b0011);
  EXPECT_TRUE(r.power_on);
  EXPECT_TRUE(r.program_running);
  EXPECT_FALSE(r.teach_button);
  EXPECT_EQ(r.encode(), 0b0011u);
  EXPECT_EQ(describe(r), "power on, program running");
  EXPECT_EQ(describe(RobotStatusBits::decode(0)), "none");
  // safety_status_bits: every single bit round-trips, and only the stop bits count as a stop.
  for (int i = 0; i < 11; ++i) {
    const auto b = SafetyStatusBits::decode(1u << i);
    EXPECT_EQ(b.encode(), 1u << i) << i;
    EXPECT_EQ(b.stopped(), i >= 2) << i;
  }
  const auto pstop = SafetyStatusBits::decode(1u << 2 | 1u << 10);
  EXPECT_EQ(describe(pstop), "protective stopped, stopped due to safety");
  EXPECT_EQ(SafetyStatusBits::decode(0xFFFFF800u).encode(), 0u);   // bits above 10 are not UR's
}

TEST(UrState, StateInOneLine) {
  RobotState s{.robot_mode = 7, .safety_mode = 1, .safety_status = 1, .runtime_state = 2, .speed_scaling = 0.5};
  s.robot_status_bits = 3;
  s.safety_status_bits = 1;
  const std::string d = describe(s);
  EXPECT_NE(d.find("robot mode RUNNING (7)"), std::string::npos) << d;
  EXPECT_NE(d.find("runtime state PLAYING (2)"), std::string::npos) << d;
  EXPECT_NE(d.find("speed scaling 0.500"), std::string::npos) << d;
  EXPECT_NE(d.find("[power on, program running]"), std::string::npos) << d;
}
