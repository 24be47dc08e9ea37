// finishing_line on synthetic preparations (surface of revolution: finishing line = the ring r = 5 at
// z = 0), degenerate meshes, and (in phantom_cases_test.cpp) the phantom cases.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "analysis/synthetic.hpp"
#include "toothprep/analysis/finishing_line.hpp"

using namespace toothprep;
using namespace toothprep::test;

namespace {
// Signed area of the loop projected on the plane normal to u, by the shoelace formula in a basis.
double signed_area(const MatX3<double>& P, const Eigen::Vector3d& u) {
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  double a = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose(), q = P.row((i + 1) % P.rows()).transpose();
    a += p.dot(e1) * q.dot(e2) - q.dot(e1) * p.dot(e2);
  }
  return a / 2;
}
}  // namespace

TEST(FinishingLine, SyntheticPrepRingIsTheLoopCounterClockwiseFromPlusZ) {
  const SynthPrep sp;
  const auto m = sp.mesh();
  const auto topo = build_topology(m);
  const auto fl = finishing_line(m, topo, Vec3<double>(0, 0, 1));
  ASSERT_EQ(fl.points.rows(), sp.n);
  EXPECT_TRUE(fl.holes.empty());
  EXPECT_TRUE(fl.axis_given);
  const double n = sp.n;
  // The ring polygon: n vertices on r = 5 at z = 0, area n/2 r² sin(2π/n), perimeter 2 n r sin(π/n).
  EXPECT_NEAR(fl.area_mm2, n / 2 * 25 * std::sin(2 * std::numbers::pi / n), 1e-9);
  EXPECT_NEAR(fl.perimeter_mm, 2 * n * 5 * std::sin(std::numbers::pi / n), 1e-9);
  EXPECT_GT(signed_area(fl.points, Eigen::Vector3d::UnitZ()), 0);
  for (Eigen::Index i = 0; i < fl.points.rows(); ++i) {
    EXPECT_NEAR(fl.points.row(i).head<2>().norm(), 5.0, 1e-12);
    EXPECT_EQ(fl.points(i, 2), 0.0);
    EXPECT_EQ((fl.points.row(i) - m.V.row(fl.vertex_ids[static_cast<std::size_t>(i)])).norm(), 0.0);
  }
  EXPECT_NEAR(fl.centroid.norm(), 0.0, 1e-12);
  EXPECT_NEAR(fl.vertex_mean.norm(), 0.0, 1e-12);
  EXPECT_EQ(fl.resampled.rows(), 0);
}

TEST(FinishingLine, ReversedAxisReversesTheOrder) {
  const auto m = SynthPrep{}.mesh();
  const auto topo = build_topology(m);
  const auto up = finishing_line(m, topo, Vec3<double>(0, 0, 1));
  const auto down = finishing_line(m, topo, Vec3<double>(0, 0, -2));
  ASSERT_EQ(up.vertex_ids.size(), down.vertex_ids.size());
  EXPECT_EQ(up.vertex_ids[0], down.vertex_ids[0]);
  for (std::size_t i = 1; i < up.vertex_ids.size(); ++i)
    EXPECT_EQ(up.vertex_ids[i], down.vertex_ids[up.vertex_ids.size() - i]);
  EXPECT_GT(signed_area(down.points, -Eigen::Vector3d::UnitZ()), 0);
  EXPECT_NEAR(down.axis.z(), -1.0, 1e-15);
}

TEST(FinishingLine, ArbitraryScanFramesAndNoAxisForm) {
  std::mt19937_64 rng(7);
  const auto m0 = SynthPrep{}.mesh();
  for (int trial = 0; trial < 8; ++trial) {
    const auto X = random_frame(rng, 25.0 * trial / 7 * std::numbers::pi / 180);
    const auto m = transformed(m0, X);
    const auto topo = build_topology(m);
    const Eigen::Vector3d z = X.linear().col(2);
    const auto fl = finishing_line(m, topo, Vec3<double>(z));
    EXPECT_GT(signed_area(fl.points, z), 0) << "trial " << trial;
    EXPECT_NEAR((fl.centroid - X.translation()).norm(), 0.0, 1e-9);
    // Without an axis: the loop's plane normal, pointing towards the tooth (+z of the design).
    const auto fl2 = finishing_line(m, topo);
    EXPECT_FALSE(fl2.axis_given);
    EXPECT_LT(angle_deg(fl2.axis, z), 1e-6) << "trial " << trial;
    EXPECT_EQ(fl2.vertex_ids, fl.vertex_ids);
    EXPECT_NEAR(fl2.area_mm2, fl.area_mm2, 1e-9);
  }
}

