// Rest material from a plan's swept envelope, checked against geometry solved by hand: a flat bur that
// runs along both walls of a sharp vertical inner corner cannot reach the corner line, a raster whose
// step-over exceeds the bur's diameter leaves strips, and the unprepared tooth bounds what is left.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/mesh/weld.hpp"
#include "toothprep/planning/rest_material.hpp"

using namespace toothprep;

namespace {

constexpr double kR = 0.5;  // flat bur d = 1 mm

CutterSpec flat_bur() {
  CutterSpec c;
  c.kind = CutterKind::flat;
  c.radius_mm = kR;
  c.flute_length_mm = 4;
  return c;
}

/// A grid of quads on the rectangle o + s·u + t·v, s ∈ [0, su], t ∈ [0, tv], step h, appended to m;
/// faces wound so that u × v is their normal.
void add_sheet(TriMesh<double>& m, const Vec3<double>& o, const Vec3<double>& u, const Vec3<double>& v, double su, double tv, double h) {
  const int ns = int(std::lround(su / h)), nt = int(std::lround(tv / h));
  const int base = int(m.V.rows());
  m.V.conservativeResize(base + (ns + 1) * (nt + 1), 3);
  for (int j = 0; j <= nt; ++j)
    for (int i = 0; i <= ns; ++i) m.V.row(base + j * (ns + 1) + i) = (o + su * i / ns * u + tv * j / nt * v).transpose();
  const int f0 = int(m.F.rows());
  m.F.conservativeResize(f0 + 2 * ns * nt, 3);
  int f = f0;
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i < ns; ++i) {
      const int a = base + j * (ns + 1) + i, b = a + 1, c = a + ns + 1, d = c + 1;
      m.F.row(f++) << a, b, d;
      m.F.row(f++) << a, d, c;
    }
}

/// Two walls 2 mm high meeting at a sharp inner corner along the z axis: y = 0 (x ∈ [0, 3], facing +y)
/// and x = 0 (y ∈ [0, 3], facing +x), shifted by `shift` in x and y. Open along their outer edges.
TriMesh<double> inner_corner(double shift = 0) {
  TriMesh<double> m;
  m.V.resize(0, 3);
  m.F.resize(0, 3);
  const Vec3<double> o(shift, shift, 0);
  add_sheet(m, o, Vec3<double>::UnitX(), Vec3<double>::UnitZ(), 3, 2, 0.05);  // normal x × z = −y: flip below
  const Eigen::Index half = m.F.rows();
  add_sheet(m, o, Vec3<double>::UnitZ(), Vec3<double>::UnitY(), 2, 3, 0.05);   // normal z × y = −x: flip too
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) std::swap(m.F(f, 1), m.F(f, 2));
  (void)half;
  return weld(m, 1e-9);  // one corner line shared by both walls
}

/// The bur's tip at z = 0 along the wall y = 0 (centre at y = R) from x = 3 to the corner, then along
/// x = 0 (centre at x = R) out to y = 3: both walls are cut exactly, the corner cannot be.
Toolpath<double> corner_path() {
  Toolpath<double> tp;
  tp.cutter = flat_bur();
  for (const Vec3<double>& p : {Vec3<double>(3, kR, 0), Vec3<double>(kR, kR, 0), Vec3<double>(kR, 3, 0)}) {
    ToolpathPoint<double> q;
    q.p_T = p;
    q.segment = Segment::axial;
    tp.points.push_back(q);
  }
  return tp;
}

/// What the corner path leaves at a wall point a distance x from the corner line: the distance to the
/// bur parked at the corner, (R, R), when x < R; nothing beyond (the bur is tangent there).
double corner_residual(double x) { return x >= kR ? 0.0 : std::hypot(kR - x, kR) - kR; }

}  // namespace

