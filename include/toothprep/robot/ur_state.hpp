#pragma once
/// \file
/// UR controller enumerations and status bits in words: robot mode, safety mode / status, runtime
/// state, the control program's status, and the decoded `robot_status_bits` and `safety_status_bits`
/// of RTDE. Every message the executor and the reference executable print names modes this way
/// ("RUNNING (7)"), never as a bare number.
///
/// Values as UR documents them (RTDE guide; URCL's and ur_rtde's enumerations for the names).

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "toothprep/robot/robot_connection.hpp"

namespace toothprep::robot {

/// robot_mode: −1 NO_CONTROLLER … 8 UPDATING_FIRMWARE.
inline std::string_view robot_mode_name(std::int32_t m) {
  switch (m) {
    case -1: return "NO_CONTROLLER";
    case 0: return "DISCONNECTED";
    case 1: return "CONFIRM_SAFETY";
    case 2: return "BOOTING";
    case 3: return "POWER_OFF";
    case 4: return "POWER_ON";
    case 5: return "IDLE";
    case 6: return "BACKDRIVE";
    case 7: return "RUNNING";
    case 8: return "UPDATING_FIRMWARE";
    default: return "UNKNOWN_ROBOT_MODE";
  }
}

/// safety_mode and safety_status: 1 NORMAL … 13 SYSTEM_THREE_POSITION_ENABLING_STOP.
inline std::string_view safety_mode_name(std::int32_t m) {
  switch (m) {
    case 1: return "NORMAL";
    case 2: return "REDUCED";
    case 3: return "PROTECTIVE_STOP";
    case 4: return "RECOVERY";
    case 5: return "SAFEGUARD_STOP";
    case 6: return "SYSTEM_EMERGENCY_STOP";
    case 7: return "ROBOT_EMERGENCY_STOP";
    case 8: return "VIOLATION";
    case 9: return "FAULT";
    case 10: return "VALIDATE_JOINT_ID";
    case 11: return "UNDEFINED_SAFETY_MODE";
    case 12: return "AUTOMATIC_MODE_SAFEGUARD_STOP";
    case 13: return "SYSTEM_THREE_POSITION_ENABLING_STOP";
    default: return "UNKNOWN_SAFETY_MODE";
  }
}

/// runtime_state: 0 STOPPING … 5 RESUMING.
inline std::string_view runtime_state_name(std::uint32_t s) {
  switch (s) {
    case 0: return "STOPPING";
    case 1: return "STOPPED";
    case 2: return "PLAYING";
    case 3: return "PAUSING";
    case 4: return "PAUSED";
    case 5: return "RESUMING";
    default: return "UNKNOWN_RUNTIME_STATE";
  }
}

inline std::string_view program_status_name(ProgramStatus s) {
  switch (s) {
    case ProgramStatus::not_running: return "not running";
    case ProgramStatus::ready: return "ready";
    case ProgramStatus::following: return "following";
    case ProgramStatus::finished: return "finished";
    case ProgramStatus::watchdog_stop: return "stopped by its watchdog";
    case ProgramStatus::commanded_stop: return "stopped on command";
  }
  return "unknown status";
}

/// "NAME (value)".
inline std::string robot_mode_text(std::int32_t m) { return std::string(robot_mode_name(m)) + " (" + std::to_string(m) + ")"; }
inline std::string safety_mode_text(std::int32_t m) { return std::string(safety_mode_name(m)) + " (" + std::to_string(m) + ")"; }
inline std::string runtime_state_text(std::uint32_t s) {
  return std::string(runtime_state_name(s)) + " (" + std::to_string(s) + ")";
}

/// robot_status_bits (RTDE guide): bit 0 power on, 1 program running, 2 teach button pressed,
/// 3 power button pressed.
struct RobotStatusBits {
  bool power_on = false, program_running = false, teach_button = false, power_button = false;
  static RobotStatusBits decode(std::uint32_t b) {
    return {(b & 1u) != 0, (b & 2u) != 0, (b & 4u) != 0, (b & 8u) != 0};
  }
  std::uint32_t encode() const {
    return (power_on ? 1u : 0u) | (program_running ? 2u : 0u) | (teach_button ? 4u : 0u) | (power_button ? 8u : 0u);
  }
};

/// safety_status_bits (RTDE guide): bit 0 normal, 1 reduced, 2 protective stopped, 3 recovery,
/// 4 safeguard stopped, 5 system emergency stopped, 6 robot emergency stopped, 7 emergency stopped,
/// 8 violation, 9 fault, 10 stopped due to safety.
struct SafetyStatusBits {
  bool normal = false, reduced = false, protective_stopped = false, recovery = false, safeguard_stopped = false,
       system_emergency_stopped = false, robot_emergency_stopped = false, emergency_stopped = false,
       violation = false, fault = false, stopped_due_to_safety = false;
  static SafetyStatusBits decode(std::uint32_t b) {
    auto bit = [&](int i) { return (b >> i & 1u) != 0; };
    return {bit(0), bit(1), bit(2), bit(3), bit(4), bit(5), bit(6), bit(7), bit(8), bit(9), bit(10)};
  }
  std::uint32_t encode() const {
    const bool v[11] = {normal, reduced, protective_stopped, recovery, safeguard_stopped, system_emergency_stopped,
                        robot_emergency_stopped, emergency_stopped, violation, fault, stopped_due_to_safety};
    std::uint32_t b = 0;
    for (int i = 0; i < 11; ++i) b |= v[i] ? (1u << i) : 0u;
    return b;
  }
  /// The bits that stop the arm (everything but normal and reduced).
  bool stopped() const {
    return protective_stopped || recovery || safeguard_stopped || system_emergency_stopped ||
           robot_emergency_stopped || emergency_stopped || violation || fault || stopped_due_to_safety;
  }
};

/// The set bits in words, e.g. "power on, program running" ("none" when no bit is set).
inline std::string describe(const RobotStatusBits& r) {
  std::string s;
  auto add = [&](bool on, const char* w) { if (on) s += (s.empty() ? "" : ", ") + std::string(w); };
  add(r.power_on, "power on");
  add(r.program_running, "program running");
  add(r.teach_button, "teach button pressed");
  add(r.power_button, "power button pressed");
  return s.empty() ? "none" : s;
}

inline std::string describe(const SafetyStatusBits& b) {
  std::string s;
  auto add = [&](bool on, const char* w) { if (on) s += (s.empty() ? "" : ", ") + std::string(w); };
  add(b.normal, "normal");
  add(b.reduced, "reduced");
  add(b.protective_stopped, "protective stopped");
  add(b.recovery, "recovery");
  add(b.safeguard_stopped, "safeguard stopped");
  add(b.system_emergency_stopped, "system emergency stopped");
  add(b.robot_emergency_stopped, "robot emergency stopped");
  add(b.emergency_stopped, "emergency stopped");
  add(b.violation, "violation");
  add(b.fault, "fault");
  add(b.stopped_due_to_safety, "stopped due to safety");
  return s.empty() ? "none" : s;
}

/// The controller state in one line: modes by name, speed scaling, program status, status bits.
inline std::string describe(const RobotState& s) {
  char b[96];
  std::snprintf(b, sizeof b, "%.3f", s.speed_scaling);
  return "robot mode " + robot_mode_text(s.robot_mode) + ", safety mode " + safety_mode_text(s.safety_mode) +
         ", safety status " + safety_mode_text(s.safety_status) + ", runtime state " +
         runtime_state_text(s.runtime_state) + ", speed scaling " + b + ", program " +
         std::string(program_status_name(s.program_status)) + ", robot status bits [" +
         describe(RobotStatusBits::decode(s.robot_status_bits)) + "], safety status bits [" +
         describe(SafetyStatusBits::decode(s.safety_status_bits)) + "]";
}

}  // namespace toothprep::robot
