// toothprep-ur3e: the reference executable that drives a UR3e over RTDE.
//
// Dry run is the default: it reads the plan and the registration, plans the 500 Hz joint trajectory
// with every pre-move check, prints what it would do and the first pose, and writes program.script.
// Moving needs both --robot-ip and --yes-move-the-robot.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/registration.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/robot.hpp"
#include "ur3e/rtde_connection.hpp"

namespace fs = std::filesystem;
using namespace toothprep;
using namespace toothprep::robot;

namespace {

const char* usage =
    "usage: toothprep-ur3e --plan DIR --registration FILE [options]\n"
    "  --plan DIR              plan directory: toolpath.json (preferred) or toolpath.csv\n"
    "  --registration FILE     X_BS, robot base <- scan, 4x4 matrix (pose/registration.hpp format)\n"
    "  --handpiece FILE        handpiece JSON (default: the built-in handpiece's TCP)\n"
    "  --script FILE           where to write the standalone URScript (default DIR/program.script)\n"
    "  --q-start q1,..,q6      joints assumed for the dry-run check (rad; default 0,-1.5708,1.5708,-1.5708,-1.5708,0)\n"
    "  --max-seconds T         run only the first T seconds of the plan (trials, simulator)\n"
    "  --robot-ip IP           controller address (needed to move)\n"
    "  --yes-move-the-robot    really move the arm (with --robot-ip)\n"
    "  --rtde-port N / --script-port N   default 30004 / 30002\n"
    "  --stale-timeout-s S     wall-clock bound for 'no fresh package' (default 3 cycles = 0.006 s)\n"
    "  --tracking-mm D         tracking-error tolerance (default 0.2)\n"
    "  --retract-mm D          instead of the plan: retract the bur D mm along the tooth's +z, then stop\n"
    "  --retract-speed S       retract speed, mm/s (default 2)\n";

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "toothprep-ur3e: %s\n", m.c_str());
  std::exit(2);
}

pose::JointVector<double> parse_q(const std::string& s) {
  pose::JointVector<double> q;
  std::stringstream ss(s);
  for (int j = 0; j < 6; ++j) {
    std::string t;
    if (!std::getline(ss, t, ',')) die("--q-start needs 6 comma-separated values");
    q[j] = std::stod(t);
  }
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
    if (!(j.contains("safe") && j["safe"].is_boolean() && j["safe"].get<bool>()))
      throw InputError((dir / "plan.json").string() +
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
      feeds.push_back(r.feed_mm_s);
    }
    p.tooth_z_B = (X_BS.linear() * rows.front().axis_S).normalized();
    return p;
  }
  throw IoError(dir.string() + ": neither toolpath.json nor toolpath.csv found");
}

}  // namespace

