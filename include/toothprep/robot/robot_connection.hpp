#pragma once
/// \file
/// The abstract robot connection the executor drives: connect, upload/start the control program,
/// read the controller state once per control cycle, stream joint targets, send non-motion commands,
/// stop. Implemented in compiled code (apps/ur3e: RTDE to a UR controller or to the loopback
/// simulator); the executor logic (robot/executor.hpp) is header-only over this interface.
///
/// Units at this interface: joint positions in rad, controller time in s, TCP pose as the controller
/// reports it (m and rotation vector, rad) — the executor converts to mm itself.

#include <array>
#include <cstdint>
#include <string>

#include "toothprep/pose/robot_model.hpp"

namespace toothprep::robot {

/// UR e-Series control period (500 Hz), s.
inline constexpr double ur_control_period_s = 0.002;

/// UR enumerations used by the fault monitor (values as UR documents them).
namespace ur {
inline constexpr std::int32_t robot_mode_running = 7;
inline constexpr std::int32_t safety_normal = 1;
inline constexpr std::int32_t safety_reduced = 2;
inline constexpr std::int32_t safety_protective_stop = 3;
inline constexpr std::uint32_t runtime_stopping = 0;
inline constexpr std::uint32_t runtime_stopped = 1;
inline constexpr std::uint32_t runtime_playing = 2;
inline constexpr std::uint32_t runtime_pausing = 3;
inline constexpr std::uint32_t runtime_paused = 4;
inline constexpr std::uint32_t runtime_resuming = 5;
}  // namespace ur

/// Values of the control program's status register (see urscript.hpp).
enum class ProgramStatus : std::int32_t {
  not_running = 0,        ///< register never written (no control program)
  ready = 1,              ///< running, waiting for the first target
  following = 2,          ///< applying targets
  finished = 3,           ///< ended normally on the finish command
  watchdog_stop = 4,      ///< stopped itself (stopl) because targets stopped arriving
  commanded_stop = 5,     ///< stopped (stopl) on the stop command
};

/// Commands in the control program's command register.
enum class ControlCommand : std::int32_t { idle = 0, follow = 1, finish = 2, stop = 3 };

/// Controller state at one control cycle.
struct RobotState {
  double timestamp_s = 0;                             ///< controller time since its start, s
  pose::JointVector<double> actual_q = pose::JointVector<double>::Zero();   ///< rad
  pose::JointVector<double> target_q = pose::JointVector<double>::Zero();   ///< rad
  std::array<double, 6> actual_tcp_pose{};            ///< x, y, z (m), rotation vector (rad), base frame
  std::int32_t robot_mode = -1;
  std::int32_t safety_mode = 0;
  std::int32_t safety_status = 0;
  std::uint32_t runtime_state = 0;
  double speed_scaling = 0;                           ///< combined slider × safety scaling, 0..1
  double target_speed_fraction = 1;                   ///< the speed slider, 0..1
  std::uint32_t robot_status_bits = 0;                ///< see robot/ur_state.hpp
  std::uint32_t safety_status_bits = 0;               ///< see robot/ur_state.hpp
  std::array<double, 6> tcp_offset{};                 ///< active TCP in the flange (m, rotation vector)
  double payload_kg = 0;                              ///< active payload mass
  std::array<double, 3> payload_cog_m{};              ///< active payload centre of gravity in the flange, m
  std::int32_t ack_seq = 0;                           ///< last target sequence the program applied
  ProgramStatus program_status = ProgramStatus::not_running;
  std::int32_t command_echo = -1;                     ///< the command register as the controller holds it
};

/// Outcome of one state read.
enum class ReadStatus {
  fresh,            ///< a new state package
  timeout,          ///< nothing within the timeout
  closed,           ///< the connection is gone
  protocol_error,   ///< a malformed frame; the stream is unusable
};

struct ReadResult {
  ReadStatus status = ReadStatus::timeout;
  std::string message;   ///< for closed / protocol_error
};

/// One streamed joint target: `seq` increases by one per control cycle.
struct JointTarget {
  std::int32_t seq = 0;
  pose::JointVector<double> q = pose::JointVector<double>::Zero();   ///< rad
};

/// A connection to one robot controller. Not thread-safe; one executor drives it.
class RobotConnection {
 public:
  virtual ~RobotConnection() = default;
  /// Opens the data channel and configures it. Throws IoError (unreachable, refused, closed) or an
  /// IoError-derived protocol error whose message names a field the controller refused (NOT_FOUND,
  /// IN_USE).
  virtual void connect() = 0;
  /// Uploads and starts the control program (URScript text). Throws IoError.
  virtual void start_program(const std::string& script) = 0;
  /// Waits up to timeout_s (wall clock) for the next state package.
  virtual ReadResult read_state(RobotState& out, double timeout_s) = 0;
  /// Streams one joint target. Throws IoError if it cannot be sent.
  virtual void send_target(const JointTarget& t) = 0;
  /// Writes the command register (heartbeat, finish, stop — never a motion target). Throws IoError.
  virtual void send_command(ControlCommand c) = 0;
  /// Stops motion now on every channel still open (the stop command over the data channel and a
  /// stopl program over the script channel); never throws.
  virtual void stop(double deceleration_m_s2) noexcept = 0;
  /// Closes the connection.
  virtual void close() noexcept = 0;
  /// Human-readable peer description for reports.
  virtual std::string describe() const = 0;
};

}  // namespace toothprep::robot
