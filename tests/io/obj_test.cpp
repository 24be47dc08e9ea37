// OBJ reading and writing: every face index form, relative indices, polygons, skipped records.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "io/io_test_util.hpp"
#include "toothprep/io/obj.hpp"

using namespace toothprep;
using io_test::io_error_of;

TEST(Obj, HandWrittenWithAllFaceFormsAndRecordsToSkip) {
  // A unit square (quad -> 2 triangles) and an apex, with texture coordinates, normals, groups,
  // a material, smoothing, a polyline, CRLF line ends and a vertex colour.
  const std::string text =
      "# comment\r\nmtllib a.mtl\r\no thing\r\ng part\r\n"
      "v 0 0 0\r\nv 1 0 0 1.0\r\nv 1 1 0 0.5 0.5 0.5\r\nv 0 1 0\r\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nusemtl red\ns off\n"
      "f 1/1 2/2 3/3 4/1\n"
      "v 0.5 0.5 -2.5e+0\n"
      "f -5//1 -1//1 -4//1\n"  // relative: vertices 1, 5, 2
      "f 2/2/1 5/1/1 3/3/1\n"
      "l 1 2 3\n  \t\n";
  const auto m = parse_obj(text, "hand.obj");
  ASSERT_EQ(m.V.rows(), 5);
  ASSERT_EQ(m.F.rows(), 4);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(m.F.row(2), Eigen::RowVector3i(0, 4, 1));
  EXPECT_EQ(m.F.row(3), Eigen::RowVector3i(1, 4, 2));
  EXPECT_EQ(m.V.row(4), Eigen::RowVector3d(0.5, 0.5, -2.5));
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(1, 1, 0));
}

TEST(Obj, ForwardReferencesAreCheckedAtTheEnd) {
  const auto m = parse_obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "fwd.obj");
  EXPECT_EQ(m.F.rows(), 1);
  EXPECT_EQ(io_error_of([] { (void)parse_obj("f 1 2 4\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", "fwd.obj"); }),
            "fwd.obj: line 1: vertex index 4 out of range (the file has 3 vertices)");
}

TEST(Obj, HexagonIsFanTriangulated) {
  std::string text;
  for (int i = 0; i < 6; ++i) text += "v " + std::to_string(i) + " 0 0\n";
  text += "f 1 2 3 4 5 6\n";
  const auto m = parse_obj(text, "hex.obj");
  ASSERT_EQ(m.F.rows(), 4);
  for (int f = 0; f < 4; ++f) EXPECT_EQ(m.F.row(f), Eigen::RowVector3i(0, f + 1, f + 2));
}

TEST(Obj, FaceTokenErrors) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_EQ(io_error_of([&] { (void)parse_obj(v + "f 1 2 x\n", "e.obj"); }), "e.obj: line 4: bad vertex index 'x' in a face");
  EXPECT_EQ(io_error_of([&] { (void)parse_obj(v + "f 1/ 2 3\n", "e.obj"); }),
            "e.obj: line 4: bad face vertex '1/' (expected a, a/b, a//c or a/b/c)");
  EXPECT_EQ(io_error_of([&] { (void)parse_obj(v + "f 1//a 2 3\n", "e.obj"); }),
            "e.obj: line 4: bad face vertex '1//a' (expected a, a/b, a//c or a/b/c)");
  EXPECT_EQ(io_error_of([&] { (void)parse_obj(v + "f\n", "e.obj"); }), "e.obj: line 4: face has 0 vertices (a face needs at least 3)");
  EXPECT_EQ(io_error_of([&] { (void)parse_obj("v 1 2 3 4 5 6 7 8\n", "e.obj"); }),
            "e.obj: line 1: vertex has 8 values (expected x y z [w] or x y z r g b)");
}

