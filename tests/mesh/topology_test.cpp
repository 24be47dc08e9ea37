// Topology on small meshes whose structure is known by hand.
#include <gtest/gtest.h>

#include "toothprep/mesh.hpp"

using namespace toothprep;

namespace {
TriMesh<double> square() {  // two triangles, z = 0, normals +z
  TriMesh<double> m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  return m;
}
TriMesh<double> tetra() {
  TriMesh<double> m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  return m;
}
}  // namespace

static_assert(TriangleMesh<TriMesh<double>>);
static_assert(TriangleMesh<TriMesh<float>>);
static_assert(TriangleMesh<MeshView<double>>);
static_assert(!TriangleMesh<int>);
static_assert(!TriangleMesh<std::vector<double>>);

TEST(Topology, SquareHasOneCounterClockwiseBoundaryLoop) {
  const auto t = build_topology(square());
  EXPECT_EQ(t.edges.size(), 5u);
  EXPECT_EQ(t.boundary_edges.size(), 4u);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  // Normals point +z, so the boundary runs counter-clockwise seen from +z: 0 -> 1 -> 2 -> 3.
  const std::vector<int> expected{0, 1, 2, 3};
  EXPECT_EQ(t.boundary_loops[0], expected);
  EXPECT_EQ(t.num_components, 1);
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_FALSE(t.closed());
}

TEST(Topology, TetrahedronIsClosedAndConsistent) {
  const auto t = build_topology(tetra());
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.edges.size(), 6u);
  EXPECT_TRUE(t.boundary_loops.empty());
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_TRUE(t.non_manifold_edges.empty());
  EXPECT_TRUE(t.non_manifold_vertices.empty());
}

TEST(Topology, FlippedFaceIsReportedInconsistent) {
  auto m = tetra();
  m.F.row(0) << 0, 1, 2;
  const auto t = build_topology(m);
  EXPECT_FALSE(t.orientation_consistent);
  EXPECT_EQ(t.inconsistent_edges.size(), 3u);
}

TEST(Topology, BowtieVertexIsNonManifold) {
  // Two triangles sharing only vertex 0.
  TriMesh<double> m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 3, 4;
  const auto t = build_topology(m);
  EXPECT_EQ(t.num_components, 2);
  ASSERT_EQ(t.non_manifold_vertices.size(), 1u);
  EXPECT_EQ(t.non_manifold_vertices[0], 0);
}

TEST(Topology, ThreeFacesOnOneEdgeIsNonManifold) {
  TriMesh<double> m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const auto t = build_topology(m);
  EXPECT_EQ(t.non_manifold_edges.size(), 1u);
}

TEST(FaceGeometry, UnitNormalsAndAreas) {
  const auto g = face_geometry(square());
  EXPECT_NEAR(g.A.sum(), 1.0, 1e-15);
  EXPECT_NEAR(g.N(0, 2), 1.0, 1e-15);
}

TEST(MeshView, MapsRowMajorArraysWithoutCopy) {
  const auto m = square();
  MeshView<double> v(m);
  EXPECT_EQ(v.V.data(), m.V.data());
  const auto t = build_topology(v);
  EXPECT_EQ(t.boundary_loops.size(), 1u);
}
