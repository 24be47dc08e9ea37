#pragma once
/// \file
/// The executor: streams a planned joint trajectory to a robot over a `RobotConnection`, one target per
/// control cycle, and watches every state package for faults.
///
/// Sequence of `run(path)`:
/// 1. connect (a refused field — NOT_FOUND, IN_USE — is `setup_rejected`; nothing is sent);
/// 2. read the state: robot mode RUNNING, safety mode and safety status NORMAL, speed scaling 1;
/// 3. plan from the actual joints (`plan_trajectory`: reachability, limits, speeds); a failed plan is
///    `precheck_failed` and nothing moves;
/// 4. upload the control program (robot/urscript.hpp) and wait for its "ready" status while sending
///    idle heartbeats;
/// 5. stream: after each fresh state package, check it, then send the next target (sequence + q);
/// 6. wait for the last acknowledgement, check the final tracking, send "finish".
///
/// Faults while moving (any one aborts): protective stop; any change of safety mode or safety status;
/// runtime state leaving PLAYING; robot mode leaving RUNNING; the control program stopping itself; lost
/// connection; malformed data; stale data — no fresh package (timestamp advanced) within `stale_cycles`
/// cycles, a timestamp gap over `stale_cycles` cycles, or the controller's acknowledgement lagging the
/// sent sequence by more than `stale_cycles`; tracking error — |p(actual q) − p(target acknowledged)| of
/// the TCP over `tracking_tolerance_mm` (default 0.2 mm).
///
/// Abort latches the fault and calls `RobotConnection::stop` (stop command + stopl program). The latch
/// is checked in `send_motion`, the only function that sends a motion target, so after an abort no
/// motion command can ever be sent by this executor; a retract needs a new executor (an explicit,
/// separate decision) and is never automatic.
///
/// Timing is measured in controller time (state timestamps and cycle counts), never the wall clock,
/// so a simulator running faster or slower than real time gives the same figures. The wall clock is
/// used only to detect a silent controller (`stale_timeout_s`).

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "toothprep/robot/robot_connection.hpp"
#include "toothprep/robot/trajectory.hpp"
#include "toothprep/robot/urscript.hpp"

namespace toothprep::robot {

enum class Fault {
  none,
  setup_rejected,          ///< connect/setup refused (e.g. a register IN_USE or NOT_FOUND)
  precheck_failed,         ///< robot not ready, or the trajectory failed its checks
  program_not_ready,       ///< the control program did not report ready
  protective_stop,
  safety_status_changed,   ///< safety mode or status differs from the start (other than protective stop)
  runtime_state_changed,
  robot_mode_changed,
  program_stopped,         ///< the control program stopped itself (its watchdog) or ended early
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
    case Fault::protective_stop: return "protective_stop";
    case Fault::safety_status_changed: return "safety_status_changed";
    case Fault::runtime_state_changed: return "runtime_state_changed";
    case Fault::robot_mode_changed: return "robot_mode_changed";
    case Fault::program_stopped: return "program_stopped";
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
  ControlProgramOptions program{};
  double tracking_tolerance_mm = 0.2;
  int stale_cycles = 3;
  /// Wall-clock bound for "no fresh package": 0 means stale_cycles × cycle (6 ms, for a real
  /// controller). A loaded test machine against a lock-step simulator may raise it; controller-time
  /// staleness (gaps, lag) is checked regardless.
  double stale_timeout_s = 0;
  double connect_timeout_s = 2.0;      ///< wall clock for the first state after connecting
  int ready_timeout_cycles = 1500;     ///< packages to wait for the program's ready status
  int finish_timeout_cycles = 250;     ///< packages to wait for the final acknowledgement / finish
  double stop_deceleration_m_s2 = 1.0; ///< stopl deceleration on abort
  bool require_full_speed_scaling = true;   ///< speed slider must be at 100 % (tracking assumes it)
};

/// What happened.
struct ExecutionResult {
  Fault fault = Fault::none;
  std::string message;                 ///< the fault's details, or a summary
  bool completed = false;              ///< every target applied and acknowledged
  PlannedTrajectory plan;              ///< the checked plan (q, p_BC) as executed
  std::int32_t first_seq = 0;          ///< sequence of the first target
  std::int32_t targets_sent = 0;
  std::int32_t last_ack = 0;           ///< last sequence the controller acknowledged
  double start_time_s = -1;            ///< controller time at which the first path target was applied
  double end_time_s = -1;              ///< controller time at which the last target was applied
  double fault_time_s = -1;            ///< controller time of the state that showed the fault (last seen)
  double max_tracking_error_mm = 0;
  std::vector<std::string> log;        ///< one line per phase and the fault

