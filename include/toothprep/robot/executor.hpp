#pragma once
/// \file
/// The executor: streams a planned joint trajectory to a robot over a `RobotConnection`, one target per
/// control cycle, and watches every state package for faults.
///
/// Sequence of `run(path)`:
/// 1. connect (a refused field — NOT_FOUND, IN_USE — is `setup_rejected`; nothing is sent);
/// 2. read the state: robot mode RUNNING, safety mode and safety status NORMAL, no safety-stop bit;
/// 3. plan from the actual joints (`plan_trajectory`: reachability, limits, speeds, with the model the
///    executor was given — the arm's calibrated kinematics on a real UR); a failed plan is
///    `precheck_failed` and nothing moves;
/// 4. upload the control program (robot/urscript.hpp: it declares the TCP and the payload) and wait for
///    its "ready" status while sending idle heartbeats; then check that the controller holds that TCP
///    and payload (`tcp_payload_mismatch`) and that the model's flange matches the controller's
///    `actual_TCP_pose` (`kinematics_mismatch`: nominal instead of calibrated kinematics, another arm);
/// 5. stream: after each fresh state package, check it, then send the next target. The targets follow
///    the controller's speed scaling: the plan time advances by `speed_scaling` per cycle (the speed
///    slider slows the preparation instead of breaking it). While the program is paused (runtime state
///    PAUSING/PAUSED/RESUMING) or the scaling is 0, the executor holds — no targets, heartbeats only —
///    for up to `pause_timeout_s` of controller time, then continues where it was, or aborts with
///    `pause_timeout`;
/// 6. wait for the last acknowledgement, check the final tracking, send "finish".
///
/// Faults while moving (any one aborts): protective stop; any change of safety mode, safety status or
/// a safety-stop bit; runtime state leaving PLAYING other than a pause; robot mode leaving RUNNING; the
/// control program stopping itself; lost connection; malformed data; stale data — no fresh package
/// within `stale_cycles` cycles, a timestamp gap over `stale_cycles` cycles, or the controller's
/// acknowledgement lagging the sent sequence by more than `stale_cycles` (+ the cycles per target at
/// the current speed scaling); tracking error — |p(actual q) − p(target acknowledged)| of the TCP over
/// `tracking_tolerance_mm` (default 0.2 mm); the model check of step 4 on every state; a pause longer
/// than its timeout.
///
/// Abort latches the fault and calls `RobotConnection::stop` (stop command + stopl program). The latch
/// is checked in `send_motion`, the only function that sends a motion target, so after an abort no
/// motion command can ever be sent by this executor; a retract or a resume needs a new executor (an
/// explicit, separate decision) and is never automatic. `ExecutionResult::last_plan_index` names the
/// plan point to resume from (`resume`).
///
/// Timing is measured in controller time (state timestamps and cycle counts), never the wall clock,
/// so a simulator running faster or slower than real time gives the same figures. The wall clock is
/// used only to detect a silent controller (`stale_timeout_s`).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/robot/robot_connection.hpp"
#include "toothprep/robot/run_log.hpp"
#include "toothprep/robot/trajectory.hpp"
#include "toothprep/robot/ur_state.hpp"
#include "toothprep/robot/urscript.hpp"

