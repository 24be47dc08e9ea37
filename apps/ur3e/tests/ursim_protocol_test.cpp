// The simulator speaks RTDE as a controller does, seen through the client: version negotiation with
// fallback, controller version, NOT_FOUND naming the field, input recipe ids from 1, IN_USE between two
// clients and for a "fieldbus" register, documented output types, text messages, start/pause.
#include <gtest/gtest.h>

#include <map>

#include "sim_fixture.hpp"
#include "toothprep/robot/ur_state.hpp"
#include "toothprep/ur/rtde_client.hpp"

using namespace ur3e_test;
using namespace toothprep::ur3e::rtde;

namespace {
UrSimOptions paced() {
  auto o = lockstep_options();
  o.time_scale = 1.0;
  return o;
}
}  // namespace

TEST(UrSimProtocol, HandshakeVersionAndDocumentedTypes) {
  UrSim sim(paced());
  sim.start();
  RtdeClient c;
  c.connect("127.0.0.1", sim.rtde_port());
  EXPECT_EQ(c.negotiate_protocol(), 2);
  const auto v = c.controller_version();
  EXPECT_EQ(v.major, 5u);
  EXPECT_EQ(c.max_frequency_hz(), 500.0);
  const std::vector<std::string> names = {"timestamp", "actual_q", "target_q", "actual_TCP_pose", "robot_mode",
                                          "safety_mode", "safety_status", "runtime_state", "speed_scaling",
                                          "output_int_register_24", "output_double_register_47",
                                          "actual_digital_input_bits", "joint_mode", "elbow_position",
                                          "output_bit_register_64", "tool_output_mode"};
  const Recipe& r = c.setup_outputs(names, 250);
  using FT = FieldType;
  EXPECT_EQ(r.types, (std::vector<FT>{FT::DOUBLE, FT::VECTOR6D, FT::VECTOR6D, FT::VECTOR6D, FT::INT32, FT::INT32,
                                      FT::INT32, FT::UINT32, FT::DOUBLE, FT::INT32, FT::DOUBLE, FT::UINT64,
                                      FT::VECTOR6INT32, FT::VECTOR3D, FT::BOOL, FT::UINT8}));
  c.start();
  DataPackage p1, p2;
  ASSERT_EQ(c.receive(p1, 2.0), RtdeClient::Status::data);
  ASSERT_EQ(c.receive(p2, 2.0), RtdeClient::Status::data);
  const double t1 = std::get<double>(p1.values[0]), t2 = std::get<double>(p2.values[0]);
  // 250 Hz: every second cycle; timestamps are whole multiples of 4 ms apart.
  const double n = (t2 - t1) / 0.004;
  EXPECT_GE(n, 1.0 - 1e-9);
  EXPECT_NEAR(n, std::round(n), 1e-6);
  EXPECT_EQ(std::get<std::int32_t>(p1.values[4]), 7);          // RUNNING
  EXPECT_EQ(std::get<std::int32_t>(p1.values[5]), 1);          // NORMAL
  EXPECT_EQ(std::get<std::uint32_t>(p1.values[7]), 1u);        // STOPPED (no program)
  const auto q = std::get<Vector6d>(p1.values[1]);
  EXPECT_NEAR(q[1], -1.5708, 1e-12);
  // actual_TCP_pose in metres.
  const auto X = toothprep::robot::from_ur_pose(std::get<Vector6d>(p1.values[3]));
  EXPECT_NEAR((X.translation() - home_tcp(sim, lockstep_options()).translation()).norm(), 0.0, 1e-6);
  c.pause();
  c.send_text({"hello from the test", "test", 3});
  EXPECT_TRUE(sim.wait_for_event(SimEvent::text_message, 2.0));
  c.close();
  sim.stop();
  bool text = false;
  for (const auto& e : sim.events()) text = text || (e.kind == SimEvent::text_message && e.detail.find("hello") != std::string::npos);
  EXPECT_TRUE(text);
}