int main(int argc, char** argv) {
  std::string plan_dir, reg_file, hp_file, script_file, robot_ip, q_start_s;
  bool yes = false;
  double max_seconds = -1, stale_timeout = 0, tracking = 0.2, retract_mm = 0, retract_speed = 2.0;
  std::uint16_t rtde_port = 30004, script_port = 30002;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) die(a + " needs a value");
      return argv[++i];
    };
    if (a == "--plan") plan_dir = val();
    else if (a == "--registration") reg_file = val();
    else if (a == "--handpiece") hp_file = val();
    else if (a == "--script") script_file = val();
    else if (a == "--q-start") q_start_s = val();
    else if (a == "--max-seconds") max_seconds = std::stod(val());
    else if (a == "--robot-ip") robot_ip = val();
    else if (a == "--yes-move-the-robot") yes = true;
    else if (a == "--rtde-port") rtde_port = static_cast<std::uint16_t>(std::stoi(val()));
    else if (a == "--script-port") script_port = static_cast<std::uint16_t>(std::stoi(val()));
    else if (a == "--stale-timeout-s") stale_timeout = std::stod(val());
    else if (a == "--tracking-mm") tracking = std::stod(val());
    else if (a == "--retract-mm") retract_mm = std::stod(val());
    else if (a == "--retract-speed") retract_speed = std::stod(val());
    else if (a == "--help" || a == "-h") { std::fputs(usage, stdout); return 0; }
    else die("unknown option " + a + "\n" + usage);
  }
  const bool move = !robot_ip.empty() && yes;
  if (yes && robot_ip.empty()) die("--yes-move-the-robot needs --robot-ip");
  if ((plan_dir.empty() || reg_file.empty()) && retract_mm <= 0) die(std::string("--plan and --registration are required\n") + usage);
  try {
    const auto ur = pose::ur3e<double>();
    const auto hp = hp_file.empty() ? pose::default_handpiece() : pose::read_handpiece(hp_file);
    const Isometry3<double> X_FC = hp.X_FH();
    ExecutorOptions eo;
    eo.tracking_tolerance_mm = tracking;
    eo.stale_timeout_s = stale_timeout;
    ur3e::RtdeConnectionOptions co;
    co.host = robot_ip;
    co.rtde_port = rtde_port;
    co.script_port = script_port;
    co.allow_remote = move;

    if (retract_mm > 0) {
      const Isometry3<double> X_BS = reg_file.empty() ? Isometry3<double>::Identity() : pose::read_registration(reg_file);
      Vec3<double> z_B = X_BS.linear().col(2);
      if (!plan_dir.empty()) {
        std::vector<double> f;
        std::string src;
        z_B = load_path(plan_dir, X_BS, f, src).tooth_z_B;
      }
      std::printf("retract: %.3f mm along the tooth's +z (base: %.4f %.4f %.4f) at %.3f mm/s\n", retract_mm, z_B.x(),
                  z_B.y(), z_B.z(), retract_speed);
      if (!move) {
        std::printf("dry run: nothing sent (add --robot-ip and --yes-move-the-robot to move)\n");
        return 0;
      }
      ur3e::RtdeConnection conn(co);
      Executor ex(conn, ur, X_FC, eo);
      const auto res = ex.retract(z_B, retract_mm, retract_speed);
      std::printf("%s\n", res.completed ? res.message.c_str() : ("ABORTED: " + std::string(to_string(res.fault)) + ": " + res.message).c_str());
      return res.completed ? 0 : 1;
    }

    const Isometry3<double> X_BS = pose::read_registration(reg_file);
    std::vector<double> feeds;
    std::string source;
    RobotPath path = load_path(plan_dir, X_BS, feeds, source);
    if (max_seconds > 0) {
      const double t_end = path.time_s.front() + max_seconds;
      std::size_t n = 0;
      while (n < path.time_s.size() && path.time_s[n] <= t_end) ++n;
      n = std::max<std::size_t>(n, 2);
      path.X_BC.resize(std::min(n, path.X_BC.size()));
      path.time_s.resize(path.X_BC.size());
      feeds.resize(path.X_BC.size());
    }
    const pose::JointVector<double> q_seed =
        q_start_s.empty() ? (pose::JointVector<double>() << 0, -1.5708, 1.5708, -1.5708, -1.5708, 0).finished()
                          : parse_q(q_start_s);
    std::printf("plan: %s, %zu poses, %.3f s at the planned feeds\n", source.c_str(), path.X_BC.size(),
                path.duration_s());
    std::printf("handpiece: %s; TCP in flange: %s\n", hp.name.c_str(), fmt_pose(X_FC).c_str());
    std::printf("first pose (TCP in base): %s\n", fmt_pose(path.X_BC.front()).c_str());
    const auto check = plan_trajectory(ur, path, X_FC, q_seed, eo.trajectory);
    if (!check.ok) {
      std::printf("pre-move check FAILED from q-start: %s\n", check.problem.c_str());
    } else {
      std::printf("pre-move check ok: %zu cycles at 500 Hz (%zu approach), max joint speed %.1f %% of limit, "
                  "IK branch %zu\n",
                  check.q.size(), check.approach_samples, 100 * check.max_speed_ratio, check.branch);
      const auto& q0 = check.q[check.approach_samples];
      std::printf("first pose joints: %.5f %.5f %.5f %.5f %.5f %.5f rad\n", q0[0], q0[1], q0[2], q0[3], q0[4], q0[5]);
      const fs::path out = script_file.empty() ? fs::path(plan_dir) / "program.script" : fs::path(script_file);
      StandaloneProgramOptions so;
      so.X_FC = X_FC;
      so.header_comment = "plan " + source + ", registration " + reg_file;
      write_script(out.string(), standalone_program(path.X_BC, feeds, q0, so));
      std::printf("wrote %s (standalone URScript for the whole path)\n", out.string().c_str());
    }
    if (!move) {
      std::printf("dry run: nothing sent. To move: --robot-ip IP --yes-move-the-robot. It would: connect RTDE "
                  "(500 Hz), check modes, plan from the actual joints, upload the control program (port %u), "
                  "stream %zu targets, abort on any fault.\n",
                  script_port, check.q.size());
      return check.ok ? 0 : 1;
    }
    std::printf("MOVING the robot at %s: RTDE %u, script %u. First pose: %s\n", robot_ip.c_str(), rtde_port,
                script_port, fmt_pose(path.X_BC.front()).c_str());
    std::fflush(stdout);
    ur3e::RtdeConnection conn(co);
    Executor ex(conn, ur, X_FC, eo);
    const auto res = ex.run(path);
    for (const auto& l : res.log) std::printf("  %s\n", l.c_str());
    if (!res.completed) {
      std::printf("ABORTED: %s: %s\n", std::string(to_string(res.fault)).c_str(), res.message.c_str());
      return 1;
    }
    std::printf("done: %.0f path cycles (planned %.0f), max tracking error %.4f mm\n", res.path_cycles(),
                std::ceil(path.duration_s() / ur_control_period_s - 1e-9), res.max_tracking_error_mm);
    return 0;
  } catch (const std::exception& e) {
    die(e.what());
  }
}
