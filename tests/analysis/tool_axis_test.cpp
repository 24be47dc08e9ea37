// tool_axis: analytic cases (single triangle, flat disc, a tapered synthetic preparation of revolution
// whose true axis is +z), a brute-force oracle over a dense sphere grid, degenerate faces, determinism,
// float and double. Phantom cases are in phantom_cases_test.cpp.
#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <random>

#include "analysis/synthetic.hpp"
#include "toothprep/analysis/detail/sphere.hpp"
#include "toothprep/analysis/tool_axis.hpp"

using namespace toothprep;
using namespace toothprep::test;

namespace {
double smooth_objective(const FaceGeometry<double>& g, const Eigen::Vector3d& z, double k) {
  double f = 0;
  for (Eigen::Index i = 0; i < g.N.rows(); ++i) f += 1.0 / (1.0 + std::exp(-k * z.dot(g.N.row(i).transpose())));
  return f;
}
}  // namespace

TEST(ToolAxis, SingleTriangleGivesItsNormal) {
  const auto m = single_triangle();
  const auto r = tool_axis(m, face_geometry(m));
  EXPECT_LT(angle_deg(r.axis, Eigen::Vector3d::UnitZ()), 1e-6);
  EXPECT_EQ(r.covered_faces, 1);
  EXPECT_EQ(r.usable_faces, 1);
  EXPECT_TRUE(r.undercut.empty());
  EXPECT_NEAR(r.objective, 1.0 / (1.0 + std::exp(-100.0)), 1e-12);
  EXPECT_TRUE(r.converged);
}

TEST(ToolAxis, FlatDiscInAnyFrameGivesItsNormal) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 4; ++trial) {
    const auto X = random_frame(rng, 0.3 * trial);
    const auto m = transformed(disc(), X);
    const auto r = tool_axis(m, face_geometry(m));
    EXPECT_LT(angle_deg(r.axis, X.linear().col(2)), 1e-6) << "trial " << trial;
    EXPECT_EQ(r.fraction_by_count, 1.0);
    EXPECT_EQ(r.fraction_by_area, 1.0);
  }
}

TEST(ToolAxis, TaperedPreparationTiltedInScanFramesGivesItsAxis) {
  // A surface of revolution about +z with 5° walls: by symmetry the optimum of (2) is +z.
  std::mt19937_64 rng(11);
  const auto m0 = SynthPrep{}.mesh();
  for (int trial = 0; trial < 6; ++trial) {
    const double tilt = 25.0 * trial / 5 * std::numbers::pi / 180;
    const auto X = random_frame(rng, tilt);
    const auto m = transformed(m0, X);
    for (const bool area : {false, true}) {
      const auto r = tool_axis(m, face_geometry(m), ToolAxisOptions<double>{.area_weighted = area});
      EXPECT_LT(angle_deg(r.axis, X.linear().col(2)), 0.05) << "trial " << trial << " area " << area;
      EXPECT_TRUE(r.undercut.empty());
      EXPECT_EQ(r.covered_faces, static_cast<int>(m.F.rows()));
      EXPECT_TRUE(r.skipped_faces.empty());
    }
  }
}

TEST(ToolAxis, ResultBeatsABruteForceGrid) {
  // Oracle: (2) on 20000 Fibonacci directions; the optimiser must be at least as good as the best.
  SynthPrep sp;
  sp.n = 40;
  sp.step = 0.4;
  // Make it asymmetric: remove a sector of the occlusal table and tilt the mesh.
  const auto m = transformed(remove_faces(sp.mesh(), [](const Eigen::Vector3d& c) { return c.z() > 3.9 && c.x() > 1.0; }),
                             Isometry3<double>(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 0).normalized())));
  const auto g = face_geometry(m);
  const auto r = tool_axis(m, g);
  double best = -1;
  for (const auto& z : analysis::detail::fibonacci_sphere(20000)) best = std::max(best, smooth_objective(g, z, 100));
  EXPECT_GE(r.objective, best - 1e-9);
  EXPECT_NEAR(r.objective, smooth_objective(g, r.axis, 100), 1e-9);
  // Binary count and fractions agree with a direct count.
  int covered = 0;
  double area = 0;
  for (Eigen::Index f = 0; f < g.N.rows(); ++f)
    if (r.axis.dot(g.N.row(f).transpose()) >= 0) { ++covered; area += g.A(f); }
  EXPECT_EQ(r.covered_faces, covered);
  EXPECT_NEAR(r.fraction_by_area, area / g.A.sum(), 1e-12);
  EXPECT_NEAR(r.objective_bound, static_cast<double>(g.N.rows()), 0);
}