  /// Controller cycles from the first to the last path target applied (planned: ⌈T/dt⌉).
  double path_cycles(double dt = ur_control_period_s) const {
    return end_time_s >= start_time_s && start_time_s >= 0 ? std::round((end_time_s - start_time_s) / dt) : -1;
  }
};

/// Faults visible in a single state, compared with the state at the start of motion.
/// `playing_required`: the program must be PLAYING (false while waiting for it to start or end).
inline std::optional<std::pair<Fault, std::string>> check_state(const RobotState& s, const RobotState& base,
                                                                bool playing_required) {
  if (s.safety_mode == ur::safety_protective_stop || s.safety_status == ur::safety_protective_stop)
    return std::pair{Fault::protective_stop, std::string("protective stop (safety mode ") +
                                                 std::to_string(s.safety_mode) + ")"};
  if (s.safety_mode != base.safety_mode || s.safety_status != base.safety_status)
    return std::pair{Fault::safety_status_changed,
                     "safety mode " + std::to_string(base.safety_mode) + " -> " + std::to_string(s.safety_mode) +
                         ", safety status " + std::to_string(base.safety_status) + " -> " +
                         std::to_string(s.safety_status)};
  if (s.robot_mode != base.robot_mode)
    return std::pair{Fault::robot_mode_changed, "robot mode " + std::to_string(base.robot_mode) + " -> " +
                                                    std::to_string(s.robot_mode)};
  if (playing_required && s.runtime_state != ur::runtime_playing)
    return std::pair{Fault::runtime_state_changed, "runtime state " + std::to_string(ur::runtime_playing) +
                                                       " (PLAYING) -> " + std::to_string(s.runtime_state)};
  if (s.program_status == ProgramStatus::watchdog_stop || s.program_status == ProgramStatus::commanded_stop)
    return std::pair{Fault::program_stopped,
                     "the control program stopped itself (status " +
                         std::to_string(static_cast<int>(s.program_status)) + ")"};
  return std::nullopt;
}

/// Streams trajectories over one connection. Not copyable; one run at a time.
template <pose::RobotModel R>
class Executor {
 public:
  /// `X_FC`: the TCP in the flange, mm.
  Executor(RobotConnection& conn, R robot, const Isometry3<double>& X_FC, ExecutorOptions opt = {})
      : conn_(conn), robot_(std::move(robot)), X_FC_(X_FC), opt_(opt) {}
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// The latched fault (none until an abort).
  Fault fault() const { return fault_; }

  /// Runs the path from the arm's current configuration (see the file comment).
  ExecutionResult run(const RobotPath& path) {
    ExecutionResult res;
    if (fault_ != Fault::none) return refuse(res);
    RobotState s;
    if (!open(res, s)) return res;
    res.plan = plan_trajectory(robot_, path, X_FC_, s.actual_q, opt_.trajectory);
    if (!res.plan.ok) return reject(res, Fault::precheck_failed, "trajectory check failed: " + res.plan.problem);
    res.log.push_back("plan: " + std::to_string(res.plan.q.size()) + " cycles (" +
                      std::to_string(res.plan.approach_samples) + " approach), path " +
                      std::to_string(res.plan.path_time_s) + " s");
    stream(res, s);
    return res;
  }

  /// Retracts the TCP from where it is along `dir_B` (the tooth's +z) — only when asked: a separate
  /// run on a fresh executor, never after an abort of this one.
  ExecutionResult retract(const Vec3<double>& dir_B, double distance_mm, double speed_mm_s) {
    ExecutionResult res;
    if (fault_ != Fault::none) return refuse(res);
    RobotState s;
    if (!open(res, s)) return res;
    const Isometry3<double> X_BC = forward(robot_, s.actual_q) * X_FC_;
    res.plan = plan_trajectory(robot_, retract_path(X_BC, dir_B, distance_mm, speed_mm_s), X_FC_, s.actual_q,
                               opt_.trajectory);
    if (!res.plan.ok) return reject(res, Fault::precheck_failed, "retract check failed: " + res.plan.problem);
    stream(res, s);
    return res;
  }

 private:
  double stale_timeout() const {
    return opt_.stale_timeout_s > 0 ? opt_.stale_timeout_s : opt_.stale_cycles * opt_.trajectory.cycle_s;
  }

  ExecutionResult& refuse(ExecutionResult& res) {
    res.fault = fault_;
    res.message = "refused: this executor aborted earlier (" + std::string(to_string(fault_)) +
                  "); no further motion is sent";
    return res;
  }

  ExecutionResult& reject(ExecutionResult& res, Fault f, std::string msg) {
    // Before any motion: report, close, nothing latched beyond this run's result (nothing moved).
    res.fault = f;
    res.message = std::move(msg);
    res.log.push_back(std::string(to_string(f)) + ": " + res.message);
    conn_.close();
    return res;
  }

