#pragma once
/// \file
/// The UR dashboard server (port 29999): a line-based text protocol — the controller greets with
/// "Connected: Universal Robots Dashboard Server", then answers each command line with one line.
/// `DashboardClient` sends commands; `preflight` checks that the arm can run a program sent over the
/// network and says, in words, what to do on the teach pendant when it cannot.
///
/// Commands used (replies as UR's dashboard server gives them):
/// | command | reply |
/// |---|---|
/// | `PolyscopeVersion` | `URSoftware 5.11.6.1000 (…)` |
/// | `is in remote control` | `true` / `false` (e-Series ≥ 5.6) |
/// | `robotmode` | `Robotmode: RUNNING` (POWER_OFF, IDLE, BOOTING, …) |
/// | `safetystatus` | `Safetystatus: NORMAL` (PROTECTIVE_STOP, ROBOT_EMERGENCY_STOP, …) |
/// | `programState` | `STOPPED <program>` / `PLAYING <program>` / `PAUSED <program>` |
/// | `power on` | `Powering on` |
/// | `brake release` | `Brake releasing` |
/// | `close safety popup` | `closing safety popup` |
/// | `unlock protective stop` | `Protective stop releasing` (or the "Cannot unlock … 5s …" refusal) |
/// | `close popup` | `closing popup` |
/// | `stop` | `Stopped` / `Failed to execute: stop` |
/// Any other reply to a command that changes the arm's state (in particular a refusal because the arm
/// is not in remote control) is reported verbatim.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/ur/net.hpp"

namespace toothprep::ur3e::dashboard {

inline constexpr const char* banner = "Connected: Universal Robots Dashboard Server";

class DashboardClient {
 public:
  /// Connects and reads the greeting. IoError if unreachable, closed, or the greeting is not the
  /// dashboard server's.
  void connect(const std::string& host, std::uint16_t port = 29999, double timeout_s = 2.0);
  /// Sends one command line, returns the reply line (without the line end). IoError on timeout/close.
  std::string command(const std::string& cmd, double timeout_s = 2.0);
  bool connected() const { return sock_.valid(); }
  void close() { sock_.close(); }
  const std::string& peer() const { return peer_; }

 private:
  std::string read_line(double timeout_s);
  net::Socket sock_;
  std::string buf_, peer_;
};

/// What the pre-flight may do by itself (each needs the operator's explicit option).
struct PreflightOptions {
  bool power_on = false;                 ///< power on and release the brakes if the arm is off
  bool unlock_protective_stop = false;   ///< close the safety pop-up and unlock a protective stop
  bool stop_running_program = false;     ///< stop a program that runs on the controller
  double settle_timeout_s = 30.0;        ///< wall clock to wait for power-on, brake release, unlock
  double poll_interval_s = 0.05;
};

enum class PreflightIssue {
  none,
  local_control,
  powered_off,
  brakes_engaged,
  booting,
  protective_stop,
  emergency_stop,
  safeguard_stop,
  safety_fault,
  reduced_mode,
  recovery_mode,
  program_running,
  not_ready,
  unexpected_reply,
};
std::string_view to_string(PreflightIssue i);

struct PreflightReport {
  bool ready = false;
  PreflightIssue issue = PreflightIssue::none;
  std::string problem;                 ///< what is wrong, in words
  std::string action;                  ///< what to do on the teach pendant (or which option does it)
  std::vector<std::string> log;        ///< every command and its reply
  std::string polyscope_version, robot_mode, safety_status, program_state;
  int remote_control = -1;             ///< 1 remote, 0 local, −1 unknown (no such command: CB-Series)
};

/// Checks, in order: remote control, safety status (unlocking a protective stop if allowed), robot
/// mode (powering on and releasing the brakes if allowed), program state (stopping it if allowed).
/// Never throws for a controller answer; IoError only when the connection fails.
PreflightReport preflight(DashboardClient& c, const PreflightOptions& o = {});

}  // namespace toothprep::ur3e::dashboard
