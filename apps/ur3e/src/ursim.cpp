#include "toothprep/ur/ursim.hpp"

#include <chrono>
#include <cstring>
#include <map>

#include "toothprep/robot/robot_connection.hpp"
#include "toothprep/robot/ur_state.hpp"
#include "toothprep/robot/urscript.hpp"
#include "toothprep/ur/dashboard.hpp"
#include "toothprep/ur/primary_protocol.hpp"

namespace toothprep::ur3e {

using namespace rtde;
using FT = FieldType;

std::string_view to_string(SimFault f) {
  switch (f) {
    case SimFault::none: return "none";
    case SimFault::disconnect: return "disconnect";
    case SimFault::protective_stop: return "protective_stop";
    case SimFault::freeze: return "freeze";
    case SimFault::malformed: return "malformed";
    case SimFault::latency: return "latency";
    case SimFault::safety_status_change: return "safety_status_change";
    case SimFault::program_pause: return "program_pause";
    case SimFault::joint_offset: return "joint_offset";
    case SimFault::speed_slider: return "speed_slider";
  }
  return "?";
}

SimFault parse_sim_fault(std::string_view s) {
  for (SimFault f : {SimFault::none, SimFault::disconnect, SimFault::protective_stop, SimFault::freeze,
                     SimFault::malformed, SimFault::latency, SimFault::safety_status_change, SimFault::program_pause,
                     SimFault::joint_offset, SimFault::speed_slider})
    if (to_string(f) == s) return f;
  throw InputError("unknown simulator fault '" + std::string(s) +
                   "' (disconnect, protective_stop, freeze, malformed, latency, safety_status_change, "
                   "program_pause, joint_offset, speed_slider)");
}

std::string_view to_string(SimEvent::Kind k) {
  static constexpr const char* names[] = {
      "rtde_connected", "rtde_disconnected", "program_started", "program_aborted", "program_finished",
      "script_stop", "script_unsupported", "target_received", "target_applied", "command_received",
      "commanded_stop", "watchdog_stop", "rtde_watchdog_stop", "fault_injected", "speed_limited", "text_message",
      "setup_refused", "script_refused_local", "primary_connected", "dashboard_command", "program_paused",
      "program_resumed", "powered_on", "brakes_released", "protective_stop_unlocked"};
  return names[k];
}

namespace {

/// Register field names: returns the index for prefix + N within [lo, hi], else -1.
int reg_index(std::string_view name, std::string_view prefix, int lo, int hi) {
  if (name.substr(0, prefix.size()) != prefix) return -1;
  const auto rest = name.substr(prefix.size());
  if (rest.empty() || rest.size() > 3) return -1;
  int v = 0;
  for (char c : rest) {
    if (c < '0' || c > '9') return -1;
    v = v * 10 + (c - '0');
  }
  if (rest.size() > 1 && rest[0] == '0') return -1;
  return v >= lo && v <= hi ? v : -1;
}

/// Output fields UR documents (RTDE guide; cross-checked with URCL's table), with their types.
const std::map<std::string, FT, std::less<>>& output_table() {
  static const std::map<std::string, FT, std::less<>> t = {
      {"timestamp", FT::DOUBLE}, {"target_q", FT::VECTOR6D}, {"target_qd", FT::VECTOR6D},
      {"target_qdd", FT::VECTOR6D}, {"target_current", FT::VECTOR6D}, {"target_moment", FT::VECTOR6D},
      {"actual_q", FT::VECTOR6D}, {"actual_qd", FT::VECTOR6D}, {"actual_current", FT::VECTOR6D},
      {"joint_control_output", FT::VECTOR6D}, {"actual_TCP_pose", FT::VECTOR6D}, {"actual_TCP_speed", FT::VECTOR6D},
      {"actual_TCP_force", FT::VECTOR6D}, {"target_TCP_pose", FT::VECTOR6D}, {"target_TCP_speed", FT::VECTOR6D},
      {"actual_digital_input_bits", FT::UINT64}, {"joint_temperatures", FT::VECTOR6D},
      {"actual_execution_time", FT::DOUBLE}, {"robot_mode", FT::INT32}, {"joint_mode", FT::VECTOR6INT32},
      {"safety_mode", FT::INT32}, {"safety_status", FT::INT32}, {"actual_tool_accelerometer", FT::VECTOR3D},
      {"speed_scaling", FT::DOUBLE}, {"target_speed_fraction", FT::DOUBLE}, {"actual_momentum", FT::DOUBLE},
      {"actual_main_voltage", FT::DOUBLE}, {"actual_robot_voltage", FT::DOUBLE}, {"actual_robot_current", FT::DOUBLE},
      {"actual_joint_voltage", FT::VECTOR6D}, {"actual_digital_output_bits", FT::UINT64},
      {"runtime_state", FT::UINT32}, {"elbow_position", FT::VECTOR3D}, {"elbow_velocity", FT::VECTOR3D},
      {"robot_status_bits", FT::UINT32}, {"safety_status_bits", FT::UINT32},
      {"analog_io_types", FT::UINT32}, {"standard_analog_input0", FT::DOUBLE}, {"standard_analog_input1", FT::DOUBLE},
      {"standard_analog_output0", FT::DOUBLE}, {"standard_analog_output1", FT::DOUBLE},
      {"io_current", FT::DOUBLE}, {"euromap67_input_bits", FT::UINT32}, {"euromap67_output_bits", FT::UINT32},
      {"euromap67_24V_voltage", FT::DOUBLE}, {"euromap67_24V_current", FT::DOUBLE}, {"tool_mode", FT::UINT32},
      {"tool_analog_input_types", FT::UINT32}, {"tool_analog_input0", FT::DOUBLE}, {"tool_analog_input1", FT::DOUBLE},
      {"tool_output_voltage", FT::INT32}, {"tool_output_current", FT::DOUBLE}, {"tool_temperature", FT::DOUBLE},
      {"tcp_force_scalar", FT::DOUBLE}, {"output_bit_registers0_to_31", FT::UINT32},
      {"output_bit_registers32_to_63", FT::UINT32}, {"input_bit_registers0_to_31", FT::UINT32},
      {"input_bit_registers32_to_63", FT::UINT32}, {"tcp_offset", FT::VECTOR6D}, {"payload", FT::DOUBLE},
      {"payload_cog", FT::VECTOR3D}, {"payload_inertia", FT::VECTOR6D}, {"script_control_line", FT::UINT32},
      {"ft_raw_wrench", FT::VECTOR6D}, {"tool_output_mode", FT::UINT8}, {"tool_digital_output0_mode", FT::UINT8},
      {"tool_digital_output1_mode", FT::UINT8}, {"speed_slider_mask", FT::UINT32},
      {"speed_slider_fraction", FT::DOUBLE}, {"standard_digital_output_mask", FT::UINT8},
      {"standard_digital_output", FT::UINT8}, {"configurable_digital_output_mask", FT::UINT8},
      {"configurable_digital_output", FT::UINT8}, {"external_force_torque", FT::VECTOR6D},
      {"actual_current_window", FT::VECTOR6D}, {"actual_current_as_torque", FT::VECTOR6D},
      {"target_execution_time", FT::DOUBLE}, {"control_step", FT::UINT64}, {"time_scale_source", FT::INT32},
      {"target_gravity", FT::VECTOR3D}, {"actual_TCP_acceleration", FT::VECTOR6D},
      {"target_TCP_acceleration", FT::VECTOR6D}, {"joint_position_deviation_ratio", FT::DOUBLE},
      {"collision_detection_ratio", FT::DOUBLE}, {"wrench_calc_from_currents", FT::VECTOR6D},
      {"target_base_acceleration", FT::VECTOR6D}, {"target_base_wrench", FT::VECTOR6D},
      {"actual_robot_energy_consumed", FT::DOUBLE}, {"actual_robot_braking_energy_dissipated", FT::DOUBLE},
      {"encoder0_raw", FT::INT32}, {"encoder1_raw", FT::INT32}, {"tool_digital_output_mask", FT::UINT8},
      {"tool_digital_output", FT::UINT8}, {"standard_analog_output_mask", FT::UINT8},
      {"standard_analog_output_type", FT::UINT8}, {"standard_analog_output_0", FT::DOUBLE},
      {"standard_analog_output_1", FT::DOUBLE},
  };
  return t;
}

std::optional<FT> output_type(std::string_view n) {
  const auto& t = output_table();
  if (auto it = t.find(n); it != t.end()) return it->second;
  if (reg_index(n, "output_int_register_", 0, 47) >= 0 || reg_index(n, "input_int_register_", 0, 47) >= 0)
    return FT::INT32;
  if (reg_index(n, "output_double_register_", 0, 47) >= 0 || reg_index(n, "input_double_register_", 0, 47) >= 0)
    return FT::DOUBLE;
  if (reg_index(n, "output_bit_register_", 64, 127) >= 0 || reg_index(n, "input_bit_register_", 64, 127) >= 0)
    return FT::BOOL;
  return std::nullopt;
}

std::optional<FT> input_type(std::string_view n) {
  static const std::map<std::string, FT, std::less<>> t = {
      {"speed_slider_mask", FT::UINT32}, {"speed_slider_fraction", FT::DOUBLE},
      {"standard_digital_output_mask", FT::UINT8}, {"standard_digital_output", FT::UINT8},
      {"configurable_digital_output_mask", FT::UINT8}, {"configurable_digital_output", FT::UINT8},
      {"tool_digital_output_mask", FT::UINT8}, {"tool_digital_output", FT::UINT8},
      {"standard_analog_output_mask", FT::UINT8}, {"standard_analog_output_type", FT::UINT8},
      {"standard_analog_output_0", FT::DOUBLE}, {"standard_analog_output_1", FT::DOUBLE},
      {"input_bit_registers0_to_31", FT::UINT32}, {"input_bit_registers32_to_63", FT::UINT32},
      {"external_force_torque", FT::VECTOR6D},
  };
  if (auto it = t.find(n); it != t.end()) return it->second;
  if (reg_index(n, "input_int_register_", 0, 47) >= 0) return FT::INT32;
  if (reg_index(n, "input_double_register_", 0, 47) >= 0) return FT::DOUBLE;
  if (reg_index(n, "input_bit_register_", 64, 127) >= 0) return FT::BOOL;
  return std::nullopt;
}

Vector6d to_v6(const pose::JointVector<double>& q) {
  Vector6d v;
  for (int j = 0; j < 6; ++j) v[static_cast<std::size_t>(j)] = q[j];
  return v;
}

Vector6d ur_pose(const Isometry3<double>& X_mm) {
  const Eigen::AngleAxisd aa(X_mm.linear());
  const Vec3<double> rv = aa.axis() * aa.angle();
  const Vec3<double> t = X_mm.translation() / 1000.0;
  return {t.x(), t.y(), t.z(), rv.x(), rv.y(), rv.z()};
}

double num_param(const std::string& line, const std::string& key, double dflt) {
  const auto p = line.find(key + "=");
  if (p == std::string::npos) return dflt;
  try {
    return std::stod(line.substr(p + key.size() + 1));
  } catch (...) {
    return dflt;
  }
}

}  // namespace

std::vector<std::string> known_output_fields() {
  std::vector<std::string> out;
  for (const auto& [k, v] : output_table()) out.push_back(k);
  return out;
}

namespace {
std::string ur_model_word(const std::string& name) {
  // "UR3e" -> "UR3" (the dashboard's `get robot model` answers the family).
  std::string s = name;
  if (!s.empty() && (s.back() == 'e' || s.back() == 'E')) s.pop_back();
  return s.empty() ? "UR" : s;
}
}  // namespace

struct UrSim::Conn {
  net::Socket sock;
  std::mutex send_m;
  int protocol = 1;
  std::optional<Recipe> output;
  int divisor = 1;
  std::vector<Recipe> inputs;
  std::vector<std::string> owned;
  bool started = false;
  std::atomic<bool> alive{true};
  void send(const std::vector<std::uint8_t>& b) {
    std::lock_guard lk(send_m);
    if (!alive) return;
    try {
      net::send_all(sock, b);
    } catch (...) {
      alive = false;
    }
  }
};

UrSim::UrSim(UrSimOptions opt) : opt_(std::move(opt)) {
  q_ = q_cmd_ = opt_.q_initial;
  in_int_updated_.fill(-1);
  if (opt_.arm) {
    model_ = *opt_.arm;
    std::array<std::uint32_t, 6> ck{0x11111111u, 0x22222222u, 0x33333333u, 0x44444444u, 0x55555555u, 0x66666666u};
    served_ = pose::calibration_of(model_, ck);
  } else {
    served_ = opt_.calibration ? *opt_.calibration : pose::example_calibration(opt_.nominal);
    model_ = pose::calibrated_model(opt_.nominal, served_);
  }
  if (opt_.corrupt_checksum) served_.checksum[2] ^= 0x00010000u;
  tcp_ = opt_.X_FC;
  robot_mode_ = mode_target_ = opt_.robot_mode;
  safety_mode_ = safety_status_ = opt_.safety;
  if (opt_.safety == robot::ur::safety_protective_stop) protective_stop_cycle_ = 0;
  remote_ = opt_.remote_control;
}

UrSim::~UrSim() { stop(); }

void UrSim::start() {
  if (running_) return;
  rtde_listen_ = net::listen_loopback(opt_.rtde_port, rtde_port_);
  script_listen_ = net::listen_loopback(opt_.script_port, script_port_);
  primary_listen_ = net::listen_loopback(opt_.primary_port, primary_port_);
  dashboard_listen_ = net::listen_loopback(opt_.dashboard_port, dashboard_port_);
  running_ = true;
  threads_.emplace_back([this] { accept_rtde(); });
  threads_.emplace_back([this] { accept_script(); });
  threads_.emplace_back([this] { accept_primary(); });
  threads_.emplace_back([this] { accept_dashboard(); });
  threads_.emplace_back([this] { cycle_loop(); });
}

void UrSim::stop() {
  if (!running_.exchange(false)) return;
  cv_.notify_all();
  {
    std::lock_guard lk(m_);
    for (auto& c : conns_) { c->alive = false; c->sock.shutdown(); }
    for (auto& s : side_socks_) s->shutdown();
  }
  for (auto& t : threads_) t.join();
  threads_.clear();
  std::vector<std::thread> ct;
  {
    std::lock_guard lk(m_);
    ct.swap(conn_threads_);
  }
  for (auto& t : ct) t.join();
}

void UrSim::spawn(std::thread t) {
  std::lock_guard lk(m_);
  conn_threads_.push_back(std::move(t));
}

void UrSim::log_locked(SimEvent::Kind k, std::int32_t v, std::string d) {
  events_.push_back(SimEvent{cycle_, k, v, std::move(d)});
  cv_.notify_all();
}

void UrSim::inject(SimFault f) {
  std::lock_guard lk(m_);
  trigger_fault_locked(f);
}

void UrSim::set_speed_scaling(double s) {
  std::lock_guard lk(m_);
  speed_scaling_ = std::clamp(s, 0.0, 1.0);
}

long long UrSim::cycle() const { std::lock_guard lk(m_); return cycle_; }
long long UrSim::fault_cycle() const { std::lock_guard lk(m_); return fault_cycle_; }
long long UrSim::last_motion_cycle() const { std::lock_guard lk(m_); return last_motion_cycle_; }
bool UrSim::program_running() const { std::lock_guard lk(m_); return prog_running_; }
std::vector<SimEvent> UrSim::events() const { std::lock_guard lk(m_); return events_; }
std::vector<TraceSample> UrSim::trace() const { std::lock_guard lk(m_); return trace_; }
pose::JointVector<double> UrSim::actual_q() const { std::lock_guard lk(m_); return q_; }
pose::UrCalibration UrSim::served_calibration() const { return served_; }
Isometry3<double> UrSim::tcp() const { std::lock_guard lk(m_); return tcp_; }
double UrSim::payload_kg() const { std::lock_guard lk(m_); return payload_kg_; }
Vec3<double> UrSim::payload_cog_mm() const { std::lock_guard lk(m_); return payload_cog_mm_; }
std::int32_t UrSim::safety_status() const { std::lock_guard lk(m_); return safety_status_; }
std::int32_t UrSim::robot_mode() const { std::lock_guard lk(m_); return robot_mode_; }

bool UrSim::wait_for_event(SimEvent::Kind k, double timeout_s) const {
  std::unique_lock lk(m_);
  return cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] {
    for (const auto& e : events_)
      if (e.kind == k) return true;
    return false;
  });
}