TEST(RestMaterial, SharpInnerCornerLeavesTheBurRadiusArc) {
  const auto design = inner_corner();
  RestMaterialOptions<double> opt;
  opt.margin_band_mm = 0;  // no margin band: the walls' open edges are not a finishing line here
  const auto rm = rest_material(design, corner_path(), opt);
  ASSERT_EQ(rm.residual_mm.size(), std::size_t(design.V.rows()));
  double worst = 0;
  for (Eigen::Index v = 0; v < design.V.rows(); ++v) {
    const double x = std::max(design.V(v, 0), design.V(v, 1));  // along its wall from the corner line
    const double got = rm.residual_mm[std::size_t(v)], want = corner_residual(x);
    // Below exact_above_mm the residual is an upper bound; above it, exact.
    worst = std::max(worst, want < opt.exact_above_mm ? std::max(0.0, got - opt.exact_above_mm) : std::abs(got - want));
  }
  // Sampling the moves every 0.05 mm shortens a cut by at most 0.05²/(8R) between samples.
  EXPECT_LT(worst, 1e-3);
  ASSERT_EQ(rm.regions.size(), 1u);
  const auto& r = rm.regions[0];
  EXPECT_NEAR(r.max_mm, kR * (std::sqrt(2.0) - 1), 1e-3);
  // Above the 0.05 mm tolerance: wall points closer to the corner than R − √((R + 0.05)² − R²), on
  // both 2 mm walls; the grid resolves the band's edge to one 0.05 mm column.
  const double band = kR - std::sqrt((kR + 0.05) * (kR + 0.05) - kR * kR);
  EXPECT_NEAR(r.area_mm2, 2 * 2 * band, 2 * 2 * 0.05);
  EXPECT_EQ(r.location, "axial groove");
  EXPECT_EQ(r.cause, RestCause::sharper_than_any_bur) << r.reason;
  EXPECT_LT(r.concave_radius_mm, 0.05);
  EXPECT_NEAR(rm.coverage(), 1 - r.area_mm2 / 12.0, 1e-9);
}

TEST(RestMaterial, UnpreparedToothBoundsTheResidual) {
  const auto design = inner_corner();
  RestMaterialOptions<double> opt;
  opt.margin_band_mm = 0;
  // The unprepared surface 0.1 mm in front of both walls: the corner holds 0.1·√2 of tooth, a wall
  // point 0.2 mm from the corner min(its corner residual, 0.1).
  const auto in_front = rest_material(design, corner_path(), inner_corner(0.1), opt);
  for (Eigen::Index v = 0; v < design.V.rows(); ++v) {
    const double x = design.V(v, 0), y = design.V(v, 1), z = design.V(v, 2);
    if (z < 0.5 || z > 1.5) continue;  // away from the sheets' open edges
    const double a = std::max(x, y);  // along its wall from the corner line
    if (a > 2.5) continue;
    const double stock = a < 0.1 ? std::hypot(0.1 - a, 0.1) : 0.1;
    const double want = std::min(corner_residual(a), stock), got = in_front.residual_mm[std::size_t(v)];
    if (want < opt.exact_above_mm) {
      ASSERT_LE(got, opt.exact_above_mm) << x << " " << y << " " << z;
    } else {
      ASSERT_NEAR(got, want, 1e-3) << x << " " << y << " " << z;
    }
  }
  // The unprepared surface 0.1 mm behind the walls: the design lies outside the tooth, nothing is left
  // (within the upper bound given below exact_above_mm where the bur passes).
  const auto behind = rest_material(design, corner_path(), inner_corner(-0.1), opt);
  for (Eigen::Index v = 0; v < design.V.rows(); ++v) {
    if (design.V(v, 2) > 0.2 && design.V(v, 2) < 1.8 && std::max(design.V(v, 0), design.V(v, 1)) < 2.5) {
      ASSERT_LE(behind.residual_mm[std::size_t(v)], opt.exact_above_mm);
    }
  }
}