TEST(UrSimProtocol, FallsBackToProtocolOne) {
  auto o = paced();
  o.max_protocol = 1;
  UrSim sim(o);
  sim.start();
  RtdeClient c;
  c.connect("127.0.0.1", sim.rtde_port());
  EXPECT_EQ(c.negotiate_protocol(), 1);
  c.controller_version();
  const Recipe& r = c.setup_outputs({"timestamp", "runtime_state"}, 500);   // v1: no frequency, no id
  EXPECT_EQ(r.types.size(), 2u);
  c.start();
  DataPackage p;
  // v1 output packages: the client accepts them with or without the recipe-id byte.
  ASSERT_EQ(c.receive(p, 2.0), RtdeClient::Status::data);
  EXPECT_GT(std::get<double>(p.values[0]), 0.0);
  EXPECT_EQ(std::get<std::uint32_t>(p.values[1]), 1u);
  sim.stop();
}

TEST(UrSimProtocol, NotFoundNamesTheField) {
  UrSim sim(paced());
  sim.start();
  RtdeClient c;
  c.connect("127.0.0.1", sim.rtde_port());
  c.negotiate_protocol();
  c.controller_version();
  try {
    c.setup_outputs({"timestamp", "actual_qq"}, 125);
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("actual_qq"), std::string::npos) << e.what();
  }
  try {
    c.setup_inputs({"input_int_register_48"});
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("input_int_register_48"), std::string::npos) << e.what();
  }
  EXPECT_THROW(c.setup_outputs({"timestamp"}, 501), toothprep::InputError);
  sim.stop();
}

TEST(UrSimProtocol, InputRecipeIdsFromOneAndInUseAcrossClients) {
  auto o = paced();
  o.in_use_field = "input_int_register_0";   // a fieldbus adapter owns it
  UrSim sim(o);
  sim.start();
  RtdeClient a, b;
  a.connect("127.0.0.1", sim.rtde_port());
  a.negotiate_protocol();
  a.controller_version();
  a.setup_outputs({"timestamp"}, 500);
  const Recipe r1 = a.setup_inputs({"input_double_register_24", "input_int_register_24"});
  const Recipe r2 = a.setup_inputs({"input_int_register_24"});   // shared fields are fine in one client
  EXPECT_EQ(r1.id, 1);
  EXPECT_EQ(r2.id, 2);
  try {
    a.setup_inputs({"input_int_register_0"});
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("IN_USE"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("input_int_register_0"), std::string::npos) << e.what();
  }
  b.connect("127.0.0.1", sim.rtde_port());
  b.negotiate_protocol();
  b.controller_version();
  try {
    b.setup_inputs({"input_double_register_25", "input_int_register_24"});
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("input_int_register_24"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("input_double_register_25"), std::string::npos) << e.what();
  }
  // Values written through a recipe read back as outputs.
  a.start();
  a.send(r1, {2.5, std::int32_t{77}});
  b.setup_outputs({"input_double_register_24", "input_int_register_24"}, 500);
  b.start();
  bool seen = false;
  for (int k = 0; k < 200 && !seen; ++k) {
    DataPackage p;
    if (b.receive(p, 1.0) != RtdeClient::Status::data) break;
    seen = std::get<double>(p.values[0]) == 2.5 && std::get<std::int32_t>(p.values[1]) == 77;
  }
  EXPECT_TRUE(seen);
  // Once client a leaves, its fields are free again.
  a.close();
  bool freed = false;
  for (int k = 0; k < 100 && !freed; ++k) {
    try {
      b.setup_inputs({"input_int_register_24"});
      freed = true;
    } catch (const ProtocolError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  EXPECT_TRUE(freed);
  sim.stop();
}

TEST(UrSimProtocol, MalformedClientFrameGetsTextMessageAndDisconnect) {
  UrSim sim(paced());
  sim.start();
  auto s = toothprep::ur3e::net::connect_tcp("127.0.0.1", sim.rtde_port(), 2.0);
  const std::vector<std::uint8_t> bad = {0x00, 0x01, 0x56};
  toothprep::ur3e::net::send_all(s, bad);
  FrameParser p;
  std::array<std::uint8_t, 512> buf{};
  std::optional<Frame> f;
  for (int k = 0; k < 40 && !f; ++k) {
    const long n = toothprep::ur3e::net::recv_some(s, buf, 0.1);
    if (n == 0) break;
    if (n > 0) p.push(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)));
    f = p.next();
  }
  ASSERT_TRUE(f);
  const auto m = decode_text_message(*f, 1);
  EXPECT_NE(m.message.find("below the 3-byte header"), std::string::npos) << m.message;
  EXPECT_TRUE(sim.wait_for_event(SimEvent::rtde_disconnected, 2.0));
  sim.stop();
}