void UrSim::trigger_fault_locked(SimFault f) {
  if (f == SimFault::none) return;
  fault_cycle_ = cycle_;
  fault_fired_ = true;
  log_locked(SimEvent::fault_injected, 0, std::string(to_string(f)));
  switch (f) {
    case SimFault::none: break;
    case SimFault::disconnect: disconnect_ = true; break;
    case SimFault::protective_stop:
      safety_mode_ = safety_status_ = robot::ur::safety_protective_stop;
      protective_stop_cycle_ = cycle_;
      if (prog_running_) {
        prog_paused_ = true;
        runtime_state_ = robot::ur::runtime_paused;
      }
      break;
    case SimFault::freeze: freeze_ = true; break;
    case SimFault::malformed: send_malformed_ = true; break;
    case SimFault::latency: latency_ = true; break;
    case SimFault::safety_status_change: safety_mode_ = safety_status_ = robot::ur::safety_reduced; break;
    case SimFault::program_pause:
      prog_paused_ = true;
      pause_cycle_ = cycle_;
      runtime_state_ = robot::ur::runtime_paused;
      log_locked(SimEvent::program_paused);
      break;
    case SimFault::joint_offset: joint_offset_ = true; break;
    case SimFault::speed_slider: speed_scaling_ = std::clamp(opt_.fault_speed_scaling, 0.0, 1.0); break;
  }
}

