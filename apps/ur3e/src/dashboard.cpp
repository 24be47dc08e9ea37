#include "toothprep/ur/dashboard.hpp"

#include <array>
#include <chrono>
#include <thread>

#include "toothprep/core/error.hpp"

namespace toothprep::ur3e::dashboard {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string after_colon(const std::string& reply) {
  const auto c = reply.find(':');
  std::string s = c == std::string::npos ? reply : reply.substr(c + 1);
  const auto b = s.find_first_not_of(' ');
  return b == std::string::npos ? std::string() : s.substr(b);
}
std::string first_word(const std::string& s) { return s.substr(0, s.find(' ')); }
bool starts_with(const std::string& s, std::string_view p) { return s.rfind(p, 0) == 0; }
}  // namespace

std::string_view to_string(PreflightIssue i) {
  switch (i) {
    case PreflightIssue::none: return "none";
    case PreflightIssue::local_control: return "local_control";
    case PreflightIssue::powered_off: return "powered_off";
    case PreflightIssue::brakes_engaged: return "brakes_engaged";
    case PreflightIssue::booting: return "booting";
    case PreflightIssue::protective_stop: return "protective_stop";
    case PreflightIssue::emergency_stop: return "emergency_stop";
    case PreflightIssue::safeguard_stop: return "safeguard_stop";
    case PreflightIssue::safety_fault: return "safety_fault";
    case PreflightIssue::reduced_mode: return "reduced_mode";
    case PreflightIssue::recovery_mode: return "recovery_mode";
    case PreflightIssue::program_running: return "program_running";
    case PreflightIssue::not_ready: return "not_ready";
    case PreflightIssue::unexpected_reply: return "unexpected_reply";
  }
  return "unknown";
}

void DashboardClient::connect(const std::string& host, std::uint16_t port, double timeout_s) {
  peer_ = host + ":" + std::to_string(port);
  sock_ = net::connect_tcp(host, port, timeout_s);
  buf_.clear();
  const std::string hello = read_line(timeout_s);
  if (!starts_with(hello, "Connected: Universal Robots Dashboard Server")) {
    sock_.close();
    throw IoError("dashboard " + peer_ + ": unexpected greeting '" + hello + "' (not a UR dashboard server)");
  }
}

std::string DashboardClient::read_line(double timeout_s) {
  const double deadline = now_s() + timeout_s;
  std::array<std::uint8_t, 1024> b{};
  while (true) {
    if (const auto nl = buf_.find('\n'); nl != std::string::npos) {
      std::string line = buf_.substr(0, nl);
      buf_.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    if (buf_.size() > 65536) throw IoError("dashboard " + peer_ + ": reply line too long");
    const double left = deadline - now_s();
    if (left <= 0) throw IoError("dashboard " + peer_ + ": no reply within " + std::to_string(timeout_s) + " s");
    const long n = net::recv_some(sock_, b, left);
    if (n == 0) {
      sock_.close();
      throw IoError("dashboard " + peer_ + ": connection closed");
    }
    if (n > 0) buf_.append(reinterpret_cast<const char*>(b.data()), static_cast<std::size_t>(n));
  }
}

std::string DashboardClient::command(const std::string& cmd, double timeout_s) {
  if (!connected()) throw IoError("dashboard: not connected");
  const std::string line = cmd + "\n";
  net::send_all(sock_, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(line.data()), line.size()));
  return read_line(timeout_s);
}

namespace {

struct Flow {
  DashboardClient& c;
  const PreflightOptions& o;
  PreflightReport& r;

  std::string ask(const std::string& cmd) {
    const std::string a = c.command(cmd);
    r.log.push_back("> " + cmd + "  < " + a);
    return a;
  }
  bool fail(PreflightIssue i, std::string problem, std::string action) {
    r.ready = false;
    r.issue = i;
    r.problem = std::move(problem);
    r.action = std::move(action);
    return false;
  }
  bool expect(const std::string& cmd, std::string_view prefix) {
    const std::string a = ask(cmd);
    if (starts_with(a, prefix)) return true;
    return fail(PreflightIssue::unexpected_reply, "the dashboard refused '" + cmd + "': " + a,
                "Check the teach pendant for a pop-up or the cause named in the reply, then run again.");
  }
  /// Polls `query` until its value (after the colon) is one of `want` or the timeout passes.
  std::string wait_for(const std::string& query, std::initializer_list<std::string_view> want) {
    const double end = now_s() + o.settle_timeout_s;
    std::string v;
    while (true) {
      v = after_colon(c.command(query));
      for (auto w : want)
        if (v == w) {
          r.log.push_back("> " + query + "  < " + v);
          return v;
        }
      if (now_s() > end) {
        r.log.push_back("> " + query + "  < " + v + " (timed out)");
        return v;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_interval_s));
    }
  }