namespace toothprep::robot {

enum class Fault {
  none,
  setup_rejected,          ///< connect/setup refused (e.g. a register IN_USE or NOT_FOUND)
  precheck_failed,         ///< robot not ready, the trajectory failed its checks, or a bad resume index
  program_not_ready,       ///< the control program did not report ready
  tcp_payload_mismatch,    ///< the controller does not hold the TCP / payload the program declared
  kinematics_mismatch,     ///< the model's TCP differs from the controller's actual_TCP_pose
  protective_stop,
  safety_status_changed,   ///< safety mode, status or a safety-stop bit differs from the start
  runtime_state_changed,
  robot_mode_changed,
  program_stopped,         ///< the control program stopped itself (its watchdog) or ended early
  pause_timeout,           ///< paused (or speed scaling 0) longer than `pause_timeout_s`
  connection_lost,
  protocol_error,          ///< malformed frame from the controller
  stale_data,
  tracking_error,
  send_failed,
};

inline std::string_view to_string(Fault f) {
  switch (f) {
    case Fault::none: return "none";
    case Fault::setup_rejected: return "setup_rejected";
    case Fault::precheck_failed: return "precheck_failed";
    case Fault::program_not_ready: return "program_not_ready";
    case Fault::tcp_payload_mismatch: return "tcp_payload_mismatch";
    case Fault::kinematics_mismatch: return "kinematics_mismatch";
    case Fault::protective_stop: return "protective_stop";
    case Fault::safety_status_changed: return "safety_status_changed";
    case Fault::runtime_state_changed: return "runtime_state_changed";
    case Fault::robot_mode_changed: return "robot_mode_changed";
    case Fault::program_stopped: return "program_stopped";
    case Fault::pause_timeout: return "pause_timeout";
    case Fault::connection_lost: return "connection_lost";
    case Fault::protocol_error: return "protocol_error";
    case Fault::stale_data: return "stale_data";
    case Fault::tracking_error: return "tracking_error";
    case Fault::send_failed: return "send_failed";
  }
  return "unknown";
}

struct ExecutorOptions {
  TrajectoryOptions trajectory{};
  /// The control program's options; the executor sets `program.X_FC` to its own TCP. Fill
  /// `payload_kg` / `payload_cog_F_mm` from the handpiece (robot/payload.hpp).
  ControlProgramOptions program{};
  double tracking_tolerance_mm = 0.2;
  /// |FK(actual q)·X_FC − actual_TCP_pose| allowed once the program has set the TCP; ≤ 0 disables.
  /// 0.05 mm separates a calibrated model (µm) from nominal kinematics (tenths of a mm to mm).
  double model_tolerance_mm = 0.05;
  bool check_tcp_payload = true;       ///< compare tcp_offset / payload / payload_cog with the program's
  double tcp_tolerance_mm = 1e-3;
  double tcp_tolerance_rad = 1e-6;
  double payload_tolerance_kg = 1e-6;
  int stale_cycles = 3;
  /// Wall-clock bound for "no fresh package": 0 means stale_cycles × cycle (6 ms, for a real
  /// controller). A loaded test machine against a lock-step simulator may raise it; controller-time
  /// staleness (gaps, lag) is checked regardless.
  double stale_timeout_s = 0;
  double connect_timeout_s = 2.0;      ///< wall clock for the first state after connecting
  int ready_timeout_cycles = 1500;     ///< packages to wait for the program's ready status
  int finish_timeout_cycles = 250;     ///< packages to wait for the final acknowledgement / finish
  double stop_deceleration_m_s2 = 1.0; ///< stopl deceleration on abort
  double pause_timeout_s = 300.0;      ///< longest hold (paused / speed scaling 0), controller time
  bool require_full_speed_scaling = false;   ///< refuse to start unless the speed scaling is 1
  ResumeOptions resume{};              ///< how `resume` leaves the measured pose and returns to the plan
  RunLogSink* run_log = nullptr;       ///< one row per state while streaming (not owned)
};

/// Where a run ended when it did not complete: before connecting / while connecting, on the robot's
/// state at the start, on the plan's checks, after the program was uploaded but before any motion,
/// or during motion.
enum class Stage { none, connect, robot_state, plan, program, motion };

inline std::string_view to_string(Stage s) {
  switch (s) {
    case Stage::none: return "none";
    case Stage::connect: return "connect";
    case Stage::robot_state: return "robot_state";
    case Stage::plan: return "plan";
    case Stage::program: return "program";
    case Stage::motion: return "motion";
  }
  return "unknown";
}

/// What happened.
struct ExecutionResult {
  Fault fault = Fault::none;
  Stage stage = Stage::none;           ///< where it stopped (none when completed)
  std::string message;                 ///< the fault's details, or a summary
  bool completed = false;              ///< every target applied and acknowledged
  PlannedTrajectory plan;              ///< the checked plan (q, p_BC) as executed
  std::int32_t first_seq = 0;          ///< sequence of the first target
  std::int32_t targets_sent = 0;
  std::int32_t last_ack = 0;           ///< last sequence the controller acknowledged
  std::int64_t last_plan_index = -1;   ///< plan point of the last acknowledged target (resume from here)
  double start_time_s = -1;            ///< controller time at which the first path target was applied
  double end_time_s = -1;              ///< controller time at which the last target was applied
  double fault_time_s = -1;            ///< controller time of the state that showed the fault (last seen)
  double max_tracking_error_mm = 0;
  double max_model_error_mm = 0;       ///< largest |FK(actual q)·X_FC − actual_TCP_pose| seen
  double hold_time_s = 0;              ///< controller time spent holding (pauses, speed scaling 0)
  int holds = 0;                       ///< number of holds
  double min_speed_scaling = 1;        ///< lowest speed scaling while streaming
  std::vector<std::string> log;        ///< one line per phase and the fault

