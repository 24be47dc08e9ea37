// weld: hand-computed cases (tolerance boundary, nearest representative, ties, non-transitivity,
// exact mode, non-finite vertices, degenerate faces) and a brute-force oracle on seeded random
// clustered points, over float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/mesh/validate.hpp"
#include "toothprep/mesh/weld.hpp"

using namespace toothprep;

namespace {

template <class S>
TriMesh<S> points(const std::vector<std::array<double, 3>>& p) {
  TriMesh<S> m;
  m.V.resize(static_cast<Eigen::Index>(p.size()), 3);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) m.V(static_cast<Eigen::Index>(i), k) = static_cast<S>(p[i][static_cast<std::size_t>(k)]);
  m.F.resize(0, 3);
  return m;
}

/// The unit tetrahedron as an STL-like soup: 12 vertices, face f uses 3f..3f+2.
template <class S>
TriMesh<S> tetra_soup() {
  const double V[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int F[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  TriMesh<S> m;
  m.V.resize(12, 3);
  m.F.resize(4, 3);
  for (int f = 0; f < 4; ++f)
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) m.V(3 * f + j, k) = static_cast<S>(V[F[f][j]][k]);
      m.F(f, j) = 3 * f + j;
    }
  return m;
}

/// The documented rule, O(n²): visit in order; join the nearest earlier representative within tol
/// (ties: lower index), else become one.
template <class S>
std::vector<int> brute_force_weld(const TriMesh<S>& m, S tol) {
  std::vector<int> map(static_cast<std::size_t>(m.V.rows()));
  std::vector<Vec3<S>> reps;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Vec3<S> p = m.V.row(i).transpose();
    int best = -1;
    S best_d2 = std::numeric_limits<S>::infinity();
    for (std::size_t r = 0; r < reps.size(); ++r) {
      const S d2 = (reps[r] - p).squaredNorm();
      if (d2 <= tol * tol && d2 < best_d2) {
        best = static_cast<int>(r);
        best_d2 = d2;
      }
    }
    if (best < 0) {
      best = static_cast<int>(reps.size());
      reps.push_back(p);
    }
    map[static_cast<std::size_t>(i)] = best;
  }
  return map;
}

}  // namespace

template <class S>
class Weld : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Weld, Scalars);

TYPED_TEST(Weld, TetrahedronSoupBecomesAClosedIndexedMesh) {
  using S = TypeParam;
  const auto soup = tetra_soup<S>();
  const auto w = weld_with_map(soup);
  ASSERT_EQ(w.mesh.V.rows(), 4);
  ASSERT_EQ(w.mesh.F.rows(), 4);
  // Output vertices in order of first occurrence: soup corners 0, 1, 2 are (0,0,0), (0,1,0), (1,0,0).
  EXPECT_EQ(w.mesh.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(w.mesh.V.row(1), (Eigen::Matrix<S, 1, 3>(0, 1, 0)));
  EXPECT_EQ(w.vertex_map.size(), 12u);
  // Automatic tolerance: 1e-6 × the unit cube's diagonal.
  EXPECT_NEAR(double(w.tolerance_mm), 1e-6 * std::sqrt(3.0), 1e-12);
  EXPECT_TRUE(validate(w.mesh).watertight()) << validate(w.mesh).summary();
}

TYPED_TEST(Weld, ToleranceIsInclusiveAndTheNearestRepresentativeWins) {
  using S = TypeParam;
  // 0 and 0.5 are exactly 0.5 apart: with tolerance 0.5 they merge.
  EXPECT_EQ(weld(points<S>({{0, 0, 0}, {0.5, 0, 0}}), 0.5).V.rows(), 1);
  EXPECT_EQ(weld(points<S>({{0, 0, 0}, {0.5, 0, 0}}), 0.4375).V.rows(), 2);
  // Representatives at x = 0 and x = 1 (1 apart, tolerance 0.75); x = 0.625 is 0.625 from the first
  // and 0.375 from the second: it joins the second.
  const auto w = weld_with_map(points<S>({{0, 0, 0}, {1, 0, 0}, {0.625, 0, 0}}), {.tolerance_mm = S(0.75)});
  EXPECT_EQ(w.vertex_map, (std::vector<int>{0, 1, 1}));
  // Equidistant (0.5 from both): the lower output index wins.
  const auto tie = weld_with_map(points<S>({{0, 0, 0}, {1, 0, 0}, {0.5, 0, 0}}), {.tolerance_mm = S(0.75)});
  EXPECT_EQ(tie.vertex_map, (std::vector<int>{0, 1, 0}));
}

TYPED_TEST(Weld, MergingIsNotTransitiveAndKeepsTheFirstPosition) {
  using S = TypeParam;
  // 0, 0.625, 1.25 with tolerance 1: 0.625 joins 0; 1.25 is 1.25 from the representative at 0.
  const auto w = weld_with_map(points<S>({{0, 0, 0}, {0.625, 0, 0}, {1.25, 0, 0}}), {.tolerance_mm = S(1)});
  EXPECT_EQ(w.vertex_map, (std::vector<int>{0, 0, 1}));
  EXPECT_EQ(w.mesh.V(0, 0), S(0));
  EXPECT_EQ(w.mesh.V(1, 0), S(1.25));
}

TYPED_TEST(Weld, NeighbourCellsInEveryDirectionAreSearched) {
  using S = TypeParam;
  // Tolerance 0.5 (cell 1): a representative at the origin and queries across cell faces, edges
  // and corners in all 26 directions, each 0.25·(unit offset) away, all merge.
  std::vector<std::array<double, 3>> p{{0, 0, 0}};
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (dx || dy || dz) p.push_back({0.25 * dx, 0.25 * dy, 0.25 * dz});
  EXPECT_EQ(weld(points<S>(p), 0.5).V.rows(), 1);
}

TYPED_TEST(Weld, ExactModeAndNonFiniteVertices) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  auto m = points<S>({{0, 0, 0}, {-0.0, 0, 0}, {1e-30, 0, 0}, {0, 0, 0}});
  EXPECT_EQ(weld_with_map(m, {.tolerance_mm = S(0)}).vertex_map, (std::vector<int>{0, 0, 1, 0}));
  m = points<S>({{0, 0, 0}, {0, 0, 0}, {1, 1, 1}});
  m.V(1, 1) = nan;
  m.V(2, 0) = inf;
  TriMesh<S> n = m;
  n.V.conservativeResize(5, 3);
  n.V.row(3) = m.V.row(1);
  n.V.row(4) = m.V.row(0);
  const auto w = weld_with_map(n, {.tolerance_mm = S(0.1)});
  EXPECT_EQ(w.vertex_map, (std::vector<int>{0, 1, 2, 3, 0}));  // NaN and inf never merge
  // Automatic tolerance uses the finite vertices only.
  EXPECT_EQ(auto_weld_tolerance(n), S(0));  // a single finite point
}