// ---- RTDE side ---------------------------------------------------------------------------------

void UrSim::accept_rtde() {
  while (running_) {
    net::Socket s = net::accept_with_timeout(rtde_listen_, 0.05);
    if (!s.valid()) continue;
    auto c = std::make_shared<Conn>();
    c->sock = std::move(s);
    std::lock_guard lk(m_);
    conns_.push_back(c);
    log_locked(SimEvent::rtde_connected);
    conn_threads_.emplace_back([this, c] { serve_rtde(c); });
  }
}

void UrSim::serve_rtde(std::shared_ptr<Conn> c) {
  FrameParser parser;
  std::array<std::uint8_t, 4096> buf{};
  while (running_ && c->alive) {
    long n;
    try {
      n = net::recv_some(c->sock, buf, 0.05);
    } catch (...) {
      break;
    }
    if (n == 0) break;
    if (n < 0) continue;
    parser.push(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)));
    try {
      while (auto f = parser.next()) handle_frame(*c, *f);
    } catch (const std::exception& e) {
      // Unrecoverable framing error: tell the client and drop it, as a controller would.
      c->send(encode_controller_text_message({std::string("RTDE: ") + e.what(), "RTDE", 1}, c->protocol));
      break;
    }
  }
  std::lock_guard lk(m_);
  c->alive = false;
  c->sock.shutdown();
  c->owned.clear();
  log_locked(SimEvent::rtde_disconnected);
  cv_.notify_all();
}

