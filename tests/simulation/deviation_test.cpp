// Signed deviation, its statistics and the deviation map on smooth phantoms with known answers.
#include <gtest/gtest.h>

#include <filesystem>

#include "simulation/shapes.hpp"
#include "toothprep/io/ply.hpp"
#include "toothprep/simulation/deviation.hpp"
#include "toothprep/simulation/deviation_map.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

namespace {
TriMesh<double> offset_along_normals(const TriMesh<double>& m, double d) {
  TriMesh<double> o = m;
  const auto N = sim_test::vertex_normals(m);
  o.V += d * N;
  return o;
}
}  // namespace

// A mesh against itself: every area-uniform sample lies on the mesh, so every deviation is 0.
TEST(Deviation, MeshAgainstItselfIsZero) {
  const auto m = sim_test::blob(4);
  const auto r = signed_deviation<double>(m, m);
  EXPECT_EQ(r.stats.count, 20000u);
  EXPECT_LT(r.stats.rmse_mm, 1e-12);
  EXPECT_LT(std::max(std::abs(r.stats.min_mm), std::abs(r.stats.max_mm)), 1e-12);
  EXPECT_EQ(r.convention, std::string(kDeviationConvention));
}

// A sphere of radius 5 (20480 faces) against its copy offset by +0.1 mm along the vertex normals:
// +0.1 (material left) everywhere to 1e-3; offset by −0.1: −0.1 (over-reduction).
TEST(Deviation, OffsetSphereGivesOffset) {
  TriMesh<double> m = sim_test::unit_icosphere(5);
  m.V *= 5.0;
  for (double off : {0.1, -0.1}) {
    const auto o = offset_along_normals(m, off);
    for (auto mode : {SampleMode::area_uniform, SampleMode::vertices}) {
      const auto r = signed_deviation<double>(m, o, Isometry3<double>::Identity(), SamplingOptions<double>{.mode = mode});
      EXPECT_NEAR(r.stats.min_mm, off, 1e-3);
      EXPECT_NEAR(r.stats.max_mm, off, 1e-3);
      EXPECT_NEAR(r.stats.rmse_mm, 0.1, 1e-3);
      EXPECT_NEAR(r.stats.p90_abs_mm, 0.1, 1e-3);
      EXPECT_NEAR(r.stats.mean_mm, off, 1e-3);
    }
  }
}

// The smooth blob offset along its normals by 0.1 mm: 0.1 ± 1e-3 as well (curvature varies).
TEST(Deviation, OffsetBlobGivesOffset) {
  const auto m = sim_test::blob(5);
  const auto r = signed_deviation<double>(m, offset_along_normals(m, 0.1));
  EXPECT_NEAR(r.stats.min_mm, 0.1, 1e-3);
  EXPECT_NEAR(r.stats.max_mm, 0.1, 1e-3);
}

// Statistics by hand: values {-0.3, -0.1, 0, 0.1, 0.2, 0.4, 0.5, 0.6, 0.7, 1.0}.
TEST(Deviation, StatsByHand) {
  const std::vector<double> v{-0.3, -0.1, 0, 0.1, 0.2, 0.4, 0.5, 0.6, 0.7, 1.0};
  const auto st = deviation_stats(v, {}, 0.5, 10);
  EXPECT_EQ(st.count, 10u);
  EXPECT_DOUBLE_EQ(st.min_mm, -0.3);
  EXPECT_DOUBLE_EQ(st.max_mm, 1.0);
  double s2 = 0;
  for (double x : v) s2 += x * x;
  EXPECT_NEAR(st.rmse_mm, std::sqrt(s2 / 10), 1e-15);
  EXPECT_DOUBLE_EQ(st.p90_abs_mm, 0.7);   // 9th of 10 sorted |values|
  EXPECT_EQ(st.histogram.above, 3u);      // 0.6, 0.7, 1.0
  EXPECT_EQ(st.histogram.below, 0u);
  std::size_t total = st.histogram.below + st.histogram.above;
  for (auto c : st.histogram.counts) total += c;
  EXPECT_EQ(total, 10u);
  EXPECT_EQ(st.histogram.edges_mm.size(), 11u);
}

// Same seed, same samples; exclusion by points removes the samples near them.
TEST(Deviation, SeededAndExclusion) {
  const auto m = sim_test::blob(3);
  const auto a = sample_surface<double>(m, SamplingOptions<double>{.samples = 500, .seed = 3});
  const auto b = sample_surface<double>(m, SamplingOptions<double>{.samples = 500, .seed = 3});
  EXPECT_TRUE(a.points == b.points);
  const AabbTree<double> tree(m);
  DeviationOptions<double> opt;
  opt.exclude_points = {Vec3<double>(a.points.row(0).transpose())};
  opt.exclude_radius_mm = 1.0;
  const auto r = signed_deviation(a, tree, Isometry3<double>::Identity(), opt);
  EXPECT_FALSE(r.used[0]);
  EXPECT_LT(r.stats.count, 500u);
  EXPECT_GT(r.stats.count, 400u);
}