TEST(ToolAxis, FlaredWallIsReportedAsAnUndercut) {
  // Walls leaning outward by 8°: no axis covers every wall face and the shoulder; the report along
  // the chosen axis must list exactly the faces with z·n < −sin(tol) (brute force) with their area.
  SynthPrep sp;
  sp.undercut_deg = 8.0;
  const auto m = sp.mesh();
  const auto g = face_geometry(m);
  const auto r = tool_axis(m, g);
  ASSERT_FALSE(r.undercut.empty());
  std::vector<int> expect;
  double area = 0;
  const double lim = -std::sin(1e-6);
  for (Eigen::Index f = 0; f < g.N.rows(); ++f)
    if (r.axis.dot(g.N.row(f).transpose()) < lim) { expect.push_back(static_cast<int>(f)); area += g.A(f); }
  EXPECT_EQ(r.undercut.faces, expect);
  EXPECT_NEAR(r.undercut.area_mm2, area, 1e-9);
  EXPECT_LT(r.fraction_by_count, 1.0);
  EXPECT_GE(r.covered_faces, static_cast<int>(g.N.rows() - expect.size()));
}

TEST(ToolAxis, DegenerateAndNaNFacesAreSkippedAndCounted) {
  const SynthPrep sp;
  auto m = sp.mesh();
  auto g = face_geometry(m);
  const auto clean = tool_axis(m, g);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  g.N.row(5) << nan, nan, nan;
  g.N.row(17) << 0, 0, 0;
  g.A(23) = nan;
  g.N.row(40) << std::numeric_limits<double>::infinity(), 0, 0;
  const auto r = tool_axis(m, g);
  EXPECT_EQ(r.skipped_faces, (std::vector<int>{5, 17, 23, 40}));
  EXPECT_EQ(r.usable_faces, static_cast<int>(m.F.rows()) - 4);
  EXPECT_LT(angle_deg(r.axis, clean.axis), 0.05);
  EXPECT_EQ(r.undercut.skipped_faces, r.skipped_faces);
  // A face with a NaN vertex and a collapsed face straight from face_geometry.
  TriMesh<double> bad = m;
  bad.V.row(bad.F(0, 0)) << nan, 0, 0;
  bad.F.row(1) << bad.F(1, 0), bad.F(1, 0), bad.F(1, 1);
  const auto gb = face_geometry(bad);
  const auto rb = tool_axis(bad, gb);
  EXPECT_GE(rb.skipped_faces.size(), 2u);
  EXPECT_TRUE(std::isfinite(rb.axis.norm()));
  // Nothing usable at all is bad input.
  FaceGeometry<double> none = g;
  none.N.setConstant(nan);
  EXPECT_THROW(tool_axis(m, none), InputError);
  EXPECT_THROW(tool_axis(m, g, ToolAxisOptions<double>{.k = 0}), InputError);
  EXPECT_THROW(tool_axis(m, g, ToolAxisOptions<double>{.num_seeds = 0}), InputError);
}

TEST(ToolAxis, DeterministicBitForBit) {
  std::mt19937_64 rng(5);
  const auto m = noisy(transformed(SynthPrep{}.mesh(), random_frame(rng, 0.3)), 0.02, 9);
  const auto g = face_geometry(m);
  const auto a = tool_axis(m, g), b = tool_axis(m, g);
  EXPECT_EQ(a.axis, b.axis);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.undercut.faces, b.undercut.faces);
}

TEST(ToolAxis, FineStageOnBinsMatchesExactStage) {
  // Force the binned fine stage on a small mesh and compare with the exact one.
  std::mt19937_64 rng(8);
  const auto m = noisy(transformed(SynthPrep{}.mesh(), random_frame(rng, 0.2)), 0.01, 4);
  const auto g = face_geometry(m);
  const auto exact = tool_axis(m, g);
  const auto binned = tool_axis(m, g, ToolAxisOptions<double>{.exact_below_faces = 0});
  EXPECT_LT(angle_deg(exact.axis, binned.axis), 1e-3);
}

