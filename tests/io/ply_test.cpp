// PLY reading and writing: hand-written ASCII and binary files with properties and elements the
// reader must skip, both byte orders, colours, round trips, truncation at every byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "io/io_test_util.hpp"
#include "toothprep/io/ply.hpp"

using namespace toothprep;
using io_test::io_error_of;

namespace {

/// A binary PLY built by hand: a 'camera' element before the vertices; vertices with double x y z,
/// uchar colours and a float quality; faces with an int count, uint indices, a skipped float list
/// before them and a uchar flag after; then an 'edge' element. The mesh is a unit square (a quad,
/// fan-triangulated) plus a triangle.
std::string hand_binary_ply(bool big) {
  using io_detail::store;
  std::string h = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\ncomment hand-written\nobj_info none\n"
                  "element camera 1\nproperty float view_x\nproperty list uchar uchar junk\n"
                  "element vertex 5\nproperty double x\nproperty double y\nproperty double z\n"
                  "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality\n"
                  "element face 2\nproperty list uchar float texcoord\nproperty list int uint vertex_indices\nproperty uchar flags\n"
                  "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
                  "end_header\n";
  store<float>(h, 1.5f, big);
  h += static_cast<char>(2);
  h += "ab";
  const double V[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 2}};
  for (int i = 0; i < 5; ++i) {
    for (double x : V[i]) store<double>(h, x, big);
    for (int k = 0; k < 3; ++k) h += static_cast<char>(static_cast<unsigned char>(10 * i + k));
    store<float>(h, 0.25f, big);
  }
  // face 0: texcoord list of 2 floats, quad 0 1 2 3, flag
  h += static_cast<char>(2);
  store<float>(h, 0.f, big);
  store<float>(h, 1.f, big);
  store<std::int32_t>(h, 4, big);
  for (std::uint32_t v : {0u, 1u, 2u, 3u}) store<std::uint32_t>(h, v, big);
  h += static_cast<char>(7);
  // face 1: empty texcoord list, triangle 0 1 4
  h += static_cast<char>(0);
  store<std::int32_t>(h, 3, big);
  for (std::uint32_t v : {0u, 1u, 4u}) store<std::uint32_t>(h, v, big);
  h += static_cast<char>(0);
  store<std::int32_t>(h, 0, big);
  store<std::int32_t>(h, 4, big);
  return h;
}

void expect_hand_mesh(const PlyMesh& p) {
  ASSERT_EQ(p.mesh.V.rows(), 5);
  ASSERT_EQ(p.mesh.F.rows(), 3);  // the quad became two triangles (fan from its first vertex)
  EXPECT_EQ(p.mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(p.mesh.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(p.mesh.F.row(2), Eigen::RowVector3i(0, 1, 4));
  EXPECT_EQ(p.mesh.V.row(4), Eigen::RowVector3d(0.5, 0.5, 2));
  ASSERT_TRUE(p.has_colours());
  EXPECT_EQ(int(p.colours(3, 0)), 30);
  EXPECT_EQ(int(p.colours(3, 2)), 32);
}

}  // namespace

TEST(Ply, HandWrittenBinaryLittleEndianSkipsUnknownElementsAndProperties) {
  expect_hand_mesh(parse_ply_with_colours(hand_binary_ply(false), "le.ply"));
}

TEST(Ply, HandWrittenBinaryBigEndian) { expect_hand_mesh(parse_ply_with_colours(hand_binary_ply(true), "be.ply")); }

TEST(Ply, HandWrittenAscii) {
  // CRLF header, a skipped leading element, extra vertex properties, float colours in [0, 1]
  // (scaled to 0..255), a face list with an 'int' count and 'vertex_index' name, a polygon of 5.
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\n"
      "element material 2\r\nproperty list uchar int ids\r\n"
      "element vertex 5\r\nproperty float nx\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property float red\r\nproperty float green\r\nproperty float blue\r\n"
      "element face 1\r\nproperty list int int vertex_index\r\nend_header\r\n"
      "3 1 2 3\r\n0\r\n"
      "9 0 0 0 1 0 0\r\n9 1 0 0 0 1 0\r\n9 1 1 0 0 0 1\r\n\r\n9 0 1 +0 0.5 0.5 0.5\r\n9 -0.5 0.5 1e-1 0 0 0\r\n"
      "5 0 1 2 3 4\r\n";
  const PlyMesh p = parse_ply_with_colours(text, "hand.ply");
  ASSERT_EQ(p.mesh.V.rows(), 5);
  ASSERT_EQ(p.mesh.F.rows(), 3);
  EXPECT_EQ(p.mesh.F.row(2), Eigen::RowVector3i(0, 3, 4));
  EXPECT_EQ(p.mesh.V.row(4), Eigen::RowVector3d(-0.5, 0.5, double(0.1f)));
  ASSERT_TRUE(p.has_colours());
  EXPECT_EQ(int(p.colours(0, 0)), 255);
  EXPECT_EQ(int(p.colours(1, 1)), 255);
  EXPECT_EQ(int(p.colours(3, 0)), 128);  // 0.5 × 255 rounded
}

TEST(Ply, FacesBeforeVerticesAndPointClouds) {
  const std::string faces_first =
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
      "element vertex 3\nproperty double x\nproperty double y\nproperty double z\nend_header\n3 2 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  const auto m = parse_ply_with_colours(faces_first, "f.ply").mesh;
  ASSERT_EQ(m.F.rows(), 1);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(2, 1, 0));
  const std::string cloud = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n";
  const auto c = parse_ply_with_colours(cloud, "c.ply");
  EXPECT_EQ(c.mesh.V.rows(), 2);
  EXPECT_EQ(c.mesh.F.rows(), 0);
  EXPECT_FALSE(c.has_colours());
}

