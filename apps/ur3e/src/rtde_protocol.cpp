#include "toothprep/ur/rtde_protocol.hpp"

#include <bit>
#include <cstring>
#include <sstream>

namespace toothprep::ur3e::rtde {

bool is_known_type(std::uint8_t t) {
  switch (t) {
    case 86: case 118: case 77: case 85: case 79: case 73: case 83: case 80: return true;
    default: return false;
  }
}

std::string_view to_string(PackageType t) {
  switch (t) {
    case PackageType::request_protocol_version: return "REQUEST_PROTOCOL_VERSION";
    case PackageType::get_urcontrol_version: return "GET_URCONTROL_VERSION";
    case PackageType::text_message: return "TEXT_MESSAGE";
    case PackageType::data_package: return "DATA_PACKAGE";
    case PackageType::control_package_setup_outputs: return "CONTROL_PACKAGE_SETUP_OUTPUTS";
    case PackageType::control_package_setup_inputs: return "CONTROL_PACKAGE_SETUP_INPUTS";
    case PackageType::control_package_start: return "CONTROL_PACKAGE_START";
    case PackageType::control_package_pause: return "CONTROL_PACKAGE_PAUSE";
  }
  return "UNKNOWN";
}

std::size_t field_size(FieldType t) {
  switch (t) {
    case FieldType::BOOL: case FieldType::UINT8: return 1;
    case FieldType::UINT32: case FieldType::INT32: return 4;
    case FieldType::UINT64: case FieldType::DOUBLE: return 8;
    case FieldType::VECTOR3D: return 24;
    case FieldType::VECTOR6D: return 48;
    case FieldType::VECTOR6INT32: case FieldType::VECTOR6UINT32: return 24;
  }
  return 0;
}

std::string_view to_string(FieldType t) {
  switch (t) {
    case FieldType::BOOL: return "BOOL";
    case FieldType::UINT8: return "UINT8";
    case FieldType::UINT32: return "UINT32";
    case FieldType::UINT64: return "UINT64";
    case FieldType::INT32: return "INT32";
    case FieldType::DOUBLE: return "DOUBLE";
    case FieldType::VECTOR3D: return "VECTOR3D";
    case FieldType::VECTOR6D: return "VECTOR6D";
    case FieldType::VECTOR6INT32: return "VECTOR6INT32";
    case FieldType::VECTOR6UINT32: return "VECTOR6UINT32";
  }
  return "?";
}

std::optional<FieldType> parse_field_type(std::string_view s) {
  static constexpr FieldType all[] = {FieldType::BOOL, FieldType::UINT8, FieldType::UINT32, FieldType::UINT64,
                                      FieldType::INT32, FieldType::DOUBLE, FieldType::VECTOR3D, FieldType::VECTOR6D,
                                      FieldType::VECTOR6INT32, FieldType::VECTOR6UINT32};
  for (FieldType t : all)
    if (to_string(t) == s) return t;
  return std::nullopt;
}

FieldType type_of(const Value& v) { return static_cast<FieldType>(v.index()); }

Value default_value(FieldType t) {
  switch (t) {
    case FieldType::BOOL: return false;
    case FieldType::UINT8: return std::uint8_t{0};
    case FieldType::UINT32: return std::uint32_t{0};
    case FieldType::UINT64: return std::uint64_t{0};
    case FieldType::INT32: return std::int32_t{0};
    case FieldType::DOUBLE: return 0.0;
    case FieldType::VECTOR3D: return Vector3d{};
    case FieldType::VECTOR6D: return Vector6d{};
    case FieldType::VECTOR6INT32: return Vector6i32{};
    case FieldType::VECTOR6UINT32: return Vector6u32{};
  }
  return false;
}

// ---- Writer / Reader ------------------------------------------------------------------------------

void Writer::u16(std::uint16_t v) {
  buf_.push_back(static_cast<std::uint8_t>(v >> 8));
  buf_.push_back(static_cast<std::uint8_t>(v));
}
void Writer::u32(std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) buf_.push_back(static_cast<std::uint8_t>(v >> s));
}
void Writer::u64(std::uint64_t v) {
  for (int s = 56; s >= 0; s -= 8) buf_.push_back(static_cast<std::uint8_t>(v >> s));
}
void Writer::f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }

void Writer::value(const Value& v) {
  std::visit(
      [this](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) u8(x ? 1 : 0);
        else if constexpr (std::is_same_v<T, std::uint8_t>) u8(x);
        else if constexpr (std::is_same_v<T, std::uint32_t>) u32(x);
        else if constexpr (std::is_same_v<T, std::uint64_t>) u64(x);
        else if constexpr (std::is_same_v<T, std::int32_t>) i32(x);
        else if constexpr (std::is_same_v<T, double>) f64(x);
        else if constexpr (std::is_same_v<T, Vector3d> || std::is_same_v<T, Vector6d>) {
          for (double e : x) f64(e);
        } else if constexpr (std::is_same_v<T, Vector6i32>) {
          for (auto e : x) i32(e);
        } else {
          for (auto e : x) u32(e);
        }
      },
      v);
}

void Reader::need(std::size_t n) const {
  if (d_.size() - pos_ < n) {
    std::ostringstream os;
    os << what_ << ": payload too short (needs " << n << " more bytes at offset " << pos_ << ", has "
       << (d_.size() - pos_) << ")";
    throw ProtocolError(os.str());
  }
}
std::uint8_t Reader::u8() {
  need(1);
  return d_[pos_++];
}
std::uint16_t Reader::u16() {
  need(2);
  const auto v = static_cast<std::uint16_t>((d_[pos_] << 8) | d_[pos_ + 1]);
  pos_ += 2;
  return v;
}
std::uint32_t Reader::u32() {
  need(4);
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | d_[pos_ + static_cast<std::size_t>(i)];
  pos_ += 4;
  return v;
}
std::uint64_t Reader::u64() {
  need(8);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d_[pos_ + static_cast<std::size_t>(i)];
  pos_ += 8;
  return v;
}
double Reader::f64() { return std::bit_cast<double>(u64()); }

Value Reader::value(FieldType t) {
  need(field_size(t));
  switch (t) {
    case FieldType::BOOL: return u8() != 0;
    case FieldType::UINT8: return u8();
    case FieldType::UINT32: return u32();
    case FieldType::UINT64: return u64();
    case FieldType::INT32: return i32();
    case FieldType::DOUBLE: return f64();
    case FieldType::VECTOR3D: { Vector3d v; for (auto& e : v) e = f64(); return v; }
    case FieldType::VECTOR6D: { Vector6d v; for (auto& e : v) e = f64(); return v; }
    case FieldType::VECTOR6INT32: { Vector6i32 v; for (auto& e : v) e = i32(); return v; }
    case FieldType::VECTOR6UINT32: { Vector6u32 v; for (auto& e : v) e = u32(); return v; }
  }
  throw ProtocolError(std::string(what_) + ": unknown field type");
}

std::string Reader::str(std::size_t n) {
  need(n);
  std::string s(reinterpret_cast<const char*>(d_.data() + pos_), n);
  pos_ += n;
  return s;
}
std::string Reader::rest() { return str(remaining()); }

// ---- frames -----------------------------------------------------------------------------------

std::vector<std::uint8_t> encode_frame(PackageType type, std::span<const std::uint8_t> payload) {
  const std::size_t n = payload.size() + header_size;
  if (n > 0xFFFF)
    throw ProtocolError(std::string(to_string(type)) + ": package of " + std::to_string(n) +
                        " bytes exceeds the 65535-byte RTDE limit");
  Writer w;
  w.u16(static_cast<std::uint16_t>(n));
  w.u8(static_cast<std::uint8_t>(type));
  auto out = w.take();
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

void FrameParser::push(std::span<const std::uint8_t> bytes) {
  if (failed()) return;
  if (pos_ > 0 && pos_ == buf_.size()) { buf_.clear(); pos_ = 0; }
  if (pos_ > 65536) { buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_)); pos_ = 0; }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

