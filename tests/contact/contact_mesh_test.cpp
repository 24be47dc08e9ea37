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