TEST(UrSimProtocol, ScriptPortStartsOnlyTheControlProgramAndStopsOnStopl) {
  UrSim sim(paced());
  sim.start();
  RtdeConnection conn(connection_options(sim));
  conn.send_script("def other():\n  textmsg(\"x\")\nend\n");
  ASSERT_TRUE(sim.wait_for_event(SimEvent::script_unsupported, 3.0));
  EXPECT_FALSE(sim.program_running());
  conn.send_script(control_program({}));
  ASSERT_TRUE(sim.wait_for_event(SimEvent::program_started, 3.0));
  // Nobody writes the command register: the rtde_set_watchdog backstop (10 Hz) stops the program.
  EXPECT_TRUE(sim.wait_for_event(SimEvent::rtde_watchdog_stop, 3.0));
  conn.send_script(stop_program(1.0));
  EXPECT_TRUE(sim.wait_for_event(SimEvent::script_stop, 3.0));
  sim.stop();
}

TEST(UrSimProtocol, RefusesNonLoopbackPeersUnlessEnabled) {
  RtdeConnectionOptions o;
  o.host = "192.168.1.10";
  EXPECT_THROW(RtdeConnection{o}, toothprep::InputError);   // never connects: refused before any socket
  EXPECT_TRUE(toothprep::ur3e::net::is_loopback("127.0.0.1"));
  EXPECT_TRUE(toothprep::ur3e::net::is_loopback("localhost"));
  EXPECT_FALSE(toothprep::ur3e::net::is_loopback("10.0.0.1"));
}

TEST(UrSimProtocol, EveryGuideOutputFieldIsServedWithItsType) {
  UrSim sim(paced());
  sim.start();
  const auto names = known_output_fields();
  ASSERT_GE(names.size(), 95u);
  // Spot checks against the RTDE guide's table (types as UR documents them).
  const std::map<std::string, FieldType> guide = {
      {"timestamp", FieldType::DOUBLE}, {"actual_TCP_pose", FieldType::VECTOR6D},
      {"joint_mode", FieldType::VECTOR6INT32}, {"runtime_state", FieldType::UINT32},
      {"robot_status_bits", FieldType::UINT32}, {"safety_status_bits", FieldType::UINT32},
      {"actual_digital_input_bits", FieldType::UINT64}, {"elbow_position", FieldType::VECTOR3D},
      {"tool_output_mode", FieldType::UINT8}, {"payload_cog", FieldType::VECTOR3D},
      {"payload_inertia", FieldType::VECTOR6D}, {"script_control_line", FieldType::UINT32},
      {"joint_position_deviation_ratio", FieldType::DOUBLE}, {"collision_detection_ratio", FieldType::DOUBLE},
      {"time_scale_source", FieldType::INT32}, {"control_step", FieldType::UINT64},
      {"target_gravity", FieldType::VECTOR3D}, {"tool_output_voltage", FieldType::INT32}};
  // One recipe per connection and ≤ 2048 bytes per request: chunks of the whole list, each decoded.
  std::size_t at = 0, checked = 0;
  while (at < names.size()) {
    std::vector<std::string> chunk;
    std::size_t bytes = 0;
    while (at < names.size() && bytes + names[at].size() + 1 < 1500) {
      bytes += names[at].size() + 1;
      chunk.push_back(names[at++]);
    }
    RtdeClient c;
    c.connect("127.0.0.1", sim.rtde_port());
    c.negotiate_protocol();
    c.controller_version();
    const Recipe& r = c.setup_outputs(chunk, 125);
    ASSERT_EQ(r.types.size(), chunk.size());
    for (std::size_t i = 0; i < chunk.size(); ++i)
      if (auto it = guide.find(chunk[i]); it != guide.end()) {
        EXPECT_EQ(r.types[i], it->second) << chunk[i];
        ++checked;
      }
    c.start();
    DataPackage p;
    ASSERT_EQ(c.receive(p, 2.0), RtdeClient::Status::data);
    EXPECT_EQ(p.values.size(), chunk.size());
    c.close();
  }
  EXPECT_EQ(checked, guide.size());
  sim.stop();
}