std::optional<Frame> FrameParser::next() {
  if (failed()) throw ProtocolError(error_);
  const std::size_t avail = buf_.size() - pos_;
  if (avail < header_size) return std::nullopt;
  const std::size_t size = (std::size_t{buf_[pos_]} << 8) | buf_[pos_ + 1];
  const std::uint8_t type = buf_[pos_ + 2];
  if (size < header_size) {
    error_ = "RTDE frame: declared package size " + std::to_string(size) + " is below the 3-byte header";
  } else if (size > opt_.max_package_bytes) {
    error_ = "RTDE frame: declared package size " + std::to_string(size) + " exceeds the maximum of " +
             std::to_string(opt_.max_package_bytes) + " bytes";
  } else if (!opt_.allow_unknown_types && !is_known_type(type)) {
    error_ = "RTDE frame: unknown package type " + std::to_string(type);
  }
  if (failed()) throw ProtocolError(error_);
  if (avail < size) return std::nullopt;
  Frame f;
  f.type = type;
  f.payload.assign(buf_.begin() + static_cast<std::ptrdiff_t>(pos_ + header_size),
                   buf_.begin() + static_cast<std::ptrdiff_t>(pos_ + size));
  pos_ += size;
  return f;
}

// ---- payloads ----------------------------------------------------------------------------------

std::string ControllerVersion::to_string() const {
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix) + "." +
         std::to_string(build);
}

std::size_t Recipe::payload_size() const {
  std::size_t n = 1;
  for (FieldType t : types) n += field_size(t);
  return n;
}

int Recipe::index_of(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> split_names(std::string_view s) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  std::size_t start = 0;
  while (true) {
    const std::size_t c = s.find(',', start);
    out.emplace_back(s.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start));
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  return out;
}

namespace {

std::string join_names(const std::vector<std::string>& names, std::string_view what) {
  if (names.empty()) throw InputError(std::string(what) + ": empty field list");
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& n = names[i];
    if (n.empty() || n.find_first_of(", \t\r\n") != std::string::npos)
      throw InputError(std::string(what) + ": invalid field name '" + n + "'");
    if (i) s += ',';
    s += n;
  }
  if (s.size() > 2048)
    throw InputError(std::string(what) + ": field list of " + std::to_string(s.size()) +
                     " bytes exceeds RTDE's 2048-byte limit");
  return s;
}

std::vector<std::uint8_t> frame(PackageType t, Writer& w) { return encode_frame(t, w.buffer()); }

std::string what_of(const Frame& f) {
  return is_known_type(f.type) ? std::string(to_string(f.package_type())) : "package type " + std::to_string(f.type);
}

void expect_type(const Frame& f, PackageType t) {
  if (f.type != static_cast<std::uint8_t>(t))
    throw ProtocolError("expected " + std::string(to_string(t)) + ", got " + what_of(f));
}

}  // namespace

std::vector<std::uint8_t> encode_request_protocol_version(std::uint16_t version) {
  Writer w;
  w.u16(version);
  return frame(PackageType::request_protocol_version, w);
}
std::vector<std::uint8_t> encode_get_controller_version() {
  return encode_frame(PackageType::get_urcontrol_version, {});
}
std::vector<std::uint8_t> encode_setup_outputs(int protocol, double frequency_hz, const std::vector<std::string>& names) {
  Writer w;
  if (protocol >= 2) w.f64(frequency_hz);
  w.bytes(join_names(names, "RTDE output setup"));
  return frame(PackageType::control_package_setup_outputs, w);
}
std::vector<std::uint8_t> encode_setup_inputs(const std::vector<std::string>& names) {
  Writer w;
  w.bytes(join_names(names, "RTDE input setup"));
  return frame(PackageType::control_package_setup_inputs, w);
}
std::vector<std::uint8_t> encode_start() { return encode_frame(PackageType::control_package_start, {}); }
std::vector<std::uint8_t> encode_pause() { return encode_frame(PackageType::control_package_pause, {}); }

