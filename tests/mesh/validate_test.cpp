// validate: named defects on hand-built meshes (each reported as a value, never thrown),
// a brute-force oracle for duplicates and repeated indices on seeded random meshes, float and double.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>

#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/mesh/validate.hpp"

using namespace toothprep;

namespace {
template <class S>
TriMesh<S> tetra() {  // unit tetrahedron, outward faces
  TriMesh<S> m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  return m;
}
template <class S>
TriMesh<S> square() {  // two triangles in z = 0
  TriMesh<S> m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  return m;
}
}  // namespace

template <class S>
class Validate : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Validate, Scalars);

TYPED_TEST(Validate, TetrahedronIsWatertight) {
  const auto r = validate(tetra<TypeParam>());
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.watertight());
  EXPECT_EQ(r.num_components, 1);
  EXPECT_EQ(r.num_boundary_loops, 0u);
  EXPECT_EQ(r.summary(), "4 faces, 4 vertices, 1 component, closed, consistently oriented: OK");
}

TYPED_TEST(Validate, OpenSquareIsOkWithOneBoundaryLoop) {
  const auto r = validate(square<TypeParam>());
  EXPECT_TRUE(r.ok());
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.num_boundary_loops, 1u);
  EXPECT_EQ(r.num_boundary_edges, 4u);
  EXPECT_EQ(r.summary(), "2 faces, 4 vertices, 1 component, 1 boundary loop (4 boundary edges), consistently oriented: OK");
}

TYPED_TEST(Validate, FlippedFaceMakesItsComponentInconsistent) {
  auto m = tetra<TypeParam>();
  m.F.row(2) << 1, 3, 2;
  const auto r = validate(m);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.num_inconsistent_edges, 3u);
  EXPECT_EQ(r.inconsistently_oriented_components, std::vector<int>{0});
  EXPECT_NE(r.summary().find("inconsistently oriented"), std::string::npos);
}

TYPED_TEST(Validate, NonFiniteVerticesAreReported) {
  using S = TypeParam;
  auto m = tetra<S>();
  m.V(2, 1) = std::numeric_limits<S>::quiet_NaN();
  m.V(3, 0) = -std::numeric_limits<S>::infinity();
  const auto r = validate(m);
  EXPECT_EQ(r.non_finite_vertices, (std::vector<int>{2, 3}));
  EXPECT_TRUE(r.zero_area_faces.empty());  // faces on them are not area-tested
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.summary().find("2 non-finite vertices (2, 3)"), std::string::npos) << r.summary();
}

TYPED_TEST(Validate, OutOfRangeIndicesAreReportedAndExcludedFromTopology) {
  auto m = tetra<TypeParam>();
  m.F.conservativeResize(6, 3);
  m.F.row(4) << 0, 1, 4;
  m.F.row(5) << -1, 2, 3;
  const auto r = validate(m);
  EXPECT_EQ(r.out_of_range_faces, (std::vector<int>{4, 5}));
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.num_boundary_edges, 0u);  // the four good faces still close up
  EXPECT_EQ(r.num_components, 1);
}

TYPED_TEST(Validate, DegenerateFaces) {
  using S = TypeParam;
  const S h = Tolerances<S>::for_scalar().length_mm;
  TriMesh<S> m;
  m.V.resize(7, 3);
  // 0,1,2 collinear; 0,1,3 a needle of height h/4 over a side of 1; 0,1,4 of height 8h; 5 == 6.
  m.V << 0, 0, 0, 1, 0, 0, 2, 0, 0, 0.5, h / 4, 0, 0.5, 8 * h, 0, 3, 3, 3, 3, 3, 3;
  m.F.resize(5, 3);
  m.F << 0, 1, 2, 0, 1, 3, 0, 1, 4, 2, 2, 1, 5, 6, 0;
  const auto r = validate(m);
  // Face 4 (5, 6, 0): distinct indices, two coincident points: zero area too.
  EXPECT_EQ(r.zero_area_faces, (std::vector<int>{0, 1, 4}));
  EXPECT_EQ(r.repeated_index_faces, std::vector<int>{3});
  EXPECT_FALSE(r.degenerate_free());
  EXPECT_FALSE(r.ok());
  m.F.resize(1, 3);
  m.F << 5, 5, 5;
  EXPECT_EQ(validate(m).repeated_index_faces, std::vector<int>{0});
}

