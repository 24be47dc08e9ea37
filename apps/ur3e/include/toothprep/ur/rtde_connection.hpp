#pragma once
/// \file
/// `RobotConnection` over RTDE (port 30004) and the script port (30002): the backend the reference
/// executable uses for a real UR arm and the tests use against the loopback simulator.

#include <cstdint>
#include <memory>
#include <string>

#include "toothprep/robot/robot_connection.hpp"
#include "toothprep/ur/rtde_client.hpp"

namespace toothprep::ur3e {

struct RtdeConnectionOptions {
  std::string host = "127.0.0.1";
  std::uint16_t rtde_port = 30004;
  std::uint16_t script_port = 30002;
  double frequency_hz = 500;        ///< output recipe rate (the executor expects one package per cycle)
  int register_offset = 24;         ///< must match ControlProgramOptions::register_offset
  double connect_timeout_s = 2.0;
  bool allow_remote = false;        ///< false: refuse anything but a loopback address (tests, simulator)
};

/// The output recipe the executor reads (in this order): timestamp, actual_q, target_q, actual_TCP_pose,
/// robot_mode, safety_mode, safety_status, runtime_state, speed_scaling, the program's acknowledge and
/// status registers, the command register read back, target_speed_fraction, robot_status_bits,
/// safety_status_bits, tcp_offset, payload, payload_cog.
std::vector<std::string> state_fields(int register_offset);

class RtdeConnection final : public robot::RobotConnection {
 public:
  explicit RtdeConnection(RtdeConnectionOptions opt);
  void connect() override;
  void start_program(const std::string& script) override;
  robot::ReadResult read_state(robot::RobotState& out, double timeout_s) override;
  void send_target(const robot::JointTarget& t) override;
  void send_command(robot::ControlCommand c) override;
  void stop(double deceleration_m_s2) noexcept override;
  void close() noexcept override;
  std::string describe() const override;

  /// Sends URScript text on the script port (connect, send, close).
  void send_script(const std::string& text);
  const rtde::ControllerVersion& controller_version() const { return version_; }
  int protocol() const { return client_.protocol(); }

 private:
  RtdeConnectionOptions opt_;
  rtde::RtdeClient client_;
  rtde::Recipe target_recipe_, command_recipe_;
  rtde::ControllerVersion version_;
  bool broken_ = false;
};

}  // namespace toothprep::ur3e
