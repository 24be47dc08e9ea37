// Tests of the stages of design_crown_preparation (design/detail/crown_*.hpp) one by one, on shapes
// whose answers are known by hand: a capped synthetic crown of revolution (elliptical sections
// 1.1 × 0.95, flat cervical cap at z = 0, height of contour r = 5 at z = 3, cusp ridge at z = 7.2),
// a straight cylinder, and random footprints against a brute-force oracle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "design/test_shapes.hpp"
#include "toothprep/design/detail/crown_frame.hpp"
#include "toothprep/design/detail/crown_margin.hpp"
#include "toothprep/design/detail/crown_mesh.hpp"
#include "toothprep/design/detail/crown_occlusal.hpp"
#include "toothprep/design/detail/crown_report.hpp"
#include "toothprep/design/detail/crown_walls.hpp"
#include "toothprep/design/detail/cross_section.hpp"
#include "toothprep/design/clinical_crown.hpp"
#include "toothprep/mesh/topology.hpp"

namespace tp = toothprep;
namespace dd = toothprep::design::detail;
using design_test::capped_crown;
using design_test::revolve;

namespace {

/// A closed cylinder of radius r from z = 0 to z = h (flat caps), n segments, turned by half a
/// segment so that the design's rays (θ = 2πj/64) meet its faces mid-edge, not along its edges.
tp::TriMesh<double> cylinder(double r, double h, int n) {
  std::vector<std::pair<double, double>> p{{0.0, 0.0}, {r, 0.0}};
  for (int k = 1; k < 20; ++k) p.push_back({r, h * k / 20});
  p.push_back({r, h});
  p.push_back({0.0, h});
  return revolve(p, n, 1.0, 1.0, std::numbers::pi / n);
}

tp::CrownDesignOptions<double> opts(int nt = 64) { return tp::CrownDesignOptions<double>{.angular_samples = nt, .profile_step_mm = 0.2}; }

/// The original all-pairs footprint clearance (before FootprintIndex): the oracle.
std::vector<double> brute_clearance(const std::vector<double>& r, const std::vector<double>& th, const std::vector<dd::Seg2>& segs) {
  const std::size_t n = r.size();
  std::vector<Eigen::Vector2d> P(n);
  for (std::size_t j = 0; j < n; ++j) P[j] = r[j] * Eigen::Vector2d(std::cos(th[j]), std::sin(th[j]));
  std::vector<double> c(n, 2.0);
  const auto inside = [&](const Eigen::Vector2d& p) {
    bool in = false;
    for (std::size_t i = 0, k = n - 1; i < n; k = i++)
      if ((P[i].y() > p.y()) != (P[k].y() > p.y()) && p.x() < (P[k].x() - P[i].x()) * (p.y() - P[i].y()) / (P[k].y() - P[i].y()) + P[i].x()) in = !in;
    return in;
  };
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector2d &a = P[j], &b = P[(j + 1) % n];
    const Eigen::Vector2d lo = a.cwiseMin(b).array() - 2.0, hi = a.cwiseMax(b).array() + 2.0;
    for (const dd::Seg2& g : segs) {
      if (std::max(g.a.x(), g.b.x()) < lo.x() || std::min(g.a.x(), g.b.x()) > hi.x() || std::max(g.a.y(), g.b.y()) < lo.y() || std::min(g.a.y(), g.b.y()) > hi.y()) continue;
      c[j] = std::min(c[j], dd::segment_distance(a, b, g.a, g.b));
    }
  }
  for (const dd::Seg2& g : segs)
    for (const Eigen::Vector2d* p : {&g.a, &g.b}) {
      if (!inside(*p)) continue;
      std::size_t best = 0;
      double bd = 1e300;
      for (std::size_t j = 0; j < n; ++j) {
        const double d = dd::point_segment_distance(*p, P[j], P[(j + 1) % n]);
        if (d < bd) { bd = d; best = j; }
      }
      c[best] = std::min(c[best], -bd);
    }
  return c;
}

}  // namespace