TYPED_TEST(Validate, DuplicatedFacesInEitherOrientation) {
  auto m = tetra<TypeParam>();
  m.F.conservativeResize(6, 3);
  m.F.row(4) << 2, 1, 0;  // face 0 again (rotated)
  m.F.row(5) << 0, 1, 2;  // face 0 reversed
  const auto r = validate(m);
  EXPECT_EQ(r.duplicated_faces, (std::vector<int>{4, 5}));
  EXPECT_FALSE(r.manifold());  // the three copies share edges three times
  EXPECT_EQ(r.non_manifold_edges.size(), 3u);
}

TYPED_TEST(Validate, NonManifoldEdgeAndVertex) {
  using S = TypeParam;
  // Three fins on the edge 0-1.
  TriMesh<S> fins;
  fins.V.resize(5, 3);
  fins.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1;
  fins.F.resize(3, 3);
  fins.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const auto r = validate(fins);
  ASSERT_EQ(r.non_manifold_edges.size(), 1u);
  EXPECT_EQ(r.non_manifold_edges[0], (std::array<int, 2>{0, 1}));
  EXPECT_FALSE(r.ok());
  // Two tetrahedra touching at vertex 0 (a bow tie): closed, two components, one non-manifold vertex.
  auto a = tetra<S>();
  TriMesh<S> two;
  two.V.resize(7, 3);
  two.V.topRows(4) = a.V;
  two.V.bottomRows(3) = -a.V.bottomRows(3);
  two.F.resize(8, 3);
  two.F.topRows(4) = a.F;
  // The mirrored tetra (x -> -x etc. through the origin) keeps orientation with the same index order.
  Eigen::Matrix<int, 4, 3, Eigen::RowMajor> b = a.F;
  for (int f = 0; f < 4; ++f)
    for (int j = 0; j < 3; ++j) b(f, j) = b(f, j) == 0 ? 0 : b(f, j) + 3;
  two.F.bottomRows(4) = b;
  const auto t = validate(two);
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.num_components, 2);
  EXPECT_EQ(t.non_manifold_vertices, std::vector<int>{0});
  EXPECT_FALSE(t.watertight());
}

TYPED_TEST(Validate, EmptyMeshAndUnreferencedVertices) {
  TriMesh<TypeParam> m;
  m.V.resize(2, 3);
  m.V.setZero();
  m.F.resize(0, 3);
  const auto r = validate(m);
  EXPECT_TRUE(r.ok());
  EXPECT_FALSE(r.closed());
  EXPECT_EQ(r.num_components, 0);
  EXPECT_EQ(r.num_unreferenced_vertices, 2u);
}

TYPED_TEST(Validate, MatchesBruteForceOnSeededRandomMeshes) {
  using S = TypeParam;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    const int nv = 12, nf = 60;
    std::uniform_int_distribution<int> idx(-1, nv);  // includes out-of-range -1 and nv
    std::uniform_real_distribution<double> u(-1, 1);
    TriMesh<S> m;
    m.V.resize(nv, 3);
    for (int i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) m.V(i, k) = static_cast<S>(u(rng));
    m.F.resize(nf, 3);
    for (int f = 0; f < nf; ++f) m.F.row(f) << idx(rng), idx(rng), idx(rng);
    const auto r = validate(m);
    std::vector<int> oor, rep, dup;
    std::vector<std::set<int>> seen;
    for (int f = 0; f < nf; ++f) {
      const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
      if (std::min({a, b, c}) < 0 || std::max({a, b, c}) >= nv) {
        oor.push_back(f);
        continue;
      }
      if (a == b || b == c || a == c) {
        rep.push_back(f);
        continue;
      }
      const std::set<int> key{a, b, c};
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) dup.push_back(f);
      seen.push_back(key);
    }
    EXPECT_EQ(r.out_of_range_faces, oor) << "seed " << seed;
    EXPECT_EQ(r.repeated_index_faces, rep) << "seed " << seed;
    EXPECT_EQ(r.duplicated_faces, dup) << "seed " << seed;
    EXPECT_EQ(r.num_faces, std::size_t(nf));
  }
}

TEST(ValidateView, WorksOnAMeshView) {
  const auto m = tetra<double>();
  EXPECT_TRUE(validate(MeshView<double>(m)).watertight());
}
