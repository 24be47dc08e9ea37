// RTDE wire protocol: big-endian packing of every type, the incremental frame parser (splits, merges,
// every malformed-frame case) and the package codecs, against hand-computed byte sequences.
#include <gtest/gtest.h>

#include <random>

#include "toothprep/ur/rtde_protocol.hpp"

using namespace toothprep::ur3e::rtde;
using Bytes = std::vector<std::uint8_t>;

namespace {
Frame parse_one(const Bytes& b) {
  FrameParser p;
  p.push(b);
  auto f = p.next();
  EXPECT_TRUE(f.has_value());
  EXPECT_EQ(p.buffered(), 0u);
  return f.value_or(Frame{});
}
}  // namespace

TEST(RtdePack, BigEndianScalars) {
  Writer w;
  w.u16(0x0102);
  w.u32(0x03040506u);
  w.u64(0x0708090a0b0c0d0eull);
  w.i32(-2);
  w.f64(125.0);   // 0x405F400000000000
  const Bytes expect = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 0xff, 0xff, 0xff, 0xfe,
                        0x40, 0x5f, 0x40, 0, 0, 0, 0, 0};
  EXPECT_EQ(w.buffer(), expect);
  Reader r(w.buffer(), "test");
  EXPECT_EQ(r.u16(), 0x0102);
  EXPECT_EQ(r.u32(), 0x03040506u);
  EXPECT_EQ(r.u64(), 0x0708090a0b0c0d0eull);
  EXPECT_EQ(r.i32(), -2);
  EXPECT_EQ(r.f64(), 125.0);
  EXPECT_EQ(r.remaining(), 0u);
  EXPECT_THROW(r.u8(), ProtocolError);
}

TEST(RtdePack, EveryTypeRoundTripsWithItsDocumentedSize) {
  const std::vector<Value> vals = {true,
                                   std::uint8_t{200},
                                   std::uint32_t{4000000000u},
                                   std::uint64_t{0x8000000000000001ull},
                                   std::int32_t{-123456},
                                   -0.5,
                                   Vector3d{1.5, -2.5, 3.25},
                                   Vector6d{1, 2, 3, 4, 5, -6e-300},
                                   Vector6i32{-1, 2, -3, 4, -5, 2147483647},
                                   Vector6u32{1, 2, 3, 4, 5, 4294967295u}};
  const std::size_t sizes[] = {1, 1, 4, 8, 4, 8, 24, 48, 24, 24};
  for (std::size_t i = 0; i < vals.size(); ++i) {
    const FieldType t = type_of(vals[i]);
    EXPECT_EQ(field_size(t), sizes[i]) << to_string(t);
    EXPECT_EQ(parse_field_type(to_string(t)), t);
    Writer w;
    w.value(vals[i]);
    ASSERT_EQ(w.buffer().size(), sizes[i]) << to_string(t);
    Reader r(w.buffer(), "test");
    EXPECT_EQ(r.value(t), vals[i]) << to_string(t);
    Reader short_r(std::span<const std::uint8_t>(w.buffer().data(), sizes[i] - 1), "short");
    EXPECT_THROW(short_r.value(t), ProtocolError) << to_string(t);
  }
  EXPECT_FALSE(parse_field_type("NOT_FOUND"));
  EXPECT_FALSE(parse_field_type("IN_USE"));
  EXPECT_FALSE(parse_field_type("double"));
  // BOOL: 0 false, anything else true.
  const Bytes b = {7};
  Reader r(b, "bool");
  EXPECT_EQ(r.value(FieldType::BOOL), Value{true});
}

