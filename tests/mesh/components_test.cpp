// split_components on meshes whose components are known by construction: two tetrahedra far apart,
// a tetrahedron beside a single loose triangle (debris below min_faces), and one tetrahedron.
#include <gtest/gtest.h>

#include "toothprep/mesh/components.hpp"

using namespace toothprep;

namespace {
TriMesh<double> tetra(const Vec3<double>& at) {
  TriMesh<double> m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.V.rowwise() += at.transpose();
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  return m;
}
}  // namespace

TEST(SplitComponents, TwoTetrahedraComeBackAsTwoMeshesWithTheirOwnVertices) {
  // The second tetrahedron's faces come first in the file, so it is component 0.
  const TriMesh<double> m = concatenate(tetra(Vec3<double>(10, 0, 0)), tetra(Vec3<double>(0, 0, 0)));
  const auto parts = split_components(m);
  ASSERT_EQ(parts.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& p = parts[k];
    EXPECT_EQ(p.mesh.V.rows(), 4);
    EXPECT_EQ(p.mesh.F.rows(), 4);
    ASSERT_EQ(p.faces.size(), 4u);
    ASSERT_EQ(p.vertices.size(), 4u);
    // Every face maps back to the same positions in the input, vertex by vertex.
    for (std::size_t f = 0; f < 4; ++f)
      for (int s = 0; s < 3; ++s)
        EXPECT_EQ(p.mesh.V.row(p.mesh.F(Eigen::Index(f), s)), m.V.row(m.F(p.faces[f], s)));
  }
  EXPECT_DOUBLE_EQ(parts[0].mesh.V.col(0).minCoeff(), 10.0);
  EXPECT_DOUBLE_EQ(parts[1].mesh.V.col(0).minCoeff(), 0.0);
}

TEST(SplitComponents, DebrisBelowMinFacesIsDropped) {
  TriMesh<double> tri;
  tri.V.resize(3, 3);
  tri.V << 5, 5, 5, 6, 5, 5, 5, 6, 5;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  const TriMesh<double> m = concatenate(tri, tetra(Vec3<double>(0, 0, 0)));
  EXPECT_EQ(split_components(m).size(), 2u);
  const auto kept = split_components(m, 2);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].faces, (std::vector<int>{1, 2, 3, 4}));
}

TEST(SplitComponents, OneComponentIsTheMeshItself) {
  // Vertices are renumbered in first-use order (the tetrahedron's first face is 0, 2, 1), and the
  // maps give the input back exactly.
  const TriMesh<double> m = tetra(Vec3<double>(1, 2, 3));
  const auto parts = split_components(m);
  ASSERT_EQ(parts.size(), 1u);
  const auto& p = parts[0];
  EXPECT_EQ(p.vertices, (std::vector<int>{0, 2, 1, 3}));
  EXPECT_EQ(p.faces, (std::vector<int>{0, 1, 2, 3}));
  for (Eigen::Index f = 0; f < 4; ++f)
    for (int s = 0; s < 3; ++s) EXPECT_EQ(p.vertices[std::size_t(p.mesh.F(f, s))], m.F(f, s));
  for (Eigen::Index i = 0; i < 4; ++i) EXPECT_EQ(p.mesh.V.row(i), m.V.row(p.vertices[std::size_t(i)]));
}
