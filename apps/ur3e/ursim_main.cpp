// toothprep-ursim: the loopback UR controller simulator as a program (see toothprep/ur/ursim.hpp).
//
// Exit codes: 0 stopped normally (SIGINT/SIGTERM or --duration), 2 usage error (bad option or value),
// 5 input error (a DH/calibration file), 6 a port could not be bound.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "toothprep/pose/robot_spec.hpp"
#include "toothprep/pose/ur_calibration.hpp"
#include "toothprep/ur/ursim.hpp"

#ifndef TOOTHPREP_VERSION
#define TOOTHPREP_VERSION "unknown"
#endif

using namespace toothprep;
using namespace toothprep::ur3e;

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

constexpr int exit_usage = 2, exit_input = 5, exit_port = 6;

const char* exit_codes_text =
    "Exit codes: 0 stopped normally, 2 usage error, 5 input file error, 6 a port could not be bound.";

pose::JointVector<double> parse_q(const std::string& s) {
  pose::JointVector<double> q;
  std::stringstream ss(s);
  for (int j = 0; j < 6; ++j) {
    std::string t;
    if (!std::getline(ss, t, ',')) throw CLI::ValidationError("--q", "needs 6 comma-separated values (rad)");
    try {
      std::size_t used = 0;
      q[j] = std::stod(t, &used);
      if (used != t.size() || !std::isfinite(q[j])) throw std::invalid_argument(t);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--q", "value " + std::to_string(j + 1) + " '" + t + "' is not a number");
    }
  }
  return q;
}