  /// Controller cycles from the first to the last path target applied (planned: ⌈T/dt⌉ at scaling 1).
  double path_cycles(double dt = ur_control_period_s) const {
    return end_time_s >= start_time_s && start_time_s >= 0 ? std::round((end_time_s - start_time_s) / dt) : -1;
  }
};

/// True while the program is paused (or pausing / resuming).
inline bool is_paused(const RobotState& s) {
  return s.runtime_state == ur::runtime_pausing || s.runtime_state == ur::runtime_paused ||
         s.runtime_state == ur::runtime_resuming;
}

/// Faults visible in a single state, compared with the state at the start of motion.
/// `playing_required`: the program must be PLAYING (false while waiting for it to start or end);
/// `pause_allowed`: PAUSING / PAUSED / RESUMING are a hold, not a fault.
inline std::optional<std::pair<Fault, std::string>> check_state(const RobotState& s, const RobotState& base,
                                                                bool playing_required, bool pause_allowed = false) {
  const auto bits = SafetyStatusBits::decode(s.safety_status_bits);
  if (s.safety_mode == ur::safety_protective_stop || s.safety_status == ur::safety_protective_stop ||
      bits.protective_stopped)
    return std::pair{Fault::protective_stop, "protective stop (safety mode " + safety_mode_text(s.safety_mode) +
                                                 ", safety status " + safety_mode_text(s.safety_status) + ")"};
  if (s.safety_mode != base.safety_mode || s.safety_status != base.safety_status)
    return std::pair{Fault::safety_status_changed, "safety mode " + safety_mode_text(base.safety_mode) + " -> " +
                                                       safety_mode_text(s.safety_mode) + ", safety status " +
                                                       safety_mode_text(base.safety_status) + " -> " +
                                                       safety_mode_text(s.safety_status)};
  if (bits.stopped())
    return std::pair{Fault::safety_status_changed, "safety status bits report a stop: " + describe(bits)};
  if (s.robot_mode != base.robot_mode)
    return std::pair{Fault::robot_mode_changed,
                     "robot mode " + robot_mode_text(base.robot_mode) + " -> " + robot_mode_text(s.robot_mode)};
  if (playing_required && s.runtime_state != ur::runtime_playing && !(pause_allowed && is_paused(s)))
    return std::pair{Fault::runtime_state_changed, "runtime state " + runtime_state_text(ur::runtime_playing) +
                                                       " -> " + runtime_state_text(s.runtime_state)};
  if (s.program_status == ProgramStatus::watchdog_stop || s.program_status == ProgramStatus::commanded_stop)
    return std::pair{Fault::program_stopped, "the control program " + std::string(program_status_name(s.program_status)) +
                                                 " (status " + std::to_string(static_cast<int>(s.program_status)) +
                                                 ")"};
  return std::nullopt;
}

/// The controller's TCP pose (m, rotation vector) → mm.
inline Isometry3<double> tcp_pose_mm(const RobotState& s) { return from_ur_pose(s.actual_tcp_pose); }

/// Streams trajectories over one connection. Not copyable; one run at a time.
template <pose::RobotModel R>
class Executor {
 public:
  /// `X_FC`: the TCP in the flange, mm. `robot`: the arm's kinematics — on a real UR its calibrated
  /// model (pose/ur_calibration.hpp); nominal kinematics fail the model check unless it is relaxed.
  Executor(RobotConnection& conn, R robot, const Isometry3<double>& X_FC, ExecutorOptions opt = {})
      : conn_(conn), robot_(std::move(robot)), X_FC_(X_FC), opt_(opt) {
    opt_.program.X_FC = X_FC_;
  }
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// The latched fault (none until an abort).
  Fault fault() const { return fault_; }
  const R& robot() const { return robot_; }

  /// Runs the path from the arm's current configuration (see the file comment).
  ExecutionResult run(const RobotPath& path) {
    ExecutionResult res;
    if (fault_ != Fault::none) return refuse(res);
    RobotState s;
    if (!open(res, s)) return res;
    res.plan = plan_trajectory(robot_, path, X_FC_, s.actual_q, opt_.trajectory);
    if (!res.plan.ok)
      return reject(res, Fault::precheck_failed, "trajectory check failed: " + res.plan.problem, Stage::plan);
    log_plan(res);
    stream(res, s);
    return res;
  }

