#pragma once
// A header-only RobotConnection double: an ideal controller (UR3e kinematics, nominal) that applies each
// target in the next cycle, takes the TCP and payload from the program's set_tcp / set_payload and
// reports actual_TCP_pose with them, with a hook to alter the state at a chosen cycle (fault injection)
// and a record of every call.
#include <functional>
#include <string>
#include <vector>

#include "toothprep/core/error.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/robot/robot_connection.hpp"
#include "toothprep/robot/urscript.hpp"

namespace robot_test {

using namespace toothprep;
using namespace toothprep::robot;

class FakeConnection : public RobotConnection {
 public:
  explicit FakeConnection(pose::JointVector<double> q0) { state_.actual_q = state_.target_q = q0; }

  struct Call {
    enum Kind { connect, program, target, command, stop, close } kind;
    std::int32_t value = 0;   // seq or command
    long long cycle = 0;
  };
  std::vector<Call> calls;
  std::function<void(RobotState&, long long cycle)> hook;   // runs on every produced state
  bool refuse_connect = false;
  long long cycle = 0;

  void connect() override {
    calls.push_back({Call::connect, 0, cycle});
    if (refuse_connect) throw IoError("RTDE input setup reply: field(s) IN_USE by another RTDE client: input_int_register_25");
  }
  bool ignore_set_tcp = false;   // a controller that does not apply the program's TCP (fault)

  void start_program(const std::string& script) override {
    calls.push_back({Call::program, 0, cycle});
    running_ = true;
    if (!ignore_set_tcp)
      if (auto t = parse_set_tcp(script)) state_.tcp_offset = *t;
    if (auto p = parse_set_payload(script)) {
      state_.payload_kg = p->first;
      state_.payload_cog_m = p->second;
    }
  }
  ReadResult read_state(RobotState& out, double) override {
    ++cycle;
    state_.timestamp_s = static_cast<double>(cycle) * ur_control_period_s;
    if (running_) {
      if (cmd_ == ControlCommand::finish) { running_ = false; state_.program_status = ProgramStatus::finished; }
      else if (cmd_ == ControlCommand::stop) { running_ = false; state_.program_status = ProgramStatus::commanded_stop; }
      else if (have_target_) {
        state_.actual_q = state_.target_q = target_.q;
        state_.ack_seq = target_.seq;
        state_.program_status = ProgramStatus::following;
        have_target_ = false;
      } else if (state_.program_status == ProgramStatus::not_running) {
        state_.program_status = ProgramStatus::ready;
      }
    }
    state_.runtime_state = running_ ? ur::runtime_playing : ur::runtime_stopped;
    state_.command_echo = static_cast<std::int32_t>(cmd_);
    if (hook) hook(state_, cycle);
    state_.actual_tcp_pose =
        to_ur_pose(pose::forward(pose::ur3e<double>(), state_.actual_q) * from_ur_pose(state_.tcp_offset));
    out = state_;
    if (closed_) return {ReadStatus::closed, "closed by test"};
    return {ReadStatus::fresh, ""};
  }
  void send_target(const JointTarget& t) override {
    calls.push_back({Call::target, t.seq, cycle});
    target_ = t;
    have_target_ = true;
    cmd_ = ControlCommand::follow;
  }
  void send_command(ControlCommand c) override {
    calls.push_back({Call::command, static_cast<std::int32_t>(c), cycle});
    cmd_ = c;
  }
  void stop(double) noexcept override { calls.push_back({Call::stop, 0, cycle}); cmd_ = ControlCommand::stop; }
  void close() noexcept override { calls.push_back({Call::close, 0, cycle}); }
  std::string describe() const override { return "fake"; }

  void drop() { closed_ = true; }
  RobotState& state() { return state_; }
  std::size_t count(Call::Kind k) const {
    std::size_t n = 0;
    for (const auto& c : calls) n += c.kind == k ? 1 : 0;
    return n;
  }
  /// Index of the first stop call (calls.size() if none).
  std::size_t first_stop() const {
    for (std::size_t i = 0; i < calls.size(); ++i)
      if (calls[i].kind == Call::stop) return i;
    return calls.size();
  }

 private:
  RobotState state_{.robot_mode = ur::robot_mode_running, .safety_mode = 1, .safety_status = 1,
                    .runtime_state = ur::runtime_stopped, .speed_scaling = 1.0};
  JointTarget target_;
  bool have_target_ = false, running_ = false, closed_ = false;
  ControlCommand cmd_ = ControlCommand::idle;
};

}  // namespace robot_test