void UrSim::handle_frame(Conn& c, const Frame& f) {
  switch (f.package_type()) {
    case PackageType::request_protocol_version: {
      std::uint16_t v = 0;
      try { v = decode_protocol_version_request(f); } catch (...) {}
      const bool ok = v >= 1 && v <= opt_.max_protocol;
      if (ok) c.protocol = v;
      c.send(encode_accepted(PackageType::request_protocol_version, ok));
      return;
    }
    case PackageType::get_urcontrol_version:
      c.send(encode_controller_version(opt_.version));
      return;
    case PackageType::control_package_setup_outputs: {
      const auto req = decode_setup_outputs_request(f, c.protocol);
      std::vector<std::string> types;
      bool ok = !req.names.empty();
      Recipe r;
      for (const auto& n : req.names) {
        const auto t = output_type(n);
        types.emplace_back(t ? std::string(to_string(*t)) : "NOT_FOUND");
        if (t) r.types.push_back(*t);
        ok = ok && t.has_value();
      }
      std::lock_guard lk(m_);
      r.names = req.names;
      r.id = 1;   // one output recipe per connection
      double freq = c.protocol >= 2 ? req.frequency_hz : 500.0;
      if (!(freq > 0) || freq > 500) {
        c.send(encode_controller_text_message({"RTDE: output frequency out of range (0, 500] Hz", "RTDE", 1}, c.protocol));
        ok = false;
        freq = 500;
      }
      if (ok) {
        c.output = r;
        c.divisor = std::max(1, static_cast<int>(std::lround(500.0 / freq)));
      } else {
        c.output.reset();
        log_locked(SimEvent::setup_refused, 0, "output setup");
      }
      c.send(encode_setup_reply(PackageType::control_package_setup_outputs, c.protocol >= 2, ok ? r.id : 0, types));
      return;
    }
    case PackageType::control_package_setup_inputs: {
      const auto names = decode_setup_inputs_request(f);
      std::lock_guard lk(m_);
      std::vector<std::string> types;
      bool ok = !names.empty();
      Recipe r;
      for (const auto& n : names) {
        const auto t = input_type(n);
        bool in_use = n == opt_.in_use_field;
        for (const auto& other : conns_)
          if (other.get() != &c && other->alive)
            for (const auto& o : other->owned) in_use = in_use || o == n;
        if (!t) types.emplace_back("NOT_FOUND");
        else if (in_use) types.emplace_back("IN_USE");
        else { types.emplace_back(to_string(*t)); r.types.push_back(*t); }
        ok = ok && t && !in_use;
      }
      if (ok) {
        r.names = names;
        r.id = static_cast<std::uint8_t>(c.inputs.size() + 1);
        c.inputs.push_back(r);
        for (const auto& n : names) c.owned.push_back(n);
      } else {
        log_locked(SimEvent::setup_refused, 0, "input setup");
      }
      c.send(encode_setup_reply(PackageType::control_package_setup_inputs, true, ok ? r.id : 0, types));
      return;
    }
    case PackageType::control_package_start: {
      std::lock_guard lk(m_);
      const bool ok = c.output.has_value() || !c.inputs.empty();
      c.started = ok;
      c.send(encode_accepted(PackageType::control_package_start, ok));
      return;
    }
    case PackageType::control_package_pause: {
      std::lock_guard lk(m_);
      c.started = false;
      c.send(encode_accepted(PackageType::control_package_pause, true));
      return;
    }
    case PackageType::text_message: {
      TextMessage m;
      try { m = decode_client_text_message(f); } catch (const std::exception& e) { m.message = e.what(); }
      std::lock_guard lk(m_);
      log_locked(SimEvent::text_message, m.level, m.source + ": " + m.message);
      return;
    }
    case PackageType::data_package: {
      const std::uint8_t id = data_package_recipe_id(f);
      std::lock_guard lk(m_);
      if (id == 0 || id > c.inputs.size()) {
        c.send(encode_controller_text_message({"RTDE: unknown input recipe id " + std::to_string(id), "RTDE", 1}, c.protocol));
        return;
      }
      const Recipe& r = c.inputs[id - 1u];
      DataPackage p;
      try {
        p = decode_data_package(f, r);
      } catch (const std::exception& e) {
        c.send(encode_controller_text_message({std::string("RTDE: ") + e.what(), "RTDE", 1}, c.protocol));
        return;
      }
      bool motion = false;
      for (std::size_t i = 0; i < r.names.size(); ++i) {
        const auto& n = r.names[i];
        if (int k = reg_index(n, "input_int_register_", 0, 47); k >= 0) {
          in_int_[static_cast<std::size_t>(k)] = std::get<std::int32_t>(p.values[i]);
          in_int_updated_[static_cast<std::size_t>(k)] = cycle_;
        } else if (int kd = reg_index(n, "input_double_register_", 0, 47); kd >= 0) {
          in_double_[static_cast<std::size_t>(kd)] = std::get<double>(p.values[i]);
          if (kd >= R_ && kd < R_ + 6) motion = true;
        }
      }
      if (motion) log_locked(SimEvent::target_received, in_int_[static_cast<std::size_t>(R_)]);
      else log_locked(SimEvent::command_received, in_int_[static_cast<std::size_t>(R_ + 1)]);
      ++inputs_since_publish_;
      cv_.notify_all();
      return;
    }
  }
}