std::vector<std::uint8_t> encode_text_message(const TextMessage& m) {
  if (m.message.size() > 255 || m.source.size() > 255)
    throw InputError("RTDE text message: message and source are limited to 255 bytes each");
  Writer w;
  w.u8(static_cast<std::uint8_t>(m.message.size()));
  w.bytes(m.message);
  w.u8(static_cast<std::uint8_t>(m.source.size()));
  w.bytes(m.source);
  w.u8(m.level);
  return frame(PackageType::text_message, w);
}

std::vector<std::uint8_t> encode_data_package(const Recipe& recipe, const std::vector<Value>& values) {
  if (values.size() != recipe.types.size())
    throw InputError("RTDE data package for recipe " + std::to_string(recipe.id) + ": " +
                     std::to_string(values.size()) + " values for " + std::to_string(recipe.types.size()) +
                     " fields");
  Writer w;
  w.u8(recipe.id);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (type_of(values[i]) != recipe.types[i])
      throw InputError("RTDE data package: field '" + recipe.names[i] + "' is " +
                       std::string(to_string(recipe.types[i])) + ", value given is " +
                       std::string(to_string(type_of(values[i]))));
    w.value(values[i]);
  }
  return frame(PackageType::data_package, w);
}

bool decode_accepted(const Frame& f) {
  if (f.payload.size() != 1)
    throw ProtocolError(what_of(f) + " reply: expected a 1-byte accepted flag, got " +
                        std::to_string(f.payload.size()) + " bytes");
  return f.payload[0] != 0;
}

ControllerVersion decode_controller_version(const Frame& f) {
  expect_type(f, PackageType::get_urcontrol_version);
  if (f.payload.size() != 16)
    throw ProtocolError("GET_URCONTROL_VERSION reply: expected 16 bytes, got " + std::to_string(f.payload.size()));
  Reader r(f.payload, "GET_URCONTROL_VERSION");
  ControllerVersion v;
  v.major = r.u32();
  v.minor = r.u32();
  v.bugfix = r.u32();
  v.build = r.u32();
  return v;
}

Recipe decode_setup_reply(const Frame& f, const std::vector<std::string>& requested, bool has_id) {
  const std::string what = what_of(f) + " reply";
  Reader r(f.payload, what);
  Recipe rec;
  if (has_id) rec.id = r.u8();
  const auto types = split_names(r.rest());
  if (types.size() != requested.size())
    throw ProtocolError(what + ": " + std::to_string(types.size()) + " types for " +
                        std::to_string(requested.size()) + " requested fields");
  std::string not_found, in_use, bad;
  for (std::size_t i = 0; i < types.size(); ++i) {
    const auto t = parse_field_type(types[i]);
    if (types[i] == "NOT_FOUND") not_found += (not_found.empty() ? "" : ", ") + requested[i];
    else if (types[i] == "IN_USE") in_use += (in_use.empty() ? "" : ", ") + requested[i];
    else if (!t) bad += (bad.empty() ? "" : ", ") + requested[i] + " (" + types[i] + ")";
    else rec.types.push_back(*t);
  }
  if (!not_found.empty()) throw ProtocolError(what + ": field(s) NOT_FOUND on this controller: " + not_found);
  if (!in_use.empty())
    throw ProtocolError(what + ": field(s) IN_USE by another RTDE client or a fieldbus: " + in_use);
  if (!bad.empty()) throw ProtocolError(what + ": unknown type for field(s): " + bad);
  rec.names = requested;
  return rec;
}

std::uint8_t data_package_recipe_id(const Frame& f) {
  expect_type(f, PackageType::data_package);
  if (f.payload.empty()) throw ProtocolError("DATA_PACKAGE: empty payload (no recipe id)");
  return f.payload[0];
}