TEST(RtdeFrames, KnownHandshakeBytes) {
  EXPECT_EQ(encode_request_protocol_version(2), (Bytes{0x00, 0x05, 0x56, 0x00, 0x02}));
  EXPECT_EQ(encode_get_controller_version(), (Bytes{0x00, 0x03, 0x76}));
  EXPECT_EQ(encode_start(), (Bytes{0x00, 0x03, 0x53}));
  EXPECT_EQ(encode_pause(), (Bytes{0x00, 0x03, 0x50}));
  const Bytes o = encode_setup_outputs(2, 125.0, {"timestamp"});
  EXPECT_EQ(o.size(), 3u + 8u + 9u);
  EXPECT_EQ(o[2], 0x4f);
  EXPECT_EQ(Bytes(o.begin() + 3, o.begin() + 11), (Bytes{0x40, 0x5f, 0x40, 0, 0, 0, 0, 0}));
  EXPECT_EQ(encode_setup_outputs(1, 125.0, {"timestamp"}).size(), 3u + 9u);
  EXPECT_TRUE(decode_accepted(parse_one({0x00, 0x04, 0x56, 0x01})));
  EXPECT_FALSE(decode_accepted(parse_one({0x00, 0x04, 0x56, 0x00})));
  EXPECT_THROW(decode_accepted(parse_one({0x00, 0x05, 0x56, 0x01, 0x01})), ProtocolError);
  EXPECT_THROW(decode_accepted(parse_one({0x00, 0x03, 0x56})), ProtocolError);
}

TEST(RtdeFrames, SplitAtEveryByteAndMergedPackagesParseIdentically) {
  Bytes stream;
  std::vector<Bytes> frames = {encode_request_protocol_version(2), encode_get_controller_version(),
                               encode_setup_inputs({"input_int_register_24", "input_double_register_24"}),
                               encode_text_message({"hello", "test", 3}), encode_start()};
  for (const auto& f : frames) stream.insert(stream.end(), f.begin(), f.end());
  // One byte at a time.
  {
    FrameParser p;
    std::size_t got = 0;
    for (std::uint8_t b : stream) {
      p.push(std::span<const std::uint8_t>(&b, 1));
      while (auto f = p.next()) {
        ASSERT_LT(got, frames.size());
        EXPECT_EQ(encode_frame(f->package_type(), f->payload), frames[got]);
        ++got;
      }
    }
    EXPECT_EQ(got, frames.size());
    EXPECT_EQ(p.buffered(), 0u);
  }
  // Random chunks (seeded), several packages merged in one read.
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    FrameParser p;
    std::size_t pos = 0, got = 0;
    while (pos < stream.size()) {
      const std::size_t n = std::min<std::size_t>(stream.size() - pos, 1 + rng() % 40);
      p.push(std::span<const std::uint8_t>(stream.data() + pos, n));
      pos += n;
      while (auto f = p.next()) {
        EXPECT_EQ(encode_frame(f->package_type(), f->payload), frames[got]) << "trial " << trial;
        ++got;
      }
    }
    EXPECT_EQ(got, frames.size()) << "trial " << trial;
  }
}

TEST(RtdeFrames, PartialHeaderAndPartialPayloadWaitForMore) {
  FrameParser p;
  const Bytes f = encode_request_protocol_version(2);
  p.push(std::span<const std::uint8_t>(f.data(), 2));
  EXPECT_FALSE(p.next());
  p.push(std::span<const std::uint8_t>(f.data() + 2, 2));
  EXPECT_FALSE(p.next());
  p.push(std::span<const std::uint8_t>(f.data() + 4, 1));
  auto fr = p.next();
  ASSERT_TRUE(fr);
  EXPECT_EQ(decode_protocol_version_request(*fr), 2);
}

