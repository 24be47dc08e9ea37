// STL reading and writing: hand-written files, binary/ASCII detection, round trips, truncation.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

#include "io/io_test_util.hpp"
#include "toothprep/io/stl.hpp"

using namespace toothprep;
using io_test::io_error_of;

namespace {

std::string binary_stl_bytes(const std::string& header, const std::vector<std::array<float, 9>>& tris) {
  std::string out = header;
  out.resize(80, ' ');
  const auto n = static_cast<std::uint32_t>(tris.size());
  out.append(reinterpret_cast<const char*>(&n), 4);  // the test machines are little-endian
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 0};
    out.append(reinterpret_cast<const char*>(normal), 12);
    out.append(reinterpret_cast<const char*>(t.data()), 36);
    out.append(2, '\0');
  }
  return out;
}

}  // namespace

TEST(Stl, HandWrittenAsciiWithCrlfUppercaseAndTwoSolids) {
  // Two solids, Windows line ends, upper-case keywords and a '+' exponent: 3 triangles.
  const std::string text =
      "solid my part name\r\n"
      "  FACET NORMAL 0 0 1\r\n    OUTER LOOP\r\n      VERTEX 0 0 0\r\n      VERTEX 1 0 0\r\n      VERTEX 0 1 0\r\n"
      "    ENDLOOP\r\n  ENDFACET\r\n"
      "  facet normal 0 0 1\r\n outer loop\r\n vertex 1 0 0\r\n vertex 1.5e+00 +2 0\r\n vertex 0 1 -0.25\r\n endloop\r\n endfacet\r\n"
      "endsolid my part name\r\n"
      "solid second\n facet normal 0 0 0\n outer loop\n vertex 10 10 10\n vertex 11 10 10\n vertex 10 11 10\n"
      " endloop\n endfacet\nendsolid second";
  const auto m = parse_stl(text, "hand.stl");
  ASSERT_EQ(m.F.rows(), 3);
  ASSERT_EQ(m.V.rows(), 9);  // a soup: 3 vertices per triangle
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(3, 4, 5));
  EXPECT_EQ(m.V.row(4), Eigen::RowVector3d(1.5, 2, 0));
  EXPECT_EQ(m.V.row(5), Eigen::RowVector3d(0, 1, -0.25));
  EXPECT_EQ(m.V.row(8), Eigen::RowVector3d(10, 11, 10));
}

TEST(Stl, EmptySolidsAreEmptyMeshes) {
  EXPECT_EQ(parse_stl("solid empty\nendsolid empty\n", "e.stl").F.rows(), 0);
  const std::string bin = binary_stl_bytes("empty", {});
  ASSERT_EQ(bin.size(), 84u);
  EXPECT_EQ(parse_stl(bin, "e.stl").F.rows(), 0);
}

TEST(Stl, BinaryWhoseHeaderStartsWithSolidIsReadAsBinary) {
  // The size is exactly 84 + 50 n, so the "solid" header does not make it ASCII.
  const std::string bin = binary_stl_bytes("solid exported by SolidWorks", {{{0, 0, 0, 1, 0, 0, 0, 1, 0}}, {{0, 0, 1, 1, 0, 1, 0, 1, 1}}});
  const auto m = parse_stl(bin, "s.stl");
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.V.row(5), Eigen::RowVector3d(0, 1, 1));
}

TEST(Stl, AsciiOverflowingNumberIsANonFiniteCoordinate) {
  const std::string text = "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1e400 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
  const std::string msg = io_error_of([&] { (void)parse_stl(text, "big.stl"); });
  EXPECT_EQ(msg, "big.stl: line 5: facet 0 vertex 1 has a non-finite coordinate (inf)");
}

TEST(Stl, FacetNormalMustBeNumbers) {
  const std::string text = "solid x\nfacet normal 0 zero 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
  EXPECT_EQ(io_error_of([&] { (void)parse_stl(text, "n.stl"); }), "n.stl: line 2: bad number 'zero' in the normal of facet 0");
}

TEST(Stl, BinaryRoundTripIsExactForFloatCoordinates) {
  const auto mesh = io_test::random_mesh<double>(50, 120, 7);
  const auto path = io_test::scratch() / "round.stl";
  write_stl(path, mesh);
  EXPECT_EQ(std::filesystem::file_size(path), 84u + 50u * 120u);
  const auto back = read_stl(path);
  ASSERT_EQ(back.F.rows(), 120);
  for (int f = 0; f < 120; ++f)
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(back.F(f, j), 3 * f + j);
      EXPECT_EQ(back.V.row(3 * f + j), mesh.V.row(mesh.F(f, j))) << "face " << f << " corner " << j;
    }
}

