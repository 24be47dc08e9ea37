// toothprep-ur3e: the reference executable that drives a UR arm (UR3e by default) over RTDE.
//
// Dry run is the default: it reads the plan and the registration, plans the 500 Hz joint trajectory
// with every pre-move check, prints what it would do and the first pose, and writes program.script;
// it connects nothing. Moving needs both --robot-ip and --yes-move-the-robot; then it runs the
// dashboard pre-flight, reads the arm's calibration from the primary interface, and streams.
// See docs/ur3e.md for the options and the exit codes.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/registration.hpp"
#include "toothprep/pose/robot_spec.hpp"
#include "toothprep/pose/ur_calibration.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/robot.hpp"
#include "toothprep/ur/dashboard.hpp"
#include "toothprep/ur/primary_protocol.hpp"
#include "toothprep/ur/rtde_connection.hpp"

#ifndef TOOTHPREP_VERSION
#define TOOTHPREP_VERSION "unknown"
#endif

namespace fs = std::filesystem;
using namespace toothprep;
using namespace toothprep::robot;
using nlohmann::json;

namespace {

/// Documented exit codes (docs/ur3e.md).
enum Exit : int {
  exit_ok = 0,              ///< dry run passed its checks; run, retract or resume completed; calibration saved
  exit_stopped = 1,         ///< a fault during motion: the arm was stopped (the message names the fault)
  exit_usage = 2,           ///< bad or missing option or value
  exit_refused = 3,         ///< refused before any motion: the plan fails a check, a bad resume index
  exit_not_ready = 4,       ///< the robot is not ready: pre-flight, calibration, modes, TCP or kinematics check
  exit_input = 5,           ///< an input file is missing or invalid (plan, registration, handpiece, DH, calibration)
  exit_connection = 6,      ///< the controller cannot be reached, or refused the RTDE setup
};

const char* exit_codes_text =
    "Exit codes: 0 ok (dry run passed, run/retract/resume completed, calibration saved); 1 stopped during motion "
    "(fault named, arm stopped); 2 usage error; 3 refused before motion (plan check, resume index); 4 robot not "
    "ready (pre-flight, calibration, modes, TCP/kinematics check); 5 input file error; 6 connection failed.";

/// Human output goes to stdout, or to stderr when --json owns stdout.
struct Out {
  bool as_json = false;
  json doc = json::object();
  FILE* f() const { return as_json ? stderr : stdout; }
  void line(const std::string& s) const { std::fprintf(f(), "%s\n", s.c_str()); }
  void warn(const std::string& s) const { std::fprintf(stderr, "WARNING: %s\n", s.c_str()); }
  int finish(int code, const std::string& status, const std::string& message) {
    if (as_json) {
      doc["exit_code"] = code;
      doc["status"] = status;
      doc["message"] = message;
      std::printf("%s\n", doc.dump(2).c_str());
    } else if (code != exit_ok && !message.empty()) {
      std::fprintf(stderr, "toothprep-ur3e: %s\n", message.c_str());
    }
    return code;
  }
};

/// A plan folder that `toothprep plan`'s safety gate did not pass: refused before anything connects (exit 3).
struct PlanRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

pose::JointVector<double> parse_q(const std::string& s) {
  pose::JointVector<double> q;
  std::stringstream ss(s);
  for (int j = 0; j < 6; ++j) {
    std::string t;
    if (!std::getline(ss, t, ',')) throw CLI::ValidationError("--q-start", "needs 6 comma-separated values (rad)");
    try {
      std::size_t used = 0;
      q[j] = std::stod(t, &used);
      if (used != t.size() || !std::isfinite(q[j])) throw std::invalid_argument(t);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--q-start", "value " + std::to_string(j + 1) + " '" + t + "' is not a number");
    }
  }
  std::string rest;
  if (std::getline(ss, rest)) throw CLI::ValidationError("--q-start", "needs exactly 6 values");
  return q;
}

std::string fmt_pose(const Isometry3<double>& X) {
  const Eigen::AngleAxisd aa(X.linear());
  const Vec3<double> rv = aa.axis() * aa.angle();
  char b[200];
  std::snprintf(b, sizeof b, "x %.4f y %.4f z %.4f mm, rotation vector (%.6f, %.6f, %.6f) rad", X.translation().x(),
                X.translation().y(), X.translation().z(), rv.x(), rv.y(), rv.z());
  return b;
}

/// The robot path from a plan directory: toolpath.json through the Toolpath type, or the CSV rows
/// (scan frame, axis and yaw per row).
RobotPath load_path(const fs::path& dir, const Isometry3<double>& X_BS, std::vector<double>& feeds,
                    std::string& source) {
  // A plan folder of `toothprep plan` carries the safety gate's verdict: a blocked plan (whose toolpath
  // --allow-unsafe kept for study) is neither scripted nor executed (docs/safety.md).
  if (fs::exists(dir / "plan.json")) {
    std::ifstream f(dir / "plan.json");
    const auto j = nlohmann::json::parse(f, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw InputError((dir / "plan.json").string() + ": not valid JSON");
    const auto passed = [](const json& o) { return o.contains("safe") && o["safe"].is_boolean() && o["safe"].get<bool>(); };
    if (!passed(j) || (j.contains("safety") && !(j["safety"].is_object() && passed(j["safety"]))))
      throw PlanRefused((dir / "plan.json").string() +
                       ": this plan did not pass toothprep's safety gate (see its report.html); it is neither scripted nor executed");
  }
  RobotPath p;
  if (fs::exists(dir / "toolpath.json")) {
    source = (dir / "toolpath.json").string();
    const auto tp = read_toolpath_json<double>(source);
    p = robot_path(tp, X_BS);
    for (const auto& pt : tp.points) feeds.push_back(pt.feed_mm_s);
    return p;
  }
  if (fs::exists(dir / "toolpath.csv")) {
    source = (dir / "toolpath.csv").string();
    const auto rows = read_toolpath_csv(source);
    if (rows.empty()) throw InputError(source + ": no points");
    for (const auto& r : rows) {
      const Vec3<double> y = r.yaw_S.squaredNorm() > 0 ? r.yaw_S : Vec3<double>::UnitY();
      Isometry3<double> X_SH = Isometry3<double>::Identity();
      X_SH.linear() = pose::handpiece_axes<double>(r.axis_S, y).R;
      X_SH.translation() = r.p_S;
      p.X_BC.push_back(X_BS * X_SH);
      p.time_s.push_back(r.time_s);
      p.plan_index.push_back(static_cast<std::int64_t>(p.plan_index.size()));
      feeds.push_back(r.feed_mm_s);
    }
    p.tooth_z_B = (X_BS.linear() * rows.front().axis_S).normalized();
    return p;
  }
  throw IoError(dir.string() + ": neither toolpath.json nor toolpath.csv found");
}

json calibration_json(const pose::UrCalibration& c, const pose::KinematicsDeviation& d, const std::string& source,
                      bool verified) {
  json ck = json::array();
  for (auto v : c.checksum) ck.push_back(v);
  return {{"source", source},
          {"checksum", ck},
          {"checksum_verified", verified},
          {"max_correction_mm", d.max_position_mm},
          {"max_correction_rad", d.max_rotation_rad}};
}

struct Settings {
  std::string plan_dir, reg_file, hp_file, script_file, robot_ip, q_start_s, robot_spec = "ur3e", calibration_file,
      save_calibration, run_log;
  bool yes = false, allow_nominal = false, power_on = false, unlock = false, stop_program = false, no_dashboard = false;
  double max_seconds = -1, stale_timeout = 0, tracking = 0.2, retract_mm = 0, retract_speed = 2.0,
         pause_timeout = 300;
  std::int64_t resume_from = -1;
  std::uint16_t rtde_port = 30004, script_port = 30002, primary_port = 30001, dashboard_port = 29999;
};

/// The result of a run in JSON and in words, with its exit code.
int report(Out& out, const ExecutionResult& res, const std::string& what) {
  for (const auto& l : res.log) out.line("  " + l);
  json r = {{"completed", res.completed},
            {"fault", std::string(to_string(res.fault))},
            {"stage", std::string(to_string(res.stage))},
            {"targets_sent", res.targets_sent},
            {"last_plan_index", res.last_plan_index},
            {"path_cycles", res.path_cycles()},
            {"max_tracking_error_mm", res.max_tracking_error_mm},
            {"max_model_error_mm", res.max_model_error_mm},
            {"holds", res.holds},
            {"hold_time_s", res.hold_time_s},
            {"min_speed_scaling", res.min_speed_scaling}};
  out.doc["result"] = r;
  if (res.completed) {
    out.line(what + " done: " + res.message);
    return out.finish(exit_ok, "completed", res.message);
  }
  std::string msg = std::string(to_string(res.fault)) + ": " + res.message;
  switch (res.stage) {
    case Stage::motion:
      if (res.last_plan_index >= 0)
        msg += " (resume with --resume-from " + std::to_string(res.last_plan_index) + " after clearing the cause)";
      out.line("ABORTED during motion: " + msg);
      return out.finish(exit_stopped, "stopped", msg);
    case Stage::plan:
      out.line("REFUSED before motion: " + msg);
      return out.finish(exit_refused, "refused", msg);
    case Stage::connect:
      out.line("CONNECTION FAILED: " + msg);
      return out.finish(exit_connection, "connection_failed", msg);
    case Stage::robot_state:
    case Stage::program:
    case Stage::none:
      out.line("ROBOT NOT READY: " + msg);
      return out.finish(exit_not_ready, "not_ready", msg);
  }
  return out.finish(exit_not_ready, "not_ready", msg);
}

template <class Model>
int execute(Out& out, const Settings& st, const Model& model, const Isometry3<double>& X_FC, ExecutorOptions eo,
            const std::optional<RobotPath>& path, ur3e::RtdeConnectionOptions co) {
  std::ofstream log_file;
  std::optional<CsvRunLog> log;
  std::string log_path = st.run_log;
  if (log_path.empty() && !st.plan_dir.empty() && st.retract_mm <= 0) log_path = (fs::path(st.plan_dir) / "run_log.csv").string();
  if (!log_path.empty()) {
    log_file.open(log_path, std::ios::binary);
    if (!log_file) return out.finish(exit_input, "input_error", log_path + ": cannot open the run log for writing");
    log.emplace(log_file);
    eo.run_log = &*log;
    out.doc["run_log"] = log_path;
  }
  ur3e::RtdeConnection conn(co);
  Executor ex(conn, model, X_FC, eo);
  ExecutionResult res;
  std::string what;
  if (st.retract_mm > 0) {
    what = "retract";
    res = ex.retract(st.retract_mm, st.retract_speed);
  } else if (st.resume_from >= 0) {
    what = "resume";
    res = ex.resume(*path, st.resume_from);
  } else {
    what = "run";
    res = ex.run(*path);
  }
  if (log) out.line("run log: " + log_path + " (" + std::to_string(log->rows()) + " rows)");
  return report(out, res, what);
}

}  // namespace

int main(int argc, char** argv) {
  Settings st;
  Out out;
  pose::JointVector<double> q_start = (pose::JointVector<double>() << 0, -1.5708, 1.5708, -1.5708, -1.5708, 0).finished();
  CLI::App app{"toothprep-ur3e: run a toothprep plan on a Universal Robots arm (UR3e by default) over RTDE. Dry "
               "run by default: plans and checks, writes program.script, connects nothing.",
               "toothprep-ur3e"};
  app.footer(exit_codes_text);
  app.set_version_flag("--version", std::string("toothprep-ur3e ") + TOOTHPREP_VERSION);
  app.add_option("--plan", st.plan_dir, "plan directory: toolpath.json (preferred) or toolpath.csv");
  app.add_option("--registration", st.reg_file, "X_BS, robot base <- scan, 4x4 matrix (pose/registration.hpp)");
  app.add_option("--handpiece", st.hp_file, "handpiece JSON (TCP and optional payload block; default: built-in)");
  app.add_option("--robot", st.robot_spec, "arm: ur3e, ur5e, ur10e or dh:FILE")->capture_default_str();
  app.add_option("--script", st.script_file, "where to write the standalone URScript (default DIR/program.script)");
  app.add_option("--q-start", st.q_start_s, "joints assumed for the dry-run check, q1,..,q6 rad");
  app.add_option("--max-seconds", st.max_seconds, "run only the first T seconds of the plan")->check(CLI::PositiveNumber);
  app.add_option("--robot-ip", st.robot_ip, "controller address (needed to move or to read the calibration)");
  app.add_flag("--yes-move-the-robot", st.yes, "really move the arm (with --robot-ip)");
  app.add_option("--rtde-port", st.rtde_port, "RTDE port")->capture_default_str();
  app.add_option("--script-port", st.script_port, "script (secondary interface) port")->capture_default_str();
  app.add_option("--primary-port", st.primary_port, "primary interface port (calibration)")->capture_default_str();
  app.add_option("--dashboard-port", st.dashboard_port, "dashboard server port")->capture_default_str();
  app.add_option("--calibration", st.calibration_file,
                 "the calibration recorded for this arm (DH file with checksums): the controller's must match");
  app.add_option("--save-calibration", st.save_calibration,
                 "read the arm's calibration from the controller and save it as a DH file with checksums");
  app.add_flag("--allow-nominal-kinematics", st.allow_nominal,
               "if the calibration cannot be read, run with nominal kinematics (errors up to mm at the bur)");
  app.add_flag("--power-on", st.power_on, "pre-flight: power the arm on and release the brakes if needed");
  app.add_flag("--unlock-protective-stop", st.unlock, "pre-flight: unlock a protective stop (after inspecting it)");
  app.add_flag("--stop-running-program", st.stop_program, "pre-flight: stop a program running on the controller");
  app.add_flag("--no-dashboard", st.no_dashboard, "skip the dashboard pre-flight (controllers without one)");
  app.add_option("--stale-timeout-s", st.stale_timeout, "wall-clock bound for 'no fresh package' (default 3 cycles)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--tracking-mm", st.tracking, "tracking-error tolerance, mm")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--pause-timeout-s", st.pause_timeout, "a pause holds this long (controller time), then aborts")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--retract-mm", st.retract_mm, "instead of the plan: retract the bur D mm along its measured axis")
      ->check(CLI::PositiveNumber);
  app.add_option("--retract-speed", st.retract_speed, "retract speed, mm/s")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--resume-from", st.resume_from,
                 "resume the plan at this plan index after a stop (retract, transfer, approach along the bur axis)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--run-log", st.run_log, "500 Hz run log CSV (default DIR/run_log.csv when moving with a plan)");
  app.add_flag("--json", out.as_json, "print the outcome as one JSON object on stdout (human text goes to stderr)");
  try {
    app.parse(argc, argv);
    if (st.yes && st.robot_ip.empty()) throw CLI::ValidationError("--yes-move-the-robot", "needs --robot-ip");
    if (!st.save_calibration.empty() && st.robot_ip.empty())
      throw CLI::ValidationError("--save-calibration", "needs --robot-ip (it reads the controller)");
    const bool need_plan = st.retract_mm <= 0 && st.save_calibration.empty();
    if (need_plan && (st.plan_dir.empty() || st.reg_file.empty()))
      throw CLI::RequiredError("--plan and --registration are required (except with --retract-mm or --save-calibration)");
    if (st.retract_mm > 0 && st.resume_from >= 0)
      throw CLI::ValidationError("--resume-from", "cannot be combined with --retract-mm");
    if (!st.q_start_s.empty()) q_start = parse_q(st.q_start_s);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    if (rc == 0) return exit_ok;
    if (out.as_json) out.finish(exit_usage, "usage_error", e.what());
    return exit_usage;
  }
  out.doc = {{"tool", "toothprep-ur3e"}, {"version", TOOTHPREP_VERSION}};
  const bool move = !st.robot_ip.empty() && st.yes;
  const bool connect = !st.robot_ip.empty() && (move || !st.save_calibration.empty());
  out.doc["mode"] = !st.save_calibration.empty() && !move ? "save_calibration"
                    : !move                             ? "dry_run"
                    : st.retract_mm > 0                 ? "retract"
                    : st.resume_from >= 0               ? "resume"
                                                        : "run";

  // ---- inputs (exit 5 on any bad file) ----------------------------------------------------------
  pose::AnyRobotModel robot;
  pose::HandpieceModel hp;
  Payload payload;
  Isometry3<double> X_BS = Isometry3<double>::Identity();
  std::optional<RobotPath> path;
  std::vector<double> feeds;
  std::string source;
  std::optional<pose::UrCalibration> recorded;
  try {
    robot = pose::parse_robot_spec(st.robot_spec);
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind("--robot", 0) == 0) {
      std::fprintf(stderr, "toothprep-ur3e: %s\n", e.what());
      return out.as_json ? out.finish(exit_usage, "usage_error", e.what()) : exit_usage;
    }
    return out.finish(exit_input, "input_error", e.what());
  } catch (const std::exception& e) {
    return out.finish(exit_input, "input_error", e.what());
  }
  const auto* nominal_ur = std::get_if<pose::UrModel<double>>(&robot);
  try {
    hp = st.hp_file.empty() ? pose::default_handpiece() : pose::read_handpiece(st.hp_file);
    payload = st.hp_file.empty() ? estimate_payload(hp) : read_payload(st.hp_file, hp);
    if (!st.reg_file.empty()) X_BS = pose::read_registration(st.reg_file);
    if (!st.plan_dir.empty() && st.retract_mm <= 0) path = load_path(st.plan_dir, X_BS, feeds, source);
    if (!st.calibration_file.empty()) {
      if (!nominal_ur) throw InputError("--calibration needs a UR arm (--robot ur3e|ur5e|ur10e)");
      std::array<std::uint32_t, 6> ck{};
      bool has = false;
      const auto m = pose::read_dh_file<double>(st.calibration_file, &ck, &has);
      if (!has) throw InputError(st.calibration_file + ": no checksum line: not a recorded calibration");
      recorded = pose::calibration_of(m, ck);
    }
  } catch (const PlanRefused& e) {
    return out.finish(exit_refused, "refused", std::string(e.what()) + "; nothing was sent");
  } catch (const std::exception& e) {
    return out.finish(exit_input, "input_error", e.what());
  }
  const Isometry3<double> X_FC = hp.X_FH();
  out.line("robot: " + std::string(pose::model_name(robot)));
  out.line("handpiece: " + hp.name + "; TCP in flange: " + fmt_pose(X_FC));
  char pb[200];
  std::snprintf(pb, sizeof pb, "payload: %.4f kg at (%.2f, %.2f, %.2f) mm in the flange (%s)", payload.mass_kg,
                payload.cog_F_mm.x(), payload.cog_F_mm.y(), payload.cog_F_mm.z(), payload.source.c_str());
  out.line(pb);
  out.doc["robot"] = std::string(pose::model_name(robot));
  out.doc["payload"] = {{"mass_kg", payload.mass_kg},
                        {"cog_F_mm", {payload.cog_F_mm.x(), payload.cog_F_mm.y(), payload.cog_F_mm.z()}},
                        {"source", payload.source}};
  if (path && st.max_seconds > 0) {
    const double t_end = path->time_s.front() + st.max_seconds;
    std::size_t n = 0;
    while (n < path->time_s.size() && path->time_s[n] <= t_end) ++n;
    n = std::min(std::max<std::size_t>(n, 2), path->X_BC.size());
    path->X_BC.resize(n);
    path->time_s.resize(n);
    path->plan_index.resize(n);
    feeds.resize(n);
  }
  if (path) {
    char b[300];
    std::snprintf(b, sizeof b, "plan: %s, %zu poses, %.3f s at the planned feeds", source.c_str(), path->X_BC.size(),
                  path->duration_s());
    out.line(b);
    out.line("first pose (TCP in base): " + fmt_pose(path->X_BC.front()));
    out.doc["plan"] = {{"source", source}, {"poses", path->X_BC.size()}, {"duration_s", path->duration_s()}};
    if (st.resume_from >= 0) {
      // The resume index is checked before anything connects.
      bool found = false;
      std::int64_t hi = -1;
      for (std::size_t i = 0; i < path->X_BC.size(); ++i) {
        found = found || path->index_of(i) == st.resume_from;
        hi = std::max(hi, path->index_of(i));
      }
      if (!found)
        return out.finish(exit_refused, "refused",
                          "--resume-from " + std::to_string(st.resume_from) + " is beyond the path (plan points 0.." +
                              std::to_string(hi) + "); nothing was sent");
    }
  }

  // ---- dry run: nothing connects ------------------------------------------------------------------
  ExecutorOptions eo;
  eo.tracking_tolerance_mm = st.tracking;
  eo.stale_timeout_s = st.stale_timeout;
  eo.pause_timeout_s = st.pause_timeout;
  eo.program.payload_kg = payload.mass_kg;
  eo.program.payload_cog_F_mm = payload.cog_F_mm;
  if (!connect) {
    if (!path)
      return out.finish(exit_ok, "dry_run", "retract: dry run, nothing sent (add --robot-ip and --yes-move-the-robot)");
    // The check uses the recorded calibration if given, else the model as specified (nominal for a UR).
    pose::AnyRobotModel check_model = robot;
    if (recorded && nominal_ur) check_model = pose::calibrated_model(*nominal_ur, *recorded);
    else if (nominal_ur) out.warn("dry run with NOMINAL " + std::string(nominal_ur->name) +
                                  " kinematics (give --calibration FILE, the arm's recorded calibration, to check with it)");
    const auto check = std::visit(
        [&](const auto& m) { return plan_trajectory(m, *path, X_FC, q_start, eo.trajectory); }, check_model);
    json pre = {{"ok", check.ok}, {"model", std::string(pose::model_name(check_model))}};
    if (!check.ok) {
      out.line("pre-move check FAILED from q-start: " + check.problem);
      pre["problem"] = check.problem;
      out.doc["pre_move_check"] = pre;
      return out.finish(exit_refused, "refused", "pre-move check failed: " + check.problem);
    }
    char b[300];
    std::snprintf(b, sizeof b,
                  "pre-move check ok: %zu cycles at 500 Hz (%zu approach), max joint speed %.1f %% of limit, IK branch %zu",
                  check.q.size(), check.approach_samples, 100 * check.max_speed_ratio, check.branch);
    out.line(b);
    const auto& q0 = check.q[check.approach_samples];
    std::snprintf(b, sizeof b, "first pose joints: %.5f %.5f %.5f %.5f %.5f %.5f rad", q0[0], q0[1], q0[2], q0[3], q0[4],
                  q0[5]);
    out.line(b);
    pre["cycles"] = check.q.size();
    pre["approach_cycles"] = check.approach_samples;
    pre["max_speed_ratio"] = check.max_speed_ratio;
    out.doc["pre_move_check"] = pre;
    const fs::path script = st.script_file.empty() ? fs::path(st.plan_dir) / "program.script" : fs::path(st.script_file);
    StandaloneProgramOptions so;
    so.X_FC = X_FC;
    so.payload_kg = payload.mass_kg;
    so.payload_cog_F_mm = payload.cog_F_mm;
    so.header_comment = "plan " + source + ", registration " + st.reg_file;
    try {
      write_script(script.string(), standalone_program(path->X_BC, feeds, q0, so));
    } catch (const std::exception& e) {
      return out.finish(exit_input, "input_error", e.what());
    }
    out.line("wrote " + script.string() + " (standalone URScript for the whole path)");
    out.doc["script"] = script.string();
    out.line("dry run: nothing sent. To move: --robot-ip IP --yes-move-the-robot. It would: run the dashboard "
             "pre-flight, read the arm's calibration, connect RTDE (500 Hz), check modes, plan from the actual "
             "joints, upload the control program (port " + std::to_string(st.script_port) + "), stream " +
             std::to_string(check.q.size()) + " targets, abort on any fault.");
    return out.finish(exit_ok, "dry_run", "dry run: pre-move check ok, nothing sent");
  }

  // ---- connected: pre-flight, calibration, then motion -------------------------------------------
  ur3e::RtdeConnectionOptions co;
  co.host = st.robot_ip;
  co.rtde_port = st.rtde_port;
  co.script_port = st.script_port;
  co.allow_remote = move;
  if (move && !st.no_dashboard) {
    ur3e::dashboard::DashboardClient dash;
    ur3e::dashboard::PreflightOptions po;
    po.power_on = st.power_on;
    po.unlock_protective_stop = st.unlock;
    po.stop_running_program = st.stop_program;
    ur3e::dashboard::PreflightReport pr;
    try {
      dash.connect(st.robot_ip, st.dashboard_port);
      pr = ur3e::dashboard::preflight(dash, po);
    } catch (const std::exception& e) {
      return out.finish(exit_connection, "connection_failed",
                        std::string("dashboard pre-flight: ") + e.what() +
                            " (use --no-dashboard for a controller without a dashboard server)");
    }
    for (const auto& l : pr.log) out.line("  dashboard " + l);
    out.doc["preflight"] = {{"ready", pr.ready},
                            {"issue", std::string(ur3e::dashboard::to_string(pr.issue))},
                            {"problem", pr.problem},
                            {"action", pr.action},
                            {"robot_mode", pr.robot_mode},
                            {"safety_status", pr.safety_status},
                            {"program_state", pr.program_state},
                            {"polyscope_version", pr.polyscope_version}};
    if (!pr.ready) {
      out.line("PRE-FLIGHT: " + pr.problem);
      out.line("WHAT TO DO: " + pr.action);
      return out.finish(exit_not_ready, "not_ready", pr.problem + " " + pr.action);
    }
    out.line("pre-flight ok: remote control, " + pr.safety_status + ", " + pr.robot_mode + ", no program running");
  }

  // The arm's calibration: the controller's kinematics, checked; nominal only when explicitly allowed.
  std::optional<pose::DhModel<double>> calibrated;
  if (nominal_ur) {
    try {
      const auto live = ur3e::primary::read_calibration(st.robot_ip, st.primary_port);
      pose::KinematicsDeviation dev;
      if (auto problem = pose::check_calibration(*nominal_ur, live, {}, &dev); !problem.empty())
        return out.finish(exit_not_ready, "not_ready", "the controller's calibration is not usable: " + problem);
      bool verified = false;
      if (recorded) {
        if (auto diff = pose::compare_calibration(live, *recorded); !diff.empty())
          return out.finish(exit_not_ready, "not_ready",
                            "calibration checksum mismatch: the controller reports a calibration that is not the one "
                            "recorded in " + st.calibration_file + " (" + diff +
                                "). The arm was re-calibrated, the message is corrupt, or this is another arm: "
                                "check it, then record it again with --save-calibration.");
        verified = true;
      }
      char b[300];
      std::snprintf(b, sizeof b,
                    "calibration: read from %s:%u, corrects the nominal flange by up to %.3f mm / %.4f rad; checksum %s",
                    st.robot_ip.c_str(), st.primary_port, dev.max_position_mm, dev.max_rotation_rad,
                    verified ? "matches the recorded calibration" : "NOT verified (no --calibration record given)");
      out.line(b);
      if (!verified && move)
        out.warn("the calibration checksum was not verified; record this arm's calibration once with "
                 "--save-calibration FILE and pass --calibration FILE on every run");
      out.doc["calibration"] = calibration_json(live, dev, "controller", verified);
      if (!st.save_calibration.empty()) {
        std::ofstream f(st.save_calibration);
        f << pose::format_dh(pose::calibrated_model(*nominal_ur, live), st.robot_spec, &live.checksum);
        if (!f) return out.finish(exit_input, "input_error", st.save_calibration + ": cannot write");
        out.line("saved the calibration to " + st.save_calibration);
        if (!move) return out.finish(exit_ok, "calibration_saved", "calibration saved to " + st.save_calibration);
      }
      calibrated = pose::calibrated_model(*nominal_ur, live);
    } catch (const std::exception& e) {
      const std::string why = std::string("could not read the arm's calibration from the primary interface: ") + e.what();
      if (!st.save_calibration.empty() || !st.allow_nominal)
        return out.finish(exit_not_ready, "not_ready",
                          why + (st.save_calibration.empty()
                                     ? " (--allow-nominal-kinematics runs with nominal kinematics: errors up to mm)"
                                     : ""));
      out.warn("==================================================================================");
      out.warn(why);
      out.warn("RUNNING WITH NOMINAL KINEMATICS (--allow-nominal-kinematics): the bur may be off by up to a");
      out.warn("millimetre or more from the plan. The model check is relaxed to 10 mm.");
      out.warn("==================================================================================");
      out.doc["calibration"] = {{"source", "nominal (fallback)"}, {"checksum_verified", false}, {"warning", why}};
      eo.model_tolerance_mm = 10.0;
    }
  } else if (!st.save_calibration.empty()) {
    return out.finish(exit_usage, "usage_error", "--save-calibration needs a UR arm (--robot ur3e|ur5e|ur10e)");
  } else {
    out.line("kinematics: the DH file " + st.robot_spec.substr(3) + " is taken as the arm's calibrated kinematics");
  }
  out.line("MOVING the robot at " + st.robot_ip + ": RTDE " + std::to_string(st.rtde_port) + ", script " +
           std::to_string(st.script_port) + (path ? ". First plan pose: " + fmt_pose(path->X_BC.front()) : std::string()));
  std::fflush(stdout);
  try {
    if (calibrated) return execute(out, st, *calibrated, X_FC, eo, path, co);
    return std::visit([&](const auto& m) { return execute(out, st, m, X_FC, eo, path, co); }, robot);
  } catch (const std::exception& e) {
    return out.finish(exit_connection, "connection_failed", e.what());
  }
}