TEST(Ply, CountsAreCheckedBeforeAllocation) {
  const std::string huge = "ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_EQ(io_error_of([&] { (void)parse_ply_with_colours(huge, "h.ply"); }),
            "h.ply: line 3: element 'vertex' declares 2147483648 vertices, more than a mesh can index");
  const std::string faces = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                            "element face 4000000000\nproperty list uchar int vertex_indices\nend_header\n\x03";
  EXPECT_EQ(io_error_of([&] { (void)parse_ply_with_colours(faces, "f.ply"); }).rfind("f.ply: byte 178: element 'face' declares 4000000000 entries", 0), 0u);
  const std::string ascii = "ply\nformat ascii 1.0\nelement vertex 100000\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
  EXPECT_EQ(io_error_of([&] { (void)parse_ply_with_colours(ascii, "a.ply"); }).rfind("a.ply: line 3: element 'vertex' declares 100000 entries but only 6 bytes remain", 0), 0u);
}

TEST(Ply, BinaryNegativeListLengthAndHugeListLength) {
  std::string h = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list char int vertex_indices\nend_header\n";
  const std::size_t body = h.size();
  for (int i = 0; i < 9; ++i) io_detail::store<float>(h, float(i), false);
  std::string neg = h + static_cast<char>(-1);
  EXPECT_EQ(io_error_of([&] { (void)parse_ply_with_colours(neg, "n.ply"); }),
            "n.ply: byte " + std::to_string(body + 36) + ": element 'face' entry 0 has a negative list length");
  std::string big = h + static_cast<char>(100) + std::string(12, '\0');
  EXPECT_EQ(io_error_of([&] { (void)parse_ply_with_colours(big, "b.ply"); }),
            "b.ply: byte " + std::to_string(body + 37) + ": file ends inside element 'face' entry 0 of 1 (truncated PLY)");
}

class PlyRoundTrip : public ::testing::TestWithParam<std::tuple<bool, bool, bool>> {};

TEST_P(PlyRoundTrip, DoubleAndFloatMeshesWithColoursComeBackExactly) {
  const auto [binary, big, colours] = GetParam();
  const auto mesh = io_test::random_mesh<double>(40, 70, 11);
  VertexColours c(40, 3);
  std::mt19937 rng(5);
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 3; ++k) c(i, k) = static_cast<std::uint8_t>(rng() & 0xff);
  const PlyWriteOptions opt{.binary = binary, .big_endian = big, .vertex_colours = colours ? &c : nullptr};
  const auto path = io_test::scratch() / "round.ply";
  write_ply(path, mesh, opt);
  const PlyMesh back = read_ply_with_colours(path);
  EXPECT_EQ(back.mesh.V, mesh.V);
  EXPECT_EQ(back.mesh.F, mesh.F);
  EXPECT_EQ(back.has_colours(), colours);
  if (colours) {
    EXPECT_EQ(back.colours, c);
  }
  // Float meshes are written with float coordinates.
  const auto meshf = io_test::random_mesh<float>(40, 70, 12);
  const std::string bytes = encode_ply(meshf, opt);
  EXPECT_NE(bytes.find("property float x"), std::string::npos);
  const PlyMesh backf = parse_ply_with_colours(bytes, "f.ply");
  EXPECT_EQ(backf.mesh.V, meshf.V.cast<double>());
  EXPECT_EQ(backf.mesh.F, meshf.F);
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PlyRoundTrip,
                         ::testing::Values(std::tuple{false, false, false}, std::tuple{false, false, true},
                                           std::tuple{true, false, false}, std::tuple{true, false, true},
                                           std::tuple{true, true, false}, std::tuple{true, true, true}));

