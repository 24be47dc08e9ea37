#pragma once
/// \file
/// `UrSim`: a loopback UR controller (UR3e by default; UR5e, UR10e or any DH arm) for tests and demos.
/// Listens on 127.0.0.1 only — RTDE (default 30004), script text (30002), the primary client
/// interface (30001) and the dashboard server (29999); port 0 picks a free port (tests do this so
/// parallel runs never clash).
///
/// What it emulates:
/// - the RTDE protocol as a controller speaks it (versions 1 and 2, controller version, one output
///   recipe per connection at 500/n Hz, input recipes numbered from 1, NOT_FOUND for unknown fields,
///   IN_USE for a field another connection (or the injected fieldbus) owns, start/pause, text messages),
///   with the type UR documents for every output field of the RTDE guide (`known_output_fields`);
///   robot_status_bits and safety_status_bits are set from its state;
/// - an arm with a factory calibration: its kinematics are the calibrated DH table it serves on the
///   primary interface (default `pose::example_calibration`, non-nominal by tenths of a millimetre and
///   milliradians); `actual_TCP_pose` is computed from that table and the active TCP;
/// - the 500 Hz control cycle with the arm's joint speed limits (excess steps clamped and logged);
/// - the control program of robot/urscript.hpp, recognised by its tag line, register for register:
///   set_tcp / set_payload (reported as tcp_offset, payload, payload_cog), sequence/acknowledge,
///   commands, its own watchdog, rtde_set_watchdog (action "stop"), stopl; any new script aborts the
///   running program, and a program containing stopl/stopj stops the arm. In Local control every
///   script is dropped, as a real e-Series controller does;
/// - the speed slider: at speed scaling s the program's servo clock runs at s, so a servoj of one
///   period completes every 1/s cycles (the program then takes the newest target); pauses (runtime
///   state PAUSED, the arm halts) and their resume;
/// - the dashboard server: remote/local control, robot mode with power on and brake release,
///   safety status with the protective-stop unlock (refused earlier than `unlock_delay_s` after the
///   stop, as UR does), popups, program state, play/pause/stop.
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
/// packages), malformed frames, added latency, IN_USE on a chosen field, safety-status change, program
/// pause (with an optional resume), a speed-slider change, a joint offset (tracking error), and a
/// kinematics message whose checksum is not the arm's (`corrupt_checksum`).

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/pose/dh_model.hpp"
#include "toothprep/pose/ur_calibration.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/ur/net.hpp"
#include "toothprep/ur/rtde_protocol.hpp"

namespace toothprep::ur3e {

enum class SimFault {
  none,
  disconnect,          ///< close every RTDE connection (and refuse none afterwards)
  protective_stop,     ///< safety mode/status 3, arm halts, program paused
  freeze,              ///< stop sending data packages (the cycle and the arm go on)
  malformed,           ///< send one malformed frame instead of a package (see `malformed_kind`)
  latency,             ///< add `latency_s` of wall time before every later package
  safety_status_change,///< safety mode/status → REDUCED (2)
  program_pause,       ///< runtime state → PAUSED, arm halts; resumes after `resume_after_cycles` (if ≥ 0)
  joint_offset,        ///< actual_q = commanded + `joint_offset_rad` on joint 1 (a tracking error)
  speed_slider,        ///< speed scaling → `fault_speed_scaling`
};
std::string_view to_string(SimFault f);
SimFault parse_sim_fault(std::string_view s);

/// Which malformed frame to send.
enum class MalformedKind { short_length, unknown_type, short_payload, oversize };

struct UrSimOptions {
  std::uint16_t rtde_port = 30004;      ///< 0 = any free port
  std::uint16_t script_port = 30002;    ///< 0 = any free port
  std::uint16_t primary_port = 30001;   ///< 0 = any free port
  std::uint16_t dashboard_port = 29999; ///< 0 = any free port
  double time_scale = 1.0;              ///< > 0: pace; 0: lock-step (see file comment)
  double lockstep_timeout_s = 5.0;
  pose::JointVector<double> q_initial = (pose::JointVector<double>() << 0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0).finished();
  Isometry3<double> X_FC = Isometry3<double>::Identity();   ///< the controller's TCP until a program sets one, mm
  pose::UrModel<double> nominal = pose::ur3e<double>();      ///< the arm type (nominal table, joint limits)
  /// The arm's factory calibration (served on the primary interface, used for actual_TCP_pose);
  /// nullopt = `pose::example_calibration(nominal)`. `pose::nominal_calibration` serves the nominal table.
  std::optional<pose::UrCalibration> calibration;
  /// A non-UR arm: this DH table is the truth (its limits too); the primary interface serves it.
  std::optional<pose::DhModel<double>> arm;
  bool corrupt_checksum = false;        ///< serve a checksum that is not the arm's (joint 3 altered)
  rtde::ControllerVersion version{5, 11, 6, 1000};
  int max_protocol = 2;                 ///< highest RTDE protocol accepted (1 to test the client's fallback)
  std::string in_use_field;             ///< an input field a "fieldbus" owns: its setup answers IN_USE
  SimFault fault = SimFault::none;      ///< scheduled fault
  long long fault_at_cycle = -1;        ///< trigger at this cycle (controller time / 2 ms), or
  long long fault_at_target = -1;       ///< trigger when this many targets have been applied
  MalformedKind malformed_kind = MalformedKind::short_payload;
  double latency_s = 0.05;
  double joint_offset_rad = 0.01;
  double fault_speed_scaling = 0.5;     ///< speed_slider: the new speed scaling
  long long resume_after_cycles = -1;   ///< program_pause: resume after this many cycles (−1: stays paused)
  // Dashboard / controller state.
  bool remote_control = true;           ///< false: Local control (scripts dropped, dashboard refuses)
  std::int32_t robot_mode = 7;          ///< initial robot mode: 3 POWER_OFF, 5 IDLE, 7 RUNNING
  std::int32_t safety = 1;              ///< initial safety mode and status (3 protective stop, 7 e-stop, …)
  std::string program_state = "STOPPED"; ///< what `programState` says while no control program runs
  double power_on_delay_s = 0.2;        ///< POWER_OFF → IDLE after `power on` (controller time)
  double brake_release_delay_s = 0.2;   ///< IDLE → RUNNING after `brake release`
  double unlock_delay_s = 5.0;          ///< `unlock protective stop` refused earlier than this after the stop
  bool record_trace = true;             ///< keep one TraceSample per cycle
};

/// One log entry. Cycles are controller cycles.
struct SimEvent {
  enum Kind {
    rtde_connected, rtde_disconnected, program_started, program_aborted, program_finished, script_stop,
    script_unsupported, target_received, target_applied, command_received, commanded_stop, watchdog_stop,
    rtde_watchdog_stop, fault_injected, speed_limited, text_message, setup_refused, script_refused_local,
    primary_connected, dashboard_command, program_paused, program_resumed, powered_on, brakes_released,
    protective_stop_unlocked,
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
  Vec3<double> p_BC = Vec3<double>::Zero();   ///< TCP position (calibrated kinematics, active TCP), mm
  Vec3<double> z_BC = Vec3<double>::UnitZ();  ///< TCP z axis (the bur axis)
  std::int32_t applied_seq = 0;               ///< target sequence applied this cycle (0: none)
  double speed_scaling = 1;
  std::uint32_t runtime_state = 0;
};

/// Every named output field the simulator serves (the RTDE guide's table and URCL's additions; the
/// register families output/input_{int,double}_register_0..47 and _bit_register_64..127 come on top).
std::vector<std::string> known_output_fields();

class UrSim {
 public:
  explicit UrSim(UrSimOptions opt = {});
  ~UrSim();
  UrSim(const UrSim&) = delete;
  UrSim& operator=(const UrSim&) = delete;