DataPackage decode_data_package(const Frame& f, const Recipe& recipe) {
  DataPackage p;
  p.recipe_id = data_package_recipe_id(f);
  if (p.recipe_id != recipe.id)
    throw ProtocolError("DATA_PACKAGE: recipe id " + std::to_string(p.recipe_id) + ", expected " +
                        std::to_string(recipe.id));
  if (f.payload.size() != recipe.payload_size())
    throw ProtocolError("DATA_PACKAGE for recipe " + std::to_string(recipe.id) + ": payload of " +
                        std::to_string(f.payload.size()) + " bytes, the recipe needs " +
                        std::to_string(recipe.payload_size()));
  Reader r(f.payload, "DATA_PACKAGE");
  r.u8();
  p.values.reserve(recipe.types.size());
  for (FieldType t : recipe.types) p.values.push_back(r.value(t));
  return p;
}

TextMessage decode_text_message(const Frame& f, int protocol) {
  expect_type(f, PackageType::text_message);
  Reader r(f.payload, "TEXT_MESSAGE");
  TextMessage m;
  if (protocol < 2) {
    m.level = r.u8();
    m.message = r.rest();
    m.source = "controller";
    return m;
  }
  m.message = r.str(r.u8());
  m.source = r.str(r.u8());
  m.level = r.u8();
  if (r.remaining()) throw ProtocolError("TEXT_MESSAGE: " + std::to_string(r.remaining()) + " trailing bytes");
  return m;
}

std::uint16_t decode_protocol_version_request(const Frame& f) {
  expect_type(f, PackageType::request_protocol_version);
  if (f.payload.size() != 2)
    throw ProtocolError("REQUEST_PROTOCOL_VERSION: expected 2 bytes, got " + std::to_string(f.payload.size()));
  Reader r(f.payload, "REQUEST_PROTOCOL_VERSION");
  return r.u16();
}

OutputSetupRequest decode_setup_outputs_request(const Frame& f, int protocol) {
  expect_type(f, PackageType::control_package_setup_outputs);
  Reader r(f.payload, "CONTROL_PACKAGE_SETUP_OUTPUTS");
  OutputSetupRequest req;
  if (protocol >= 2) req.frequency_hz = r.f64();
  req.names = split_names(r.rest());
  return req;
}

std::vector<std::string> decode_setup_inputs_request(const Frame& f) {
  expect_type(f, PackageType::control_package_setup_inputs);
  Reader r(f.payload, "CONTROL_PACKAGE_SETUP_INPUTS");
  return split_names(r.rest());
}

TextMessage decode_client_text_message(const Frame& f) { return decode_text_message(f, 2); }

std::vector<std::uint8_t> encode_accepted(PackageType t, bool accepted) {
  Writer w;
  w.u8(accepted ? 1 : 0);
  return frame(t, w);
}

std::vector<std::uint8_t> encode_controller_version(const ControllerVersion& v) {
  Writer w;
  w.u32(v.major);
  w.u32(v.minor);
  w.u32(v.bugfix);
  w.u32(v.build);
  return frame(PackageType::get_urcontrol_version, w);
}

std::vector<std::uint8_t> encode_setup_reply(PackageType t, bool with_id, std::uint8_t id,
                                             const std::vector<std::string>& types) {
  Writer w;
  if (with_id) w.u8(id);
  std::string s;
  for (std::size_t i = 0; i < types.size(); ++i) s += (i ? "," : "") + types[i];
  w.bytes(s);
  return frame(t, w);
}

std::vector<std::uint8_t> encode_controller_text_message(const TextMessage& m, int protocol) {
  if (protocol >= 2) return encode_text_message(m);
  Writer w;
  w.u8(m.level);
  w.bytes(m.message);
  return frame(PackageType::text_message, w);
}

}  // namespace toothprep::ur3e::rtde