TYPED_TEST(Weld, CollapsedFacesAreKeptOrDropped) {
  using S = TypeParam;
  // A square (0,1,2),(0,2,3) plus a sliver (1, 4, 2) whose vertex 4 is 1e-3 from vertex 1.
  TriMesh<S> m = points<S>({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1.001, 0, 0}});
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 0, 2, 3, 1, 4, 2;
  const auto keep = weld_with_map(m, {.tolerance_mm = S(0.01)});
  EXPECT_EQ(keep.mesh.F.rows(), 3);
  EXPECT_EQ(keep.num_dropped_faces, 0);
  EXPECT_EQ(keep.mesh.V.rows(), 4);
  EXPECT_EQ(keep.mesh.F.row(2), Eigen::RowVector3i(1, 1, 2));
  const auto wide = weld_with_map(m, {.tolerance_mm = S(0.01), .drop_degenerate_faces = true});
  EXPECT_EQ(wide.num_dropped_faces, 1);
  EXPECT_EQ(wide.mesh.F.rows(), 2);
  EXPECT_EQ(wide.mesh.F.row(1), Eigen::RowVector3i(0, 2, 3));
}

TYPED_TEST(Weld, MatchesBruteForceOnSeededClusteredPoints) {
  using S = TypeParam;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> centre(-5, 5), jitter(-0.02, 0.02);
    std::vector<std::array<double, 3>> p;
    std::vector<std::array<double, 3>> centres(40);
    for (auto& c : centres) c = {centre(rng), centre(rng), centre(rng)};
    std::uniform_int_distribution<std::size_t> pick(0, centres.size() - 1);
    for (int i = 0; i < 600; ++i) {
      const auto& c = centres[pick(rng)];
      p.push_back({c[0] + jitter(rng), c[1] + jitter(rng), c[2] + jitter(rng)});
    }
    const auto m = points<S>(p);
    for (S tol : {S(0.005), S(0.02), S(0.05), S(3)}) {
      const auto w = weld_with_map(m, {.tolerance_mm = tol});
      EXPECT_EQ(w.vertex_map, brute_force_weld(m, tol)) << "seed " << seed << " tolerance " << tol;
      EXPECT_EQ(static_cast<int>(w.mesh.V.rows()), 1 + *std::max_element(w.vertex_map.begin(), w.vertex_map.end()));
    }
  }
}

TEST(WeldErrors, OutOfRangeIndexIsAnInputErrorAndHugeCoordinatesAreSafe) {
  TriMesh<double> m = points<double>({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  m.F.resize(1, 3);
  m.F << 0, 1, 3;
  EXPECT_THROW((void)weld(m), InputError);
  // Grid keys are clamped: 1e300 / 2e-300 would overflow any integer.
  const auto big = points<double>({{1e300, -1e300, 1e300}, {1e300, -1e300, 1e300}, {-1e300, 0, 0}});
  EXPECT_EQ(weld(big, 1e-300).V.rows(), 2);
}

TEST(WeldErrors, WorksOnAMeshView) {
  const auto soup = tetra_soup<double>();
  const MeshView<double> view(soup);
  EXPECT_EQ(weld(view).V.rows(), 4);
}
