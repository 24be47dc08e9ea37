// Stocks from meshes and surfaces from dexels: volumes, closedness and wall accuracy.
#include <gtest/gtest.h>

#include <numbers>

#include "simulation/shapes.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/simulation/dexel_surface.hpp"
#include "toothprep/simulation/removal.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

// A sphere of radius 3 (icosphere, 5120 faces) cast into dexels: the volume is the mesh's own volume
// within the grid bound (band of half-width d/√2 around the outline times the height, bounded by
// surface area · d), the three families agree, no row is inconsistent.
TEST(DexelStock, SphereMeshVolume) {
  TriMesh<double> m = sim_test::unit_icosphere(4);
  m.V *= 3.0;
  const double exact = sim_test::mesh_volume(m);
  const double d = 0.05;
  const auto vol = make_mesh_stock(m, StockOptions<double>{.resolution_mm = d});
  EXPECT_EQ(vol.inconsistent_rows, 0u);
  EXPECT_NEAR(vol.volume_mm3(), exact, 4 * std::numbers::pi * 9 * d * 0.1);
  // x-dexel volume agrees.
  double vx = 0;
  for (const auto& r : vol.family[0].rows) vx += simulation::detail::total_length(r);
  vx *= d * d;
  EXPECT_NEAR(vx, exact, 4 * std::numbers::pi * 9 * d * 0.1);
}

// Rays through shared vertices and edges (a grid-aligned octahedron: vertices on grid lines) are
// counted once: every row closes and the volume is right.
TEST(DexelStock, RaysThroughVerticesAndEdges) {
  TriMesh<double> m;
  m.V.resize(6, 3);
  m.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  m.F.resize(8, 3);
  m.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  const auto vol = make_mesh_stock(m, StockOptions<double>{.resolution_mm = 0.05});
  EXPECT_EQ(vol.inconsistent_rows, 0u);
  EXPECT_NEAR(vol.volume_mm3(), 4.0 / 3.0, 0.02);
  const auto& f = vol.family[2];
  const int i0 = vol.grid.index_floor(0, 1e-9), j0 = vol.grid.index_floor(1, 1e-9);
  const auto& axis = f.rows[f.row(j0, i0)];
  ASSERT_EQ(axis.size(), 2u);   // the ray through the apexes (0, 0, ±1): one interval
  EXPECT_NEAR(axis[0], -1.0, 1e-12);
  EXPECT_NEAR(axis[1], 1.0, 1e-12);
}

// The surface of a box stock is closed, outward, encloses the box volume and has its vertices on
// the box faces (flat faces are exact; the 12 edges are rounded within one cell).
TEST(DexelSurface, BoxIsClosedAndExact) {
  Eigen::AlignedBox<double, 3> b(Vec3<double>(0.013, 0.007, 0.011), Vec3<double>(2.013, 1.507, 1.011));
  const auto vol = make_box_stock(b, StockOptions<double>{.resolution_mm = 0.05});
  const auto mesh = extract_surface(vol);
  const auto topo = build_topology(mesh);
  EXPECT_TRUE(topo.closed());
  EXPECT_TRUE(topo.orientation_consistent);
  const double v = sim_test::mesh_volume(mesh);
  EXPECT_NEAR(v, 3.0, 3.0 * 0.05);   // edges and corners rounded by < 1 cell
  EXPECT_GT(v, 0);
  // Vertices away from the box edges lie on the faces to rounding.
  int face_vertices = 0;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    const Vec3<double> p = mesh.V.row(i).transpose();
    const Vec3<double> dlo = p - b.min(), dhi = b.max() - p;
    int near_faces = 0;
    double dmin = 1e9;
    for (int a = 0; a < 3; ++a) {
      const double da = std::min(std::abs(dlo[a]), std::abs(dhi[a]));
      dmin = std::min(dmin, da);
      if (da < 0.1) ++near_faces;
    }
    if (near_faces == 1) {
      ++face_vertices;
      EXPECT_LT(dmin, 1e-12) << p.transpose();
    }
  }
  EXPECT_GT(face_vertices, 1000);
}

// A flat-end bur plunged into a box leaves a cylindrical hole: the hole's wall vertices lie on the
// cylinder r = R within the chord sagitta of a cell (d²/(4R)) — exact crossings from the x/y dexels.
TEST(DexelSurface, CylindricalHoleWallIsExact) {
  Eigen::AlignedBox<double, 3> b(Vec3<double>(0, 0, 0), Vec3<double>(4, 4, 3));
  auto vol = make_box_stock(b, StockOptions<double>{.resolution_mm = 0.02});
  Toolpath<double> tp;
  tp.cutter = CutterSpec{CutterKind::flat, 0.5, 4.0, 0, 0};
  tp.points.resize(1);
  tp.points[0].p_T = {2.0031, 1.9967, 1.0};
  sweep_toolpath(vol, tp);
  const auto mesh = extract_surface(vol);
  EXPECT_TRUE(build_topology(mesh).closed());
  int wall = 0;
  const double d = 0.02, R = 0.5;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    const Vec3<double> p = mesh.V.row(i).transpose();
    if (p.z() < 1.0 + 2 * d || p.z() > 3.0 - 2 * d) continue;
    const double r = std::hypot(p.x() - 2.0031, p.y() - 1.9967);
    if (r > 1.0) continue;
    ++wall;
    EXPECT_NEAR(r, R, d * d / (4 * R) + 1e-9) << p.transpose();
  }
  EXPECT_GT(wall, 1000);
  // The enclosed volume is the box minus the hole.
  EXPECT_NEAR(sim_test::mesh_volume(mesh), 48.0 - std::numbers::pi * R * R * 2.0, 0.05);
}

// Stock, sweep and surface do not depend on the thread count: the same rows and, bit for bit, the
// same mesh for 1, 2, 3 and 7 threads (a mesh stock, a ball-end loop cut through it).
TEST(DexelSurface, IdenticalForAnyThreadCount) {
  const TriMesh<double> m = sim_test::blob(4);   // about 10 × 9 × 7 mm
  Toolpath<double> tp;
  tp.cutter = CutterSpec{CutterKind::ball, 0.5, 4.0, 0.5, 0};
  for (int i = 0; i < 200; ++i) {
    const double a = i * 0.06;
    ToolpathPoint<double> p;
    p.p_T = {4.2 * std::cos(a), 3.6 * std::sin(a), 6.5 - 0.01 * i};
    p.feed_mm_s = 1;
    tp.points.push_back(p);
  }
  std::vector<DexelVolume<double>> vols;
  std::vector<TriMesh<double>> meshes;
  for (const int t : {1, 2, 3, 7}) {
    auto vol = make_mesh_stock(m, StockOptions<double>{.resolution_mm = 0.05, .threads = t});
    sweep_toolpath(vol, tp, RemovalOptions<double>{.threads = t});
    meshes.push_back(extract_surface(vol, SurfaceOptions{.threads = t}));
    vols.push_back(std::move(vol));
  }
  EXPECT_GT(meshes[0].F.rows(), 10000);
  EXPECT_TRUE(build_topology(meshes[0]).closed());
  for (std::size_t c = 1; c < vols.size(); ++c) {
    EXPECT_EQ(vols[c].inconsistent_rows, vols[0].inconsistent_rows);
    for (int w = 0; w < 3; ++w) EXPECT_TRUE(vols[c].family[w].rows == vols[0].family[w].rows) << "case " << c << ", family " << w;
    EXPECT_TRUE(meshes[c].V == meshes[0].V) << "case " << c;
    EXPECT_TRUE(meshes[c].F == meshes[0].F) << "case " << c;
  }
}
