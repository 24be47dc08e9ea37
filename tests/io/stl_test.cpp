// STL reading and writing: hand-written files, binary/ASCII detection, round trips, truncation.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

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

TEST(Stl, AsciiTruncationIsRefusedUntilEndsolidIsCompleteAndThenGivesTheWholeMesh) {
  // An ASCII STL ends with the keyword 'endsolid' (its name after it is optional): every prefix that
  // stops before the keyword's last letter is truncated, every longer one is the whole file.
  const std::string text = encode_stl(io_test::random_mesh<double>(8, 6, 5), false);
  const auto whole = parse_stl(text, "whole.stl");
  ASSERT_EQ(whole.F.rows(), 6);
  const std::size_t complete = text.rfind("endsolid") + std::strlen("endsolid");
  for (std::size_t n = 0; n <= text.size(); ++n) {
    TriMesh<double> m;
    const auto refusal = io_test::io_refusal([&] { m = parse_stl(std::string_view(text).substr(0, n), "cut.stl"); });
    if (n < complete) {
      ASSERT_TRUE(refusal) << "prefix of " << n << " bytes (of " << text.size() << ") was accepted with " << m.F.rows() << " faces";
      EXPECT_EQ(refusal->rfind("cut.stl: ", 0), 0u) << *refusal;
    } else {
      ASSERT_FALSE(refusal) << "prefix of " << n << " bytes: " << *refusal;
      EXPECT_EQ(m.V, whole.V) << "prefix of " << n << " bytes";
      EXPECT_EQ(m.F, whole.F) << "prefix of " << n << " bytes";
    }
  }
}

namespace {

/// What a binary STL holds, decoded here independently of the reader: the count at byte 80 and the
/// 9 little-endian floats of triangle f at 84 + 50 f + 12 (normals and attribute bytes ignored).
struct StlBinaryReference {
  std::string refusal;           ///< the reader's message after "<name>: " for a file it must refuse
  std::vector<float> xyz;        ///< 9 floats per triangle when the file is to be accepted
};

StlBinaryReference stl_binary_reference(const std::string& s) {
  StlBinaryReference r;
  std::uint32_t n = 0;
  std::memcpy(&n, s.data() + 80, 4);
  const std::uint64_t expected = 84 + 50 * std::uint64_t(n);
  if (s.size() < expected) {
    const std::uint64_t whole = (s.size() - 84) / 50;
    r.refusal = "byte " + std::to_string(84 + 50 * whole) + ": file ends after " + std::to_string(whole) + " of " + std::to_string(n) +
                " triangles (truncated binary STL)";
    return r;
  }
  if (s.size() > expected) {
    r.refusal = "byte " + std::to_string(expected) + ": " + std::to_string(s.size() - expected) + " bytes follow the " +
                std::to_string(n) + " triangles the header declares";
    return r;
  }
  for (std::uint32_t f = 0; f < n; ++f)
    for (int c = 0; c < 9; ++c) {
      const std::size_t at = 84 + 50 * std::size_t(f) + 12 + 4 * std::size_t(c);
      float x;
      std::memcpy(&x, s.data() + at, 4);
      if (!std::isfinite(x)) {
        r.refusal = "byte " + std::to_string(at) + ": triangle " + std::to_string(f) + " vertex " + std::to_string(c / 3) +
                    " has a non-finite coordinate";
        return r;
      }
      r.xyz.push_back(x);
    }
  return r;
}

}  // namespace

TEST(Stl, CorruptedBinaryFilesGiveWhatAnIndependentDecoderReads) {
  // Each trial makes three corruptions, each of one kind: a random byte anywhere, a non-finite float
  // written over a random normal or vertex coordinate, or a random triangle count. The decoder above
  // says whether the reader must accept (and then with exactly which coordinates) or refuse (and
  // then naming which byte and problem).
  const std::string bin = encode_stl(io_test::random_mesh<double>(10, 12, 3));
  std::mt19937 rng(99);
  std::uniform_int_distribution<std::size_t> any_byte(0, bin.size() - 1), any_float(0, 12 * 12 - 1);
  const float non_finite[] = {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                              std::numeric_limits<float>::quiet_NaN()};
  int accepted = 0, refused_value = 0, refused_size = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::string s = bin;
    for (int k = 0; k < 3; ++k) {
      switch (rng() % 3) {
        case 0: s[any_byte(rng)] = static_cast<char>(rng() & 0xff); break;
        case 1: {
          const std::size_t slot = any_float(rng);  // 12 floats per triangle: the normal, then 3 vertices
          std::memcpy(s.data() + 84 + 50 * (slot / 12) + 4 * (slot % 12), &non_finite[rng() % 3], 4);
          break;
        }
        default: {
          if (rng() % 4 != 0) break;  // a changed count makes every later check moot: keep it rarer
          const auto n = static_cast<std::uint32_t>(rng() % 40);
          std::memcpy(s.data() + 80, &n, 4);
        }
      }
    }
    const StlBinaryReference expect = stl_binary_reference(s);
    TriMesh<double> m;
    const auto refusal = io_test::io_refusal([&] { m = parse_stl(s, "x.stl"); });
    if (!expect.refusal.empty()) {
      ASSERT_TRUE(refusal) << "trial " << trial << ": accepted, expected " << expect.refusal;
      EXPECT_EQ(refusal->rfind("x.stl: " + expect.refusal, 0), 0u) << "trial " << trial << "\n  message:  " << *refusal
                                                                     << "\n  expected: x.stl: " << expect.refusal;
      ++(expect.refusal.find("non-finite") != std::string::npos ? refused_value : refused_size);
      continue;
    }
    ASSERT_FALSE(refusal) << "trial " << trial << ": " << *refusal;
    ASSERT_EQ(m.V.rows() * 3, Eigen::Index(expect.xyz.size())) << "trial " << trial;
    for (Eigen::Index i = 0; i < m.V.rows(); ++i)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(m.V(i, k), double(expect.xyz[std::size_t(3 * i + k)])) << "trial " << trial << " vertex " << i << " axis " << k;
    ++accepted;
  }
  // Every outcome occurred often enough for the comparison to mean something.
  EXPECT_GE(accepted, 60);
  EXPECT_GE(refused_value, 60);
  EXPECT_GE(refused_size, 60);
}