TEST(Ply, EndiannessIsActuallyWritten) {
  const auto tet = io_test::tetrahedron<double>();
  const std::string le = encode_ply(tet, {.binary = true, .big_endian = false});
  const std::string be = encode_ply(tet, {.binary = true, .big_endian = true});
  ASSERT_EQ(le.size(), be.size() + 3);  // "little" vs "big" in the header: 3 characters
  // x of vertex 1 is 1.0: IEEE 0x3ff0000000000000, its high byte last in little-endian.
  const std::size_t ble = le.find("end_header\n") + 11, bbe = be.find("end_header\n") + 11;
  EXPECT_EQ(static_cast<unsigned char>(le[ble + 24 + 7]), 0x3f);
  EXPECT_EQ(static_cast<unsigned char>(be[bbe + 24]), 0x3f);
}

TEST(Ply, ColoursWithTheWrongRowCountAreAnInputError) {
  const VertexColours c(3, 3);
  EXPECT_THROW((void)encode_ply(io_test::tetrahedron<double>(), {.vertex_colours = &c}), InputError);
}

TEST(Ply, EveryTruncationFailsCleanly) {
  const auto mesh = io_test::random_mesh<double>(6, 5, 21);
  VertexColours c = VertexColours::Constant(6, 3, 9);
  for (bool binary : {true, false}) {
    const std::string s = encode_ply(mesh, {.binary = binary, .vertex_colours = &c});
    for (std::size_t n = 0; n + 1 < s.size(); ++n) {
      try {
        (void)parse_ply_with_colours(std::string_view(s).substr(0, n), "cut.ply");
        ADD_FAILURE() << "prefix " << n << " of " << s.size() << " parsed (binary " << binary << ")";
      } catch (const IoError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("cut.ply: ", 0), 0u) << e.what();
      }
    }
  }
}

