// OBJ reading and writing: every face index form, relative indices, polygons, skipped records.
#include <gtest/gtest.h>

#include <string>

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

TEST(Obj, EveryTruncationParsesOrFailsCleanly) {
  const std::string s = encode_obj(io_test::random_mesh<double>(6, 6, 19));
  for (std::size_t n = 0; n < s.size(); ++n) {
    try {
      const auto m = parse_obj(std::string_view(s).substr(0, n), "cut.obj");
      for (Eigen::Index f = 0; f < m.F.rows(); ++f)
        for (int j = 0; j < 3; ++j) ASSERT_LT(m.F(f, j), m.V.rows());
    } catch (const IoError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut.obj: ", 0), 0u) << e.what();
    }
  }
}
