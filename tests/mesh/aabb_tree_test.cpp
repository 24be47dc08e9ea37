// AabbTree: closest point, first ray hit and box overlap equal brute force over all faces on 10^4 seeded
// random queries per mesh (a UV sphere, a random triangle soup, a thin plate), over float and double;
// plus hand-computed cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

using namespace toothprep;

namespace {

template <class S>
TriMesh<S> uv_sphere(S radius, int nu, int nv) {  // closed, radius `radius` about the origin
  TriMesh<S> m;
  const int n = 2 + nu * (nv - 1);
  m.V.resize(n, 3);
  m.V.row(0) << 0, 0, radius;
  m.V.row(1) << 0, 0, -radius;
  const double pi = 3.14159265358979323846;
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = pi * j / nv, ph = 2 * pi * i / nu;
      m.V.row(2 + (j - 1) * nu + i) << S(radius * std::sin(th) * std::cos(ph)), S(radius * std::sin(th) * std::sin(ph)),
          S(radius * std::cos(th));
    }
  std::vector<std::array<int, 3>> f;
  auto id = [&](int j, int i) { return 2 + (j - 1) * nu + (i % nu); };
  for (int i = 0; i < nu; ++i) f.push_back({0, id(1, i), id(1, i + 1)});
  for (int j = 1; j < nv - 1; ++j)
    for (int i = 0; i < nu; ++i) {
      f.push_back({id(j, i), id(j + 1, i), id(j + 1, i + 1)});
      f.push_back({id(j, i), id(j + 1, i + 1), id(j, i + 1)});
    }
  for (int i = 0; i < nu; ++i) f.push_back({1, id(nv - 1, i + 1), id(nv - 1, i)});
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) << f[k][0], f[k][1], f[k][2];
  return m;
}

template <class S>
TriMesh<S> soup(int nf, unsigned seed) {  // independent random triangles of size ~1 in a 10 mm cube
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> c(-5, 5), d(-0.7, 0.7);
  TriMesh<S> m;
  m.V.resize(3 * nf, 3);
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f) {
    const double cx = c(rng), cy = c(rng), cz = c(rng);
    for (int k = 0; k < 3; ++k) m.V.row(3 * f + k) << S(cx + d(rng)), S(cy + d(rng)), S(cz + d(rng));
    m.F.row(f) << 3 * f, 3 * f + 1, 3 * f + 2;
  }
  return m;
}

template <class S>
TriMesh<S> thin_plate(int n, S thickness) {  // a 10×10 mm plate, `thickness` thick, closed box, grid n×n on top and bottom
  TriMesh<S> m;
  std::vector<Vec3<S>> V;
  std::vector<std::array<int, 3>> F;
  auto grid = [&](S z, bool up) {
    const int base = static_cast<int>(V.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) V.push_back(Vec3<S>(S(-5) + S(10) * S(i) / S(n), S(-5) + S(10) * S(j) / S(n), z));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int a = base + j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        if (up) {
          F.push_back({a, b, d});
          F.push_back({a, d, c});
        } else {
          F.push_back({a, d, b});
          F.push_back({a, c, d});
        }
      }
  };
  grid(thickness / 2, true);
  grid(-thickness / 2, false);
  // Side walls as quads between the two grids' borders (ids in the top grid t, bottom grid b).
  const int off = (n + 1) * (n + 1);
  auto wall = [&](int t0, int t1) {
    F.push_back({t0, t0 + off, t1 + off});
    F.push_back({t0, t1 + off, t1});
  };
  for (int i = 0; i < n; ++i) {
    wall(i + 1, i);                                   // y = -5
    wall(n * (n + 1) + i, n * (n + 1) + i + 1);       // y = +5
    wall(i * (n + 1), (i + 1) * (n + 1));             // x = -5
    wall((i + 1) * (n + 1) + n, i * (n + 1) + n);     // x = +5
  }
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t k = 0; k < V.size(); ++k) m.V.row(static_cast<Eigen::Index>(k)) = V[k].transpose();
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t k = 0; k < F.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) << F[k][0], F[k][1], F[k][2];
  return m;
}