namespace {

/// What the reader must make of the body of a PLY in the layout encode_ply writes for a
/// TriMesh<double> with colours (vertex: double x y z, uchar red green blue; face: list uchar int
/// vertex_indices), decoded here independently of the reader, in file order: the first problem (its
/// place and the start of its description), or the vertices, colours and fan-triangulated faces.
struct PlyReference {
  std::string refusal;  ///< "" when the file is to be accepted
  std::vector<double> xyz;
  std::vector<int> rgb, tri;
};

void ply_reference_face(PlyReference& r, const std::vector<long long>& poly, const std::string& place, int f, int nv) {
  if (poly.size() < 3) {
    r.refusal = place + ": face " + std::to_string(f) + " has " + std::to_string(poly.size()) + " vertices";
    return;
  }
  for (long long v : poly)
    if (v < 0 || v >= nv) {
      r.refusal = place + ": face " + std::to_string(f) + " has " + (v < 0 ? "a negative vertex index" : "vertex index " + std::to_string(v));
      return;
    }
  for (std::size_t k = 1; k + 1 < poly.size(); ++k)
    for (long long v : {poly[0], poly[k], poly[k + 1]}) r.tri.push_back(int(v));
}

PlyReference ply_binary_reference(const std::string& s, std::size_t body, int nv, int nf, bool big) {
  PlyReference r;
  auto get = [&](std::size_t at, auto& out) {
    char b[sizeof out];
    std::memcpy(b, s.data() + at, sizeof out);
    if (big) std::reverse(b, b + sizeof out);
    std::memcpy(&out, b, sizeof out);
  };
  std::size_t pos = body;
  for (int v = 0; v < nv; ++v, pos += 27) {
    for (int k = 0; k < 3; ++k) {
      double x;
      get(pos + 8 * std::size_t(k), x);
      if (!std::isfinite(x)) {
        r.refusal = "byte " + std::to_string(pos) + ": vertex " + std::to_string(v) + " has a non-finite coordinate";
        return r;
      }
      r.xyz.push_back(x);
    }
    for (int k = 0; k < 3; ++k) r.rgb.push_back(static_cast<unsigned char>(s[pos + 24 + std::size_t(k)]));
  }
  for (int f = 0; f < nf && r.refusal.empty(); ++f) {
    const std::size_t entry = pos;
    if (pos >= s.size()) {
      r.refusal = "byte " + std::to_string(pos) + ": file ends inside element 'face' entry " + std::to_string(f) + " of " + std::to_string(nf);
      return r;
    }
    const auto count = static_cast<unsigned char>(s[pos++]);
    if (4 * std::size_t(count) > s.size() - pos) {
      r.refusal = "byte " + std::to_string(pos) + ": file ends inside element 'face' entry " + std::to_string(f) + " of " + std::to_string(nf);
      return r;
    }
    std::vector<long long> poly;
    for (int k = 0; k < count; ++k, pos += 4) {
      std::int32_t v;
      get(pos, v);
      poly.push_back(v);
    }
    ply_reference_face(r, poly, "byte " + std::to_string(entry), f, nv);
  }
  return r;  // bytes after the last face are not looked at
}

/// The same for the ASCII layout: one vertex per line "x y z r g b", one face per line "n i1 ... in";
/// strtod/strtol must consume each token whole; integer colours are clamped to 0..255.
PlyReference ply_ascii_reference(const std::string& s, std::size_t body, std::size_t body_line, int nv, int nf) {
  PlyReference r;
  std::size_t pos = body, line = body_line;
  for (int e = 0; e < nv + nf && r.refusal.empty(); ++e, ++line) {
    const std::size_t end = s.find('\n', pos);
    std::vector<std::string> t;
    for (std::size_t b = pos; b < end;) {
      const std::size_t sp = std::min(s.find(' ', b), end);
      if (sp > b) t.push_back(s.substr(b, sp - b));
      b = sp + 1;
    }
    pos = end + 1;
    const std::string place = "line " + std::to_string(line);
    std::vector<double> d;
    bool numbers = true;
    for (const std::string& x : t) {
      char* stop = nullptr;
      d.push_back(e < nv && d.size() < 3 ? std::strtod(x.c_str(), &stop) : double(std::strtoll(x.c_str(), &stop, 10)));
      numbers = numbers && stop == x.c_str() + x.size();
    }
    if (!numbers) {
      r.refusal = place + ": ";
    } else if (e < nv) {
      if (t.size() != 6) r.refusal = place + ": ";
      for (int k = 0; k < 3 && r.refusal.empty(); ++k) r.xyz.push_back(d[std::size_t(k)]);
      for (int k = 3; k < 6 && r.refusal.empty(); ++k) r.rgb.push_back(int(std::clamp(d[std::size_t(k)], 0.0, 255.0)));
    } else if (d.empty() || d[0] < 0 || d[0] != double(t.size() - 1)) {
      r.refusal = place + ": ";  // a list length that does not match the values on the line
    } else {
      ply_reference_face(r, std::vector<long long>(d.begin() + 1, d.end()), place, e - nv, nv);
    }
  }
  return r;
}

void expect_ply_like_reference(const std::string& s, const PlyReference& expect, const std::string& what) {
  PlyMesh p;
  const auto refusal = io_test::io_refusal([&] { p = parse_ply_with_colours(s, "x.ply"); });
  if (!expect.refusal.empty()) {
    ASSERT_TRUE(refusal) << what << ": accepted, expected " << expect.refusal;
    EXPECT_EQ(refusal->rfind("x.ply: " + expect.refusal, 0), 0u) << what << "\n  message:  " << *refusal
                                                                   << "\n  expected: x.ply: " << expect.refusal;
    return;
  }
  ASSERT_FALSE(refusal) << what << ": " << *refusal;
  ASSERT_EQ(p.mesh.V.rows() * 3, Eigen::Index(expect.xyz.size())) << what;
  ASSERT_EQ(p.mesh.F.rows() * 3, Eigen::Index(expect.tri.size())) << what;
  ASSERT_EQ(p.colours.rows() * 3, Eigen::Index(expect.rgb.size())) << what;
  for (Eigen::Index i = 0; i < p.mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(p.mesh.V(i, k), expect.xyz[std::size_t(3 * i + k)]) << what << " vertex " << i;
      ASSERT_EQ(int(p.colours(i, k)), expect.rgb[std::size_t(3 * i + k)]) << what << " colour " << i;
    }
  for (Eigen::Index f = 0; f < p.mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(p.mesh.F(f, k), expect.tri[std::size_t(3 * f + k)]) << what << " triangle " << f;
}

}  // namespace

TEST(Ply, CorruptedBinaryBodiesGiveWhatAnIndependentDecoderReads) {
  // One or two corruptions per trial, each of one kind: a random body byte, a non-finite double over
  // a vertex coordinate, a random face list length (0..5), a random face index (-2..#V+2).
  const auto mesh = io_test::random_mesh<double>(8, 9, 2);
  VertexColours c(8, 3);
  for (int i = 0; i < 8; ++i) c.row(i) << std::uint8_t(30 * i), std::uint8_t(255 - 7 * i), std::uint8_t(i);
  std::mt19937 rng(1234);
  const double non_finite[] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                               std::numeric_limits<double>::quiet_NaN()};
  int accepted = 0, refused = 0;
  for (const bool big : {false, true}) {
    const std::string src = encode_ply(mesh, {.binary = true, .big_endian = big, .vertex_colours = &c});
    const std::size_t body = src.find("end_header\n") + 11, faces = body + 8 * 27;
    ASSERT_EQ(src.size(), faces + 9 * 13);
    for (int trial = 0; trial < 400; ++trial) {
      std::string s = src;
      const int corruptions = 1 + int(rng() % 2);
      for (int k = 0; k < corruptions; ++k) {
        const int f = int(rng() % 9);
        switch (rng() % 4) {
          case 0: s[body + rng() % (s.size() - body)] = static_cast<char>(rng() & 0xff); break;
          case 1: {
            std::string v;
            io_detail::store<double>(v, non_finite[rng() % 3], big);
            s.replace(body + 27 * (rng() % 8) + 8 * (rng() % 3), 8, v);
            break;
          }
          case 2: s[faces + 13 * std::size_t(f)] = static_cast<char>(rng() % 6); break;
          default: {
            std::string v;
            io_detail::store<std::int32_t>(v, int(rng() % 13) - 2, big);
            s.replace(faces + 13 * std::size_t(f) + 1 + 4 * (rng() % 3), 4, v);
          }
        }
      }
      const PlyReference expect = ply_binary_reference(s, body, 8, 9, big);
      expect_ply_like_reference(s, expect, std::string(big ? "big" : "little") + "-endian trial " + std::to_string(trial));
      ++(expect.refusal.empty() ? accepted : refused);
    }
  }
  // Both outcomes occurred often enough for the comparison to mean something (218 / 582 with these seeds).
  EXPECT_GE(accepted, 100);
  EXPECT_GE(refused, 100);
}

