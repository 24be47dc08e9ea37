#pragma once
/// \file
/// The RTDE wire protocol (Universal Robots Real-Time Data Exchange, port 30004), both directions:
/// big-endian packing of every RTDE data type, the package header, an incremental frame parser
/// (bytes in, frames out) and encoders/decoders for every package the client or the controller sends.
///
/// Everything here is pure (no sockets, no clocks); the fuzz target drives `FrameParser` and the
/// decoders directly. Malformed input never crashes: it raises `ProtocolError` (a `toothprep::IoError`)
/// whose message names the package type and the problem.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "toothprep/core/error.hpp"

namespace toothprep::ur3e::rtde {

/// A malformed or unexpected package, or a controller refusal (NOT_FOUND, IN_USE, not accepted).
class ProtocolError : public toothprep::IoError {
 public:
  using toothprep::IoError::IoError;
};

/// Package types (the header's third byte); replies reuse the request's type.
enum class PackageType : std::uint8_t {
  request_protocol_version = 86,        ///< 'V'
  get_urcontrol_version = 118,          ///< 'v'
  text_message = 77,                    ///< 'M'
  data_package = 85,                    ///< 'U'
  control_package_setup_outputs = 79,   ///< 'O'
  control_package_setup_inputs = 73,    ///< 'I'
  control_package_start = 83,           ///< 'S'
  control_package_pause = 80,           ///< 'P'
};

/// True for the eight type bytes above.
bool is_known_type(std::uint8_t t);
std::string_view to_string(PackageType t);

/// Header size in bytes (uint16 size including the header, uint8 type).
inline constexpr std::size_t header_size = 3;

/// RTDE field types.
enum class FieldType : std::uint8_t {
  BOOL, UINT8, UINT32, UINT64, INT32, DOUBLE, VECTOR3D, VECTOR6D, VECTOR6INT32, VECTOR6UINT32,
};
/// Wire size in bytes.
std::size_t field_size(FieldType t);
std::string_view to_string(FieldType t);
/// Parses a type name from a setup reply; nullopt for anything else (including NOT_FOUND, IN_USE).
std::optional<FieldType> parse_field_type(std::string_view s);

using Vector3d = std::array<double, 3>;
using Vector6d = std::array<double, 6>;
using Vector6i32 = std::array<std::int32_t, 6>;
using Vector6u32 = std::array<std::uint32_t, 6>;
/// One field value; the alternative index matches `FieldType`.
using Value = std::variant<bool, std::uint8_t, std::uint32_t, std::uint64_t, std::int32_t, double, Vector3d,
                           Vector6d, Vector6i32, Vector6u32>;
/// The type a value holds.
FieldType type_of(const Value& v);
/// A zero value of type t.
Value default_value(FieldType t);

// ---- big-endian packing -------------------------------------------------------------------------

/// Appends big-endian values to a byte buffer.
class Writer {
 public:
  void u8(std::uint8_t v) { buf_.push_back(v); }
  void u16(std::uint16_t v);
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f64(double v);
  void bytes(std::string_view s) { buf_.insert(buf_.end(), s.begin(), s.end()); }
  void value(const Value& v);
  std::vector<std::uint8_t>& buffer() { return buf_; }
  std::vector<std::uint8_t> take() { return std::move(buf_); }

 private:
  std::vector<std::uint8_t> buf_;
};

/// Reads big-endian values from a byte span; every read past the end throws ProtocolError naming
/// `what` (the package being decoded) and the offset.
class Reader {
 public:
  Reader(std::span<const std::uint8_t> data, std::string_view what) : d_(data), what_(what) {}
  std::uint8_t u8();
  std::uint16_t u16();
  std::uint32_t u32();
  std::uint64_t u64();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64();
  Value value(FieldType t);
  std::string rest();
  std::string str(std::size_t n);
  std::size_t remaining() const { return d_.size() - pos_; }
  std::size_t offset() const { return pos_; }