TEST(FinishingLine, ResamplingIsEvenAndOnTheLoop) {
  const auto m = SynthPrep{}.mesh();
  const auto fl = finishing_line(m, build_topology(m), Vec3<double>(0, 0, 1), FinishingLineOptions<double>{.spacing_mm = 0.1});
  const double L = fl.perimeter_mm;
  const auto n = fl.resampled.rows();
  EXPECT_EQ(n, static_cast<Eigen::Index>(std::round(L / 0.1)));
  EXPECT_EQ((fl.resampled.row(0) - fl.points.row(0)).norm(), 0.0);
  // Chord lengths equal the arc step except across polygon corners (shorter by at most step²·κ).
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = (fl.resampled.row((i + 1) % n) - fl.resampled.row(i)).norm();
    EXPECT_NEAR(d, L / static_cast<double>(n), 2e-3);
    // every resampled point lies on the polygon (between r·cos(π/n_ring) and r) at z = 0
    const double r = fl.resampled.row(i).head<2>().norm();
    EXPECT_LE(r, 5.0 + 1e-12);
    EXPECT_GE(r, 5.0 * std::cos(std::numbers::pi / 96) - 1e-12);
    EXPECT_NEAR(fl.resampled(i, 2), 0.0, 1e-15);
  }
  EXPECT_GT(signed_area(fl.resampled, Eigen::Vector3d::UnitZ()), 0);
}

TEST(FinishingLine, ClosedSurfaceIsAnInputErrorWithTheExactMessage) {
  // Close the synthetic preparation with its bottom disc (reversed faces, normals −z).
  const SynthPrep sp;
  auto m = sp.mesh();
  TriMesh<double> bottom = disc(sp.R, sp.n);
  for (Eigen::Index f = 0; f < bottom.F.rows(); ++f) std::swap(bottom.F(f, 1), bottom.F(f, 2));
  // Reuse the preparation's ring vertices for the bottom so the result is watertight.
  TriMesh<double> closed = m;
  const auto nv = closed.V.rows();
  closed.V.conservativeResize(nv + 1, 3);
  closed.V.row(nv) << 0, 0, 0;
  closed.F.conservativeResize(m.F.rows() + sp.n, 3);
  for (int j = 0; j < sp.n; ++j) closed.F.row(m.F.rows() + j) << (j + 1) % sp.n, j, static_cast<int>(nv);
  const auto topo = build_topology(closed);
  ASSERT_TRUE(topo.closed());
  try {
    finishing_line(closed, topo, Vec3<double>(0, 0, 1));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "the prepared tooth is a closed surface; a full-crown preparation must be open, with the "
                 "finishing line as its boundary");
  }
  EXPECT_THROW(finishing_line(closed, topo), InputError);
  const TriMesh<double> empty;
  EXPECT_THROW(finishing_line(empty, build_topology(empty)), InputError);
  EXPECT_THROW(finishing_line(m, build_topology(m), Vec3<double>(0, 0, 0)), InputError);
}

TEST(FinishingLine, TwoBoundaryLoopsReportTheSmallerAsAHole) {
  // Cut a hole into the occlusal table: faces with centroid within 1 mm of (1.5, 0, top).
  const SynthPrep sp;
  const auto m = remove_faces(sp.mesh(), [](const Eigen::Vector3d& c) {
    return c.z() > 3.9 && std::hypot(c.x() - 1.5, c.y()) < 1.0;
  });
  const auto topo = build_topology(m);
  ASSERT_EQ(topo.boundary_loops.size(), 2u);
  for (const bool with_axis : {true, false}) {
    const auto fl = with_axis ? finishing_line(m, topo, Vec3<double>(0, 0, 1)) : finishing_line(m, topo);
    ASSERT_EQ(fl.points.rows(), sp.n);
    for (Eigen::Index i = 0; i < fl.points.rows(); ++i) EXPECT_NEAR(fl.points.row(i).head<2>().norm(), 5.0, 1e-12);
    ASSERT_EQ(fl.holes.size(), 1u);
    const auto& h = fl.holes[0];
    EXPECT_NEAR(h.centroid.x(), 1.5, 0.25);
    EXPECT_NEAR(h.centroid.y(), 0.0, 0.25);
    EXPECT_NEAR(h.centroid.z(), sp.fillet_centre().z + sp.fillet, 1e-9);
    // A hole of radius about 1 mm (a jagged triangle-edge outline): area about π, perimeter about 2π.
    EXPECT_GT(h.area_mm2, 2.0);
    EXPECT_LT(h.area_mm2, 5.0);
    EXPECT_NEAR(h.projected_area_mm2, h.area_mm2, 1e-9);
    EXPECT_GT(h.perimeter_mm, 5.0);
    EXPECT_EQ(h.points.rows(), static_cast<Eigen::Index>(h.vertex_ids.size()));
  }
}

