// The primary client interface as toothprep reads it: framing with any split, sub-package walking,
// the KINEMATICS_INFO layout (round trip, exact size), every malformed case a ProtocolError naming the
// problem, and the calibration read from the simulator equal to what it serves. Plus the fuzz corpus
// of primary_corpus/ replayed with seeded mutations.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <random>

#include "sim_fixture.hpp"
#include "toothprep/ur/primary_protocol.hpp"

extern "C" int toothprep_fuzz_primary(const std::uint8_t* data, std::size_t size);

using namespace ur3e_test;
using namespace toothprep::ur3e::primary;

namespace {
std::vector<std::uint8_t> robot_state(const pose::UrCalibration& c) {
  std::vector<std::uint8_t> mode(46, 7);
  auto payload = encode_subpackage(0, mode);
  const auto k = encode_kinematics_info(c);
  payload.insert(payload.end(), k.begin(), k.end());
  return encode_package(robot_state_message, payload);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PrimaryProtocol, KinematicsInfoRoundTripsThroughEverySplit) {
  const auto cal = pose::example_calibration(pose::ur3e<double>());
  std::vector<std::uint8_t> stream = encode_version_message("URControl", 5, 11, 6, 1000);
  const auto st = robot_state(cal);
  stream.insert(stream.end(), st.begin(), st.end());
  EXPECT_EQ(encode_kinematics_info(cal).size(), kinematics_info_payload_size + header_size);
  for (std::size_t chunk : {std::size_t{1}, std::size_t{3}, std::size_t{7}, std::size_t{64}, stream.size()}) {
    PackageParser p;
    std::vector<Package> got;
    for (std::size_t off = 0; off < stream.size(); off += chunk) {
      p.push(std::span<const std::uint8_t>(stream.data() + off, std::min(chunk, stream.size() - off)));
      while (auto pk = p.next()) got.push_back(*pk);
    }
    ASSERT_EQ(got.size(), 2u) << "chunk " << chunk;
    EXPECT_EQ(got[0].type, robot_message);
    const auto c = find_kinematics_info(got[1]);
    ASSERT_TRUE(c);
    EXPECT_EQ(*c, cal);
  }
}

TEST(PrimaryProtocol, MalformedInputIsAProtocolErrorNamingTheProblem) {
  // KINEMATICS_INFO one byte short.
  std::vector<std::uint8_t> short_k(kinematics_info_payload_size - 1, 0);
  EXPECT_NE(error_of([&] { parse_kinematics_info(short_k); }).find("219 bytes, expected 220"), std::string::npos);
  // A sub-package running past its robot state package.
  Package p{robot_state_message, {0, 0, 1, 0x90, 5, 1, 2, 3}};
  EXPECT_NE(error_of([&] { split_robot_state(p); }).find("declares 400 bytes"), std::string::npos);
  Package q{robot_state_message, {0, 0, 0, 2, 5}};
  EXPECT_NE(error_of([&] { split_robot_state(q); }).find("declares 2 bytes"), std::string::npos);
  // A package size below the header latches the parser.
  PackageParser pp;
  const std::vector<std::uint8_t> bad = {0, 0, 0, 3, 16, 0, 0, 0, 5, 16};
  pp.push(bad);
  EXPECT_NE(error_of([&] { pp.next(); }).find("below the 5-byte header"), std::string::npos);
  EXPECT_TRUE(pp.failed());
  EXPECT_THROW(pp.next(), ProtocolError);
  // Oversize.
  PackageParser small(100);
  const std::vector<std::uint8_t> big = {0, 0, 1, 0, 16};
  small.push(big);
  EXPECT_NE(error_of([&] { small.next(); }).find("exceeds the maximum"), std::string::npos);
  // Not a robot state.
  EXPECT_NE(error_of([&] { split_robot_state(Package{20, {}}); }).find("not a ROBOT_STATE"), std::string::npos);
}

TEST(PrimaryProtocol, SimulatorServesItsCalibrationAndTheModelIsItsArm) {
  auto so = lockstep_options();
  so.time_scale = 1.0;
  UrSim sim(so);
  sim.start();
  const auto c = read_calibration("127.0.0.1", sim.primary_port());
  EXPECT_EQ(c, sim.served_calibration());
  // Nothing listening: a clear IoError naming the peer, no hang.
  sim.stop();
  try {
    read_calibration("127.0.0.1", sim.primary_port(), 0.5);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1"), std::string::npos) << e.what();
  }
  // The model from it reproduces the simulator's arm exactly.
  const auto m = pose::calibrated_model(pose::ur3e<double>(), c);
  const pose::JointVector<double> q = (pose::JointVector<double>() << 0.3, -1.2, 1.4, -1.9, -1.4, 0.7).finished();
  EXPECT_LE((pose::forward(m, q).matrix() - pose::forward(sim.true_model(), q).matrix()).norm(), 1e-12);
}

TEST(PrimaryProtocol, FuzzCorpusAndSeededMutationsNeverCrash) {
  std::vector<std::vector<std::uint8_t>> seeds;
  for (const auto& e : std::filesystem::directory_iterator(std::string(TOOTHPREP_UR3E_CORPUS) + "/../primary_corpus")) {
    std::ifstream f(e.path(), std::ios::binary);
    seeds.emplace_back(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  ASSERT_GE(seeds.size(), 5u);
  for (const auto& s : seeds) toothprep_fuzz_primary(s.data(), s.size());
  std::mt19937 rng(17);
  for (int trial = 0; trial < 3000; ++trial) {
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
    toothprep_fuzz_primary(s.data(), s.size());
  }
  SUCCEED();
}