  /// Retracts the TCP from where it is along its measured bur axis (+z of the TCP: out of the
  /// material, the way the bur came in) by `distance_mm` at `speed_mm_s` — only when asked: a separate
  /// run on a fresh executor, never after an abort of this one.
  ExecutionResult retract(double distance_mm, double speed_mm_s) {
    ExecutionResult res;
    if (fault_ != Fault::none) return refuse(res);
    if (!(distance_mm > 0) || !(speed_mm_s > 0))
      return reject_unconnected(res, "retract distance and speed must be > 0");
    RobotState s;
    if (!open(res, s)) return res;
    const Isometry3<double> X_BC = forward(robot_, s.actual_q) * X_FC_;
    res.plan = plan_trajectory(robot_, axis_retract_path(X_BC, distance_mm, speed_mm_s), X_FC_, s.actual_q,
                               opt_.trajectory);
    if (!res.plan.ok)
      return reject(res, Fault::precheck_failed, "retract check failed: " + res.plan.problem, Stage::plan);
    const Vec3<double> a = X_BC.linear().col(2);
    res.log.push_back("retract " + std::to_string(distance_mm) + " mm along the measured bur axis (" +
                      std::to_string(a.x()) + ", " + std::to_string(a.y()) + ", " + std::to_string(a.z()) + ")");
    stream(res, s);
    return res;
  }

  /// Resumes `path` at plan index K after a stop: from the measured pose, a retract along the measured
  /// bur axis to the clearance height, a transfer above plan point K, an approach along K's bur axis,
  /// then the rest of the path (`resume_path`). A K that is not in the path is `precheck_failed`
  /// before anything is connected or sent.
  ExecutionResult resume(const RobotPath& path, std::int64_t K) {
    ExecutionResult res;
    if (fault_ != Fault::none) return refuse(res);
    bool found = false;
    std::int64_t hi = -1;
    for (std::size_t i = 0; i < path.X_BC.size(); ++i) {
      found = found || path.index_of(i) == K;
      hi = std::max(hi, path.index_of(i));
    }
    if (!found)
      return reject_unconnected(res, "resume index " + std::to_string(K) + " is beyond the path (plan points up to " +
                                         std::to_string(hi) + ")");
    RobotState s;
    if (!open(res, s)) return res;
    const Isometry3<double> X_BC = forward(robot_, s.actual_q) * X_FC_;
    RobotPath rp;
    try {
      rp = resume_path(X_BC, path, K, opt_.resume);
    } catch (const std::exception& e) {
      return reject(res, Fault::precheck_failed, e.what(), Stage::plan);
    }
    res.plan = plan_trajectory(robot_, rp, X_FC_, s.actual_q, opt_.trajectory);
    if (!res.plan.ok)
      return reject(res, Fault::precheck_failed, "resume check failed: " + res.plan.problem, Stage::plan);
    res.log.push_back("resume at plan point " + std::to_string(K) + ": retract along the measured bur axis, transfer, "
                      "approach along the plan's axis");
    log_plan(res);
    stream(res, s);
    return res;
  }

 private:
  double stale_timeout() const {
    return opt_.stale_timeout_s > 0 ? opt_.stale_timeout_s : opt_.stale_cycles * opt_.trajectory.cycle_s;
  }

  void log_plan(ExecutionResult& res) {
    res.log.push_back("plan: " + std::to_string(res.plan.q.size()) + " cycles (" +
                      std::to_string(res.plan.approach_samples) + " approach), path " +
                      std::to_string(res.plan.path_time_s) + " s, model " + std::string(model_name(robot_)));
  }

  ExecutionResult& refuse(ExecutionResult& res) {
    res.fault = fault_;
    res.message = "refused: this executor aborted earlier (" + std::string(to_string(fault_)) +
                  "); no further motion is sent";
    return res;
  }

  ExecutionResult& reject_unconnected(ExecutionResult& res, std::string msg) {
    res.fault = Fault::precheck_failed;
    res.stage = Stage::plan;
    res.message = std::move(msg);
    res.log.push_back("precheck_failed: " + res.message);
    return res;
  }

  ExecutionResult& reject(ExecutionResult& res, Fault f, std::string msg, Stage stage) {
    // Before any motion: report, close, nothing latched beyond this run's result (nothing moved).
    res.fault = f;
    res.stage = stage;
    res.message = std::move(msg);
    res.log.push_back(std::string(to_string(f)) + ": " + res.message);
    conn_.close();
    return res;
  }

