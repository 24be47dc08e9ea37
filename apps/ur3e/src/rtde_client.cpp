#include "toothprep/ur/rtde_client.hpp"

#include <array>
#include <chrono>

namespace toothprep::ur3e::rtde {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void RtdeClient::connect(const std::string& host, std::uint16_t port, double timeout_s) {
  sock_ = net::connect_tcp(host, port, timeout_s);
  parser_ = FrameParser(opt_.parser);
  closed_ = false;
  protocol_ = 1;
  output_ready_ = started_ = false;
  pending_.clear();
}

void RtdeClient::close() {
  sock_.close();
  closed_ = true;
}

std::optional<Frame> RtdeClient::read_frame(double timeout_s, bool& closed) {
  closed = false;
  const double deadline = now_s() + timeout_s;
  std::array<std::uint8_t, 4096> buf{};
  while (true) {
    if (auto f = parser_.next()) return f;
    if (closed_) { closed = true; return std::nullopt; }
    const double left = deadline - now_s();
    const long n = net::recv_some(sock_, buf, left > 0 ? left : 0);
    if (n == 0) { closed_ = true; closed = true; return std::nullopt; }
    if (n < 0) return std::nullopt;
    parser_.push(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)));
  }
}

DataPackage RtdeClient::decode_output(const Frame& f) {
  if (protocol_ < 2) {
    // Protocol 1: the output reply carries no recipe id and clients disagree on whether v1 packages
    // carry the id byte (the RTDE guide shows it, URCL assumes not): accept both, by size.
    if (f.payload.size() + 1 == output_.payload_size()) {
      Frame g = f;
      g.payload.insert(g.payload.begin(), output_.id);
      return decode_data_package(g, output_);
    }
    if (f.payload.size() == output_.payload_size() && !f.payload.empty()) output_.id = f.payload[0];
  }
  return decode_data_package(f, output_);
}

void RtdeClient::handle_unsolicited(const Frame& f) {
  if (f.package_type() == PackageType::text_message) {
    messages_.push_back(decode_text_message(f, protocol_));
  } else if (f.package_type() == PackageType::data_package && output_ready_) {
    pending_.push_back(decode_data_package(f, output_));
    if (pending_.size() > 64) pending_.pop_front();
  }
  // Anything else outside a request is ignored, as UR's own clients do.
}

Frame RtdeClient::request(const std::vector<std::uint8_t>& bytes, PackageType reply_type) {
  if (!connected()) throw IoError("RTDE: not connected");
  net::send_all(sock_, bytes);
  const double deadline = now_s() + opt_.reply_timeout_s;
  while (true) {
    const double left = deadline - now_s();
    bool closed = false;
    auto f = read_frame(left > 0 ? left : 0, closed);
    if (closed) throw IoError("RTDE: controller closed the connection while waiting for " +
                              std::string(to_string(reply_type)));
    if (!f) throw IoError("RTDE: no " + std::string(to_string(reply_type)) + " reply within " +
                          std::to_string(opt_.reply_timeout_s) + " s");
    if (f->type == static_cast<std::uint8_t>(reply_type)) return *f;
    // URCL treats a data package before the start reply as a successful start.
    if (reply_type == PackageType::control_package_start && f->package_type() == PackageType::data_package) {
      handle_unsolicited(*f);
      Frame ok;
      ok.type = f->type;
      ok.payload = {1};
      ok.type = static_cast<std::uint8_t>(reply_type);
      return ok;
    }
    handle_unsolicited(*f);
  }
}

int RtdeClient::negotiate_protocol() {
  for (std::uint16_t v : {std::uint16_t{2}, std::uint16_t{1}}) {
    const Frame r = request(encode_request_protocol_version(v), PackageType::request_protocol_version);
    if (decode_accepted(r)) {
      protocol_ = v;
      return v;
    }
  }
  throw ProtocolError("RTDE: the controller accepted neither protocol version 2 nor 1");
}

ControllerVersion RtdeClient::controller_version() {
  version_ = decode_controller_version(request(encode_get_controller_version(), PackageType::get_urcontrol_version));
  return version_;
}

const Recipe& RtdeClient::setup_outputs(const std::vector<std::string>& names, double frequency_hz) {
  if (!(frequency_hz > 0) || frequency_hz > max_frequency_hz())
    throw InputError("RTDE output frequency " + std::to_string(frequency_hz) + " Hz outside (0, " +
                     std::to_string(max_frequency_hz()) + "]");
  const Frame r = request(encode_setup_outputs(protocol_, frequency_hz, names),
                          PackageType::control_package_setup_outputs);
  output_ = decode_setup_reply(r, names, protocol_ >= 2);
  output_ready_ = true;
  return output_;
}

Recipe RtdeClient::setup_inputs(const std::vector<std::string>& names) {
  const Frame r = request(encode_setup_inputs(names), PackageType::control_package_setup_inputs);
  Recipe rec = decode_setup_reply(r, names, true);
  if (rec.id == 0) throw ProtocolError("RTDE input setup: controller returned recipe id 0 (setup failed)");
  return rec;
}

void RtdeClient::start() {
  if (!decode_accepted(request(encode_start(), PackageType::control_package_start)))
    throw ProtocolError("RTDE: the controller refused CONTROL_PACKAGE_START");
  started_ = true;
}

void RtdeClient::pause() {
  if (!decode_accepted(request(encode_pause(), PackageType::control_package_pause)))
    throw ProtocolError("RTDE: the controller refused CONTROL_PACKAGE_PAUSE");
  started_ = false;
}

void RtdeClient::send_text(const TextMessage& m) {
  if (!connected()) throw IoError("RTDE: not connected");
  net::send_all(sock_, encode_text_message(m));
}

void RtdeClient::send(const Recipe& input, const std::vector<Value>& values) {
  if (!connected()) throw IoError("RTDE: not connected");
  net::send_all(sock_, encode_data_package(input, values));
}

RtdeClient::Status RtdeClient::receive(DataPackage& out, double timeout_s) {
  bool have = false;
  if (!pending_.empty()) {
    out = std::move(pending_.back());   // newest
    pending_.clear();
    have = true;
  }
  if (!have) {
    if (!sock_.valid()) return Status::closed;
    const double deadline = now_s() + timeout_s;
    while (!have) {
      const double left = deadline - now_s();
      bool closed = false;
      auto f = read_frame(left > 0 ? left : 0, closed);
      if (closed) return Status::closed;
      if (!f) return Status::timeout;
      if (f->package_type() == PackageType::data_package) {
        if (!output_ready_) throw ProtocolError("RTDE: DATA_PACKAGE before any output recipe");
        out = decode_output(*f);
        have = true;
      } else {
        handle_unsolicited(*f);
      }
    }
  }
  if (opt_.newest_only) {
    // Drop older packages already received: act on the newest state, as UR's Python client does.
    while (true) {
      bool closed = false;
      auto f = read_frame(0, closed);
      if (!f) break;
      if (f->package_type() == PackageType::data_package) {
        out = decode_output(*f);
        ++dropped_;
      } else {
        handle_unsolicited(*f);
      }
    }
  }
  return Status::data;
}

std::vector<TextMessage> RtdeClient::take_messages() {
  std::vector<TextMessage> m;
  m.swap(messages_);
  return m;
}

}  // namespace toothprep::ur3e::rtde