TEST(FinishingLine, FlatDiscAndSingleTriangle) {
  const auto d = disc(3.0, 32);
  const auto fd = finishing_line(d, build_topology(d));
  EXPECT_EQ(fd.points.rows(), 32);
  EXPECT_NEAR(fd.axis.z(), 1.0, 1e-15);  // flat: the faces' own side
  EXPECT_NEAR(fd.area_mm2, 16 * 9 * std::sin(2 * std::numbers::pi / 32), 1e-12);
  const auto t = single_triangle();
  const auto ft = finishing_line(t, build_topology(t), Vec3<double>(0, 0, 1));
  EXPECT_EQ(ft.vertex_ids, (std::vector<int>{0, 1, 2}));
  EXPECT_NEAR(ft.area_mm2, 1.0, 1e-15);
  const auto ft2 = finishing_line(t, build_topology(t), Vec3<double>(0, 0, -1));
  EXPECT_EQ(ft2.vertex_ids, (std::vector<int>{0, 2, 1}));
  // Seen edge-on the loop still is the only one.
  const auto ft3 = finishing_line(t, build_topology(t), Vec3<double>(1, 0, 0));
  EXPECT_EQ(ft3.vertex_ids.size(), 3u);
  EXPECT_EQ(ft3.area_mm2, 0.0);
}

TEST(FinishingLine, FloatMatchesDouble) {
  const auto md = SynthPrep{}.mesh();
  const auto mf = to_trimesh<float>(md);
  const auto fd = finishing_line(md, build_topology(md), Vec3<double>(0, 0, 1));
  const auto ff = finishing_line(mf, build_topology(mf), Vec3<float>(0, 0, 1), FinishingLineOptions<float>{.spacing_mm = 0.2f});
  static_assert(std::is_same_v<decltype(ff.points), MatX3<float>>);
  EXPECT_EQ(ff.vertex_ids, fd.vertex_ids);
  EXPECT_NEAR(ff.area_mm2, fd.area_mm2, 1e-4 * fd.area_mm2);
  EXPECT_GT(ff.resampled.rows(), 100);
}

// ---- Phantom cases (analysis/phantoms.hpp): 4 kinds × tilts 0°, 12.5°, 25°, arbitrary scan frames.
#include "analysis/phantoms.hpp"

TEST(FinishingLinePhantom, EqualsTheGeneratedPolylineToOneNanometre) {
  for (ToothKind kind : kKinds)
    for (int t = 0; t < 3; ++t) {
      const auto& pc = phantom_case(kind, t);
      const std::string what = std::string(to_string(kind)) + " tilt " + std::to_string(kTilts[t]);
      const auto topo = build_topology(pc.prepared);
      for (const bool with_axis : {true, false}) {
        const auto fl = with_axis ? finishing_line(pc.prepared, topo, Vec3<double>(pc.insertion_axis_S))
                                  : finishing_line(pc.prepared, topo);
        EXPECT_TRUE(fl.holes.empty()) << what;
        const auto& G = pc.finishing_line_S;
        ASSERT_EQ(fl.points.rows(), G.rows()) << what;
        // Same closed polyline, same direction (counter-clockwise seen from +z of the tooth frame),
        // up to the choice of the first vertex.
        const Eigen::Index n = G.rows();
        Eigen::Index shift = -1;
        for (Eigen::Index s = 0; s < n && shift < 0; ++s)
          if ((fl.points.row(s) - G.row(0)).norm() < 1e-6) shift = s;
        ASSERT_GE(shift, 0) << what;
        double worst = 0;
        for (Eigen::Index i = 0; i < n; ++i) worst = std::max(worst, (fl.points.row((i + shift) % n) - G.row(i)).norm());
        EXPECT_LT(worst, 1e-6) << what << (with_axis ? " (axis)" : " (no axis)");
        if (!with_axis) {
          EXPECT_LT(angle_deg(fl.axis, pc.insertion_axis_S), 30.0) << what;  // the margin's own plane
        }
      }
    }
}