// ---- script side -------------------------------------------------------------------------------

void UrSim::accept_script() {
  while (running_) {
    net::Socket s = net::accept_with_timeout(script_listen_, 0.05);
    if (!s.valid()) continue;
    serve_script(std::move(s));   // programs are short; one at a time, as the controller takes them
  }
}

void UrSim::serve_script(net::Socket s) {
  std::string text;
  std::array<std::uint8_t, 4096> buf{};
  const auto t_end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (running_ && std::chrono::steady_clock::now() < t_end) {
    long n;
    try { n = net::recv_some(s, buf, 0.05); } catch (...) { break; }
    if (n == 0) break;
    if (n > 0) text.append(reinterpret_cast<const char*>(buf.data()), static_cast<std::size_t>(n));
    if (text.size() > 1 << 20) break;
  }
  if (text.empty()) return;
  std::lock_guard lk(m_);
  handle_script_locked(text);
}

void UrSim::handle_script_locked(const std::string& text) {
  if (!remote_) {
    // e-Series in Local control: programs from the network are dropped without an answer.
    log_locked(SimEvent::script_refused_local, 0, text.substr(0, 120));
    return;
  }
  if (prog_running_) {
    prog_running_ = false;
    prog_paused_ = false;
    following_ = false;
    runtime_state_ = robot::ur::runtime_stopped;
    log_locked(SimEvent::program_aborted, 0, "a new program arrived");
  }
  const auto tag = text.find(robot::control_program_tag);
  if (tag != std::string::npos) {
    if (robot_mode_ != robot::ur::robot_mode_running || safety_status_ != robot::ur::safety_normal) {
      log_locked(SimEvent::script_unsupported, 0, "not started: robot mode " + robot::robot_mode_text(robot_mode_) +
                                                      ", safety " + robot::safety_mode_text(safety_status_));
      return;
    }
    const auto eol = text.find('\n', tag);
    const std::string line = text.substr(tag, eol == std::string::npos ? std::string::npos : eol - tag);
    R_ = std::clamp(static_cast<int>(num_param(line, "register_offset", 24)), 0, 42);
    watchdog_cycles_ = std::max(1, static_cast<int>(num_param(line, "watchdog_cycles", 2)));
    rtde_watchdog_hz_ = num_param(line, "rtde_watchdog_hz", 10);
    if (const auto t = robot::parse_set_tcp(text)) tcp_ = robot::from_ur_pose(*t);
    if (const auto p = robot::parse_set_payload(text)) {
      payload_kg_ = p->first;
      payload_cog_mm_ = Vec3<double>(p->second[0], p->second[1], p->second[2]) * 1000.0;
    }
    const auto uR = static_cast<std::size_t>(R_);
    out_int_[uR] = in_int_[uR];
    out_int_[uR + 1] = static_cast<std::int32_t>(robot::ProgramStatus::ready);
    last_seq_ = in_int_[uR];
    in_int_updated_[uR + 1] = cycle_;
    stale_ = 0;
    servo_acc_ = 0;
    following_ = false;
    armed_ = false;
    prog_paused_ = false;
    prog_running_ = true;
    last_apply_cycle_ = cycle_;
    runtime_state_ = robot::ur::runtime_playing;
    log_locked(SimEvent::program_started, R_, line);
    return;
  }
  if (text.find("stopl(") != std::string::npos || text.find("stopj(") != std::string::npos) {
    log_locked(SimEvent::script_stop, 0, text.substr(0, 120));
    return;
  }
  log_locked(SimEvent::script_unsupported, 0, text.substr(0, 120));
}

// ---- primary interface ---------------------------------------------------------------------------

void UrSim::accept_primary() {
  while (running_) {
    net::Socket s = net::accept_with_timeout(primary_listen_, 0.05);
    if (!s.valid()) continue;
    auto sp = std::make_shared<net::Socket>(std::move(s));
    {
      std::lock_guard lk(m_);
      side_socks_.push_back(sp);
      log_locked(SimEvent::primary_connected);
    }
    spawn(std::thread([this, sp] { serve_primary(sp); }));
  }
}

void UrSim::serve_primary(std::shared_ptr<net::Socket> s) {
  // A version message, then robot state messages at 10 Hz (wall clock), each with an opaque robot
  // mode data sub-package (which a client must skip) and the kinematics information.
  try {
    const auto v = primary::encode_version_message("URControl", static_cast<std::uint8_t>(opt_.version.major),
                                                   static_cast<std::uint8_t>(opt_.version.minor),
                                                   static_cast<std::int32_t>(opt_.version.bugfix),
                                                   static_cast<std::int32_t>(opt_.version.build));
    net::send_all(*s, v);
    std::vector<std::uint8_t> mode_data(46, 0);
    while (running_) {
      std::vector<std::uint8_t> payload = primary::encode_subpackage(0, mode_data);
      const auto k = primary::encode_kinematics_info(served_);
      payload.insert(payload.end(), k.begin(), k.end());
      net::send_all(*s, primary::encode_package(primary::robot_state_message, payload));
      std::array<std::uint8_t, 256> buf{};
      const long n = net::recv_some(*s, buf, 0.1);   // waits 100 ms; the client sends nothing we need
      if (n == 0) break;
    }
  } catch (...) {
  }
}