TEST(Stl, AsciiRoundTripIsExactInDouble) {
  auto mesh = io_test::random_mesh<double>(30, 40, 8);
  mesh.V *= 1.0 / 3.0;  // not float-representable any more
  const auto path = io_test::scratch() / "round_ascii.stl";
  write_stl(path, mesh, /*binary=*/false);
  EXPECT_EQ(io_test::read_bytes(path).rfind("solid ", 0), 0u);
  const auto back = read_stl(path);
  ASSERT_EQ(back.F.rows(), 40);
  for (int f = 0; f < 40; ++f)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(back.V.row(3 * f + j), mesh.V.row(mesh.F(f, j)));
}

TEST(Stl, WritesFloatMeshesAndRightHandNormals) {
  const auto tet = io_test::tetrahedron<float>();
  const std::string bin = encode_stl(tet);
  ASSERT_EQ(bin.size(), 84u + 200u);
  // Face 0 = (0, 2, 1) lies in z = 0 and faces -z.
  float n[3];
  std::memcpy(n, bin.data() + 84, 12);
  EXPECT_EQ(n[0], 0.f);
  EXPECT_EQ(n[1], 0.f);
  EXPECT_EQ(n[2], -1.f);
  const auto back = parse_stl(encode_stl(tet, false), "t.stl");
  ASSERT_EQ(back.F.rows(), 4);
  EXPECT_EQ(back.V.row(1), Eigen::RowVector3d(0, 1, 0));
}

TEST(Stl, EveryTruncationOfABinaryFileFailsCleanly) {
  const std::string bin = encode_stl(io_test::tetrahedron<double>());
  for (std::size_t n = 0; n < bin.size(); ++n) {
    const std::string msg = io_error_of([&] { (void)parse_stl(std::string_view(bin).substr(0, n), "cut.stl"); });
    EXPECT_EQ(msg.rfind("cut.stl: byte ", 0), 0u) << "prefix " << n << ": " << msg;
  }
}

TEST(Stl, EveryTruncationOfAnAsciiFileFailsOrGivesAPrefixOfTheTriangles) {
  const std::string text = encode_stl(io_test::tetrahedron<double>(), false);
  for (std::size_t n = 0; n < text.size(); ++n) {
    try {
      const auto m = parse_stl(std::string_view(text).substr(0, n), "cut.stl");
      EXPECT_LE(m.F.rows(), 4) << "prefix " << n;
    } catch (const IoError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut.stl: ", 0), 0u) << e.what();
    }
  }
}

TEST(Stl, RandomByteCorruptionNeverEscapesAsAnythingButIoError) {
  const std::string bin = encode_stl(io_test::random_mesh<double>(10, 12, 3));
  const std::string text = encode_stl(io_test::random_mesh<double>(10, 12, 4), false);
  std::mt19937 rng(99);
  for (const std::string* src : {&bin, &text})
    for (int trial = 0; trial < 300; ++trial) {
      std::string s = *src;
      std::uniform_int_distribution<std::size_t> at(0, s.size() - 1);
      for (int k = 0; k < 3; ++k) s[at(rng)] = static_cast<char>(rng() & 0xff);
      try {
        (void)parse_stl(s, "x.stl");
      } catch (const IoError&) {
      }
    }
}

TEST(Stl, MissingFileAndUnwritablePathNameThePath) {
  const auto missing = io_test::scratch() / "no_such.stl";
  EXPECT_EQ(io_error_of([&] { (void)read_stl(missing); }),
            missing.string() + ": cannot open for reading (No such file or directory)");
  EXPECT_EQ(io_error_of([&] { (void)read_stl(io_test::scratch()); }).rfind(io_test::scratch().string() + ": is a directory", 0), 0u);
  const auto bad = io_test::scratch() / "no_dir" / "x.stl";
  EXPECT_EQ(io_error_of([&] { write_stl(bad, io_test::tetrahedron<double>()); }).rfind(bad.string() + ": cannot open for writing", 0), 0u);
}

TEST(Stl, WritingAFaceWithABadIndexIsAnInputError) {
  auto tet = io_test::tetrahedron<double>();
  tet.F(2, 1) = 4;
  EXPECT_THROW((void)encode_stl(tet), InputError);
}

TEST(Stl, WritingNonFiniteOrOutOfFloatRangeCoordinatesIsAnInputError) {
  auto tet = io_test::tetrahedron<double>();
  tet.V(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)encode_stl(tet), InputError);
  tet.V(1, 2) = 1e39;  // fine in ASCII (double), not in binary (float32)
  EXPECT_THROW((void)encode_stl(tet), InputError);
  EXPECT_NO_THROW((void)encode_stl(tet, false));
}
