#pragma once
/// \file
/// `UrSim`: a loopback UR3e controller for tests and demos. Listens on 127.0.0.1 only — RTDE
/// (default 30004) and script text (default 30002); port 0 picks a free port (tests do this so
/// parallel runs never clash).
///
/// What it emulates:
/// - the RTDE protocol as a controller speaks it (versions 1 and 2, controller version, one output
///   recipe per connection at 500/n Hz, input recipes numbered from 1, NOT_FOUND for unknown fields,
///   IN_USE for a field another connection (or the injected fieldbus) owns, start/pause, text messages),
///   with the types UR documents for every field it knows;
/// - the 500 Hz control cycle with UR3e kinematics (pose/ur_kinematics.hpp) and joint speed limits
///   (targets beyond a joint's per-cycle limit are clamped and logged);
/// - the control program of robot/urscript.hpp, recognised by its tag line, register for register:
///   sequence/acknowledge, commands, its own watchdog, rtde_set_watchdog (action "stop"), stopl;
///   any new script aborts the running program, and a program containing stopl/stopj stops the arm.
/// stopl is modelled as an immediate stop (at dental feeds, ≤ 1.5 mm/s, a 1 m/s² ramp lasts < 1 cycle).
///
/// Clock: controller time is cycle × 2 ms. `time_scale` > 0 paces cycles at time_scale × real time;
/// `time_scale` = 0 is lock-step: while the control program runs, each cycle waits (up to
/// `lockstep_timeout_s` of wall time) for the client's reply to the last package, so a slow or loaded
/// client never misses cycles and every figure in controller time is deterministic. (A real controller
/// never waits; lock-step is a test device. The executor measures in controller time, so its figures do
/// not depend on the mode.)
///
/// Fault injection (command line or `inject`): disconnect, protective stop, freeze (stop sending
/// packages), malformed frames, added latency, IN_USE on a chosen field, plus safety-status change,
/// program pause and a joint offset (tracking error).

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/pose/ur_kinematics.hpp"
#include "ur3e/net.hpp"
#include "ur3e/rtde_protocol.hpp"

namespace toothprep::ur3e {

enum class SimFault {
  none,
  disconnect,          ///< close every RTDE connection (and refuse none afterwards)
  protective_stop,     ///< safety mode/status 3, arm halts, program paused
  freeze,              ///< stop sending data packages (the cycle and the arm go on)
  malformed,           ///< send one malformed frame instead of a package (see `malformed_kind`)
  latency,             ///< add `latency_s` of wall time before every later package
  safety_status_change,///< safety mode/status → REDUCED (2)
  program_pause,       ///< runtime state → PAUSED, arm halts
  joint_offset,        ///< actual_q = commanded + `joint_offset_rad` on joint 1 (a tracking error)
};
std::string_view to_string(SimFault f);
SimFault parse_sim_fault(std::string_view s);

/// Which malformed frame to send.
enum class MalformedKind { short_length, unknown_type, short_payload, oversize };

struct UrSimOptions {
  std::uint16_t rtde_port = 30004;     ///< 0 = any free port
  std::uint16_t script_port = 30002;   ///< 0 = any free port
  double time_scale = 1.0;             ///< > 0: pace; 0: lock-step (see file comment)
  double lockstep_timeout_s = 5.0;
  pose::JointVector<double> q_initial = (pose::JointVector<double>() << 0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0).finished();
  Isometry3<double> X_FC = Isometry3<double>::Identity();   ///< TCP offset for actual_TCP_pose, mm
  rtde::ControllerVersion version{5, 11, 6, 1000};
  int max_protocol = 2;                ///< highest RTDE protocol accepted (1 to test the client's fallback)
  std::string in_use_field;            ///< an input field a "fieldbus" owns: its setup answers IN_USE
  SimFault fault = SimFault::none;     ///< scheduled fault
  long long fault_at_cycle = -1;       ///< trigger at this cycle (controller time / 2 ms), or
  long long fault_at_target = -1;      ///< trigger when this many targets have been applied
  MalformedKind malformed_kind = MalformedKind::short_payload;
  double latency_s = 0.05;
  double joint_offset_rad = 0.01;
  bool record_trace = true;            ///< keep one TraceSample per cycle
};

/// One log entry. Cycles are controller cycles.
struct SimEvent {
  enum Kind {
    rtde_connected, rtde_disconnected, program_started, program_aborted, program_finished, script_stop,
    script_unsupported, target_received, target_applied, command_received, commanded_stop, watchdog_stop,
    rtde_watchdog_stop, fault_injected, speed_limited, text_message, setup_refused,
  };
  long long cycle = 0;
  Kind kind = text_message;
  std::int32_t value = 0;              ///< sequence (target_*) or command
  std::string detail;
};
std::string_view to_string(SimEvent::Kind k);

struct TraceSample {
  long long cycle = 0;
  pose::JointVector<double> q = pose::JointVector<double>::Zero();
  Vec3<double> p_BC = Vec3<double>::Zero();   ///< TCP position, mm
  std::int32_t applied_seq = 0;               ///< target sequence applied this cycle (0: none)
};

class UrSim {
 public:
  explicit UrSim(UrSimOptions opt = {});
  ~UrSim();
  UrSim(const UrSim&) = delete;
  UrSim& operator=(const UrSim&) = delete;