TEST(CrownStages, ValidateReturnsTheTopologyAndRejectsAZeroAxis) {
  const auto U = capped_crown();
  const tp::Topology t = dd::validate_crown_input(U, opts());
  EXPECT_EQ(t.num_components, 1);
  EXPECT_TRUE(t.boundary_loops.empty());
  auto o = opts();
  o.insertion_axis_S = Eigen::Vector3d::Zero();
  EXPECT_THROW(dd::validate_crown_input(U, o), tp::InputError);
}

TEST(CrownStages, FrameMovesTheToothOntoItsAxis) {
  // The crown tilted by 30° about x and moved: in D its cap lies at z = 0, its top at the crown's
  // height (7.2 mm), its largest radius is the bulge's (5.5 mm mesiodistally), and X_SD maps D back.
  const Eigen::Isometry3d X(Eigen::Translation3d(3, -2, 5) * Eigen::AngleAxisd(std::numbers::pi / 6, Eigen::Vector3d::UnitX()));
  const auto U = design_test::moved(capped_crown(), X);
  const Eigen::Vector3d z = X.linear() * Eigen::Vector3d::UnitZ();
  const auto fr = dd::make_crown_frame(U, z, dd::validate_crown_input(U, opts()), 64);
  EXPECT_NEAR(fr.U.V.col(2).minCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(fr.zmax, 7.2, 1e-9);
  EXPECT_NEAR(fr.rmax, 5.5, 0.05);
  double worst = 0;
  for (Eigen::Index i = 0; i < U.V.rows(); ++i) worst = std::max(worst, (fr.X_SD * Eigen::Vector3d(fr.U.V.row(i).transpose()) - Eigen::Vector3d(U.V.row(i).transpose())).norm());
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR((fr.X_SD.linear().col(2) - z).norm(), 0.0, 1e-12);
  EXPECT_EQ(fr.num_angles(), 64);
  // Radii from the rays: at z = 3 the ellipse 5.5 × 4.75 (to the 96-gon's chord error, ≤ 3 µm·r).
  EXPECT_NEAR(*fr.outer(0, 3.0), 5.5, 0.02);
  EXPECT_NEAR(*fr.outer(16, 3.0), 4.75, 0.02);
  EXPECT_TRUE(fr.side(0, 0.01).has_value());  // just above the cap: the side wall
  EXPECT_FALSE(fr.outer(0, -0.5).has_value());  // below the tooth: nothing
}

TEST(CrownStages, MarginFollowsTheCervicalEndAndMeasuresTheNeighbourGap) {
  // A cylinder r = 4 (128-gon) capped at z = 0: the cervical end is z = 0 all round (the first
  // side hit above the cap), the margin 0.5 mm above it, the finishing-line radius the cylinder's.
  // A neighbour cylinder 0.3 mm away along x: the footprint clearance is 0.3 mm (± the polygons'
  // chord errors, < 0.01 mm); with 0.5 mm requested, the margin cannot help on a straight wall: it
  // is lowered to the floor (0.05 mm above the cervical end) and the clearance stays 0.3.
  const auto U = cylinder(4.0, 7.0, 128);
  auto o = opts(64);
  const auto fr = dd::make_crown_frame(U, Eigen::Vector3d::UnitZ(), dd::validate_crown_input(U, o), 64);
  const auto m0 = dd::design_margin(fr, o);
  ASSERT_TRUE(m0.failure.empty()) << m0.failure;
  for (int j = 0; j < 64; ++j) {
    EXPECT_LE(m0.zc[std::size_t(j)], 1e-3 + 1e-9);
    EXPECT_NEAR(m0.zm[std::size_t(j)] - m0.zc[std::size_t(j)], 0.5, 1e-9);
    EXPECT_NEAR(m0.rm[std::size_t(j)], 4.0, 4.0 * (1 - std::cos(std::numbers::pi / 128)) + 1e-9);
  }
  EXPECT_TRUE(std::isinf(m0.min_neighbour_clearance_mm));
  const Eigen::Isometry3d shift(Eigen::Translation3d(8.3, 0, 0));
  o.neighbours_S = {design_test::moved(U, shift)};
  const auto m1 = dd::design_margin(fr, o);
  ASSERT_TRUE(m1.failure.empty());
  EXPECT_NEAR(m1.min_neighbour_clearance_mm, 0.3, 0.01);
  EXPECT_NEAR(m1.max_lowering_mm, 0.0, 1e-12);
  o.neighbour_clearance_mm = 0.5;
  const auto m2 = dd::design_margin(fr, o);
  EXPECT_NEAR(m2.min_neighbour_clearance_mm, 0.3, 0.01);
  EXPECT_NEAR(m2.min_height_mm, 0.05, 1e-9);
  EXPECT_NEAR(m2.max_lowering_mm, 0.45, 1e-9);
}

TEST(CrownStages, FootprintClearanceMatchesTheBruteForceOracle) {
  // Random star-shaped footprints (r in [3, 5]) against random segment soups around them (some
  // inside, most outside): the indexed clearance equals the all-pairs one exactly.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 16 + int(u(rng) * 80);
    std::vector<double> r(static_cast<std::size_t>(n)), th(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      th[std::size_t(j)] = 2 * std::numbers::pi * j / n;
      r[std::size_t(j)] = 3 + 2 * u(rng);
    }
    std::vector<dd::Seg2> segs;
    const int m = int(u(rng) * 3000);
    for (int k = 0; k < m; ++k) {
      const double rad = 2 + 6 * u(rng), ang = 2 * std::numbers::pi * u(rng);
      const Eigen::Vector2d a = rad * Eigen::Vector2d(std::cos(ang), std::sin(ang));
      const Eigen::Vector2d b = a + 0.6 * Eigen::Vector2d(u(rng) - 0.5, u(rng) - 0.5);
      segs.push_back({a, b});
    }
    const auto want = brute_clearance(r, th, segs);
    const auto got = dd::footprint_edge_clearance(r, th, dd::FootprintIndex(segs));
    ASSERT_EQ(want.size(), got.size());
    for (std::size_t j = 0; j < want.size(); ++j) ASSERT_EQ(want[j], got[j]) << "trial " << trial << " edge " << j;
  }
}

