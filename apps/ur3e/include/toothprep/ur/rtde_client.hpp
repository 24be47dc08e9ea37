#pragma once
/// \file
/// RTDE client over POSIX sockets: protocol negotiation (2, falling back to 1), controller version,
/// one output recipe (up to 500 Hz on e-Series), input recipes, start/pause, text messages both ways,
/// data packages. Text messages from the controller arriving at any time are collected, not lost.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/ur/net.hpp"
#include "toothprep/ur/rtde_protocol.hpp"

namespace toothprep::ur3e::rtde {

struct ClientOptions {
  double reply_timeout_s = 1.0;     ///< wait for a setup reply (the Python client uses 1 s)
  FrameParserOptions parser{};
  bool newest_only = true;          ///< `receive` returns the newest package, dropping older buffered ones
};

class RtdeClient {
 public:
  explicit RtdeClient(ClientOptions opt = {}) : opt_(opt), parser_(opt.parser) {}

  /// TCP connect to host:port (30004 on a controller).
  void connect(const std::string& host, std::uint16_t port, double timeout_s = 2.0);
  /// Asks for protocol 2, then 1 if refused; returns the version in use. Throws if both are refused.
  int negotiate_protocol();
  ControllerVersion controller_version();
  /// Maximum output frequency for the controller (500 Hz for major ≥ 5, else 125); call after
  /// `controller_version`.
  double max_frequency_hz() const { return version_.major >= 5 ? 500.0 : 125.0; }
  /// Sets up the output recipe. frequency_hz in (0, max]; under protocol 1 the frequency is not sent.
  /// Throws ProtocolError naming NOT_FOUND fields, InputError for a bad frequency.
  const Recipe& setup_outputs(const std::vector<std::string>& names, double frequency_hz);
  /// Sets up one input recipe (several are allowed); throws ProtocolError naming NOT_FOUND/IN_USE fields.
  Recipe setup_inputs(const std::vector<std::string>& names);
  /// Starts/pauses the synchronisation loop; throws ProtocolError if the controller refuses.
  void start();
  void pause();
  void send_text(const TextMessage& m);
  /// Sends an input data package.
  void send(const Recipe& input, const std::vector<Value>& values);

  enum class Status { data, timeout, closed };
  /// Waits up to timeout_s for the next output data package (text messages are queued); with
  /// `newest_only`, older packages already received are dropped (counted in `dropped()`). Malformed
  /// frames throw ProtocolError; a closed connection returns `closed`.
  Status receive(DataPackage& out, double timeout_s);
  /// Controller text messages received so far (and clears them).
  std::vector<TextMessage> take_messages();

  int protocol() const { return protocol_; }
  /// Data packages dropped in favour of a newer one.
  std::uint64_t dropped() const { return dropped_; }
  const Recipe& output_recipe() const { return output_; }
  bool connected() const { return sock_.valid() && !closed_; }
  void close();

 private:
  Frame request(const std::vector<std::uint8_t>& bytes, PackageType reply_type);
  /// Next frame within timeout; nullopt on timeout; throws IoError if closed.
  std::optional<Frame> read_frame(double timeout_s, bool& closed);
  void handle_unsolicited(const Frame& f);
  DataPackage decode_output(const Frame& f);

  ClientOptions opt_;
  net::Socket sock_;
  FrameParser parser_;
  int protocol_ = 1;
  ControllerVersion version_;
  Recipe output_;
  bool output_ready_ = false;
  bool started_ = false;
  bool closed_ = false;
  std::uint64_t dropped_ = 0;
  std::deque<DataPackage> pending_;
  std::vector<TextMessage> messages_;
};

}  // namespace toothprep::ur3e::rtde