  bool safety() {
    std::string s = after_colon(ask("safetystatus"));
    r.safety_status = s;
    if (s == "NORMAL") return true;
    if (s == "PROTECTIVE_STOP") {
      if (!o.unlock_protective_stop)
        return fail(PreflightIssue::protective_stop, "The arm is in a protective stop.",
                    "Find and remove what stopped it (a collision, a limit), then tap 'Enable' on the pop-up of the "
                    "teach pendant — or, after inspecting, run again with --unlock-protective-stop (UR allows the "
                    "unlock 5 s after the stop).");
      ask("close safety popup");
      const std::string a = ask("unlock protective stop");
      if (!starts_with(a, "Protective stop releasing"))
        return fail(PreflightIssue::protective_stop, "The protective stop could not be unlocked: " + a,
                    "Wait until 5 s have passed since the stop, inspect its cause, and run again (or tap 'Enable' "
                    "on the teach pendant).");
      s = wait_for("safetystatus", {"NORMAL"});
      r.safety_status = s;
      if (s != "NORMAL")
        return fail(PreflightIssue::protective_stop, "The safety status is still " + s + " after the unlock.",
                    "Check the teach pendant for the cause.");
      return true;
    }
    if (s == "SYSTEM_EMERGENCY_STOP" || s == "ROBOT_EMERGENCY_STOP")
      return fail(PreflightIssue::emergency_stop, "An emergency stop is active (" + s + ").",
                  "Release the emergency-stop button (twist it out), confirm the pop-up on the teach pendant, then "
                  "power the arm on again (Initialize screen: ON, then START) or use --power-on.");
    if (s == "SAFEGUARD_STOP" || s == "AUTOMATIC_MODE_SAFEGUARD_STOP")
      return fail(PreflightIssue::safeguard_stop, "A safeguard input stops the arm (" + s + ").",
                  "Close or reset the safeguard (door, light curtain, enabling input); the arm can run once the "
                  "input is cleared.");
    if (s == "SYSTEM_THREE_POSITION_ENABLING_STOP")
      return fail(PreflightIssue::safeguard_stop, "The three-position enabling device is released (" + s + ").",
                  "Hold the enabling device in its middle position, or switch the arm to automatic mode.");
    if (s == "REDUCED")
      return fail(PreflightIssue::reduced_mode, "The arm runs in Reduced mode (a safety plane or the reduced-mode input).",
                  "Clear the reduced-mode trigger before a preparation; the plan assumes Normal mode.");
    if (s == "RECOVERY")
      return fail(PreflightIssue::recovery_mode, "The arm is outside its safety limits (Recovery mode).",
                  "Jog the arm back within its limits on the teach pendant (Move tab).");
    return fail(PreflightIssue::safety_fault, "The safety system reports " + s + ".",
                "Read the cause in the teach pendant's log, fix it, and restart the safety system (pop-up 'Restart "
                "safety' or power cycle as UR's manual says).");
  }

  bool mode() {
    std::string m = after_colon(ask("robotmode"));
    r.robot_mode = m;
    if (m == "BOOTING" || m == "POWER_ON") {
      m = wait_for("robotmode", {"IDLE", "RUNNING", "POWER_OFF"});
      r.robot_mode = m;
    }
    if (m == "POWER_OFF") {
      if (!o.power_on)
        return fail(PreflightIssue::powered_off, "The arm is powered off.",
                    "On the teach pendant tap the red button at the bottom left (Initialize), press ON, then START to "
                    "release the brakes — or run again with --power-on.");
      if (!expect("power on", "Powering on")) return false;
      m = wait_for("robotmode", {"IDLE", "RUNNING"});
      r.robot_mode = m;
      if (m != "IDLE" && m != "RUNNING")
        return fail(PreflightIssue::not_ready, "The arm did not power on (robot mode " + m + ").",
                    "Check the Initialize screen of the teach pendant.");
    }
    if (m == "IDLE") {
      if (!o.power_on)
        return fail(PreflightIssue::brakes_engaged, "The arm is powered on but its brakes are engaged.",
                    "On the Initialize screen of the teach pendant press START — or run again with --power-on. The "
                    "arm moves slightly when the brakes release.");
      if (!expect("brake release", "Brake releasing")) return false;
      m = wait_for("robotmode", {"RUNNING"});
      r.robot_mode = m;
    }
    if (m != "RUNNING")
      return fail(PreflightIssue::not_ready, "The robot mode is " + m + ", not RUNNING.",
                  m == "CONFIRM_SAFETY" ? "Confirm the safety configuration on the teach pendant."
                  : m == "BACKDRIVE"    ? "Finish the backdrive (manual brake release) on the teach pendant."
                                        : "Bring the arm to Running on the teach pendant's Initialize screen.");
    return true;
  }

  bool program() {
    const std::string a = ask("programState");
    r.program_state = a;
    const std::string w = first_word(a);
    if (w == "STOPPED") return true;
    if (w == "PLAYING" || w == "PAUSED") {
      if (!o.stop_running_program)
        return fail(PreflightIssue::program_running, "A program is " + w + " on the controller (" + a + ").",
                    "Stop it on the teach pendant (or run again with --stop-running-program).");
      return expect("stop", "Stopped");
    }
    return fail(PreflightIssue::unexpected_reply, "Unexpected program state '" + a + "'.", "Check the teach pendant.");
  }
};

}  // namespace

PreflightReport preflight(DashboardClient& c, const PreflightOptions& o) {
  PreflightReport r;
  Flow f{c, o, r};
  r.polyscope_version = f.ask("PolyscopeVersion");
  const std::string rc = f.ask("is in remote control");
  if (rc == "false") {
    r.remote_control = 0;
    f.fail(PreflightIssue::local_control,
           "The arm is in Local control, so it ignores programs sent over the network.",
           "On the teach pendant tap the Local/Remote icon at the top right and choose Remote Control (if there is "
           "no such icon, enable it first in Settings > System > Remote Control).");
    return r;
  }
  r.remote_control = rc == "true" ? 1 : -1;
  if (!f.safety() || !f.mode() || !f.program()) return r;
  r.ready = true;
  return r;
}

}  // namespace toothprep::ur3e::dashboard
