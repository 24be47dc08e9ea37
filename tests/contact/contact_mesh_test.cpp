// ContactMesh: every unique edge and vertex is owned by exactly one face; the transform is applied once.
#include <gtest/gtest.h>

#include <bit>

#include "contact/test_meshes.hpp"
#include "toothprep/contact.hpp"

using namespace toothprep;

template <class S>
class ContactMeshTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ContactMeshTyped, Scalars);

TYPED_TEST(ContactMeshTyped, EachEdgeAndVertexOwnedOnce) {
  using S = TypeParam;
  for (const auto& m : {toothprep::testing::synthetic_tooth<S>(16, 9), toothprep::testing::soup<S>(50, 2u)}) {
    const ContactMesh<S> cm(m);
    std::size_t edges = 0, verts = 0;
    for (const auto& f : cm.faces()) {
      edges += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(f.own & 7u)));
      verts += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(f.own >> 3)));
    }
    EXPECT_EQ(edges, cm.num_edges());
    EXPECT_EQ(verts, static_cast<std::size_t>(m.V.rows()));
    EXPECT_EQ(cm.num_faces(), static_cast<std::size_t>(m.F.rows()));
    for (std::size_t i = 0; i < cm.num_faces(); ++i) EXPECT_EQ(cm.position_of(cm.faces()[i].id), static_cast<int>(i));
  }
}

TYPED_TEST(ContactMeshTyped, TransformIntoToolFrameOnce) {
  using S = TypeParam;
  // A wall x = 2 given in a mesh frame rotated 90° about z and shifted: in the tool frame it must be the
  // wall x = 2 again, so a push along +x touches at x = 2 − r.
  const auto wall_T = toothprep::testing::quad<S>({2, -5, -1}, {2, 5, -1}, {2, 5, 5}, {2, -5, 5});
  Isometry3<S> X_TM = Isometry3<S>::Identity();
  X_TM.linear() = Eigen::AngleAxis<S>(S(1.5707963267948966), Vec3<S>::UnitZ()).toRotationMatrix();
  X_TM.translation() = Vec3<S>(1, 2, 3);
  const TriMesh<S> wall_M = transformed(wall_T, Isometry3<S>(X_TM.inverse()));
  const ContactMesh<S> cm(wall_M, X_TM);
  const auto r = push_cutter(FlatEndCutter<S>(S(0.5), S(4)), cm, PushQuery<S>{Vec2<S>(0, 0), Vec2<S>(4, 0), S(0)});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->cl.x(), S(1.5), S(1e-4));
}

namespace {
/// Leaf positions [first, first + count) of every leaf below node i, appended to out.
template <class S>
void leaf_positions(const AabbTree<S>& tree, int i, std::vector<int>& out) {
  const auto& n = tree.nodes()[static_cast<std::size_t>(i)];
  if (n.leaf()) {
    for (int t = n.first; t < n.first + n.count; ++t) out.push_back(t);
    return;
  }
  leaf_positions(tree, n.first, out);
  leaf_positions(tree, n.first + 1, out);
}

/// Every node reachable from the root (skips the tree's padding slot at index 1).
template <class S>
std::vector<int> reachable_nodes(const AabbTree<S>& tree) {
  std::vector<int> out, todo{0};
  while (!todo.empty()) {
    const int i = todo.back();
    todo.pop_back();
    out.push_back(i);
    const auto& n = tree.nodes()[static_cast<std::size_t>(i)];
    if (!n.leaf()) {
      todo.push_back(n.first);
      todo.push_back(n.first + 1);
    }
  }
  return out;
}
}  // namespace

TYPED_TEST(ContactMeshTyped, NodeSlabsAreAnOctagonAroundEveryNodesTriangles) {
  using S = TypeParam;
  // For each node and each of the eight directions N_k (x, x+y, y, y−x, −x, …): N_k·q ≥ min[k] for
  // every vertex q below the node (exactly, in long double), and min[k] is within a few float ulps of
  // the smallest N_k·q of its triangles at the leaves (the octagon is tight, not just safe).
  static constexpr int N[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  for (const auto& m : {toothprep::testing::synthetic_tooth<S>(24, 12), toothprep::testing::soup<S>(200, 5u)}) {
    const ContactMesh<S> cm(m);
    ASSERT_EQ(cm.node_slabs().size(), cm.tree().nodes().size());
    for (const int i : reachable_nodes(cm.tree())) {
      std::vector<int> below;
      leaf_positions(cm.tree(), i, below);
      const auto& slab = cm.node_slabs()[static_cast<std::size_t>(i)].min;
      for (int k = 0; k < 8; ++k) {
        long double lowest = std::numeric_limits<long double>::infinity();
        for (const int t : below) {
          const auto& f = cm.faces()[static_cast<std::size_t>(t)];
          for (const Vec3<S>* q : {&f.a, &f.b, &f.c}) {
            const long double v = N[k][0] * static_cast<long double>(q->x()) + N[k][1] * static_cast<long double>(q->y());
            lowest = std::min(lowest, v);
          }
        }
        EXPECT_LE(static_cast<long double>(slab[static_cast<std::size_t>(k)]), lowest) << "node " << i << " k " << k;
        if (cm.tree().nodes()[static_cast<std::size_t>(i)].leaf()) {
          EXPECT_GE(static_cast<long double>(slab[static_cast<std::size_t>(k)]),
                    lowest - 4 * std::numeric_limits<float>::epsilon() * (1 + std::abs(lowest)));
        }
      }
    }
  }
}

TYPED_TEST(ContactMeshTyped, SlabDirectionBoundsEveryPointAndIsAtLeastTheBoxBound) {
  using S = TypeParam;
  // For unit directions v at every 2° and exactly along the eight slab normals: the octagon's lower
  // bound of v·q is ≤ v·q for every vertex below the node and ≥ the node box's own lower bound
  // (up to rounding), so the push's node bound stays exact and never looser than with boxes.
  const auto m = toothprep::testing::synthetic_tooth<S>(24, 12);
  const ContactMesh<S> cm(m);
  const auto nodes = reachable_nodes(cm.tree());
  const double pi = 3.14159265358979323846;
  std::vector<double> angles;
  for (int d = 0; d < 360; d += 2) angles.push_back(d * pi / 180 + 1e-3);
  for (int k = 0; k < 8; ++k) angles.push_back(k * pi / 4);
  for (const double a : angles) {
    const S vx = S(std::cos(a)), vy = S(std::sin(a));
    const detail::SlabDirection<S> dir(vx, vy);
    EXPECT_GE(dir.alpha, S(-1e-6));
    EXPECT_GE(dir.beta, S(-1e-6));
    for (const int i : nodes) {
      const auto& n = cm.tree().nodes()[static_cast<std::size_t>(i)];
      const S lb = dir.lower(cm.node_slabs()[static_cast<std::size_t>(i)]);
      const S box = std::min(vx * S(n.lo[0]), vx * S(n.hi[0])) + std::min(vy * S(n.lo[1]), vy * S(n.hi[1]));
      // Node boxes and slabs are floats rounded outwards separately: compare to a few float ulps.
      const S tol = S(8) * S(std::numeric_limits<float>::epsilon()) * (1 + std::abs(box));
      EXPECT_GE(lb, box - tol) << "angle " << a << " node " << i;
      std::vector<int> below;
      leaf_positions(cm.tree(), i, below);
      for (const int t : below) {
        const auto& f = cm.faces()[static_cast<std::size_t>(t)];
        for (const Vec3<S>* q : {&f.a, &f.b, &f.c}) EXPECT_LE(lb, vx * q->x() + vy * q->y() + tol);
      }
    }
  }
}