  bool open(ExecutionResult& res, RobotState& s) {
    try {
      conn_.connect();
    } catch (const std::exception& e) {
      reject(res, Fault::setup_rejected, std::string("connect/setup to ") + conn_.describe() + ": " + e.what(),
             Stage::connect);
      return false;
    }
    res.log.push_back("connected: " + conn_.describe());
    const ReadResult r = conn_.read_state(s, opt_.connect_timeout_s);
    if (r.status != ReadStatus::fresh) {
      reject(res, r.status == ReadStatus::protocol_error ? Fault::protocol_error : Fault::connection_lost,
             "no state after connecting: " + r.message, Stage::connect);
      return false;
    }
    std::string why;
    const auto bits = SafetyStatusBits::decode(s.safety_status_bits);
    if (s.robot_mode != ur::robot_mode_running)
      why = "robot mode is " + robot_mode_text(s.robot_mode) + ", not RUNNING (7)";
    else if (s.safety_mode != ur::safety_normal || s.safety_status != ur::safety_normal)
      why = "safety mode " + safety_mode_text(s.safety_mode) + ", safety status " + safety_mode_text(s.safety_status) +
            ", not NORMAL (1)";
    else if (bits.stopped())
      why = "safety status bits report a stop: " + describe(bits);
    else if (is_paused(s))
      why = "a program is " + runtime_state_text(s.runtime_state) + " on the controller";
    else if (opt_.require_full_speed_scaling && std::abs(s.speed_scaling - 1.0) > 1e-6)
      why = "speed scaling is " + std::to_string(s.speed_scaling) + ", not 1";
    if (!why.empty()) {
      reject(res, Fault::precheck_failed, "robot not ready: " + why, Stage::robot_state);
      return false;
    }
    res.log.push_back("state: " + describe(s));
    return true;
  }

  /// Latches the fault and stops the robot. After this, `send_motion` refuses.
  void abort(ExecutionResult& res, Fault f, std::string msg, double t) {
    fault_ = f;
    res.fault = f;
    res.stage = res.targets_sent > 0 ? Stage::motion : Stage::program;
    res.message = std::move(msg);
    if (res.last_plan_index >= 0)
      res.message += "; last plan point acknowledged: " + std::to_string(res.last_plan_index);
    res.fault_time_s = t;
    res.log.push_back("ABORT " + std::string(to_string(f)) + " at controller t = " + std::to_string(t) +
                      " s: " + res.message);
    conn_.stop(opt_.stop_deceleration_m_s2);
  }

  /// The single place that sends motion. Refuses once a fault is latched.
  bool send_motion(ExecutionResult& res, const JointTarget& t) {
    if (fault_ != Fault::none) return false;
    try {
      conn_.send_target(t);
    } catch (const std::exception& e) {
      abort(res, Fault::send_failed, std::string("sending target failed: ") + e.what(), res.fault_time_s);
      return false;
    }
    return true;
  }

  bool send_heartbeat(ExecutionResult& res, ControlCommand c, double t) {
    try {
      conn_.send_command(c);
      return true;
    } catch (const std::exception& e) {
      abort(res, Fault::connection_lost, std::string("sending command failed: ") + e.what(), t);
      return false;
    }
  }

  /// Next fresh state (timestamp advanced), with the staleness rules. False after an abort.
  bool next_state(ExecutionResult& res, RobotState& s, double& last_t, bool check_gap = true) {
    int repeats = 0;
    while (true) {
      const ReadResult r = conn_.read_state(s, stale_timeout());
      switch (r.status) {
        case ReadStatus::fresh: break;
        case ReadStatus::timeout:
          abort(res, Fault::stale_data,
                "no state package within " + std::to_string(stale_timeout()) + " s (" +
                    std::to_string(opt_.stale_cycles) + " cycles)",
                last_t);
          return false;
        case ReadStatus::closed:
          abort(res, Fault::connection_lost, "connection lost: " + r.message, last_t);
          return false;
        case ReadStatus::protocol_error:
          abort(res, Fault::protocol_error, "malformed data from the controller: " + r.message, last_t);
          return false;
      }
      if (s.timestamp_s <= last_t) {
        if (++repeats >= opt_.stale_cycles) {
          abort(res, Fault::stale_data, "controller timestamp not advancing for " + std::to_string(repeats) +
                                            " packages", last_t);
          return false;
        }
        continue;
      }
      const double gap = (s.timestamp_s - last_t) / opt_.trajectory.cycle_s;
      if (check_gap && last_t >= 0 && gap > opt_.stale_cycles + 0.5) {
        abort(res, Fault::stale_data, "state packages missing: gap of " + std::to_string(gap) + " cycles",
              s.timestamp_s);
        return false;
      }
      last_t = s.timestamp_s;
      return true;
    }
  }