  /// Binds both ports and starts the threads. Throws IoError if a port is taken.
  void start();
  void stop();
  std::uint16_t rtde_port() const { return rtde_port_; }
  std::uint16_t script_port() const { return script_port_; }

  /// Test hook: the fault takes effect at the next cycle.
  void inject(SimFault f);
  long long cycle() const;
  /// The cycle a fault was injected at (-1: none yet).
  long long fault_cycle() const;
  /// Last cycle in which any joint moved (-1: never).
  long long last_motion_cycle() const;
  bool program_running() const;
  std::vector<SimEvent> events() const;
  std::vector<TraceSample> trace() const;
  pose::JointVector<double> actual_q() const;
  /// Blocks until the condition on the event log holds or timeout_s passes; true if it held.
  bool wait_for_event(SimEvent::Kind k, double timeout_s) const;

 private:
  struct Conn;
  void accept_rtde();
  void accept_script();
  void serve_rtde(std::shared_ptr<Conn> c);
  void serve_script(net::Socket s);
  void cycle_loop();
  void step_locked();
  void publish_locked(bool& any_sent);
  void handle_script_locked(const std::string& text);
  void trigger_fault_locked(SimFault f);
  void log_locked(SimEvent::Kind k, std::int32_t v = 0, std::string d = {});
  void handle_frame(Conn& c, const rtde::Frame& f);

  UrSimOptions opt_;
  pose::UrModel<double> model_ = pose::ur3e<double>();
  net::Socket rtde_listen_, script_listen_;
  std::uint16_t rtde_port_ = 0, script_port_ = 0;
  std::atomic<bool> running_{false};
  std::vector<std::thread> threads_;

  mutable std::mutex m_;
  mutable std::condition_variable cv_;
  std::vector<std::shared_ptr<Conn>> conns_;
  std::vector<std::thread> conn_threads_;
  long long cycle_ = 0;
  long long inputs_since_publish_ = 0;
  // registers
  std::array<std::int32_t, 48> in_int_{}, out_int_{};
  std::array<double, 48> in_double_{}, out_double_{};
  std::array<long long, 48> in_int_updated_{};
  // robot
  pose::JointVector<double> q_, q_cmd_;
  std::int32_t safety_mode_ = 1, safety_status_ = 1, robot_mode_ = 7;
  std::uint32_t runtime_state_ = 1;
  // program
  bool prog_running_ = false, prog_paused_ = false, following_ = false, armed_ = false;
  int R_ = 24, watchdog_cycles_ = 2;
  double rtde_watchdog_hz_ = 10;
  std::int32_t last_seq_ = 0;
  int stale_ = 0;
  long long targets_applied_ = 0;
  // faults
  bool freeze_ = false, latency_ = false, joint_offset_ = false, fault_fired_ = false, send_malformed_ = false,
       disconnect_ = false;
  long long fault_cycle_ = -1, last_motion_cycle_ = -1;
  std::vector<SimEvent> events_;
  std::vector<TraceSample> trace_;
};

}  // namespace toothprep::ur3e