TEST(RtdeFrames, MalformedLengthBelowHeaderIsLatchedError) {
  for (std::uint8_t len : {std::uint8_t{0}, std::uint8_t{1}, std::uint8_t{2}}) {
    FrameParser p;
    const Bytes b = {0x00, len, 0x55, 0x00, 0x05, 0x56, 0x00, 0x02};
    p.push(b);
    try {
      p.next();
      FAIL() << "no error for length " << int(len);
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find("below the 3-byte header"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(p.failed());
    EXPECT_THROW(p.next(), ProtocolError);   // latched: the stream cannot resynchronise
  }
}

TEST(RtdeFrames, MalformedUnknownTypeAndOversize) {
  {
    FrameParser p;
    p.push(Bytes{0x00, 0x04, 0x42, 0x00});
    try {
      p.next();
      FAIL();
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find("unknown package type 66"), std::string::npos) << e.what();
    }
  }
  {
    FrameParser p(FrameParserOptions{.max_package_bytes = 100});
    p.push(Bytes{0x00, 101, 0x55});   // declared oversize: detected from the header alone
    try {
      p.next();
      FAIL();
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find("exceeds the maximum"), std::string::npos) << e.what();
    }
  }
  {
    FrameParser p(FrameParserOptions{.max_package_bytes = 100, .allow_unknown_types = true});
    p.push(Bytes{0x00, 0x04, 0x42, 0x07});
    auto f = p.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->type, 0x42);
  }
  const Bytes big(70000, 0);
  EXPECT_THROW(encode_frame(PackageType::data_package, big), ProtocolError);
}

TEST(RtdeCodec, ControllerVersionExactly16Bytes) {
  const auto b = encode_controller_version({5, 11, 6, 1234});
  const auto v = decode_controller_version(parse_one(b));
  EXPECT_EQ(v.to_string(), "5.11.6.1234");
  EXPECT_THROW(decode_controller_version(parse_one({0x00, 0x07, 0x76, 0, 0, 0, 5})), ProtocolError);
  Bytes longer = b;
  longer[1] = static_cast<std::uint8_t>(longer[1] + 1);
  longer.push_back(0);
  EXPECT_THROW(decode_controller_version(parse_one(longer)), ProtocolError);
}

TEST(RtdeCodec, SetupReplyNamesNotFoundAndInUseFields) {
  const std::vector<std::string> names = {"timestamp", "actual_q", "no_such_field"};
  const auto ok = decode_setup_reply(
      parse_one(encode_setup_reply(PackageType::control_package_setup_outputs, true, 1, {"DOUBLE", "VECTOR6D"})),
      {"timestamp", "actual_q"}, true);
  EXPECT_EQ(ok.id, 1);
  EXPECT_EQ(ok.types, (std::vector<FieldType>{FieldType::DOUBLE, FieldType::VECTOR6D}));
  EXPECT_EQ(ok.payload_size(), 1u + 8u + 48u);
  EXPECT_EQ(ok.index_of("actual_q"), 1);
  try {
    decode_setup_reply(parse_one(encode_setup_reply(PackageType::control_package_setup_outputs, true, 1,
                                                    {"DOUBLE", "VECTOR6D", "NOT_FOUND"})),
                       names, true);
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("NOT_FOUND"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no_such_field"), std::string::npos) << e.what();
  }
  try {
    decode_setup_reply(parse_one(encode_setup_reply(PackageType::control_package_setup_inputs, true, 0,
                                                    {"INT32", "IN_USE"})),
                       {"input_int_register_24", "input_int_register_25"}, true);
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("IN_USE"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("input_int_register_25"), std::string::npos) << e.what();
  }
  EXPECT_THROW(decode_setup_reply(parse_one(encode_setup_reply(PackageType::control_package_setup_inputs, true, 1,
                                                               {"INT32"})),
                                  {"a", "b"}, true),
               ProtocolError);   // count mismatch
  EXPECT_THROW(decode_setup_reply(parse_one(encode_setup_reply(PackageType::control_package_setup_inputs, true, 1,
                                                               {"FLOAT"})),
                                  {"a"}, true),
               ProtocolError);   // unknown type
  // Protocol 1 output reply has no id byte.
  const auto v1 = decode_setup_reply(
      parse_one(encode_setup_reply(PackageType::control_package_setup_outputs, false, 0, {"DOUBLE"})), {"timestamp"},
      false);
  EXPECT_EQ(v1.types.size(), 1u);
  EXPECT_THROW(decode_setup_reply(Frame{79, {}}, {"timestamp"}, true), ProtocolError);
}

TEST(RtdeCodec, DataPackageRoundTripAndShortOrLongPayload) {
  Recipe r;
  r.id = 3;
  r.names = {"timestamp", "runtime_state", "actual_q"};
  r.types = {FieldType::DOUBLE, FieldType::UINT32, FieldType::VECTOR6D};
  const std::vector<Value> v = {12.5, std::uint32_t{2}, Vector6d{0.1, 0.2, 0.3, 0.4, 0.5, 0.6}};
  const Bytes b = encode_data_package(r, v);
  EXPECT_EQ(b.size(), 3u + r.payload_size());
  const auto p = decode_data_package(parse_one(b), r);
  EXPECT_EQ(p.recipe_id, 3);
  EXPECT_EQ(p.values, v);
  // Payload shorter than the recipe.
  Frame f = parse_one(b);
  f.payload.pop_back();
  try {
    decode_data_package(f, r);
    FAIL();
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("recipe needs"), std::string::npos) << e.what();
  }
  f.payload.push_back(0);
  f.payload.push_back(0);
  EXPECT_THROW(decode_data_package(f, r), ProtocolError);   // longer
  Frame wrong_id = parse_one(b);
  wrong_id.payload[0] = 4;
  EXPECT_THROW(decode_data_package(wrong_id, r), ProtocolError);
  EXPECT_THROW(data_package_recipe_id(Frame{85, {}}), ProtocolError);
  EXPECT_THROW(encode_data_package(r, {12.5}), toothprep::InputError);
  EXPECT_THROW(encode_data_package(r, {12.5, std::int32_t{2}, Vector6d{}}), toothprep::InputError);
}

