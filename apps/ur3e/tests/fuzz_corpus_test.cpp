// Replays the fuzz seed corpus (real handshakes, both directions, split every way) and seeded random
// mutations of it through the fuzz harness, so every compiler runs it — not only clang's libFuzzer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "toothprep/ur/rtde_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {
std::vector<std::vector<std::uint8_t>> corpus() {
  std::vector<std::vector<std::uint8_t>> out;
  for (const auto& e : std::filesystem::directory_iterator(TOOTHPREP_UR3E_CORPUS)) {
    std::ifstream f(e.path(), std::ios::binary);
    out.emplace_back(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  return out;
}
}  // namespace

TEST(FuzzCorpus, ControllerHandshakeDecodesAsRecorded) {
  std::ifstream f(std::string(TOOTHPREP_UR3E_CORPUS) + "/controller_handshake_v2", std::ios::binary);
  std::vector<std::uint8_t> b(std::istreambuf_iterator<char>(f), {});
  ASSERT_GT(b.size(), 1u);
  using namespace toothprep::ur3e::rtde;
  FrameParser p;
  p.push(std::span<const std::uint8_t>(b.data() + 1, b.size() - 1));
  std::vector<Frame> frames;
  while (auto fr = p.next()) frames.push_back(*fr);
  ASSERT_EQ(frames.size(), 9u);
  EXPECT_TRUE(decode_accepted(frames[0]));
  EXPECT_EQ(decode_controller_version(frames[1]).to_string(), "5.11.6.1000");
  const std::vector<std::string> names = {"timestamp", "actual_q", "robot_mode", "runtime_state",
                                          "actual_digital_input_bits", "joint_mode", "elbow_position",
                                          "output_bit_register_64", "tool_output_mode", "actual_current"};
  const Recipe r = decode_setup_reply(frames[2], names, true);
  EXPECT_EQ(r.payload_size(), frames[5].payload.size());
  const auto d = decode_data_package(frames[5], r);
  EXPECT_EQ(std::get<double>(d.values[0]), 12.5);
  EXPECT_EQ(std::get<std::int32_t>(d.values[2]), 7);
  EXPECT_EQ(decode_text_message(frames[7], 2).message, "watchdog");
}

TEST(FuzzCorpus, SeedsAndSeededMutationsNeverCrash) {
  const auto seeds = corpus();
  ASSERT_GE(seeds.size(), 5u);
  for (const auto& s : seeds) LLVMFuzzerTestOneInput(s.data(), s.size());
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 5000; ++trial) {
    auto s = seeds[rng() % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[at] = static_cast<std::uint8_t>(rng()); break;
        case 1: s.erase(s.begin() + static_cast<std::ptrdiff_t>(at)); break;
        default: s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::uint8_t>(rng())); break;
      }
    }
    LLVMFuzzerTestOneInput(s.data(), s.size());
  }
  SUCCEED();
}