TEST(UrSimProtocol, AStandardClientsDefaultRecipeIsAccepted) {
  // The 32 fields a general-purpose RTDE receive client asks for by default (ur_rtde-style), including
  // joint_position_deviation_ratio, which the simulator used to refuse.
  const std::vector<std::string> recipe = {
      "timestamp", "target_q", "target_qd", "target_qdd", "target_current", "target_moment", "actual_q",
      "actual_qd", "actual_current", "joint_control_output", "actual_TCP_pose", "actual_TCP_speed",
      "actual_TCP_force", "target_TCP_pose", "target_TCP_speed", "actual_digital_input_bits", "joint_temperatures",
      "actual_execution_time", "robot_mode", "joint_mode", "safety_mode", "actual_tool_accelerometer",
      "speed_scaling", "target_speed_fraction", "actual_momentum", "actual_main_voltage", "actual_robot_voltage",
      "actual_robot_current", "actual_joint_voltage", "actual_digital_output_bits", "runtime_state",
      "joint_position_deviation_ratio"};
  ASSERT_EQ(recipe.size(), 32u);
  UrSim sim(paced());
  sim.start();
  RtdeClient c;
  c.connect("127.0.0.1", sim.rtde_port());
  c.negotiate_protocol();
  c.controller_version();
  const Recipe& r = c.setup_outputs(recipe, 500);
  EXPECT_EQ(r.types.size(), 32u);
  c.start();
  DataPackage p;
  ASSERT_EQ(c.receive(p, 2.0), RtdeClient::Status::data);
  EXPECT_EQ(std::get<std::int32_t>(p.values[18]), 7);
  sim.stop();
}

TEST(UrSimProtocol, StatusBitsFollowTheState) {
  UrSim sim(paced());
  sim.start();
  RtdeClient c;
  c.connect("127.0.0.1", sim.rtde_port());
  c.negotiate_protocol();
  c.controller_version();
  c.setup_outputs({"robot_status_bits", "safety_status_bits", "safety_status"}, 500);
  c.start();
  DataPackage p;
  ASSERT_EQ(c.receive(p, 2.0), RtdeClient::Status::data);
  auto rb = RobotStatusBits::decode(std::get<std::uint32_t>(p.values[0]));
  auto sb = SafetyStatusBits::decode(std::get<std::uint32_t>(p.values[1]));
  EXPECT_TRUE(rb.power_on);
  EXPECT_FALSE(rb.program_running);
  EXPECT_TRUE(sb.normal);
  EXPECT_FALSE(sb.stopped());
  sim.inject(SimFault::protective_stop);
  bool seen = false;
  for (int k = 0; k < 200 && !seen; ++k) {
    ASSERT_EQ(c.receive(p, 2.0), RtdeClient::Status::data);
    sb = SafetyStatusBits::decode(std::get<std::uint32_t>(p.values[1]));
    seen = std::get<std::int32_t>(p.values[2]) == 3;
  }
  ASSERT_TRUE(seen);
  EXPECT_TRUE(sb.protective_stopped);
  EXPECT_TRUE(sb.stopped_due_to_safety);
  EXPECT_FALSE(sb.normal);
  EXPECT_EQ(describe(sb), "protective stopped, stopped due to safety");
  sim.stop();
}
