// libFuzzer target: the RTDE incremental frame parser and every package decoder, both directions.
// The first input byte chooses the read-chunk size and the protocol version, so packets are split and
// merged across "reads" in every way; the rest is the byte stream. Any exception other than the
// library's own ProtocolError / InputError, or any sanitizer report, is a bug.
#include <cstddef>
#include <cstdint>

#include "toothprep/ur/rtde_protocol.hpp"

using namespace toothprep::ur3e::rtde;

namespace {
Recipe state_recipe() {
  Recipe r;
  r.id = 1;
  r.names = {"timestamp", "actual_q", "robot_mode", "runtime_state", "actual_digital_input_bits", "joint_mode",
             "elbow_position", "output_bit_register_64", "tool_output_mode", "actual_current"};
  r.types = {FieldType::DOUBLE, FieldType::VECTOR6D, FieldType::INT32, FieldType::UINT32, FieldType::UINT64,
             FieldType::VECTOR6INT32, FieldType::VECTOR3D, FieldType::BOOL, FieldType::UINT8, FieldType::VECTOR6D};
  return r;
}

void decode_all(const Frame& f, int protocol, const Recipe& rec) {
  auto guard = [](auto&& fn) {
    try {
      fn();
    } catch (const ProtocolError&) {
    } catch (const toothprep::InputError&) {
    }
  };
  switch (f.package_type()) {
    case PackageType::request_protocol_version:
      guard([&] { decode_accepted(f); });
      guard([&] { decode_protocol_version_request(f); });
      break;
    case PackageType::get_urcontrol_version: guard([&] { decode_controller_version(f); }); break;
    case PackageType::text_message:
      guard([&] { decode_text_message(f, protocol); });
      guard([&] { decode_client_text_message(f); });
      break;
    case PackageType::data_package:
      guard([&] { data_package_recipe_id(f); });
      guard([&] { decode_data_package(f, rec); });
      break;
    case PackageType::control_package_setup_outputs:
      guard([&] { decode_setup_reply(f, rec.names, protocol >= 2); });
      guard([&] { decode_setup_outputs_request(f, protocol); });
      break;
    case PackageType::control_package_setup_inputs:
      guard([&] { decode_setup_reply(f, {"input_int_register_24", "input_double_register_24"}, true); });
      guard([&] { decode_setup_inputs_request(f); });
      break;
    case PackageType::control_package_start:
    case PackageType::control_package_pause: guard([&] { decode_accepted(f); }); break;
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + (data[0] & 0x3f);
  const int protocol = (data[0] & 0x40) ? 1 : 2;
  const bool unknown_ok = (data[0] & 0x80) != 0;
  static const Recipe rec = state_recipe();
  FrameParser p(FrameParserOptions{.max_package_bytes = 4096, .allow_unknown_types = unknown_ok});
  for (std::size_t off = 1; off < size; off += chunk) {
    const std::size_t n = std::min(chunk, size - off);
    p.push(std::span<const std::uint8_t>(data + off, n));
    try {
      while (auto f = p.next()) {
        if (f->payload.size() + header_size > 4096) __builtin_trap();   // parser must enforce the maximum
        decode_all(*f, protocol, rec);
      }
    } catch (const ProtocolError&) {
      if (!p.failed()) __builtin_trap();   // a framing error must latch
    }
  }
  return 0;
}
