// read_mesh / write_mesh: dispatch by extension (case-insensitive), STL welded by default.
#include <gtest/gtest.h>

#include "io/io_test_util.hpp"
#include "toothprep/io.hpp"
#include "toothprep/mesh/validate.hpp"

using namespace toothprep;
using io_test::io_error_of;

TEST(ReadMesh, FormatFromExtensionIgnoresCase) {
  EXPECT_EQ(mesh_format("a/b/tooth.STL"), MeshFormat::stl);
  EXPECT_EQ(mesh_format("x.Ply"), MeshFormat::ply);
  EXPECT_EQ(mesh_format("x.obj"), MeshFormat::obj);
  EXPECT_EQ(io_error_of([] { (void)mesh_format("scan.stl.gz"); }), "scan.stl.gz: unknown mesh file extension '.gz' (expected .stl, .ply or .obj)");
  EXPECT_EQ(io_error_of([] { (void)mesh_format("noext"); }), "noext: unknown mesh file extension '' (expected .stl, .ply or .obj)");
}

TEST(ReadMesh, StlIsWeldedIntoAClosedTetrahedronUnlessAskedNotTo) {
  const auto path = io_test::scratch() / "TET.STL";
  write_mesh(path, io_test::tetrahedron<double>());
  const auto m = read_mesh(path);
  EXPECT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.F.rows(), 4);
  EXPECT_TRUE(validate(m).watertight()) << validate(m).summary();
  const auto soup = read_mesh(path, {.weld_stl = false});
  EXPECT_EQ(soup.V.rows(), 12);
  EXPECT_FALSE(validate(soup).closed());
}

TEST(ReadMesh, WeldToleranceOption) {
  // A soup whose copies of each corner differ by up to 1e-4 mm: the automatic tolerance
  // (1e-6 × diagonal ≈ 1.7e-6 mm) keeps them apart; 1e-3 mm merges them.
  auto tet = io_test::tetrahedron<double>();
  TriMesh<double> soup;
  soup.V.resize(12, 3);
  soup.F.resize(4, 3);
  for (int f = 0; f < 4; ++f)
    for (int j = 0; j < 3; ++j) {
      soup.V.row(3 * f + j) = tet.V.row(tet.F(f, j)) + Eigen::RowVector3d::Constant(1e-4 * ((3 * f + j) % 2));
      soup.F(f, j) = 3 * f + j;
    }
  const auto path = io_test::scratch() / "noisy.stl";
  write_mesh(path, soup, {.binary = false});
  EXPECT_GT(read_mesh(path).V.rows(), 4);
  EXPECT_EQ(read_mesh(path, {.weld_tolerance_mm = 1e-3}).V.rows(), 4);
}

TEST(ReadMesh, PlyAndObjByExtensionAndColoursThroughWriteMesh) {
  const auto tet = io_test::tetrahedron<double>();
  VertexColours c(4, 3);
  c << 255, 0, 0, 0, 255, 0, 0, 0, 255, 9, 9, 9;
  const auto ply = io_test::scratch() / "tet.PLY";
  write_mesh(ply, tet, {.binary = true, .big_endian = true, .vertex_colours = &c});
  EXPECT_EQ(read_mesh(ply).V, tet.V);
  EXPECT_EQ(read_ply_with_colours(ply).colours, c);
  const auto obj = io_test::scratch() / "tet.Obj";
  write_mesh(obj, tet);
  EXPECT_EQ(read_mesh(obj).F, tet.F);
  EXPECT_EQ(io_error_of([&] { write_mesh(io_test::scratch() / "tet.off", tet); }).rfind((io_test::scratch() / "tet.off").string() + ": unknown mesh file extension", 0), 0u);
}

TEST(ReadMesh, MissingFileNamesThePath) {
  const auto p = io_test::scratch() / "missing.obj";
  EXPECT_EQ(io_error_of([&] { (void)read_mesh(p); }), p.string() + ": cannot open for reading (No such file or directory)");
}