std::int32_t mode_code(const std::string& m) {
  if (m == "power_off") return 3;
  if (m == "idle") return 5;
  return 7;
}
std::int32_t safety_code(const std::string& s) {
  static const char* names[] = {"normal", "reduced", "protective_stop", "recovery", "safeguard_stop",
                                "system_emergency_stop", "robot_emergency_stop", "violation", "fault"};
  for (int i = 0; i < 9; ++i)
    if (s == names[i]) return i + 1;
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  UrSimOptions o;
  o.record_trace = false;
  std::string port_file, log_file, robot_spec = "ur3e", calibration = "example", write_cal, fault = "none",
              malformed = "short_payload", q_text, robot_mode = "running", safety = "normal";
  double duration = -1, latency_ms = 50, cal_scale = 1.0;
  bool lockstep = false, json = false;

  CLI::App app{"toothprep-ursim: a loopback UR controller (RTDE, script port, primary interface with the arm's "
               "calibration, dashboard server) for tests and demos. Listens on 127.0.0.1 only.",
               "toothprep-ursim"};
  app.footer(exit_codes_text);
  app.set_version_flag("--version", std::string("toothprep-ursim ") + TOOTHPREP_VERSION);
  app.add_option("--rtde-port", o.rtde_port, "RTDE port (0 = any free port)")->capture_default_str();
  app.add_option("--script-port", o.script_port, "script (secondary) port")->capture_default_str();
  app.add_option("--primary-port", o.primary_port, "primary interface port (kinematics information)")->capture_default_str();
  app.add_option("--dashboard-port", o.dashboard_port, "dashboard server port")->capture_default_str();
  app.add_option("--port-file", port_file, "write 'RTDE SCRIPT PRIMARY DASHBOARD' ports there once listening");
  app.add_flag("--json", json, "print the ports and settings as JSON once listening, and a summary on exit");
  app.add_option("--time-scale", o.time_scale, "controller time runs X times real time")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_flag("--lockstep", lockstep, "each cycle waits for the client's reply (deterministic tests)");
  app.add_option("--robot", robot_spec, "arm: ur3e, ur5e, ur10e or dh:FILE")->capture_default_str();
  app.add_option("--calibration", calibration,
                 "the arm's factory calibration: example (non-nominal, tenths of a mm / mrad), nominal, or a DH "
                 "file with a checksum line")->capture_default_str();
  app.add_option("--calibration-scale", cal_scale, "multiplies the example calibration's corrections")->capture_default_str();
  app.add_flag("--corrupt-checksum", o.corrupt_checksum, "serve a kinematics checksum that is not the arm's");
  app.add_option("--write-calibration", write_cal, "write the served calibration as a DH file (with checksums)");
  app.add_option("--fault", fault, "disconnect protective_stop freeze malformed latency safety_status_change "
                                   "program_pause joint_offset speed_slider")->capture_default_str();
  app.add_option("--fault-at-cycle", o.fault_at_cycle, "trigger the fault at this controller cycle");
  app.add_option("--fault-at-target", o.fault_at_target, "trigger the fault when this many targets were applied");
  app.add_option("--malformed", malformed, "short_length | unknown_type | short_payload | oversize")
      ->check(CLI::IsMember({"short_length", "unknown_type", "short_payload", "oversize"}))->capture_default_str();
  app.add_option("--latency-ms", latency_ms, "latency fault: added delay per package")->capture_default_str();
  app.add_option("--joint-offset-rad", o.joint_offset_rad, "joint_offset fault: offset on joint 1")->capture_default_str();
  app.add_option("--speed-scaling", o.fault_speed_scaling, "speed_slider fault: the new speed scaling")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_option("--resume-after-cycles", o.resume_after_cycles, "program_pause fault: resume after N cycles (-1: never)")
      ->capture_default_str();
  app.add_option("--in-use", o.in_use_field, "an input field a fieldbus owns (its setup answers IN_USE)");
  app.add_flag("--local-control", [&](std::int64_t) { o.remote_control = false; }, "the arm is in Local control");
  app.add_option("--robot-mode", robot_mode, "initial robot mode")
      ->check(CLI::IsMember({"power_off", "idle", "running"}))->capture_default_str();
  app.add_option("--safety", safety, "initial safety status")
      ->check(CLI::IsMember({"normal", "reduced", "protective_stop", "recovery", "safeguard_stop",
                             "system_emergency_stop", "robot_emergency_stop", "violation", "fault"}))
      ->capture_default_str();
  app.add_option("--unlock-delay-s", o.unlock_delay_s, "protective-stop unlock refused earlier than this")->capture_default_str();
  app.add_option("--power-on-delay-s", o.power_on_delay_s, "power on / brake release take this long")->capture_default_str();
  app.add_option("--q", q_text, "initial joints q1,..,q6 (rad)");
  app.add_option("--duration", duration, "exit after S seconds of wall time (default: until SIGINT/SIGTERM)");
  app.add_option("--log", log_file, "write the event log there on exit");
  try {
    app.parse(argc, argv);
    if (!q_text.empty()) o.q_initial = parse_q(q_text);
    o.fault = parse_sim_fault(fault);
    if (o.fault != SimFault::none && o.fault_at_cycle < 0 && o.fault_at_target < 0)
      throw CLI::ValidationError("--fault", "needs --fault-at-cycle or --fault-at-target");
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : exit_usage;
  } catch (const InputError& e) {
    std::fprintf(stderr, "toothprep-ursim: %s\n", e.what());
    return exit_usage;
  }
  if (lockstep) o.time_scale = 0;
  o.latency_s = latency_ms / 1000.0;
  o.malformed_kind = malformed == "short_length"   ? MalformedKind::short_length
                     : malformed == "unknown_type" ? MalformedKind::unknown_type
                     : malformed == "oversize"     ? MalformedKind::oversize
                                                   : MalformedKind::short_payload;
  o.robot_mode = mode_code(robot_mode);
  o.safety = safety_code(safety);
  try {
    const auto robot = pose::parse_robot_spec(robot_spec);
    if (const auto* ur = std::get_if<pose::UrModel<double>>(&robot)) {
      o.nominal = *ur;
      if (calibration == "example") o.calibration = pose::example_calibration(*ur, cal_scale);
      else if (calibration == "nominal") o.calibration = pose::nominal_calibration(*ur, {1, 2, 3, 4, 5, 6});
      else {
        std::array<std::uint32_t, 6> ck{};
        bool has = false;
        const auto m = pose::read_dh_file<double>(calibration, &ck, &has);
        o.calibration = pose::calibration_of(m, ck);
      }
    } else {
      o.arm = std::get<pose::DhModel<double>>(robot);
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : exit_usage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "toothprep-ursim: %s\n", e.what());
    return exit_input;
  }
  UrSim sim(o);
  try {
    sim.start();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "toothprep-ursim: %s\n", e.what());
    return exit_port;
  }
  if (!write_cal.empty()) {
    auto c = sim.served_calibration();
    std::ofstream f(write_cal);
    f << pose::format_dh(pose::calibrated_model(o.nominal, c, std::string(o.nominal.name) + " (simulated arm)"),
                         robot_spec.rfind("dh:", 0) == 0 ? "auto" : robot_spec, &c.checksum);
    if (!f) {
      std::fprintf(stderr, "toothprep-ursim: %s: cannot write\n", write_cal.c_str());
      sim.stop();
      return exit_input;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (json) {
    nlohmann::json j = {{"tool", "toothprep-ursim"},
                        {"version", TOOTHPREP_VERSION},
                        {"ports",
                         {{"rtde", sim.rtde_port()},
                          {"script", sim.script_port()},
                          {"primary", sim.primary_port()},
                          {"dashboard", sim.dashboard_port()}}},
                        {"robot", std::string(pose::model_name(sim.true_model()))},
                        {"remote_control", o.remote_control},
                        {"clock", o.time_scale > 0 ? "paced" : "lockstep"}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("toothprep-ursim: RTDE 127.0.0.1:%u, script %u, primary %u, dashboard %u, %s, %s\n", sim.rtde_port(),
                sim.script_port(), sim.primary_port(), sim.dashboard_port(), std::string(sim.true_model().name).c_str(),
                o.time_scale > 0 ? ("time scale " + std::to_string(o.time_scale)).c_str() : "lock-step");
  }
  std::fflush(stdout);
  if (!port_file.empty()) {
    const std::string tmp = port_file + ".tmp";
    std::ofstream(tmp) << sim.rtde_port() << " " << sim.script_port() << " " << sim.primary_port() << " "
                       << sim.dashboard_port() << "\n";
    std::rename(tmp.c_str(), port_file.c_str());
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (duration > 0 && std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(duration)) break;
  }
  sim.stop();
  if (!log_file.empty()) {
    std::ofstream f(log_file);
    for (const auto& e : sim.events())
      f << e.cycle << " " << to_string(e.kind) << " " << e.value << " " << e.detail << "\n";
  }
  if (json) std::printf("%s\n", nlohmann::json({{"stopped_at_cycle", sim.cycle()}}).dump().c_str());
  else std::printf("toothprep-ursim: stopped at cycle %lld\n", sim.cycle());
  return 0;
}