// ---- dashboard server ----------------------------------------------------------------------------

void UrSim::accept_dashboard() {
  while (running_) {
    net::Socket s = net::accept_with_timeout(dashboard_listen_, 0.05);
    if (!s.valid()) continue;
    auto sp = std::make_shared<net::Socket>(std::move(s));
    {
      std::lock_guard lk(m_);
      side_socks_.push_back(sp);
    }
    spawn(std::thread([this, sp] { serve_dashboard(sp); }));
  }
}

void UrSim::serve_dashboard(std::shared_ptr<net::Socket> s) {
  auto send_line = [&](const std::string& l) {
    const std::string t = l + "\n";
    net::send_all(*s, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(t.data()), t.size()));
  };
  try {
    send_line(dashboard::banner);
    std::string buf;
    std::array<std::uint8_t, 512> b{};
    while (running_) {
      const long n = net::recv_some(*s, b, 0.05);
      if (n == 0) break;
      if (n < 0) continue;
      buf.append(reinterpret_cast<const char*>(b.data()), static_cast<std::size_t>(n));
      if (buf.size() > 4096) break;
      std::size_t nl;
      bool quit = false;
      while ((nl = buf.find('\n')) != std::string::npos) {
        std::string cmd = buf.substr(0, nl);
        buf.erase(0, nl + 1);
        if (!cmd.empty() && cmd.back() == '\r') cmd.pop_back();
        std::string reply;
        {
          std::lock_guard lk(m_);
          reply = dashboard_reply_locked(cmd, quit);
          log_locked(SimEvent::dashboard_command, 0, cmd + " -> " + reply);
        }
        send_line(reply);
        if (quit) break;
      }
      if (quit) break;
    }
  } catch (...) {
  }
  s->shutdown();
}

std::string UrSim::dashboard_reply_locked(const std::string& cmd, bool& quit) {
  using namespace robot;
  const std::string mode(robot_mode_name(robot_mode_));
  const std::string safety(safety_mode_name(safety_status_));
  auto program_state = [&]() -> std::string {
    if (!prog_running_) return opt_.program_state + " <unnamed>";
    return std::string(prog_paused_ ? "PAUSED" : "PLAYING") + " toothprep_control";
  };
  // Commands that change the arm's state need remote control on an e-Series controller.
  static const char* needs_remote[] = {"power on", "power off", "brake release", "unlock protective stop",
                                       "close safety popup", "play", "pause", "stop", "restart safety", "load"};
  if (!remote_)
    for (const char* c : needs_remote)
      if (cmd.rfind(c, 0) == 0) return "Command is not allowed due to safety reasons: the robot is not in remote control";
  if (cmd == "PolyscopeVersion") return "URSoftware " + opt_.version.to_string() + " (simulated)";
  if (cmd == "is in remote control") return remote_ ? "true" : "false";
  if (cmd == "robotmode") return "Robotmode: " + mode;
  if (cmd == "safetystatus") return "Safetystatus: " + safety;
  if (cmd == "safetymode") return "Safetymode: " + safety;
  if (cmd == "programState") return program_state();
  if (cmd == "running") return std::string("Program running: ") + (prog_running_ && !prog_paused_ ? "true" : "false");
  if (cmd == "get robot model") return ur_model_word(std::string(opt_.nominal.name));
  if (cmd == "get serial number") return "20235500001";
  if (cmd == "close popup") return "closing popup";
  if (cmd == "close safety popup") return "closing safety popup";
  if (cmd == "quit") { quit = true; return "Disconnected"; }
  if (cmd == "power on") {
    if (robot_mode_ == ur::robot_mode_running || robot_mode_ == 5) return "Powering on";
    if (safety_status_ != ur::safety_normal) return "Failed to execute: power on (safety status " + safety + ")";
    robot_mode_ = 2;   // BOOTING
    mode_target_ = 5;  // IDLE
    mode_change_cycle_ = cycle_ + static_cast<long long>(opt_.power_on_delay_s / 0.002);
    return "Powering on";
  }
  if (cmd == "power off") {
    robot_mode_ = mode_target_ = 3;
    mode_change_cycle_ = -1;
    return "Powering off";
  }
  if (cmd == "brake release") {
    if (robot_mode_ == ur::robot_mode_running) return "Brake releasing";
    if (robot_mode_ != 5) return "Failed to execute: brake release (robot mode " + mode + ")";
    robot_mode_ = 6;   // BACKDRIVE while the brakes open
    mode_target_ = ur::robot_mode_running;
    mode_change_cycle_ = cycle_ + static_cast<long long>(opt_.brake_release_delay_s / 0.002);
    return "Brake releasing";
  }
  if (cmd == "unlock protective stop") {
    if (safety_status_ != ur::safety_protective_stop) return "Protective stop releasing";
    if (static_cast<double>(cycle_ - protective_stop_cycle_) * 0.002 < opt_.unlock_delay_s)
      return "Cannot unlock protective stop until 5s after occurrence. Always inspect cause of protective stop before "
             "unlocking";
    safety_mode_ = safety_status_ = ur::safety_normal;
    log_locked(SimEvent::protective_stop_unlocked);
    return "Protective stop releasing";
  }
  if (cmd == "stop") {
    if (!prog_running_) return "Failed to execute: stop";
    prog_running_ = prog_paused_ = following_ = false;
    runtime_state_ = ur::runtime_stopped;
    log_locked(SimEvent::program_aborted, 0, "dashboard stop");
    return "Stopped";
  }
  if (cmd == "pause") {
    if (!prog_running_ || prog_paused_) return "Failed to execute: pause";
    prog_paused_ = true;
    pause_cycle_ = cycle_;
    runtime_state_ = ur::runtime_paused;
    log_locked(SimEvent::program_paused, 0, "dashboard");
    return "Pausing program";
  }
  if (cmd == "play") {
    if (!prog_running_ || !prog_paused_ || safety_status_ != ur::safety_normal) return "Failed to execute: play";
    prog_paused_ = false;
    runtime_state_ = ur::runtime_playing;
    log_locked(SimEvent::program_resumed, 0, "dashboard");
    return "Starting program";
  }
  return "could not understand: '" + cmd + "'";
}