namespace {

/// Vertices of a well-formed ASCII STL read independently of the reader: the three numbers after
/// each 'vertex' keyword (strtod on whitespace-separated tokens).
std::vector<double> stl_ascii_reference_vertices(const std::string& text) {
  std::vector<std::string> tokens;
  std::string t;
  for (char c : text + '\n') {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!t.empty()) tokens.push_back(t);
      t.clear();
    } else {
      t += c;
    }
  }
  std::vector<double> xyz;
  for (std::size_t i = 0; i + 3 < tokens.size(); ++i)
    if (tokens[i] == "vertex")
      for (int k = 1; k <= 3; ++k) xyz.push_back(std::strtod(tokens[i + std::size_t(k)].c_str(), nullptr));
  return xyz;
}

}  // namespace

TEST(Stl, AsciiDigitCorruptionChangesThatNumberAndKeywordCorruptionNamesItsLine) {
  const std::string text = encode_stl(io_test::random_mesh<double>(10, 12, 4), false);
  std::vector<std::size_t> digits, keyword_letters;
  std::vector<std::size_t> line_of(text.size());
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    line_of[i] = line;
    if (text[i] == '\n') ++line;
    if (std::isdigit(static_cast<unsigned char>(text[i]))) digits.push_back(i);
  }
  // The letters of the keywords: all-letter tokens between the first line and the name after the
  // last 'endsolid' (the solid's name is free text; exponents are inside number tokens).
  const std::size_t keywords_begin = text.find('\n') + 1, keywords_end = text.rfind("endsolid") + std::strlen("endsolid");
  for (std::size_t b = keywords_begin; b < keywords_end;) {
    std::size_t e = b;
    while (e < keywords_end && !std::isspace(static_cast<unsigned char>(text[e]))) ++e;
    bool letters = e > b;
    for (std::size_t i = b; i < e; ++i) letters = letters && text[i] >= 'a' && text[i] <= 'z';
    for (std::size_t i = b; letters && i < e; ++i) keyword_letters.push_back(i);
    b = e + 1;
  }
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    std::string s = text;
    const std::size_t at = digits[rng() % digits.size()];
    s[at] = static_cast<char>('0' + (s[at] - '0' + 1 + rng() % 9) % 10);
    const auto expected = stl_ascii_reference_vertices(s);
    TriMesh<double> m;
    const auto refusal = io_test::io_refusal([&] { m = parse_stl(s, "x.stl"); });
    ASSERT_FALSE(refusal) << "digit at byte " << at << ": " << *refusal;
    ASSERT_EQ(m.V.rows() * 3, Eigen::Index(expected.size()));
    for (Eigen::Index i = 0; i < m.V.rows(); ++i)
      for (int k = 0; k < 3; ++k) ASSERT_EQ(m.V(i, k), expected[std::size_t(3 * i + k)]) << "digit at byte " << at;
  }
  for (int trial = 0; trial < 300; ++trial) {
    std::string s = text;
    const std::size_t at = keyword_letters[rng() % keyword_letters.size()];
    s[at] = '7';
    std::size_t b = at, e = at;
    while (b > 0 && !std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    while (e < s.size() && !std::isspace(static_cast<unsigned char>(s[e]))) ++e;
    const std::string token = s.substr(b, e - b);
    const auto refusal = io_test::io_refusal([&] { (void)parse_stl(s, "x.stl"); });
    ASSERT_TRUE(refusal) << "keyword '" << token << "' at byte " << at << " was accepted";
    const std::string place = "x.stl: line " + std::to_string(line_of[at]) + ": expected '";
    EXPECT_EQ(refusal->rfind(place, 0), 0u) << *refusal << "\n  expected to start with: " << place;
    EXPECT_NE(refusal->find("found '" + token + "'"), std::string::npos) << *refusal;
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