TEST(CrownStages, OcclusalSurfaceIsTheOffsetTopAndKeepsTheWallAboveTheMargin) {
  // A flat-topped cylinder r = 4, h = 7: away from the rim the offset of the top by 1.8 mm (+0.02)
  // is the plane z = 5.18, and the apex (on the axis) is there too, 4.68 mm above the 0.5 mm margin.
  const auto U = cylinder(4.0, 7.0, 128);
  const auto o = opts(64);
  const auto fr = dd::make_crown_frame(U, Eigen::Vector3d::UnitZ(), dd::validate_crown_input(U, o), 64);
  const auto mg = dd::design_margin(fr, o);
  const auto oc = dd::design_occlusal(fr, mg, o);
  ASSERT_TRUE(oc.failure.empty());
  EXPECT_NEAR(oc.apex_z, 7.0 - 1.82, 1e-9);
  EXPECT_NEAR(oc.z(0, 1.5), 7.0 - 1.82, 1e-9);
  EXPECT_NEAR(oc.clearance_mm, 7.0 - 1.82 - mg.zm_max, 1e-9);
  // Everywhere it is held at least min_wall (0.5 mm) above the margin.
  for (int j = 0; j < 64; j += 8)
    for (double r = 0; r <= 4.0; r += 0.5) EXPECT_GE(oc.z(j, r), mg.zm[std::size_t(j)] + 0.5 - 1e-12);
  // A margin as high as the offset top: the surface is held min_wall (0.5 mm) above it.
  dd::CrownMargin high = mg;
  for (double& z : high.zm) z = 5.5;
  high.zm_max = 5.5;
  const auto oh = dd::design_occlusal(fr, high, o);
  EXPECT_NEAR(oh.z(3, 1.0), 6.0, 1e-12);
}