template <class S>
std::vector<int> box_brute_force(const TriMesh<S>& m, const Eigen::AlignedBox<S, 3>& box) {
  std::vector<int> out;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    Eigen::AlignedBox<S, 3> b;
    for (int k = 0; k < 3; ++k) b.extend(m.V.row(m.F(f, k)).transpose());
    if (b.intersects(box)) out.push_back(static_cast<int>(f));
  }
  return out;
}

template <class S>
void check_against_brute_force(const TriMesh<S>& m, unsigned seed, int queries) {
  const AabbTree<S> tree(m);
  ASSERT_EQ(tree.num_faces(), static_cast<std::size_t>(m.F.rows()));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-8, 8), dir(-1, 1), size(0.0, 2.0);
  int ray_hits = 0;
  for (int q = 0; q < queries; ++q) {
    // Every fourth query point is snapped to a mesh vertex, to exercise exact ties between faces.
    Vec3<S> p(S(u(rng)), S(u(rng)), S(u(rng)));
    if (q % 4 == 0) p = m.V.row(static_cast<Eigen::Index>(rng() % static_cast<unsigned>(m.V.rows()))).transpose();
    const auto cp = tree.closest_point(p);
    const auto bf = closest_point_brute_force(m, p);
    ASSERT_EQ(cp.face, bf.face) << "closest point query " << q << " at " << p.transpose();
    ASSERT_EQ(cp.sq_distance, bf.sq_distance) << "query " << q;
    ASSERT_EQ(cp.point, bf.point) << "query " << q;

    Vec3<S> d(S(dir(rng)), S(dir(rng)), S(dir(rng)));
    if (q % 5 == 0) d = Vec3<S>(0, 0, S(-1));  // axis-aligned rays (zero direction components)
    const S t_max = q % 3 == 0 ? std::numeric_limits<S>::infinity() : S(size(rng) * 5);
    const auto rh = tree.ray(p, d, t_max);
    const auto rb = ray_brute_force(m, p, d, t_max);
    ASSERT_EQ(rh.hit, rb.hit) << "ray query " << q << " from " << p.transpose() << " dir " << d.transpose();
    if (rh.hit) {
      ++ray_hits;
      ASSERT_EQ(rh.face, rb.face) << "ray query " << q;
      ASSERT_EQ(rh.t, rb.t);
      ASSERT_EQ(rh.u, rb.u);
      ASSERT_EQ(rh.v, rb.v);
    }

    const Vec3<S> h(S(size(rng)), S(size(rng)), S(size(rng)));
    const Eigen::AlignedBox<S, 3> box(p - h, p + h);
    std::vector<int> got;
    tree.visit_box(box, [&](int f) { got.push_back(f); });
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, box_brute_force(m, box)) << "box query " << q;
  }
  EXPECT_GT(ray_hits, queries / 20) << "the ray queries should hit often enough to test something";
}

}  // namespace

template <class S>
class AabbTreeTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(AabbTreeTyped, Scalars);

TYPED_TEST(AabbTreeTyped, SphereMatchesBruteForce) {
  using S = TypeParam;
  check_against_brute_force(uv_sphere<S>(S(5), 24, 12), 11u, 10000);
}

TYPED_TEST(AabbTreeTyped, RandomSoupMatchesBruteForce) {
  using S = TypeParam;
  check_against_brute_force(soup<S>(500, 7u), 12u, 10000);
}

TYPED_TEST(AabbTreeTyped, ThinPlateMatchesBruteForce) {
  using S = TypeParam;
  check_against_brute_force(thin_plate<S>(10, S(0.05)), 13u, 10000);
}

