// toothprep-ursim: the loopback UR3e simulator as a program (see src/ur3e/ursim.hpp).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "ur3e/ursim.hpp"

using namespace toothprep::ur3e;

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

const char* usage =
    "usage: toothprep-ursim [options]   (listens on 127.0.0.1 only)\n"
    "  --rtde-port N --script-port N   default 30004 / 30002; 0 = any free port\n"
    "  --port-file FILE                write 'RTDE_PORT SCRIPT_PORT' there once listening\n"
    "  --time-scale X                  controller time runs X times real time (default 1)\n"
    "  --lockstep                      each cycle waits for the client's reply (deterministic tests)\n"
    "  --fault KIND                    disconnect protective_stop freeze malformed latency\n"
    "                                  safety_status_change program_pause joint_offset\n"
    "  --fault-at-cycle N | --fault-at-target N\n"
    "  --malformed short_length|unknown_type|short_payload|oversize\n"
    "  --latency-ms X  --joint-offset-rad X  --in-use FIELD\n"
    "  --q q1,..,q6                    initial joints (rad)\n"
    "  --duration S                    exit after S seconds of wall time (default: until SIGINT/SIGTERM)\n"
    "  --log FILE                      write the event log there on exit\n";

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "toothprep-ursim: %s\n", m.c_str());
  std::exit(2);
}
}  // namespace

int main(int argc, char** argv) {
  UrSimOptions o;
  o.record_trace = false;
  std::string port_file, log_file;
  double duration = -1;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto val = [&]() -> std::string {
        if (i + 1 >= argc) die(a + " needs a value");
        return argv[++i];
      };
      if (a == "--rtde-port") o.rtde_port = static_cast<std::uint16_t>(std::stoi(val()));
      else if (a == "--script-port") o.script_port = static_cast<std::uint16_t>(std::stoi(val()));
      else if (a == "--port-file") port_file = val();
      else if (a == "--time-scale") o.time_scale = std::stod(val());
      else if (a == "--lockstep") o.time_scale = 0;
      else if (a == "--fault") o.fault = parse_sim_fault(val());
      else if (a == "--fault-at-cycle") o.fault_at_cycle = std::stoll(val());
      else if (a == "--fault-at-target") o.fault_at_target = std::stoll(val());
      else if (a == "--malformed") {
        const std::string k = val();
        if (k == "short_length") o.malformed_kind = MalformedKind::short_length;
        else if (k == "unknown_type") o.malformed_kind = MalformedKind::unknown_type;
        else if (k == "short_payload") o.malformed_kind = MalformedKind::short_payload;
        else if (k == "oversize") o.malformed_kind = MalformedKind::oversize;
        else die("unknown --malformed kind " + k);
      } else if (a == "--latency-ms") o.latency_s = std::stod(val()) / 1000.0;
      else if (a == "--joint-offset-rad") o.joint_offset_rad = std::stod(val());
      else if (a == "--in-use") o.in_use_field = val();
      else if (a == "--q") {
        std::stringstream ss(val());
        for (int j = 0; j < 6; ++j) {
          std::string t;
          if (!std::getline(ss, t, ',')) die("--q needs 6 values");
          o.q_initial[j] = std::stod(t);
        }
      } else if (a == "--duration") duration = std::stod(val());
      else if (a == "--log") log_file = val();
      else if (a == "--help" || a == "-h") { std::fputs(usage, stdout); return 0; }
      else die("unknown option " + a + "\n" + usage);
    }
    if (o.fault != SimFault::none && o.fault_at_cycle < 0 && o.fault_at_target < 0)
      die("--fault needs --fault-at-cycle or --fault-at-target");
    UrSim sim(o);
    sim.start();
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::printf("toothprep-ursim: RTDE 127.0.0.1:%u, script 127.0.0.1:%u, %s\n", sim.rtde_port(), sim.script_port(),
                o.time_scale > 0 ? ("time scale " + std::to_string(o.time_scale)).c_str() : "lock-step");
    std::fflush(stdout);
    if (!port_file.empty()) {
      const std::string tmp = port_file + ".tmp";
      std::ofstream(tmp) << sim.rtde_port() << " " << sim.script_port() << "\n";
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
    std::printf("toothprep-ursim: stopped at cycle %lld\n", sim.cycle());
    return 0;
  } catch (const std::exception& e) {
    die(e.what());
  }
}
