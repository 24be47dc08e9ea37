#include "toothprep/ur/primary_protocol.hpp"

#include <array>
#include <chrono>

#include "toothprep/ur/net.hpp"

namespace toothprep::ur3e::primary {

using rtde::Reader;
using rtde::Writer;

void PackageParser::push(std::span<const std::uint8_t> bytes) {
  if (failed()) return;
  if (pos_ > 0 && pos_ == buf_.size()) { buf_.clear(); pos_ = 0; }
  if (pos_ > 65536) { buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_)); pos_ = 0; }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

std::optional<Package> PackageParser::next() {
  if (failed()) throw ProtocolError(error_);
  const std::size_t avail = buf_.size() - pos_;
  if (avail < header_size) return std::nullopt;
  std::uint32_t size = 0;
  for (int i = 0; i < 4; ++i) size = (size << 8) | buf_[pos_ + static_cast<std::size_t>(i)];
  const auto ssize = static_cast<std::int32_t>(size);
  if (ssize < static_cast<std::int32_t>(header_size))
    error_ = "primary interface: declared package size " + std::to_string(ssize) + " is below the 5-byte header";
  else if (size > max_)
    error_ = "primary interface: declared package size " + std::to_string(size) + " exceeds the maximum of " +
             std::to_string(max_) + " bytes";
  if (failed()) throw ProtocolError(error_);
  if (avail < size) return std::nullopt;
  Package p;
  p.type = buf_[pos_ + 4];
  p.payload.assign(buf_.begin() + static_cast<std::ptrdiff_t>(pos_ + header_size),
                   buf_.begin() + static_cast<std::ptrdiff_t>(pos_ + size));
  pos_ += size;
  return p;
}

std::vector<SubPackage> split_robot_state(const Package& p) {
  if (p.type != robot_state_message)
    throw ProtocolError("primary interface: package type " + std::to_string(p.type) + " is not a ROBOT_STATE (16)");
  std::vector<SubPackage> out;
  std::size_t off = 0;
  const auto& d = p.payload;
  while (off < d.size()) {
    if (d.size() - off < header_size)
      throw ProtocolError("ROBOT_STATE: " + std::to_string(d.size() - off) + " trailing bytes, shorter than a sub-package header");
    std::uint32_t size = 0;
    for (int i = 0; i < 4; ++i) size = (size << 8) | d[off + static_cast<std::size_t>(i)];
    if (size < header_size || size > d.size() - off)
      throw ProtocolError("ROBOT_STATE: sub-package at offset " + std::to_string(off) + " declares " +
                          std::to_string(size) + " bytes, " + std::to_string(d.size() - off) + " remain");
    out.push_back(SubPackage{d[off + 4], std::span<const std::uint8_t>(d.data() + off + header_size, size - header_size)});
    off += size;
  }
  return out;
}

pose::UrCalibration parse_kinematics_info(std::span<const std::uint8_t> payload) {
  if (payload.size() != kinematics_info_payload_size)
    throw ProtocolError("KINEMATICS_INFO: " + std::to_string(payload.size()) + " bytes, expected " +
                        std::to_string(kinematics_info_payload_size) +
                        " (6 checksums uint32, DH theta, a, d, alpha as 6 doubles each, calibration status uint32)");
  Reader r(payload, "KINEMATICS_INFO");
  pose::UrCalibration c;
  for (auto& v : c.checksum) v = r.u32();
  for (auto& v : c.theta_rad) v = r.f64();
  for (auto& v : c.a_m) v = r.f64();
  for (auto& v : c.d_m) v = r.f64();
  for (auto& v : c.alpha_rad) v = r.f64();
  c.calibration_status = r.u32();
  return c;
}

std::optional<pose::UrCalibration> find_kinematics_info(const Package& robot_state) {
  for (const auto& s : split_robot_state(robot_state))
    if (s.type == kinematics_info_subpackage) return parse_kinematics_info(s.payload);
  return std::nullopt;
}

std::vector<std::uint8_t> encode_package(std::uint8_t type, std::span<const std::uint8_t> payload) {
  Writer w;
  w.u32(static_cast<std::uint32_t>(payload.size() + header_size));
  w.u8(type);
  auto out = w.take();
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

std::vector<std::uint8_t> encode_subpackage(std::uint8_t type, std::span<const std::uint8_t> payload) {
  return encode_package(type, payload);   // same 5-byte header form
}

std::vector<std::uint8_t> encode_kinematics_info(const pose::UrCalibration& c) {
  Writer w;
  for (auto v : c.checksum) w.u32(v);
  for (auto v : c.theta_rad) w.f64(v);
  for (auto v : c.a_m) w.f64(v);
  for (auto v : c.d_m) w.f64(v);
  for (auto v : c.alpha_rad) w.f64(v);
  w.u32(c.calibration_status);
  return encode_subpackage(kinematics_info_subpackage, w.buffer());
}

std::vector<std::uint8_t> encode_version_message(const std::string& project, std::uint8_t major, std::uint8_t minor,
                                                 std::int32_t bugfix, std::int32_t build) {
  Writer w;
  w.u64(0);                                      // timestamp
  w.u8(static_cast<std::uint8_t>(-1));           // source
  w.u8(3);                                       // robot message type: VERSION
  w.u8(static_cast<std::uint8_t>(project.size()));
  w.bytes(project);
  w.u8(major);
  w.u8(minor);
  w.i32(bugfix);
  w.i32(build);
  w.bytes("01-01-2024, 00:00:00");
  return encode_package(robot_message, w.buffer());
}

pose::UrCalibration read_calibration(const std::string& host, std::uint16_t port, double timeout_s) {
  const std::string peer = host + ":" + std::to_string(port);
  net::Socket s = net::connect_tcp(host, port, timeout_s);
  PackageParser parser;
  std::array<std::uint8_t, 4096> buf{};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    while (auto p = parser.next()) {
      if (p->type != robot_state_message) continue;
      if (auto c = find_kinematics_info(*p)) return *c;
    }
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0)
      throw IoError("primary interface " + peer + ": no kinematics information within " + std::to_string(timeout_s) + " s");
    const long n = net::recv_some(s, buf, left);
    if (n == 0) throw IoError("primary interface " + peer + ": closed before sending the kinematics information");
    if (n > 0) parser.push(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)));
  }
}

}  // namespace toothprep::ur3e::primary