TEST(CrownStages, WallsLeanByHalfTheConvergenceAndKeepTheReduction) {
  // The cylinder again: every axial wall is a straight line leaning inward by 5° from the inner
  // shoulder edge, which is ≥ the shoulder width (1 mm) inside the finishing line, and each
  // profile's radius never grows with height (no undercut).
  const auto U = cylinder(4.0, 7.0, 128);
  const auto o = opts(64);
  const auto fr = dd::make_crown_frame(U, Eigen::Vector3d::UnitZ(), dd::validate_crown_input(U, o), 64);
  const auto mg = dd::design_margin(fr, o);
  const auto oc = dd::design_occlusal(fr, mg, o);
  const auto w = dd::design_walls(fr, mg, oc, o);
  ASSERT_TRUE(w.failure.empty()) << w.failure;
  ASSERT_EQ(w.prof.size(), 64u);
  for (std::size_t j = 0; j < w.prof.size(); ++j) {
    const auto& p = w.prof[j];
    EXPECT_LE(w.rb[j], mg.rm[j] - 1.0 + 1e-12);
    const auto &a = p.pts[std::size_t(p.wall_begin)], &b = p.pts[std::size_t(p.wall_end - 1)];
    EXPECT_NEAR(std::atan2(a.r - b.r, b.z - a.z), 5.0 * std::numbers::pi / 180, 1e-9);
    for (std::size_t i = 1; i < p.pts.size(); ++i) EXPECT_LE(p.pts[i].r, p.pts[i - 1].r + 1e-12);
    // The wall is ≥ 1.2 mm (+ safety) inside the cylinder above the shoulder ramp (0.2 mm high).
    for (int i = p.wall_begin; i < p.wall_end; ++i)
      if (p.pts[std::size_t(i)].z - mg.zm[j] >= 0.2) {
        EXPECT_LE(p.pts[std::size_t(i)].r, 4.0 - 1.2 - 0.02 + 1e-9);
      }
  }
}

TEST(CrownStages, MeshIsTheProfileGridWithTheFinishingLineAsItsOnlyBoundary) {
  const auto U = capped_crown();
  const auto o = opts(48);
  const auto fr = dd::make_crown_frame(U, Eigen::Vector3d::UnitZ(), dd::validate_crown_input(U, o), 48);
  const auto mg = dd::design_margin(fr, o);
  const auto oc = dd::design_occlusal(fr, mg, o);
  const auto w = dd::design_walls(fr, mg, oc, o);
  ASSERT_TRUE(w.failure.empty()) << w.failure;
  const auto P = dd::profile_mesh(fr, w, oc.apex_z);
  const int L = int(w.prof[0].pts.size());
  EXPECT_EQ(P.V.rows(), 48 * L + 1);
  EXPECT_EQ(P.F.rows(), 48 * (2 * (L - 1) + 1));
  const tp::Topology t = tp::build_topology(P);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.boundary_loops[0].size(), 48u);
  for (int v : t.boundary_loops[0]) EXPECT_EQ(v % L, 0);
  EXPECT_TRUE(t.orientation_consistent);
  EXPECT_TRUE(t.non_manifold_edges.empty());
  EXPECT_DOUBLE_EQ(P.V(Eigen::Index(48) * L, 2), oc.apex_z);
}

