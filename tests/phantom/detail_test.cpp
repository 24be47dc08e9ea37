// Tests of the phantom generator's private helpers: portable random numbers, exact mesh distance,
// ring stitching.
#include <gtest/gtest.h>

#include <random>

#include "phantom/phantom_test_util.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/phantom/detail/grid.hpp"
#include "toothprep/phantom/detail/mesh_distance.hpp"
#include "toothprep/phantom/detail/random.hpp"

namespace {

using namespace toothprep;
using namespace toothprep::phantom::detail;
using phantom_test::V3;

// The C++ standard fixes mt19937_64's 10000th output for the default seed; our uniform mapping is the
// top 53 bits, so the phantoms are the same with every standard library.
TEST(PhantomRandom, PortableSequence) {
  Rng r(5489u);
  for (int i = 0; i < 9999; ++i) r.unit();
  EXPECT_EQ(r.unit(), double(9981545732273789042ull >> 11) * 0x1.0p-53);
  Rng a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform(-2, 3);
    EXPECT_EQ(x, b.uniform(-2, 3));
    EXPECT_GE(x, -2);
    EXPECT_LT(x, 3);
  }
  EXPECT_NE(Rng(7).unit(), c.unit());
  EXPECT_NE(mix_seed(1), mix_seed(2));
}

TriMesh<double> random_blob(std::mt19937_64& g, const V3& centre, int n) {
  // A closed octahedron-like star: random radii on a UV grid (closed, manifold).
  auto u = [&] { return double(g() >> 11) * 0x1.0p-53; };
  GridBuilder gb;
  std::vector<int> prev = gb.add_ring({centre + V3(0, 0, -1)});
  for (int k = 1; k < n; ++k) {
    const double th = M_PI * k / n;
    std::vector<Vec3<double>> ring;
    for (int j = 0; j < 2 * n; ++j) {
      const double ph = M_PI * j / n, r = 0.7 + 0.3 * u();
      ring.push_back(centre + r * V3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), -std::cos(th)));
    }
    const auto cur = gb.add_ring(ring);
    gb.strip(prev, cur, 0);
    prev = cur;
  }
  gb.strip(prev, gb.add_ring({centre + V3(0, 0, 1)}), 0);
  return gb.mesh();
}

// Exact mesh distance equals brute force over all triangle pairs (independent oracle), with offsets.
TEST(PhantomMeshDistance, MatchesBruteForce) {
  std::mt19937_64 g(3);
  for (int trial = 0; trial < 20; ++trial) {
    const TriMesh<double> a = random_blob(g, V3(0, 0, 0), 5);
    const TriMesh<double> b = random_blob(g, V3(0, 0, 0), 4);
    const V3 off(2.1 + 0.1 * trial, 0.3 * std::sin(trial), 0.2 * std::cos(trial));
    const BoxTree ta(a), tb(b);
    const MeshDistance md = mesh_distance(ta, tb, off);
    double brute = 1e300;
    for (Eigen::Index i = 0; i < a.F.rows(); ++i)
      for (Eigen::Index j = 0; j < b.F.rows(); ++j) {
        V3 as[3], bs[3];
        for (int k = 0; k < 3; ++k) {
          as[k] = phantom_test::vtx(a, int(i), k);
          bs[k] = phantom_test::vtx(b, int(j), k) + off;
        }
        for (int k = 0; k < 3; ++k) {
          brute = std::min(brute, phantom_test::point_triangle(as[k], bs[0], bs[1], bs[2]));
          brute = std::min(brute, phantom_test::point_triangle(bs[k], as[0], as[1], as[2]));
          for (int l = 0; l < 3; ++l)
            brute = std::min(brute, phantom_test::segment_segment(as[k], as[(k + 1) % 3], bs[l], bs[(l + 1) % 3]));
        }
      }
    EXPECT_NEAR(md.distance, brute, 1e-12) << "trial " << trial;
    EXPECT_NEAR((md.pb - md.pa).norm(), md.distance, 1e-12);
  }
  // Interpenetrating meshes: distance 0.
  const TriMesh<double> a = random_blob(g, V3(0, 0, 0), 5);
  const BoxTree t(a);
  EXPECT_EQ(mesh_distance(t, t, V3(0.3, 0, 0)).distance, 0.0);
}

// Rings of different sizes (power-of-two decimation) and poles stitch into a closed, consistently
// oriented, outward surface.
TEST(PhantomGrid, StitchedRingsAreClosedAndOutward) {
  std::mt19937_64 g(9);
  const TriMesh<double> m = random_blob(g, V3(1, 2, 3), 8);
  GridBuilder gb;
  std::vector<int> prev = gb.add_ring({V3(0, 0, -1)});
  const int sizes[] = {8, 16, 32, 32, 16, 4};
  for (int k = 0; k < 6; ++k) {
    std::vector<Vec3<double>> ring;
    const double z = -0.8 + 0.3 * k;
    for (int j = 0; j < sizes[k]; ++j)
      ring.emplace_back(std::cos(2 * M_PI * j / sizes[k]), std::sin(2 * M_PI * j / sizes[k]), z);
    const auto cur = gb.add_ring(ring);
    gb.strip(prev, cur, 0);
    prev = cur;
  }
  gb.strip(prev, gb.add_ring({V3(0, 0, 1.2)}), 0);
  const TriMesh<double> stitched = gb.mesh();
  for (const TriMesh<double>* mesh : {&m, &stitched}) {
    const Topology t = build_topology(*mesh);
    EXPECT_TRUE(t.closed());
    EXPECT_TRUE(t.orientation_consistent);
    EXPECT_TRUE(t.non_manifold_edges.empty());
    EXPECT_TRUE(t.non_manifold_vertices.empty());
    EXPECT_GT(phantom_test::signed_volume(*mesh), 0.5);
  }
}

}  // namespace