  /// |FK(actual q)·X_FC − actual_TCP_pose|, mm.
  double model_error(const RobotState& s) const {
    return ((forward(robot_, s.actual_q) * X_FC_).translation() - tcp_pose_mm(s).translation()).norm();
  }

  /// The TCP and payload the program declared, as the controller holds them; empty if they agree.
  std::string tcp_payload_problem(const RobotState& s) const {
    const Isometry3<double> X = from_ur_pose(s.tcp_offset);
    const double dp = (X.translation() - X_FC_.translation()).norm();
    const double dr = Eigen::AngleAxisd(X.linear().transpose() * X_FC_.linear()).angle();
    char b[400];
    if (!(dp <= opt_.tcp_tolerance_mm) || !(dr <= opt_.tcp_tolerance_rad)) {
      std::snprintf(b, sizeof b,
                    "the controller's TCP offset differs from the handpiece's by %.4f mm and %.6f rad: set_tcp was "
                    "not applied (another program or the pendant's TCP setting)",
                    dp, dr);
      return b;
    }
    const Vec3<double> cog(s.payload_cog_m[0] * 1000, s.payload_cog_m[1] * 1000, s.payload_cog_m[2] * 1000);
    if (!(std::abs(s.payload_kg - opt_.program.payload_kg) <= opt_.payload_tolerance_kg) ||
        !((cog - opt_.program.payload_cog_F_mm).norm() <= opt_.tcp_tolerance_mm)) {
      std::snprintf(b, sizeof b,
                    "the controller's payload is %.4f kg at (%.2f, %.2f, %.2f) mm, the program declared %.4f kg at "
                    "(%.2f, %.2f, %.2f) mm: set_payload was not applied",
                    s.payload_kg, cog.x(), cog.y(), cog.z(), opt_.program.payload_kg, opt_.program.payload_cog_F_mm.x(),
                    opt_.program.payload_cog_F_mm.y(), opt_.program.payload_cog_F_mm.z());
      return b;
    }
    return {};
  }

  struct Sent {
    JointVec q = JointVec::Zero();
    double tau = 0;
  };

