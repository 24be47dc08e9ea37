// PLY reading and writing: hand-written ASCII and binary files with properties and elements the
// reader must skip, both byte orders, colours, round trips, truncation at every byte.
#include <gtest/gtest.h>

#include <random>
#include <string>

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

TEST(Ply, RandomByteCorruptionNeverEscapesAsAnythingButIoError) {
  std::mt19937 rng(1234);
  for (const std::string& src : {hand_binary_ply(false), hand_binary_ply(true), encode_ply(io_test::random_mesh<double>(8, 9, 2), {.binary = false})})
    for (int trial = 0; trial < 400; ++trial) {
      std::string s = src;
      std::uniform_int_distribution<std::size_t> at(0, s.size() - 1);
      for (int k = 0; k < 2; ++k) s[at(rng)] = static_cast<char>(rng() & 0xff);
      try {
        const PlyMesh p = parse_ply_with_colours(s, "x.ply");
        for (Eigen::Index f = 0; f < p.mesh.F.rows(); ++f)
          for (int j = 0; j < 3; ++j) ASSERT_LT(p.mesh.F(f, j), p.mesh.V.rows());
      } catch (const IoError&) {
      }
    }
}