// The map colours the offset sphere uniformly red (material left) at +range and writes a PLY.
TEST(DeviationMap, ColoursLegendAndPly) {
  TriMesh<double> m = sim_test::unit_icosphere(3);
  m.V *= 5.0;
  const AabbTree<double> tree(offset_along_normals(m, 0.3));
  const auto map = deviation_map(m, tree, Isometry3<double>::Identity(), DeviationMapOptions<double>{.range_mm = 0.3});
  ASSERT_EQ(map.colours.rows(), m.V.rows());
  for (Eigen::Index i = 0; i < map.colours.rows(); ++i) {
    EXPECT_NEAR(int(map.colours(i, 0)), 180, 1);
    EXPECT_NEAR(int(map.colours(i, 2)), 38, 1);
  }
  ASSERT_EQ(map.legend.size(), 7u);
  EXPECT_DOUBLE_EQ(map.legend.front().value_mm, -0.3);
  EXPECT_EQ(map.legend.front().rgb, (std::array<std::uint8_t, 3>{59, 76, 192}));
  EXPECT_EQ(map.legend[3].rgb, (std::array<std::uint8_t, 3>{221, 221, 221}));
  EXPECT_NE(map.legend_text.find("over-reduction"), std::string::npos);
  EXPECT_EQ(deviation_colour(-1.0, 0.3), (std::array<std::uint8_t, 3>{59, 76, 192}));   // clamped
  const auto path = std::filesystem::temp_directory_path() / "toothprep_simulation_map_test.ply";
  write_deviation_map_ply(path, m, map);
  const auto back = read_ply_with_colours(path);
  EXPECT_EQ(back.mesh.V.rows(), m.V.rows());
  ASSERT_EQ(back.colours.rows(), m.V.rows());
  EXPECT_EQ(int(back.colours(0, 0)), int(map.colours(0, 0)));
  std::filesystem::remove(path);
  std::filesystem::remove(path.string() + ".legend.txt");
}

// The sign follows the side of the prepared solid, not the design's normal, where the two disagree: a
// sphere of radius 5 is the prepared tooth (uncut stock); a design sample 0.3 mm inside it whose
// normal points inward (the far wall of a fin thinner than the bur, standing in that stock) has
// material left, +0.3; a sample 0.2 mm outside with the same inward normal is over-reduced, −0.2.
// Samples whose normal agrees with the radial direction keep the usual sign.
TEST(Deviation, SignComesFromTheSideOfThePreparedSolidAcrossAThinFeature) {
  TriMesh<double> m = sim_test::unit_icosphere(5);
  m.V *= 5.0;
  const AabbTree<double> tree(m);
  const Vec3<double> u = Vec3<double>(1, 2, 3).normalized();
  SurfaceSamples<double> s;
  s.points.resize(4, 3);
  s.normals.resize(4, 3);
  s.points.row(0) = (4.7 * u).transpose(), s.normals.row(0) = (-u).transpose();
  s.points.row(1) = (5.2 * u).transpose(), s.normals.row(1) = (-u).transpose();
  s.points.row(2) = (4.7 * u).transpose(), s.normals.row(2) = u.transpose();
  s.points.row(3) = (5.2 * u).transpose(), s.normals.row(3) = u.transpose();
  const auto r = signed_deviation(s, tree);
  EXPECT_NEAR(r.signed_mm[0], 0.3, 2e-3);
  EXPECT_NEAR(r.signed_mm[1], -0.2, 2e-3);
  EXPECT_NEAR(r.signed_mm[2], 0.3, 2e-3);
  EXPECT_NEAR(r.signed_mm[3], -0.2, 2e-3);
}

// Inside a prepared solid with a re-entrant edge, the closest point of the surface can be that edge,
// off to the side of every face's normal line; the sign must still say "material left". The prepared
// solid is an L-shaped prism (the square [0,2]×[0,2] without its corner [1,2]×[1,2], z in [0,1]); a
// sample at (0.7, 0.7, 0.5) lies inside it, 0.424 mm from the re-entrant edge x = y = 1, whichever way
// the design's normal there points.
TEST(Deviation, SignInsideARecessIsMaterialLeftWhateverTheDesignNormal) {
  TriMesh<double> m;
  const double L[6][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  m.V.resize(12, 3);
  for (int i = 0; i < 6; ++i) {
    m.V.row(i) << L[i][0], L[i][1], 0;
    m.V.row(i + 6) << L[i][0], L[i][1], 1;
  }
  std::vector<Eigen::RowVector3i> f;
  for (int i = 0; i < 6; ++i) {  // walls, outward (the polygon runs counter-clockwise seen from +z)
    const int j = (i + 1) % 6;
    f.push_back({i, j, j + 6});
    f.push_back({i, j + 6, i + 6});
  }
  for (const auto& t : {Eigen::RowVector3i(0, 1, 2), Eigen::RowVector3i(0, 2, 3), Eigen::RowVector3i(0, 3, 4), Eigen::RowVector3i(0, 4, 5)}) {
    f.push_back({t[0], t[2], t[1]});              // bottom, facing −z
    f.push_back({t[0] + 6, t[1] + 6, t[2] + 6});  // top, facing +z
  }
  m.F.resize(Eigen::Index(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(Eigen::Index(i)) = f[i];
  const AabbTree<double> tree(m);
  const Vec3<double> d = Vec3<double>(1, 1, 0).normalized();
  SurfaceSamples<double> s;
  s.points.resize(2, 3);
  s.normals.resize(2, 3);
  s.points.row(0) << 0.7, 0.7, 0.5;
  s.points.row(1) << 0.7, 0.7, 0.5;
  s.normals.row(0) = (-d).transpose();
  s.normals.row(1) = d.transpose();
  const auto r = signed_deviation(s, tree);
  EXPECT_NEAR(r.signed_mm[0], 0.3 * std::sqrt(2.0), 1e-9) << "design normal pointing away from the edge";
  EXPECT_NEAR(r.signed_mm[1], 0.3 * std::sqrt(2.0), 1e-9) << "design normal pointing at the edge";
}