TEST(Obj, RoundTripIsExactForDoubleAndFloat) {
  auto mesh = io_test::random_mesh<double>(30, 50, 17);
  mesh.V *= 1.0 / 7.0;
  const auto path = io_test::scratch() / "round.obj";
  write_obj(path, mesh);
  const auto back = read_obj(path);
  EXPECT_EQ(back.V, mesh.V);
  EXPECT_EQ(back.F, mesh.F);
  const auto meshf = io_test::random_mesh<float>(10, 12, 18);
  const auto backf = parse_obj(encode_obj(meshf), "f.obj");
  EXPECT_EQ(backf.V, meshf.V.cast<double>());
  EXPECT_EQ(backf.F, meshf.F);
}

namespace {

/// An OBJ in the form encode_obj writes ('#' comment, 'v x y z', 'f a b c'; numbers separated by one
/// space) read independently of the reader, for its prefixes: either the first line that is not
/// complete (a vertex with fewer than 3 numbers, a face with fewer than 3 indices, a bad number), or
/// the vertices and triangles. strtod/strtol must consume each token whole.
struct ObjPrefixReference {
  std::size_t bad_line = 0;  ///< 1-based; 0 when the text is to be accepted
  std::vector<double> xyz;
  std::vector<int> tri;
};

ObjPrefixReference obj_prefix_reference(const std::string& text) {
  ObjPrefixReference r;
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> tokens;
    for (std::size_t b = 2; b <= line.size();) {  // after the one-letter keyword and its space
      const std::size_t e = std::min(line.find(' ', b), line.size());
      if (e > b) tokens.push_back(line.substr(b, e - b));
      b = e + 1;
    }
    bool ok = tokens.size() >= 3;
    for (const std::string& t : tokens) {
      char* stop = nullptr;
      if (line[0] == 'v') (void)std::strtod(t.c_str(), &stop);
      else (void)std::strtol(t.c_str(), &stop, 10);
      ok = ok && stop == t.c_str() + t.size();
    }
    if (!ok) {
      r.bad_line = line_no;
      return r;
    }
    for (std::size_t k = 0; k < 3; ++k)
      if (line[0] == 'v') r.xyz.push_back(std::strtod(tokens[k].c_str(), nullptr));
      else r.tri.push_back(int(std::strtol(tokens[k].c_str(), nullptr, 10)) - 1);
  }
  return r;
}

}  // namespace

TEST(Obj, EveryTruncationIsReadAsAnIndependentReaderReadsThatPrefix) {
  const std::string s = encode_obj(io_test::random_mesh<double>(6, 6, 19));
  int accepted = 0, refused = 0;
  for (std::size_t n = 0; n <= s.size(); ++n) {
    const std::string prefix = s.substr(0, n);
    const ObjPrefixReference expect = obj_prefix_reference(prefix);
    TriMesh<double> m;
    const auto refusal = io_test::io_refusal([&] { m = parse_obj(prefix, "cut.obj"); });
    if (n == 0) {
      EXPECT_EQ(refusal, std::optional<std::string>("cut.obj: byte 0: file is empty"));
      continue;
    }
    if (expect.bad_line) {
      ASSERT_TRUE(refusal) << "prefix of " << n << " bytes accepted; line " << expect.bad_line << " is incomplete";
      EXPECT_EQ(refusal->rfind("cut.obj: line " + std::to_string(expect.bad_line) + ": ", 0), 0u) << *refusal;
      ++refused;
      continue;
    }
    ASSERT_FALSE(refusal) << "prefix of " << n << " bytes: " << *refusal;
    ASSERT_EQ(m.V.rows() * 3, Eigen::Index(expect.xyz.size())) << "prefix of " << n << " bytes";
    ASSERT_EQ(m.F.rows() * 3, Eigen::Index(expect.tri.size())) << "prefix of " << n << " bytes";
    for (Eigen::Index i = 0; i < m.V.rows(); ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.V(i, k), expect.xyz[std::size_t(3 * i + k)]) << "prefix of " << n << " bytes";
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.F(f, k), expect.tri[std::size_t(3 * f + k)]) << "prefix of " << n << " bytes";
    ++accepted;
  }
  EXPECT_GE(accepted, 50);
  EXPECT_GE(refused, 50);
}