TEST(CrownStages, ReportMeasuresTheRequestedReductionsOnTheCrown) {
  // The synthetic crown with the default reductions: the measured axial reduction is ≥ 1.2 mm, the
  // unraised occlusal ≥ 1.8 − sampling, convergence 10°, nothing outside, no undercut, no warning
  // but the raised occlusal samples (the crown is 7.2 mm tall: the fossa 1.8 mm under is high enough).
  const auto U = capped_crown();
  const auto o = opts(64);
  const auto fr = dd::make_crown_frame(U, Eigen::Vector3d::UnitZ(), dd::validate_crown_input(U, o), 64);
  const auto mg = dd::design_margin(fr, o);
  const auto oc = dd::design_occlusal(fr, mg, o);
  const auto w = dd::design_walls(fr, mg, oc, o);
  const auto P = dd::profile_mesh(fr, w, oc.apex_z);
  tp::CrownDesignReport<double> rep;
  rep.occlusal_clearance_mm = oc.clearance_mm;  // as design_on_axis fills it
  dd::measure_crown_design(fr, mg, oc, w, P, o, rep);
  dd::crown_design_warnings(o, rep);
  EXPECT_GE(rep.min_axial_reduction_mm, 1.2 - 1e-3);
  EXPECT_GE(rep.min_unraised_occlusal_reduction_mm, 1.8 - 0.05);
  EXPECT_NEAR(rep.convergence_deg, 10.0, 0.01);
  EXPECT_EQ(rep.outside_vertices, 0);
  EXPECT_EQ(rep.undercut_area_mm2, 0.0);
  EXPECT_GE(rep.min_shoulder_width_mm, 1.0 - 1e-9);
  for (const auto& s : rep.warnings) EXPECT_NE(s.find("raised"), std::string::npos) << s;
}

TEST(CrossSection, AreasAndLoopsOfKnownSections) {
  // A 128-gon cylinder r = 4: every section's area is the polygon's, 64·16·sin(2π/128), one loop;
  // two cylinders side by side: two loops of that area each.
  const auto U = cylinder(4.0, 7.0, 128);
  const double poly = 0.5 * 128 * 16 * std::sin(2 * std::numbers::pi / 128);
  const auto s = dd::cross_sections(U, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), {0.5, 3.3, 6.9});
  for (const auto& c : s) {
    EXPECT_NEAR(c.area_mm2, poly, 1e-9);
    EXPECT_EQ(c.loops(1.0), 1);
  }
  const auto two = tp::concatenate(U, design_test::moved(U, Eigen::Isometry3d(Eigen::Translation3d(10, 0, 0))));
  const auto s2 = dd::cross_sections(two, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), {2.0});
  EXPECT_EQ(s2[0].loops(1.0), 2);
  EXPECT_NEAR(s2[0].area_mm2, 2 * poly, 1e-9);
  // Above and below the solid: empty.
  EXPECT_EQ(dd::cross_sections(U, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), {-1.0, 8.0})[1].loops(0.0), 0);
}

TEST(CrossSection, ClipKeepsTheUpperPartWithItsCutOnThePlane) {
  // The cylinder cut at z = 2.5 (between rings at 2.45 and 2.8): the upper part is one manifold component open in
  // one loop, all its boundary vertices on the plane, nothing below it, and its section area above
  // the cut unchanged.
  const auto U = cylinder(4.0, 7.0, 128);
  const auto C = dd::clip_above(U, Eigen::Vector3d(0, 0, 2.5), Eigen::Vector3d::UnitZ());
  const tp::Topology t = tp::build_topology(C);
  EXPECT_EQ(t.num_components, 1);
  EXPECT_TRUE(t.non_manifold_edges.empty());
  EXPECT_TRUE(t.orientation_consistent);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  for (int v : t.boundary_loops[0]) EXPECT_NEAR(C.V(v, 2), 2.5, 1e-12);
  EXPECT_GE(C.V.col(2).minCoeff(), 2.5 - 1e-12);
  const double poly = 0.5 * 128 * 16 * std::sin(2 * std::numbers::pi / 128);
  // An open mesh's section still closes above the cut.
  EXPECT_NEAR(dd::cross_sections(C, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), {5.0})[0].area_mm2, poly, 1e-9);
}
