#pragma once
/// \file
/// The UR primary/secondary client interface (ports 30001/30002, read-only 30011/30012), as far as
/// toothprep reads it: package framing, the robot state message and its sub-packages, and the
/// kinematics information (the arm's calibrated DH table and per-joint checksums).
///
/// Layout (big-endian), as the public UR client libraries parse it (Universal_Robots_Client_Library's
/// primary interface; UR does not publish a stable specification for every software version):
/// - package: int32 size (bytes, including this 5-byte header), uint8 message type
///   (16 ROBOT_STATE, 20 ROBOT_MESSAGE, 25 PROGRAM_STATE_MESSAGE, …);
/// - ROBOT_STATE payload: sub-packages back to back, each int32 size (including its 5-byte header),
///   uint8 sub-package type (0 robot mode data, 1 joint data, … 5 KINEMATICS_INFO, …);
/// - KINEMATICS_INFO payload (220 bytes): uint32 checksum[6], double DH θ[6], double DH a[6],
///   double DH d[6], double DH α[6] (m, rad), uint32 calibration_status.
/// The layout assumption of KINEMATICS_INFO lives in `parse_kinematics_info` alone (and its encoder,
/// used by the simulator), so a correction is one change; every malformed input is a ProtocolError
/// naming the package and the problem.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "toothprep/pose/ur_calibration.hpp"
#include "toothprep/ur/rtde_protocol.hpp"

namespace toothprep::ur3e::primary {

using rtde::ProtocolError;

inline constexpr std::uint8_t robot_state_message = 16;
inline constexpr std::uint8_t robot_message = 20;
inline constexpr std::uint8_t program_state_message = 25;
inline constexpr std::uint8_t kinematics_info_subpackage = 5;
inline constexpr std::size_t header_size = 5;
inline constexpr std::size_t kinematics_info_payload_size = 6 * 4 + 4 * 6 * 8 + 4;   // 220

/// One package: message type and payload (after the 5-byte header).
struct Package {
  std::uint8_t type = 0;
  std::vector<std::uint8_t> payload;
};

/// One sub-package of a robot state message (a view into the package's payload).
struct SubPackage {
  std::uint8_t type = 0;
  std::span<const std::uint8_t> payload;
};

/// Incremental package parser (bytes in, packages out, any split). A declared size below the header
/// or above `max_package_bytes` is an error that latches (the stream cannot be resynchronised).
class PackageParser {
 public:
  explicit PackageParser(std::size_t max_package_bytes = 65536) : max_(max_package_bytes) {}
  void push(std::span<const std::uint8_t> bytes);
  /// The next complete package, or nullopt. Throws ProtocolError on a malformed header (and after).
  std::optional<Package> next();
  bool failed() const { return !error_.empty(); }

 private:
  std::size_t max_;
  std::vector<std::uint8_t> buf_;
  std::size_t pos_ = 0;
  std::string error_;
};

/// The sub-packages of a ROBOT_STATE package. ProtocolError if a sub-package size is below its header
/// or runs past the package.
std::vector<SubPackage> split_robot_state(const Package& p);

/// The KINEMATICS_INFO layout (see the file comment): ProtocolError unless the payload is exactly 220
/// bytes. Values are returned as received (finite or not; `pose::check_calibration` judges them).
pose::UrCalibration parse_kinematics_info(std::span<const std::uint8_t> payload);

/// The calibration in a ROBOT_STATE package, if it carries a KINEMATICS_INFO sub-package.
std::optional<pose::UrCalibration> find_kinematics_info(const Package& robot_state);

// Encoders (the simulator speaks the controller's side).
std::vector<std::uint8_t> encode_package(std::uint8_t type, std::span<const std::uint8_t> payload);
std::vector<std::uint8_t> encode_subpackage(std::uint8_t type, std::span<const std::uint8_t> payload);
std::vector<std::uint8_t> encode_kinematics_info(const pose::UrCalibration& c);
/// The version message a controller sends first (ROBOT_MESSAGE, source −1, type 3 VERSION).
std::vector<std::uint8_t> encode_version_message(const std::string& project, std::uint8_t major, std::uint8_t minor,
                                                 std::int32_t bugfix, std::int32_t build);

/// Connects to the primary (or secondary) interface, reads until a robot state message carries the
/// kinematics information (within `timeout_s`), closes. IoError (unreachable, closed, timed out) or
/// ProtocolError (malformed).
pose::UrCalibration read_calibration(const std::string& host, std::uint16_t port, double timeout_s = 3.0);

}  // namespace toothprep::ur3e::primary
