// Fuzz target: the primary-interface package parser, the robot-state splitter and the
// KINEMATICS_INFO parser. The first input byte chooses the read-chunk size; the rest is the byte
// stream. Any exception other than the library's ProtocolError, or any sanitizer report, is a bug.
// Built as a libFuzzer binary with TOOTHPREP_FUZZ_PRIMARY_MAIN; test_ur3e calls the entry point
// directly on the seed corpus and seeded mutations.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "toothprep/ur/primary_protocol.hpp"

using namespace toothprep::ur3e;

extern "C" int toothprep_fuzz_primary(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + (data[0] & 0x3f);
  primary::PackageParser p(4096);
  for (std::size_t off = 1; off < size; off += chunk) {
    const std::size_t n = std::min(chunk, size - off);
    p.push(std::span<const std::uint8_t>(data + off, n));
    try {
      while (auto pk = p.next()) {
        if (pk->payload.size() + primary::header_size > 4096) __builtin_trap();   // the maximum is enforced
        if (pk->type != primary::robot_state_message) continue;
        try {
          for (const auto& s : primary::split_robot_state(*pk)) {
            if (s.payload.data() < pk->payload.data() ||
                s.payload.data() + s.payload.size() > pk->payload.data() + pk->payload.size())
              __builtin_trap();   // a sub-package view must stay inside its package
            if (s.type == primary::kinematics_info_subpackage) {
              const auto c = primary::parse_kinematics_info(s.payload);
              // Re-encoding what was parsed gives back the same bytes.
              const auto e = primary::encode_kinematics_info(c);
              if (e.size() != s.payload.size() + primary::header_size) __builtin_trap();
              for (std::size_t i = 0; i < s.payload.size(); ++i)
                if (e[i + primary::header_size] != s.payload[i]) __builtin_trap();
            }
          }
        } catch (const primary::ProtocolError&) {
        }
      }
    } catch (const primary::ProtocolError&) {
      if (!p.failed()) __builtin_trap();   // a framing error must latch
    }
  }
  return 0;
}

#ifdef TOOTHPREP_FUZZ_PRIMARY_MAIN
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return toothprep_fuzz_primary(data, size);
}
#endif