TEST(Ply, AsciiDigitCorruptionIsReadAsAnIndependentReaderReadsIt) {
  // One body digit changed per trial: a coordinate, a colour (clamped), a list length or an index.
  const auto mesh = io_test::random_mesh<double>(8, 9, 2);
  VertexColours c(8, 3);
  for (int i = 0; i < 8; ++i) c.row(i) << std::uint8_t(30 * i), std::uint8_t(255 - 7 * i), std::uint8_t(i);
  const std::string src = encode_ply(mesh, {.binary = false, .vertex_colours = &c});
  const std::size_t body = src.find("end_header\n") + 11;
  const auto body_line = std::size_t(std::count(src.begin(), src.begin() + std::ptrdiff_t(body), '\n')) + 1;
  // Digits of the vertex lines and of the face lines, drawn from each half of the time.
  std::vector<std::size_t> digits[2];
  std::size_t line = body_line;
  for (std::size_t i = body; i < src.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(src[i]))) digits[line >= body_line + 8].push_back(i);
    if (src[i] == '\n') ++line;
  }
  std::mt19937 rng(4321);
  int accepted = 0, refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string s = src;
    const auto& from = digits[trial % 2];
    const std::size_t at = from[rng() % from.size()];
    s[at] = static_cast<char>('0' + (s[at] - '0' + 1 + rng() % 9) % 10);
    const PlyReference expect = ply_ascii_reference(s, body, body_line, 8, 9);
    expect_ply_like_reference(s, expect, "digit at byte " + std::to_string(at));
    ++(expect.refusal.empty() ? accepted : refused);
  }
  // Both outcomes occurred often enough for the comparison to mean something (313 / 87 with these seeds).
  EXPECT_GE(accepted, 100);
  EXPECT_GE(refused, 40);
}