TEST(RestMaterial, RasterWiderThanTheBurLeavesStripsBetweenPasses) {
  // A flat floor z = 0 cut by passes along x at y = 0 and y = 1.5: the strip 0.5 < y < 1 is never
  // under the bur; a floor point there holds its distance to the nearer pass's edge.
  TriMesh<double> floor;
  floor.V.resize(0, 3);
  floor.F.resize(0, 3);
  add_sheet(floor, Vec3<double>(0, 0, 0), Vec3<double>::UnitX(), Vec3<double>::UnitY(), 4, 1.5, 0.05);
  Toolpath<double> tp;
  tp.cutter = flat_bur();
  for (const Vec3<double>& p : {Vec3<double>(-1, 0, 0), Vec3<double>(5, 0, 0), Vec3<double>(5, 1.5, 1), Vec3<double>(5, 1.5, 0),
                                Vec3<double>(-1, 1.5, 0)}) {
    ToolpathPoint<double> q;
    q.p_T = p;
    tp.points.push_back(q);
  }
  RestMaterialOptions<double> opt;
  opt.margin_band_mm = 0;
  const auto rm = rest_material(floor, tp, opt);
  for (Eigen::Index v = 0; v < floor.V.rows(); ++v) {
    const double y = floor.V(v, 1), want = std::max(0.0, std::min(y - kR, 1.5 - kR - y));
    // Below exact_above_mm the search stops at the first tool position that close: an upper bound.
    if (want < opt.exact_above_mm) {
      ASSERT_LE(rm.residual_mm[std::size_t(v)], opt.exact_above_mm) << y;
    } else {
      ASSERT_NEAR(rm.residual_mm[std::size_t(v)], want, 1e-9) << y;
    }
  }
  ASSERT_EQ(rm.regions.size(), 1u);
  EXPECT_NEAR(rm.regions[0].max_mm, 0.25, 1e-9);
  EXPECT_EQ(rm.regions[0].cause, RestCause::between_passes) << rm.regions[0].reason;
  EXPECT_EQ(rm.regions[0].location, "occlusal slope");  // flat (not concave), facing the axis
  EXPECT_NEAR(rm.regions[0].concave_radius_mm, kR, 1e-9);
}

TEST(RestMaterial, CutterDistanceMatchesSampledProfiles) {
  // Every kind's exact distance against the minimum over a dense sampling of the solid's profile.
  std::vector<CutterSpec> kinds(5);
  kinds[0] = flat_bur();
  kinds[1] = {.kind = CutterKind::ball, .radius_mm = 0.5, .flute_length_mm = 4};
  kinds[2] = {.kind = CutterKind::bull, .radius_mm = 0.5, .flute_length_mm = 4, .corner_radius_mm = 0.2};
  kinds[3] = {.kind = CutterKind::taper_flat, .radius_mm = 0.3, .flute_length_mm = 4, .half_angle_rad = 0.1};
  kinds[4] = {.kind = CutterKind::taper_round, .radius_mm = 0, .flute_length_mm = 4, .corner_radius_mm = 0.3, .half_angle_rad = 0.1};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ur(0, 1.5), uh(-0.8, 4.8);
  for (const auto& c : kinds) {
    // The boundary of the solid's (ρ, h) profile, sampled every 0.0005 mm: its tip (lowest height at
    // each radius), its flank (radius at each height) and its top.
    std::vector<std::array<double, 2>> solid;
    const double L = c.flute_length_mm, Rm = cutter_max_radius<double>(c);
    for (double r = 0; r <= Rm; r += 0.0005) {
      const double h = cutter_tip_height_at_radius(c, r);
      if (std::isfinite(h)) solid.push_back({r, h});
      solid.push_back({r, L});
    }
    for (double h = 0; h <= L; h += 0.0005) solid.push_back({cutter_radius_at_height(c, h), h});
    for (int k = 0; k < 200; ++k) {
      const double r = ur(rng), h = uh(rng);
      double brute = cutter_contains(c, r, 0.0, h) ? 0.0 : 1e9;
      if (brute > 0)
        for (const auto& q : solid) brute = std::min(brute, std::hypot(r - q[0], h - q[1]));
      ASSERT_NEAR(cutter_distance(c, r, h), brute, 0.001) << to_string(c.kind) << " rho " << r << " h " << h;
    }
  }
}

TEST(RestMaterial, RejectsBadTolerances) {
  const auto design = inner_corner();
  for (double tol : {0.0, -0.1, std::nan("")}) {
    RestMaterialOptions<double> opt;
    opt.tolerance_mm = tol;
    EXPECT_THROW(rest_material(design, corner_path(), opt), InputError);
  }
  RestMaterialOptions<double> opt;
  opt.sample_spacing_mm = 0;
  EXPECT_THROW(rest_material(design, corner_path(), opt), InputError);
}