// ---- control cycle -----------------------------------------------------------------------------

void UrSim::cycle_loop() {
  using clock = std::chrono::steady_clock;
  const double dt = 0.002;
  auto next = clock::now();
  while (running_) {
    bool sent = false;
    bool wait_reply = false;
    {
      std::lock_guard lk(m_);
      step_locked();
      inputs_since_publish_ = 0;
      publish_locked(sent);
      wait_reply = opt_.time_scale <= 0 && sent && prog_running_;
    }
    if (wait_reply) {
      std::unique_lock lk(m_);
      cv_.wait_for(lk, std::chrono::duration<double>(opt_.lockstep_timeout_s),
                   [&] { return inputs_since_publish_ > 0 || !running_ || !prog_running_; });
      next = clock::now();
    } else {
      const double scale = opt_.time_scale > 0 ? opt_.time_scale : 1.0;
      next += std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(dt / scale));
      const auto now = clock::now();
      if (next < now - std::chrono::milliseconds(100)) next = now;   // fell far behind: do not burst
      std::this_thread::sleep_until(next);
    }
  }
}

void UrSim::step_locked() {
  ++cycle_;
  if (!fault_fired_ && opt_.fault != SimFault::none &&
      ((opt_.fault_at_cycle >= 0 && cycle_ >= opt_.fault_at_cycle) ||
       (opt_.fault_at_target >= 0 && targets_applied_ >= opt_.fault_at_target)))
    trigger_fault_locked(opt_.fault);
  if (disconnect_) {
    for (auto& c : conns_) {
      if (c->alive) {
        c->alive = false;
        c->sock.shutdown();
      }
    }
  }
  // Power on / brake release transitions.
  if (mode_change_cycle_ >= 0 && cycle_ >= mode_change_cycle_) {
    robot_mode_ = mode_target_;
    mode_change_cycle_ = -1;
    log_locked(robot_mode_ == robot::ur::robot_mode_running ? SimEvent::brakes_released : SimEvent::powered_on,
               robot_mode_);
  }
  // A scheduled resume of a program pause.
  if (prog_running_ && prog_paused_ && opt_.resume_after_cycles >= 0 && pause_cycle_ >= 0 &&
      safety_status_ == robot::ur::safety_normal && cycle_ - pause_cycle_ >= opt_.resume_after_cycles) {
    prog_paused_ = false;
    pause_cycle_ = -1;
    runtime_state_ = robot::ur::runtime_playing;
    log_locked(SimEvent::program_resumed, 0, "scheduled");
  }
  const pose::JointVector<double> q_prev = q_;
  std::int32_t applied = 0;
  const auto uR = static_cast<std::size_t>(R_);
  if (prog_running_ && !prog_paused_) {
    const std::int32_t cmd = in_int_[uR + 1];
    const std::int32_t seq = in_int_[uR];
    const double wd_cycles = 500.0 / std::max(rtde_watchdog_hz_, 1e-3);
    auto end_program = [&](robot::ProgramStatus st, SimEvent::Kind k, std::string why) {
      out_int_[uR + 1] = static_cast<std::int32_t>(st);
      prog_running_ = false;
      following_ = false;
      runtime_state_ = robot::ur::runtime_stopped;
      log_locked(k, seq, std::move(why));
    };
    // The program's loop: while following, an iteration ends when its servoj of one period has run,
    // which takes 1/speed_scaling cycles; otherwise (sync) every cycle.
    bool iteration = true;
    if (following_) {
      servo_acc_ += speed_scaling_;
      iteration = servo_acc_ >= 1.0 - 1e-9;
      if (iteration) servo_acc_ -= 1.0;
    }
    if (static_cast<double>(cycle_ - in_int_updated_[uR + 1]) > wd_cycles) {
      end_program(robot::ProgramStatus::commanded_stop, SimEvent::rtde_watchdog_stop,
                  "rtde_set_watchdog: input_int_register_" + std::to_string(R_ + 1) + " not updated");
    } else if (!iteration) {
      // servoj still running
    } else {
      if (cmd == static_cast<int>(robot::ControlCommand::idle)) armed_ = true;
      if (cmd == static_cast<int>(robot::ControlCommand::stop)) {
        end_program(robot::ProgramStatus::commanded_stop, SimEvent::commanded_stop, "stop command: stopl");
      } else if (armed_ && cmd == static_cast<int>(robot::ControlCommand::finish)) {
        end_program(robot::ProgramStatus::finished, SimEvent::program_finished, "finish command");
      } else if (armed_ && cmd == static_cast<int>(robot::ControlCommand::follow) && seq != last_seq_) {
        pose::JointVector<double> target;
        for (int j = 0; j < 6; ++j) target[j] = in_double_[uR + static_cast<std::size_t>(j)];
        // servoj: follow the target within the joint speed limits.
        bool limited = false;
        const double span = static_cast<double>(std::max<long long>(1, cycle_ - last_apply_cycle_)) * 0.002;
        for (int j = 0; j < 6; ++j) {
          const double step = model_.limits.max_speed[j] * span;
          const double d = target[j] - q_cmd_[j];
          if (std::abs(d) > step) { limited = true; target[j] = q_cmd_[j] + std::copysign(step, d); }
        }
        if (limited) log_locked(SimEvent::speed_limited, seq);
        q_cmd_ = target;
        last_seq_ = seq;
        stale_ = 0;
        following_ = true;
        applied = seq;
        last_apply_cycle_ = cycle_;
        ++targets_applied_;
        out_int_[uR] = seq;
        out_int_[uR + 1] = static_cast<std::int32_t>(robot::ProgramStatus::following);
        log_locked(SimEvent::target_applied, seq);
      } else if (following_) {
        if (++stale_ >= watchdog_cycles_)
          end_program(robot::ProgramStatus::watchdog_stop, SimEvent::watchdog_stop,
                      "no new target for " + std::to_string(stale_) + " cycles: stopl");
      }
    }
  }
  // Otherwise halted (no program, paused, protective stop): the servo target stays where it is.
  q_ = q_cmd_;
  if (joint_offset_) q_[0] = q_cmd_[0] + opt_.joint_offset_rad;
  if ((q_ - q_prev).cwiseAbs().maxCoeff() > 0) last_motion_cycle_ = cycle_;
  if (opt_.record_trace) {
    TraceSample ts;
    ts.cycle = cycle_;
    ts.q = q_;
    const Isometry3<double> X = pose::forward(model_, q_) * tcp_;
    ts.p_BC = X.translation();
    ts.z_BC = X.linear().col(2);
    ts.applied_seq = applied;
    ts.speed_scaling = speed_scaling_;
    ts.runtime_state = runtime_state_;
    trace_.push_back(ts);
  }
}