  bool open(ExecutionResult& res, RobotState& s) {
    try {
      conn_.connect();
    } catch (const std::exception& e) {
      reject(res, Fault::setup_rejected, std::string("connect/setup to ") + conn_.describe() + ": " + e.what());
      return false;
    }
    res.log.push_back("connected: " + conn_.describe());
    const ReadResult r = conn_.read_state(s, opt_.connect_timeout_s);
    if (r.status != ReadStatus::fresh) {
      reject(res, r.status == ReadStatus::protocol_error ? Fault::protocol_error : Fault::connection_lost,
             "no state after connecting: " + r.message);
      return false;
    }
    std::string why;
    if (s.robot_mode != ur::robot_mode_running) why = "robot mode is " + std::to_string(s.robot_mode) + ", not RUNNING (7)";
    else if (s.safety_mode != ur::safety_normal || s.safety_status != ur::safety_normal)
      why = "safety mode/status " + std::to_string(s.safety_mode) + "/" + std::to_string(s.safety_status) +
            ", not NORMAL";
    else if (opt_.require_full_speed_scaling && std::abs(s.speed_scaling - 1.0) > 1e-6)
      why = "speed scaling is " + std::to_string(s.speed_scaling) + ", not 1";
    if (!why.empty()) {
      reject(res, Fault::precheck_failed, "robot not ready: " + why);
      return false;
    }
    return true;
  }

  /// Latches the fault and stops the robot. After this, `send_motion` refuses.
  void abort(ExecutionResult& res, Fault f, std::string msg, double t) {
    fault_ = f;
    res.fault = f;
    res.message = std::move(msg);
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
    res.log.push_back("control program uploaded");
    int waited = 0;
    while (true) {
      if (!next_state(res, s, last_t, false)) return;
      if (auto f = check_state(s, base, false)) return abort(res, f->first, f->second, s.timestamp_s);
      if (s.program_status == ProgramStatus::ready && s.runtime_state == ur::runtime_playing) break;
      if (++waited > opt_.ready_timeout_cycles)
        return abort(res, Fault::program_not_ready, "the control program did not report ready within " +
                                                       std::to_string(opt_.ready_timeout_cycles) + " cycles",
                     s.timestamp_s);
      if (!send_heartbeat(res, ControlCommand::idle, s.timestamp_s)) return;
    }
    const std::int32_t seq0 = s.ack_seq;
    res.first_seq = seq0 + 1;
    res.log.push_back("program ready at controller t = " + std::to_string(s.timestamp_s) + " s");
    const auto N = static_cast<std::int32_t>(plan.q.size());
    const auto path_first = seq0 + 1 + static_cast<std::int32_t>(plan.approach_samples);
    const Vec3<double> p_start = (forward(robot_, base.actual_q) * X_FC_).translation();
    std::int32_t sent = seq0;
    int settle = 0;
    while (true) {
      if (sent < seq0 + N) {
        const JointTarget t{sent + 1, plan.q[static_cast<std::size_t>(sent - seq0)]};
        if (!send_motion(res, t)) return;
        ++sent;
        res.targets_sent = sent - seq0;
      } else {
        if (!send_heartbeat(res, ControlCommand::follow, s.timestamp_s)) return;
      }
      if (!next_state(res, s, last_t)) return;
      if (auto f = check_state(s, base, true)) return abort(res, f->first, f->second, s.timestamp_s);
      const std::int32_t ack = s.ack_seq;
      if (ack < seq0 || ack > sent)
        return abort(res, Fault::protocol_error, "acknowledged sequence " + std::to_string(ack) +
                                                     " outside the sent range", s.timestamp_s);
      if (sent - ack > opt_.stale_cycles)
        return abort(res, Fault::stale_data, "controller lags: applied sequence " + std::to_string(ack) +
                                                 ", sent " + std::to_string(sent),
                     s.timestamp_s);
      const Vec3<double> p_cmd = ack > seq0 ? plan.p_BC[static_cast<std::size_t>(ack - seq0 - 1)] : p_start;
      const double err = ((forward(robot_, s.actual_q) * X_FC_).translation() - p_cmd).norm();
      res.max_tracking_error_mm = std::max(res.max_tracking_error_mm, err);
      if (!(err <= opt_.tracking_tolerance_mm))
        return abort(res, Fault::tracking_error, "tracking error " + std::to_string(err) + " mm over " +
                                                     std::to_string(opt_.tracking_tolerance_mm) + " mm at sequence " +
                                                     std::to_string(ack),
                     s.timestamp_s);
      if (ack >= path_first && res.last_ack < path_first) res.start_time_s = s.timestamp_s;
      res.last_ack = ack;
      if (ack == seq0 + N) {
        res.end_time_s = s.timestamp_s;
        break;
      }
      if (sent == seq0 + N && ++settle > opt_.finish_timeout_cycles)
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
                  std::to_string(res.max_tracking_error_mm) + " mm";
    res.log.push_back(res.message);
    conn_.close();
  }

  RobotConnection& conn_;
  R robot_;
  Isometry3<double> X_FC_;
  ExecutorOptions opt_;
  Fault fault_ = Fault::none;
};

}  // namespace toothprep::robot
