#include "toothprep/ur/rtde_connection.hpp"

#include "toothprep/robot/urscript.hpp"

namespace toothprep::ur3e {

using namespace rtde;

std::vector<std::string> state_fields(int R) {
  return {"timestamp", "actual_q", "target_q", "actual_TCP_pose", "robot_mode", "safety_mode", "safety_status",
          "runtime_state", "speed_scaling", "output_int_register_" + std::to_string(R),
          "output_int_register_" + std::to_string(R + 1), "input_int_register_" + std::to_string(R + 1),
          "target_speed_fraction", "robot_status_bits", "safety_status_bits", "tcp_offset", "payload", "payload_cog"};
}

RtdeConnection::RtdeConnection(RtdeConnectionOptions opt) : opt_(std::move(opt)) {
  if (!opt_.allow_remote && !net::is_loopback(opt_.host))
    throw InputError("RtdeConnection: " + opt_.host + " is not a loopback address and remote robots were not enabled");
}

std::string RtdeConnection::describe() const {
  return "RTDE " + opt_.host + ":" + std::to_string(opt_.rtde_port) + " (script port " +
         std::to_string(opt_.script_port) + ")";
}

void RtdeConnection::connect() {
  broken_ = false;
  client_.connect(opt_.host, opt_.rtde_port, opt_.connect_timeout_s);
  client_.negotiate_protocol();
  version_ = client_.controller_version();
  const int R = opt_.register_offset;
  client_.setup_outputs(state_fields(R), std::min(opt_.frequency_hz, client_.max_frequency_hz()));
  std::vector<std::string> tgt = {"input_int_register_" + std::to_string(R), "input_int_register_" + std::to_string(R + 1)};
  for (int j = 0; j < 6; ++j) tgt.push_back("input_double_register_" + std::to_string(R + j));
  target_recipe_ = client_.setup_inputs(tgt);
  command_recipe_ = client_.setup_inputs({"input_int_register_" + std::to_string(R + 1)});
  client_.start();
}

void RtdeConnection::send_script(const std::string& text) {
  auto s = net::connect_tcp(opt_.host, opt_.script_port, opt_.connect_timeout_s);
  const auto* p = reinterpret_cast<const std::uint8_t*>(text.data());
  net::send_all(s, std::span<const std::uint8_t>(p, text.size()));
  s.shutdown();
}

void RtdeConnection::start_program(const std::string& script) { send_script(script); }

robot::ReadResult RtdeConnection::read_state(robot::RobotState& out, double timeout_s) {
  if (broken_) return {robot::ReadStatus::protocol_error, "stream unusable after an earlier malformed frame"};
  DataPackage p;
  RtdeClient::Status st;
  try {
    st = client_.receive(p, timeout_s);
  } catch (const ProtocolError& e) {
    broken_ = true;
    return {robot::ReadStatus::protocol_error, e.what()};
  } catch (const std::exception& e) {
    return {robot::ReadStatus::closed, e.what()};
  }
  if (st == RtdeClient::Status::closed) return {robot::ReadStatus::closed, "controller closed the RTDE connection"};
  if (st == RtdeClient::Status::timeout) return {robot::ReadStatus::timeout, ""};
  const auto& v = p.values;
  out.timestamp_s = std::get<double>(v[0]);
  const auto& aq = std::get<Vector6d>(v[1]);
  const auto& tq = std::get<Vector6d>(v[2]);
  for (int j = 0; j < 6; ++j) {
    out.actual_q[j] = aq[static_cast<std::size_t>(j)];
    out.target_q[j] = tq[static_cast<std::size_t>(j)];
  }
  out.actual_tcp_pose = std::get<Vector6d>(v[3]);
  out.robot_mode = std::get<std::int32_t>(v[4]);
  out.safety_mode = std::get<std::int32_t>(v[5]);
  out.safety_status = std::get<std::int32_t>(v[6]);
  out.runtime_state = std::get<std::uint32_t>(v[7]);
  out.speed_scaling = std::get<double>(v[8]);
  out.ack_seq = std::get<std::int32_t>(v[9]);
  out.program_status = static_cast<robot::ProgramStatus>(std::get<std::int32_t>(v[10]));
  out.command_echo = std::get<std::int32_t>(v[11]);
  out.target_speed_fraction = std::get<double>(v[12]);
  out.robot_status_bits = std::get<std::uint32_t>(v[13]);
  out.safety_status_bits = std::get<std::uint32_t>(v[14]);
  out.tcp_offset = std::get<Vector6d>(v[15]);
  out.payload_kg = std::get<double>(v[16]);
  out.payload_cog_m = std::get<Vector3d>(v[17]);
  return {robot::ReadStatus::fresh, ""};
}

void RtdeConnection::send_target(const robot::JointTarget& t) {
  std::vector<Value> v = {t.seq, static_cast<std::int32_t>(robot::ControlCommand::follow)};
  for (int j = 0; j < 6; ++j) v.emplace_back(t.q[j]);
  client_.send(target_recipe_, v);
}

void RtdeConnection::send_command(robot::ControlCommand c) {
  client_.send(command_recipe_, {static_cast<std::int32_t>(c)});
}

void RtdeConnection::stop(double a) noexcept {
  try {
    if (client_.connected()) send_command(robot::ControlCommand::stop);
  } catch (...) {
  }
  try {
    send_script(robot::stop_program(a));
  } catch (...) {
  }
}

void RtdeConnection::close() noexcept {
  try {
    client_.close();
  } catch (...) {
  }
}

}  // namespace toothprep::ur3e