void UrSim::publish_locked(bool& any_sent) {
  any_sent = false;
  if (freeze_) return;
  const double t = static_cast<double>(cycle_) * 0.002;
  const Isometry3<double> X_BC = pose::forward(model_, q_) * tcp_;
  const Isometry3<double> X_BC_target = pose::forward(model_, q_cmd_) * tcp_;
  robot::RobotStatusBits rb;
  rb.power_on = robot_mode_ >= 4;
  rb.program_running = prog_running_ && !prog_paused_;
  robot::SafetyStatusBits sb;
  sb.normal = safety_status_ == 1;
  sb.reduced = safety_status_ == 2;
  sb.protective_stopped = safety_status_ == 3;
  sb.recovery = safety_status_ == 4;
  sb.safeguard_stopped = safety_status_ == 5 || safety_status_ == 12;
  sb.system_emergency_stopped = safety_status_ == 6;
  sb.robot_emergency_stopped = safety_status_ == 7;
  sb.emergency_stopped = safety_status_ == 6 || safety_status_ == 7;
  sb.violation = safety_status_ == 8;
  sb.fault = safety_status_ == 9;
  sb.stopped_due_to_safety = sb.protective_stopped || sb.safeguard_stopped || sb.emergency_stopped || sb.violation ||
                             sb.fault || safety_status_ == 13;
  const std::uint32_t robot_bits = rb.encode(), safety_bits = sb.encode();
  const auto conns = conns_;   // the lock may be released below (latency)
  for (auto& c : conns) {
    if (!c->alive || !c->started || !c->output || cycle_ % c->divisor != 0) continue;
    if (send_malformed_) {
      std::vector<std::uint8_t> bad;
      switch (opt_.malformed_kind) {
        case MalformedKind::short_length: bad = {0x00, 0x02, 0x55}; break;
        case MalformedKind::unknown_type: bad = {0x00, 0x04, 0x42, 0x01}; break;
        case MalformedKind::short_payload: bad = {0x00, 0x06, 0x55, c->output->id, 0x00, 0x00}; break;
        case MalformedKind::oversize: bad = {0xFF, 0xFF, 0x55, c->output->id}; break;
      }
      c->send(bad);
      any_sent = true;
      continue;
    }
    Writer w;
    w.u8(c->output->id);
    for (std::size_t i = 0; i < c->output->names.size(); ++i) {
      const std::string& n = c->output->names[i];
      const FT type = c->output->types[i];
      Value v = default_value(type);
      if (n == "timestamp") v = t;
      else if (n == "actual_q") v = to_v6(q_);
      else if (n == "target_q") v = to_v6(q_cmd_);
      else if (n == "actual_TCP_pose") v = ur_pose(X_BC);
      else if (n == "target_TCP_pose") v = ur_pose(X_BC_target);
      else if (n == "tcp_offset") v = ur_pose(tcp_);
      else if (n == "payload") v = payload_kg_;
      else if (n == "payload_cog") v = Vector3d{payload_cog_mm_.x() / 1000, payload_cog_mm_.y() / 1000, payload_cog_mm_.z() / 1000};
      else if (n == "robot_mode") v = robot_mode_;
      else if (n == "safety_mode") v = safety_mode_;
      else if (n == "safety_status") v = safety_status_;
      else if (n == "runtime_state") v = runtime_state_;
      else if (n == "speed_scaling" || n == "target_speed_fraction") v = speed_scaling_;
      else if (n == "robot_status_bits") v = robot_bits;
      else if (n == "safety_status_bits") v = safety_bits;
      else if (n == "control_step") v = static_cast<std::uint64_t>(cycle_);
      else if (n == "actual_execution_time" || n == "target_execution_time") v = 0.0004;
      else if (n == "joint_temperatures") v = Vector6d{32, 33, 33, 35, 35, 34};
      else if (n == "joint_mode") v = Vector6i32{253, 253, 253, 253, 253, 253};   // JOINT_RUNNING_MODE
      else if (n == "actual_main_voltage") v = 48.0;
      else if (n == "actual_robot_voltage") v = 48.0;
      else if (n == "target_gravity") v = Vector3d{0, 0, -9.82};
      else if (int k = reg_index(n, "output_int_register_", 0, 47); k >= 0) v = out_int_[static_cast<std::size_t>(k)];
      else if (int k2 = reg_index(n, "input_int_register_", 0, 47); k2 >= 0) v = in_int_[static_cast<std::size_t>(k2)];
      else if (int k3 = reg_index(n, "output_double_register_", 0, 47); k3 >= 0) v = out_double_[static_cast<std::size_t>(k3)];
      else if (int k4 = reg_index(n, "input_double_register_", 0, 47); k4 >= 0) v = in_double_[static_cast<std::size_t>(k4)];
      w.value(v);
    }
    const auto frame = encode_frame(PackageType::data_package, w.buffer());
    if (latency_) {
      // Added latency: the package leaves late (wall clock); the controller clock is not held.
      m_.unlock();
      std::this_thread::sleep_for(std::chrono::duration<double>(opt_.latency_s));
      m_.lock();
    }
    c->send(frame);
    any_sent = true;
  }
  send_malformed_ = false;
}

}  // namespace toothprep::ur3e