TEST(ToolAxis, FloatAgreesWithDouble) {
  std::mt19937_64 rng(2);
  const auto md = transformed(SynthPrep{}.mesh(), random_frame(rng, 0.35));
  const auto mf = to_trimesh<float>(md);
  const auto rd = tool_axis(md, face_geometry(md));
  const auto rf = tool_axis(mf, face_geometry(mf));
  static_assert(std::is_same_v<decltype(rf.axis), Vec3<float>>);
  EXPECT_LT(angle_deg(rd.axis, rf.axis.cast<double>()), 0.05);
  EXPECT_TRUE(rf.undercut.empty());
}

// ---- Phantom cases (analysis/phantoms.hpp): 4 kinds × tilts 0°, 12.5°, 25°, arbitrary scan frames.
#include "analysis/phantoms.hpp"

TEST(ToolAxisPhantom, AxisWithinOneDegreeAndNoUndercutOnUndercutFreeDesigns) {
  // Some anterior phantoms carry small incidental undercuts on their incisal plane (the generator
  // reports them in undercut_area_mm2); those are checked for the report, the others for "none".
  int clean = 0;
  for (ToothKind kind : kKinds)
    for (int t = 0; t < 3; ++t) {
      const auto& pc = phantom_case(kind, t);
      const auto g = face_geometry(pc.prepared);
      const auto r = tool_axis(pc.prepared, g);
      const std::string what = std::string(to_string(kind)) + " tilt " + std::to_string(kTilts[t]);
      if (pc.undercut_area_mm2 == 0) {
        ++clean;
        EXPECT_LT(angle_deg(r.axis, pc.insertion_axis_S), 1.0) << what;
        EXPECT_TRUE(r.undercut.empty()) << what << ": " << r.undercut.area_mm2 << " mm²";
        EXPECT_EQ(r.covered_faces, r.usable_faces) << what;
        EXPECT_EQ(r.fraction_by_area, 1.0) << what;
      } else {
        // The optimiser trades a few incisal faces against many near-vertical ones: still close.
        EXPECT_LT(angle_deg(r.axis, pc.insertion_axis_S), 2.5) << what;
        const auto rep = undercut_report(pc.prepared, g, Vec3<double>(pc.insertion_axis_S));
        EXPECT_NEAR(rep.area_mm2, pc.undercut_area_mm2, 0.02 * pc.undercut_area_mm2) << what;
      }
    }
  EXPECT_GE(clean, 7);  // every posterior case at least
}

TEST(ToolAxisPhantom, DeliberateUndercutAreaAlongTheInsertionAxisWithinTwoPercent) {
  // The distal wall leans outward by 3° or 8°; the generator reports the exact area of faces with
  // z·n < 0 along its insertion axis. The report along that axis must match it within 2 %.
  for (ToothKind kind : kKinds)
    for (double uc : {3.0, 8.0}) {
      const auto& pc = undercut_case(kind, uc);
      const std::string what = std::string(to_string(kind)) + " " + std::to_string(uc) + "°";
      const auto g = face_geometry(pc.prepared);
      const auto rep = undercut_report(pc.prepared, g, Vec3<double>(pc.insertion_axis_S));
      ASSERT_GT(pc.undercut_area_mm2, 1.0);
      EXPECT_NEAR(rep.area_mm2, pc.undercut_area_mm2, 0.02 * pc.undercut_area_mm2) << what;
      ASSERT_FALSE(rep.clusters.empty());
      EXPECT_TRUE(rep.bounds.contains(rep.centroid));
      // The largest patch is on the distal (+x of the tooth frame) wall.
      const Eigen::Vector3d c_T = pc.X_ST.inverse() * Eigen::Vector3d(rep.clusters[0].centroid);
      EXPECT_GT(c_T.x(), 1.0) << what;
      const auto r = tool_axis(pc.prepared, g);
      EXPECT_LT(angle_deg(r.axis, pc.insertion_axis_S), 5.0) << what;
      if (!is_posterior(kind)) continue;
      // Posterior designs have no other undercut: one patch, uc deep. The optimiser tilts away
      // from the leaning wall (as eq. (1) asks): a 3° lean is within the 5° half-convergence and
      // disappears; an 8° one shrinks but stays.
      EXPECT_EQ(rep.clusters.size(), 1u) << what;
      EXPECT_NEAR(rep.max_depth_rad * 180 / std::numbers::pi, uc, 0.1) << what;
      if (uc < 5) {
        EXPECT_TRUE(r.undercut.empty()) << what;
      } else {
        EXPECT_FALSE(r.undercut.empty()) << what;
        EXPECT_LE(r.undercut.area_mm2, rep.area_mm2) << what;
      }
    }
}