 private:
  void need(std::size_t n) const;
  std::span<const std::uint8_t> d_;
  std::size_t pos_ = 0;
  std::string_view what_;
};

// ---- frames ------------------------------------------------------------------------------------

/// One package: its type byte and payload (everything after the 3-byte header).
struct Frame {
  std::uint8_t type = 0;
  std::vector<std::uint8_t> payload;
  PackageType package_type() const { return static_cast<PackageType>(type); }
};

/// A whole package on the wire: header + payload. Throws ProtocolError if it exceeds 65535 bytes.
std::vector<std::uint8_t> encode_frame(PackageType type, std::span<const std::uint8_t> payload);

/// Options of the frame parser.
struct FrameParserOptions {
  std::size_t max_package_bytes = 8192;   ///< larger declared sizes are an error (RTDE packages are small)
  bool allow_unknown_types = false;       ///< if false, an unknown type byte is an error
};

/// Incremental parser: feed bytes as they arrive (any split, several packages merged in one read),
/// take complete frames out. An error (declared size < 3, size above the maximum, unknown type) is
/// latched: the stream cannot be resynchronised, so every later `next()` reports the same error.
class FrameParser {
 public:
  explicit FrameParser(FrameParserOptions opt = {}) : opt_(opt) {}
  /// Appends received bytes. Ignored once in the error state.
  void push(std::span<const std::uint8_t> bytes);
  /// The next complete frame, or nullopt if more bytes are needed. Throws ProtocolError on a
  /// malformed header (and on every call after one).
  std::optional<Frame> next();
  /// Bytes buffered but not yet returned as frames.
  std::size_t buffered() const { return buf_.size() - pos_; }
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  FrameParserOptions opt_;
  std::vector<std::uint8_t> buf_;
  std::size_t pos_ = 0;
  std::string error_;
};

// ---- package payloads --------------------------------------------------------------------------

struct ControllerVersion {
  std::uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
  std::string to_string() const;
};

/// A configured recipe: id and the fields with their types, in order.
struct Recipe {
  std::uint8_t id = 0;
  std::vector<std::string> names;
  std::vector<FieldType> types;
  /// Payload bytes of a data package for this recipe, including the recipe-id byte.
  std::size_t payload_size() const;
  /// Index of a field, or -1.
  int index_of(std::string_view name) const;
};

/// A decoded data package.
struct DataPackage {
  std::uint8_t recipe_id = 0;
  std::vector<Value> values;
};

/// Text message (both directions). Levels: 0 exception, 1 error, 2 warning, 3 info.
struct TextMessage {
  std::string message;
  std::string source;
  std::uint8_t level = 3;
};

// Client -> controller requests.
std::vector<std::uint8_t> encode_request_protocol_version(std::uint16_t version);
std::vector<std::uint8_t> encode_get_controller_version();
/// Output setup: under protocol 2 the frequency (Hz) precedes the names; under 1 only the names.
/// Names are validated (non-empty, no comma or space, list ≤ 2048 bytes) — InputError otherwise.
std::vector<std::uint8_t> encode_setup_outputs(int protocol, double frequency_hz, const std::vector<std::string>& names);
std::vector<std::uint8_t> encode_setup_inputs(const std::vector<std::string>& names);
std::vector<std::uint8_t> encode_start();
std::vector<std::uint8_t> encode_pause();
/// Text message; protocol 1 and 2 use the same layout client→controller.
std::vector<std::uint8_t> encode_text_message(const TextMessage& m);
/// Data package: recipe id byte, then each value in the recipe's type. Throws InputError if the values
/// do not match the recipe's types.
std::vector<std::uint8_t> encode_data_package(const Recipe& recipe, const std::vector<Value>& values);

// Controller -> client replies (payload only; the caller has matched the type byte).
/// 'V' reply: accepted flag (payload exactly 1 byte).
bool decode_accepted(const Frame& f);
/// 'v' reply: exactly 16 bytes.
ControllerVersion decode_controller_version(const Frame& f);
/// 'O' or 'I' reply. `requested` are the names sent, used for the error message: a NOT_FOUND or IN_USE
/// type, a count mismatch or an unknown type string throws ProtocolError naming the field(s).
/// `has_id` is false only for an output reply under protocol 1.
Recipe decode_setup_reply(const Frame& f, const std::vector<std::string>& requested, bool has_id);
/// 'U' package for a known recipe: the id must match and the payload must be exactly the recipe's size.
DataPackage decode_data_package(const Frame& f, const Recipe& recipe);
/// The recipe id byte of a 'U' package (throws if empty).
std::uint8_t data_package_recipe_id(const Frame& f);
/// 'M' package as the controller sends it under `protocol` (1: type byte + text; 2: length-prefixed).
TextMessage decode_text_message(const Frame& f, int protocol);

// Controller side: decoders of requests and encoders of replies (the simulator uses these).
std::uint16_t decode_protocol_version_request(const Frame& f);
struct OutputSetupRequest {
  double frequency_hz = 0;   ///< 0 under protocol 1 (no frequency sent)
  std::vector<std::string> names;
};
OutputSetupRequest decode_setup_outputs_request(const Frame& f, int protocol);
std::vector<std::string> decode_setup_inputs_request(const Frame& f);
/// Client→controller text message (same layout under both protocols).
TextMessage decode_client_text_message(const Frame& f);
std::vector<std::uint8_t> encode_accepted(PackageType t, bool accepted);
std::vector<std::uint8_t> encode_controller_version(const ControllerVersion& v);
/// 'O'/'I' reply; `types` are type names or NOT_FOUND / IN_USE. `with_id` false for output under protocol 1.
std::vector<std::uint8_t> encode_setup_reply(PackageType t, bool with_id, std::uint8_t id,
                                             const std::vector<std::string>& types);
/// Controller→client text message under `protocol`.
std::vector<std::uint8_t> encode_controller_text_message(const TextMessage& m, int protocol);

/// Splits a comma-separated list (no trimming; empty input gives an empty list).
std::vector<std::string> split_names(std::string_view s);

}  // namespace toothprep::ur3e::rtde