TEST(RtdeCodec, TextMessagesBothVersions) {
  const TextMessage m{"watchdog", "RTDE", 1};
  const auto d2 = decode_text_message(parse_one(encode_controller_text_message(m, 2)), 2);
  EXPECT_EQ(d2.message, "watchdog");
  EXPECT_EQ(d2.source, "RTDE");
  EXPECT_EQ(d2.level, 1);
  const auto d1 = decode_text_message(parse_one(encode_controller_text_message(m, 1)), 1);
  EXPECT_EQ(d1.message, "watchdog");
  EXPECT_EQ(d1.level, 1);
  const auto c = decode_client_text_message(parse_one(encode_text_message({"hi", "client", 3})));
  EXPECT_EQ(c.message, "hi");
  EXPECT_EQ(c.source, "client");
  EXPECT_THROW(decode_text_message(parse_one({0x00, 0x05, 0x4d, 10, 'a'}), 2), ProtocolError);
  EXPECT_THROW(encode_text_message({std::string(300, 'x'), "s", 3}), toothprep::InputError);
}

TEST(RtdeCodec, SetupRequestsValidateNames) {
  EXPECT_THROW(encode_setup_inputs({}), toothprep::InputError);
  EXPECT_THROW(encode_setup_inputs({"a,b"}), toothprep::InputError);
  EXPECT_THROW(encode_setup_inputs({"has space"}), toothprep::InputError);
  std::vector<std::string> many(300, "input_double_register_24");
  EXPECT_THROW(encode_setup_inputs(many), toothprep::InputError);   // > 2048 bytes
  const auto req = decode_setup_outputs_request(parse_one(encode_setup_outputs(2, 500, {"timestamp", "actual_q"})), 2);
  EXPECT_EQ(req.frequency_hz, 500);
  EXPECT_EQ(req.names, (std::vector<std::string>{"timestamp", "actual_q"}));
  EXPECT_EQ(split_names(""), std::vector<std::string>{});
  EXPECT_EQ(split_names("a,,b"), (std::vector<std::string>{"a", "", "b"}));
}