TYPED_TEST(AabbTreeTyped, HandComputedQueries) {
  using S = TypeParam;
  // Unit right triangle in z = 0: (0,0,0), (1,0,0), (0,1,0).
  TriMesh<S> m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  const AabbTree<S> tree(m);
  // Above the interior: foot of the perpendicular.
  auto cp = tree.closest_point(Vec3<S>(S(0.25), S(0.25), S(2)));
  EXPECT_EQ(cp.face, 0);
  EXPECT_NEAR(cp.sq_distance, S(4), S(1e-6));
  EXPECT_NEAR(cp.point.x(), S(0.25), S(1e-6));
  // Beyond vertex (1,0,0): the vertex.
  cp = tree.closest_point(Vec3<S>(S(3), S(-1), S(0)));
  EXPECT_NEAR((cp.point - Vec3<S>(1, 0, 0)).norm(), S(0), S(1e-6));
  EXPECT_NEAR(cp.sq_distance, S(5), S(1e-5));
  // Beyond the hypotenuse: its midpoint.
  cp = tree.closest_point(Vec3<S>(S(1), S(1), S(0)));
  EXPECT_NEAR((cp.point - Vec3<S>(S(0.5), S(0.5), 0)).norm(), S(0), S(1e-6));
  // Ray down through (0.2, 0.3): t = 1 with unit direction from z = 1, barycentrics u = 0.2, v = 0.3.
  auto rh = tree.ray(Vec3<S>(S(0.2), S(0.3), S(1)), Vec3<S>(0, 0, -1));
  ASSERT_TRUE(rh.hit);
  EXPECT_NEAR(rh.t, S(1), S(1e-6));
  EXPECT_NEAR(rh.u, S(0.2), S(1e-6));
  EXPECT_NEAR(rh.v, S(0.3), S(1e-6));
  // t_max shorter than the hit: miss. Ray away from the plane: miss. Ray in the plane: miss.
  EXPECT_FALSE(tree.ray(Vec3<S>(S(0.2), S(0.3), S(1)), Vec3<S>(0, 0, -1), S(0.5)).hit);
  EXPECT_FALSE(tree.ray(Vec3<S>(S(0.2), S(0.3), S(1)), Vec3<S>(0, 0, 1)).hit);
  EXPECT_FALSE(tree.ray(Vec3<S>(S(-1), S(0.2), S(0)), Vec3<S>(1, 0, 0)).hit);
  // Box overlap: touching counts, a gap does not.
  int n = 0;
  tree.visit_box({Vec3<S>(1, 0, 0), Vec3<S>(2, 1, 1)}, [&](int) { ++n; });
  EXPECT_EQ(n, 1);
  n = 0;
  tree.visit_box({Vec3<S>(S(1.01), 0, 0), Vec3<S>(2, 1, 1)}, [&](int) { ++n; });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(tree.bounds().min(), Vec3<S>(0, 0, 0));
  EXPECT_EQ(tree.bounds().max(), Vec3<S>(1, 1, 0));
}

TEST(AabbTree, EmptyMeshAnswersNothing) {
  const AabbTree<double> tree{TriMesh<double>{}};
  EXPECT_TRUE(tree.empty());
  EXPECT_EQ(tree.closest_point(Vec3<double>::Zero()).face, -1);
  EXPECT_FALSE(tree.ray(Vec3<double>::Zero(), Vec3<double>(0, 0, 1)).hit);
  EXPECT_TRUE(tree.bounds().isEmpty());
}

TEST(AabbTree, BuildIsDeterministicAndAPermutation) {
  const auto m = soup<double>(3000, 3u);
  const AabbTree<double> a(m), b(m);
  EXPECT_EQ(a.leaf_order(), b.leaf_order());
  std::vector<int> order = a.leaf_order();
  std::sort(order.begin(), order.end());
  for (int i = 0; i < static_cast<int>(order.size()); ++i) ASSERT_EQ(order[static_cast<std::size_t>(i)], i);
  EXPECT_LT(a.depth(), 40);
}