  void stream(ExecutionResult& res, RobotState s) {
    const auto& plan = res.plan;
    const RobotState base = s;
    double last_t = s.timestamp_s;
    // Heartbeat first, and wait until the controller holds it: a command left in the register by an
    // earlier session (finish, stop) must not reach the new program.
    if (!send_heartbeat(res, ControlCommand::idle, last_t)) return;
    for (int k = 0; s.command_echo != static_cast<std::int32_t>(ControlCommand::idle); ++k) {
      if (k > opt_.ready_timeout_cycles)
        return abort(res, Fault::program_not_ready, "the controller never showed the idle command", s.timestamp_s);
      if (!next_state(res, s, last_t, false)) return;
      if (auto f = check_state(s, base, false)) return abort(res, f->first, f->second, s.timestamp_s);
      if (!send_heartbeat(res, ControlCommand::idle, s.timestamp_s)) return;
    }
    try {
      conn_.start_program(control_program(opt_.program));
    } catch (const std::exception& e) {
      abort(res, Fault::connection_lost, std::string("uploading the control program failed: ") + e.what(), last_t);
      return;
    }
    res.log.push_back("control program uploaded (TCP and payload declared)");
    int waited = 0;
    while (true) {
      if (!next_state(res, s, last_t, false)) return;
      if (auto f = check_state(s, base, false)) return abort(res, f->first, f->second, s.timestamp_s);
      if (s.program_status == ProgramStatus::ready && s.runtime_state == ur::runtime_playing) break;
      if (++waited > opt_.ready_timeout_cycles)
        return abort(res, Fault::program_not_ready,
                     "the control program did not report ready within " + std::to_string(opt_.ready_timeout_cycles) +
                         " cycles (runtime state " + runtime_state_text(s.runtime_state) +
                         "; in Local control the controller drops programs sent over the network)",
                     s.timestamp_s);
      if (!send_heartbeat(res, ControlCommand::idle, s.timestamp_s)) return;
    }
    res.log.push_back("program ready at controller t = " + std::to_string(s.timestamp_s) + " s");
    if (opt_.check_tcp_payload) {
      if (auto p = tcp_payload_problem(s); !p.empty()) return abort(res, Fault::tcp_payload_mismatch, p, s.timestamp_s);
    }
    if (opt_.model_tolerance_mm > 0) {
      const double e = model_error(s);
      res.max_model_error_mm = e;
      if (!(e <= opt_.model_tolerance_mm))
        return abort(res, Fault::kinematics_mismatch, model_mismatch_text(e), s.timestamp_s);
    }
    const std::int32_t seq0 = s.ack_seq;
    res.first_seq = seq0 + 1;
    const auto N = static_cast<std::int32_t>(plan.q.size());
    const double tau_end = static_cast<double>(N - 1);
    const Vec3<double> p_start = (forward(robot_, base.actual_q) * X_FC_).translation();
    constexpr std::size_t ring_size = 4096;
    std::vector<Sent> ring(ring_size);
    std::int32_t sent = seq0;
    double tau = 0;
    bool done_sending = N == 0;
    bool holding = false;
    double hold_start = -1;
    int settle = 0;
    while (true) {
      const bool paused = is_paused(s);
      const double scale = std::clamp(s.speed_scaling, 0.0, 1.0);
      if (!done_sending && !paused) {
        const JointTarget t{sent + 1, interpolate(plan, tau)};
        if (!send_motion(res, t)) return;
        ++sent;
        ring[static_cast<std::size_t>(sent) % ring_size] = Sent{t.q, tau};
        res.targets_sent = sent - seq0;
        if (tau >= tau_end) done_sending = true;
        else tau = std::min(tau_end, tau + scale);
      } else {
        if (!send_heartbeat(res, ControlCommand::follow, s.timestamp_s)) return;
      }
      if (!next_state(res, s, last_t)) return;
      if (auto f = check_state(s, base, true, true)) return abort(res, f->first, f->second, s.timestamp_s);
      res.min_speed_scaling = std::min(res.min_speed_scaling, s.speed_scaling);
      // Holds: a paused program or a speed scaling of 0, bounded in controller time.
      const bool hold_now = is_paused(s) || !(s.speed_scaling > 1e-6);
      if (hold_now) {
        if (!holding) {
          holding = true;
          hold_start = s.timestamp_s;
          ++res.holds;
          res.log.push_back("hold at controller t = " + std::to_string(s.timestamp_s) + " s: runtime state " +
                            runtime_state_text(s.runtime_state) + ", speed scaling " + std::to_string(s.speed_scaling));
        }
        if (s.timestamp_s - hold_start > opt_.pause_timeout_s)
          return abort(res, Fault::pause_timeout,
                       "paused for " + std::to_string(s.timestamp_s - hold_start) + " s, longer than the " +
                           std::to_string(opt_.pause_timeout_s) + " s pause timeout (runtime state " +
                           runtime_state_text(s.runtime_state) + ")",
                       s.timestamp_s);
      } else if (holding) {
        holding = false;
        res.hold_time_s += s.timestamp_s - hold_start;
        res.log.push_back("continue at controller t = " + std::to_string(s.timestamp_s) + " s after " +
                          std::to_string(s.timestamp_s - hold_start) + " s");
      }
      const std::int32_t ack = s.ack_seq;
      if (ack < seq0 || ack > sent)
        return abort(res, Fault::protocol_error, "acknowledged sequence " + std::to_string(ack) +
                                                     " outside the sent range", s.timestamp_s);
      if (sent - ack > static_cast<std::int32_t>(ring_size) - 8)
        return abort(res, Fault::stale_data, "controller lags by " + std::to_string(sent - ack) + " targets",
                     s.timestamp_s);
      const double cycles_per_target = 1.0 / std::max(s.speed_scaling, 1e-3);
      if (!hold_now && sent - ack > opt_.stale_cycles + static_cast<int>(std::ceil(cycles_per_target)))
        return abort(res, Fault::stale_data, "controller lags: applied sequence " + std::to_string(ack) +
                                                 ", sent " + std::to_string(sent),
                     s.timestamp_s);
      const Sent* a = ack > seq0 ? &ring[static_cast<std::size_t>(ack) % ring_size] : nullptr;
      const Isometry3<double> X_cmd = a ? Isometry3<double>(forward(robot_, a->q) * X_FC_)
                                        : Isometry3<double>(forward(robot_, base.actual_q) * X_FC_);
      const Vec3<double> p_cmd = a ? X_cmd.translation() : p_start;
      const Isometry3<double> X_act = forward(robot_, s.actual_q) * X_FC_;
      const double err = (X_act.translation() - p_cmd).norm();
      res.max_tracking_error_mm = std::max(res.max_tracking_error_mm, err);
      const std::int64_t idx = a ? plan.plan_index[static_cast<std::size_t>(std::floor(a->tau))] : -1;
      if (idx >= 0) res.last_plan_index = idx;
      if (!(err <= opt_.tracking_tolerance_mm))
        return abort(res, Fault::tracking_error, "tracking error " + std::to_string(err) + " mm over " +
                                                     std::to_string(opt_.tracking_tolerance_mm) + " mm at sequence " +
                                                     std::to_string(ack),
                     s.timestamp_s);
      if (opt_.model_tolerance_mm > 0) {
        const double e = (X_act.translation() - tcp_pose_mm(s).translation()).norm();
        res.max_model_error_mm = std::max(res.max_model_error_mm, e);
        if (!(e <= opt_.model_tolerance_mm))
          return abort(res, Fault::kinematics_mismatch, model_mismatch_text(e), s.timestamp_s);
      }
      if (a && res.start_time_s < 0 && a->tau >= static_cast<double>(plan.approach_samples))
        res.start_time_s = s.timestamp_s;
      res.last_ack = ack;
      if (opt_.run_log) {
        RunLogRow row;
        row.t_s = s.timestamp_s;
        row.phase = hold_now ? "hold" : (done_sending && ack == sent ? "settle"
                                         : (a && a->tau < static_cast<double>(plan.approach_samples) ? "approach"
                                                                                                       : "path"));
        row.plan_index = idx;
        row.seq = sent;
        row.ack = ack;
        row.q_target = a ? a->q : base.actual_q;
        row.q_actual = s.actual_q;
        row.X_target = X_cmd;
        row.X_actual = tcp_pose_mm(s);
        row.speed_scaling = s.speed_scaling;
        row.robot_mode = s.robot_mode;
        row.safety_mode = s.safety_mode;
        row.safety_status = s.safety_status;
        row.runtime_state = s.runtime_state;
        row.program_status = static_cast<std::int32_t>(s.program_status);
        opt_.run_log->row(row);
      }
      if (done_sending && ack == sent) {
        res.end_time_s = s.timestamp_s;
        break;
      }
      if (done_sending && !hold_now && ++settle > opt_.finish_timeout_cycles)
        return abort(res, Fault::stale_data, "the last target was never acknowledged", s.timestamp_s);
    }
    // Finish: the program leaves its loop; PLAYING -> STOPPED is expected now.
    if (!send_heartbeat(res, ControlCommand::finish, s.timestamp_s)) return;
    for (int k = 0; k < opt_.finish_timeout_cycles; ++k) {
      const ReadResult r = conn_.read_state(s, std::max(stale_timeout(), 0.1));
      if (r.status != ReadStatus::fresh) break;
      if (auto f = check_state(s, base, false)) return abort(res, f->first, f->second, s.timestamp_s);
      if (s.program_status == ProgramStatus::finished) break;
      if (!send_heartbeat(res, ControlCommand::finish, s.timestamp_s)) return;
    }
    res.completed = true;
    res.message = "completed: " + std::to_string(res.targets_sent) + " targets, path " +
                  std::to_string(res.path_cycles(opt_.trajectory.cycle_s)) + " cycles, max tracking error " +
                  std::to_string(res.max_tracking_error_mm) + " mm, max model error " +
                  std::to_string(res.max_model_error_mm) + " mm";
    if (res.holds > 0)
      res.message += ", " + std::to_string(res.holds) + " hold(s) totalling " + std::to_string(res.hold_time_s) + " s";
    res.log.push_back(res.message);
    conn_.close();
  }

  std::string model_mismatch_text(double e) const {
    return "the TCP from " + std::string(model_name(robot_)) + " kinematics differs from the controller's actual_TCP_pose by " +
           std::to_string(e) + " mm (tolerance " + std::to_string(opt_.model_tolerance_mm) +
           " mm): the model is not this arm's calibrated kinematics";
  }

  RobotConnection& conn_;
  R robot_;
  Isometry3<double> X_FC_;
  ExecutorOptions opt_;
  Fault fault_ = Fault::none;
};

}  // namespace toothprep::robot