  /// Binds the ports and starts the threads. Throws IoError if a port is taken.
  void start();
  void stop();
  std::uint16_t rtde_port() const { return rtde_port_; }
  std::uint16_t script_port() const { return script_port_; }
  std::uint16_t primary_port() const { return primary_port_; }
  std::uint16_t dashboard_port() const { return dashboard_port_; }

  /// Test hook: the fault takes effect at the next cycle.
  void inject(SimFault f);
  /// Test hook: the speed slider (0..1).
  void set_speed_scaling(double s);
  long long cycle() const;
  /// The cycle a fault was injected at (-1: none yet).
  long long fault_cycle() const;
  /// Last cycle in which any joint moved (-1: never).
  long long last_motion_cycle() const;
  bool program_running() const;
  std::vector<SimEvent> events() const;
  std::vector<TraceSample> trace() const;
  pose::JointVector<double> actual_q() const;
  /// The arm's true kinematics (the calibrated table).
  const pose::DhModel<double>& true_model() const { return model_; }
  /// The calibration served on the primary interface (with the corrupted checksum if so configured).
  pose::UrCalibration served_calibration() const;
  /// The active TCP (mm) and payload (kg, flange frame mm).
  Isometry3<double> tcp() const;
  double payload_kg() const;
  Vec3<double> payload_cog_mm() const;
  std::int32_t safety_status() const;
  std::int32_t robot_mode() const;
  /// Blocks until the condition on the event log holds or timeout_s passes; true if it held.
  bool wait_for_event(SimEvent::Kind k, double timeout_s) const;

 private:
  struct Conn;
  void accept_rtde();
  void accept_script();
  void accept_primary();
  void accept_dashboard();
  void serve_rtde(std::shared_ptr<Conn> c);
  void serve_script(net::Socket s);
  void serve_primary(std::shared_ptr<net::Socket> s);
  void serve_dashboard(std::shared_ptr<net::Socket> s);
  std::string dashboard_reply_locked(const std::string& cmd, bool& quit);
  void cycle_loop();
  void step_locked();
  void publish_locked(bool& any_sent);
  void handle_script_locked(const std::string& text);
  void trigger_fault_locked(SimFault f);
  void log_locked(SimEvent::Kind k, std::int32_t v = 0, std::string d = {});
  void handle_frame(Conn& c, const rtde::Frame& f);
  void spawn(std::thread t);

  UrSimOptions opt_;
  pose::DhModel<double> model_;
  pose::UrCalibration served_;
  net::Socket rtde_listen_, script_listen_, primary_listen_, dashboard_listen_;
  std::uint16_t rtde_port_ = 0, script_port_ = 0, primary_port_ = 0, dashboard_port_ = 0;
  std::atomic<bool> running_{false};
  std::vector<std::thread> threads_;

  mutable std::mutex m_;
  mutable std::condition_variable cv_;
  std::vector<std::shared_ptr<Conn>> conns_;
  std::vector<std::shared_ptr<net::Socket>> side_socks_;   // primary and dashboard peers (shut down on stop)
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
  double speed_scaling_ = 1.0, servo_acc_ = 0;
  long long last_apply_cycle_ = 0;
  Isometry3<double> tcp_ = Isometry3<double>::Identity();
  double payload_kg_ = 0;
  Vec3<double> payload_cog_mm_ = Vec3<double>::Zero();
  std::int32_t mode_target_ = 7;
  long long mode_change_cycle_ = -1, protective_stop_cycle_ = -1, pause_cycle_ = -1;
  bool remote_ = true;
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