TEST(AabbTree, CoincidentTrianglesTieToLowestFace) {
  // 50 copies of the same triangle: all centroids coincide (median-split fall-back); ties go to face 0.
  TriMesh<double> m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(50, 3);
  for (int f = 0; f < 50; ++f) m.F.row(f) << 0, 1, 2;
  const AabbTree<double> tree(m);
  EXPECT_EQ(tree.closest_point(Vec3<double>(0.2, 0.2, 1)).face, 0);
  EXPECT_EQ(tree.ray(Vec3<double>(0.2, 0.2, 1), Vec3<double>(0, 0, -1)).face, 0);
}

TEST(AabbTree, VisitOrderedFindsHighestVertex) {
  // Best-first visitor with key = -max z: finds the triangle with the highest vertex of a sphere.
  const auto m = uv_sphere<double>(5, 30, 15);
  const AabbTree<double> tree(m);
  int best_i = -1;
  const double key = tree.visit_ordered([](const AabbTree<double>::Node& n) { return -n.hi[2]; },
                                        [&, best = std::numeric_limits<double>::infinity()](int i) mutable {
                                          const auto& t = tree.triangle(static_cast<std::size_t>(i));
                                          const double k = -std::max({t.a.z(), t.b.z(), t.c.z()});
                                          if (k < best) {
                                            best = k;
                                            best_i = i;
                                          }
                                          return best;
                                        });
  EXPECT_DOUBLE_EQ(key, -5.0);
  ASSERT_GE(best_i, 0);
}

TEST(AabbTree, FloatNodeBoxesContainTheirTrianglesAndSiblingsShareACacheLine) {
  // Node boxes are stored in float rounded outwards: every triangle below a node (coordinates chosen
  // so float rounding is inexact, ~1e-8 relative) lies inside the node's box, exactly, in double.
  // Internal nodes' children sit at (first, first + 1) with first even: one 64-byte line.
  auto m = soup<double>(4000, 11u);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) = (m.V.row(i).array() * 1.0000001 + 1e-9 * double(i)).matrix();
  const AabbTree<double> tree(m);
  const auto nodes = tree.nodes();
  ASSERT_FALSE(nodes.empty());
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(nodes.data()) % 64, 0u);
  std::vector<int> stack{0};
  std::size_t seen = 0;
  while (!stack.empty()) {
    const int ni = stack.back();
    stack.pop_back();
    const auto& n = nodes[static_cast<std::size_t>(ni)];
    auto below = [&](auto&& self, int k, auto&& fn) -> void {
      const auto& c = nodes[static_cast<std::size_t>(k)];
      if (c.leaf()) {
        for (int i = c.first; i < c.first + c.count; ++i) fn(tree.triangle(static_cast<std::size_t>(i)));
        return;
      }
      self(self, c.first, fn);
      self(self, c.first + 1, fn);
    };
    below(below, ni, [&](const AabbTree<double>::Triangle& t) {
      for (const Vec3<double>* p : {&t.a, &t.b, &t.c})
        for (int k = 0; k < 3; ++k) {
          ASSERT_LE(double(n.lo[static_cast<std::size_t>(k)]), (*p)[k]);
          ASSERT_GE(double(n.hi[static_cast<std::size_t>(k)]), (*p)[k]);
        }
    });
    if (n.leaf()) {
      seen += static_cast<std::size_t>(n.count);
    } else {
      ASSERT_EQ(n.first % 2, 0);
      stack.push_back(n.first);
      stack.push_back(n.first + 1);
    }
  }
  EXPECT_EQ(seen, tree.num_faces());
  // The whole-mesh box stays exact (double), not the float-rounded root box.
  Vec3<double> lo = Vec3<double>::Constant(1e300), hi = -lo;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    lo = lo.cwiseMin(Vec3<double>(m.V.row(i).transpose()));
    hi = hi.cwiseMax(Vec3<double>(m.V.row(i).transpose()));
  }
  EXPECT_EQ(tree.bounds().min(), lo);
  EXPECT_EQ(tree.bounds().max(), hi);
}
