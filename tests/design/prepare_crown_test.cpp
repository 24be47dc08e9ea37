// Tests of design/prepare_crown.hpp: full-crown preparations designed on real crowns (lower first
// molar FDI 36, first premolar FDI 34, canine FDI 33, central incisor FDI 31; tests/data/real)
// and on the phantom molar, premolar, canine and incisor (compared with their known preparation),
// checked for topology, the finishing line on the unprepared surface, undercut, convergence,
// reductions and neighbour clearance; the real molar and premolar designs are then planned and
// simulated against their real neighbours with zero neighbour intersection. Bad input is rejected
// with InputError (non-finite, tiny, flat, several components, a hole away from the cervical end).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>
#include <string>
#include <utility>

#include "toothprep/design.hpp"
#include "design/design_test_support.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/design/arch_direction.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/simulation/simulate.hpp"

namespace tp = toothprep;

namespace {

/// Real crowns of the SJTU case-0 lower arch: FDI 35–37 in sjtu-case0-lower-molar36, FDI 31–34 and 41
/// in sjtu-case0-lower-anterior (same frame; +y occlusal, see the folders' SOURCE.md).
tp::TriMesh<double> real(int fdi) {
  const std::string dir = fdi >= 35 && fdi <= 37 ? "sjtu-case0-lower-molar36" : "sjtu-case0-lower-anterior";
  return tp::read_mesh(std::string(TOOTHPREP_TEST_DATA) + "/real/" + dir + "/Ref_Mesh_Tag=0_FDI=" + std::to_string(fdi) + ".obj");
}

/// The data's occlusal axis (SOURCE.md: y is occlusal–gingival, +y occlusal for the lower arch): the
/// path of insertion a clinician would pick parallel to the neighbours.
const Eigen::Vector3d kDataOcclusal(0, 1, 0);

Eigen::Vector3d centroid(const tp::TriMesh<double>& m) { return m.V.colwise().mean().transpose(); }

/// Buccal (outward) direction of the middle tooth of three neighbours in an arch (the library's rule).
Eigen::Vector3d outward_from_neighbours(const Eigen::Vector3d& axis, const Eigen::Vector3d& c_mid,
                                        const Eigen::Vector3d& c_mes, const Eigen::Vector3d& c_dis) {
  const auto r = tp::buccal_from_neighbours(axis, c_mid, c_mes, c_dis);
  EXPECT_GT(r.offset_mm, 0.3) << "the tooth should stand buccal of its neighbours' chord";
  return r.outward;
}

/// Common checks of a design: one boundary loop = the finishing line, lying on the unprepared surface.
void expect_well_formed(const tp::CrownDesign<double>& d, const tp::TriMesh<double>& unprepared) {
  ASSERT_TRUE(d.ok) << d.reason;
  const tp::Topology t = tp::build_topology(d.prepared_S);
  EXPECT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.num_components, 1);
  EXPECT_TRUE(t.non_manifold_edges.empty());
  EXPECT_TRUE(t.orientation_consistent);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_EQ(t.boundary_loops[0].size(), static_cast<std::size_t>(d.finishing_line_S.rows()));
  const tp::AabbTree<double> tree(unprepared);
  double worst = 0;
  for (Eigen::Index i = 0; i < d.finishing_line_S.rows(); ++i)
    worst = std::max(worst, std::sqrt(tree.closest_point(Eigen::Vector3d(d.finishing_line_S.row(i).transpose())).sq_distance));
  EXPECT_LE(worst, 1e-6) << "finishing line off the unprepared surface";
  std::vector<int> loop = t.boundary_loops[0], fl = d.finishing_line_vertices;
  std::sort(loop.begin(), loop.end());
  std::sort(fl.begin(), fl.end());
  EXPECT_EQ(loop, fl) << "the boundary is not exactly the finishing line";
  // Outward normals: the shoulder faces (next to the finishing line) face along the insertion axis.
  const auto g = tp::face_geometry(d.prepared_S);
  for (Eigen::Index f = 0; f < d.prepared_S.F.rows(); ++f)
    if (d.prepared_S.F(f, 0) == fl[0] || d.prepared_S.F(f, 1) == fl[0] || d.prepared_S.F(f, 2) == fl[0]) {
      EXPECT_GT(g.N.row(f).dot(d.insertion_axis_S.transpose()), 0.0);
    }
  EXPECT_EQ(d.report.undercut_area_mm2, 0.0);
}

/// Plans `d` (outward = buccal/labial from the arch of the three crowns) and simulates it against the
/// two neighbours; returns the simulation's neighbour intersection (mm³).
double plan_and_simulate(const tp::CrownDesign<double>& d, const tp::TriMesh<double>& U, const tp::TriMesh<double>& mes,
                         const tp::TriMesh<double>& dis, tp::ToothKind kind) {
  const Eigen::Vector3d out = outward_from_neighbours(d.insertion_axis_S, centroid(U), centroid(mes), centroid(dis));
  EXPECT_NEAR(out.dot(d.insertion_axis_S), 0.0, 1e-12);
  tp::AnalysisInputs<double> ai;
  ai.tooth = kind;
  ai.outward_S = out;
  ai.unprepared_S = &U;
  ai.tool_axis_S = d.insertion_axis_S;
  tp::PlanOptions<double> po;
  po.max_step_mm = 0.1;
  const auto plan = tp::plan_preparation(d.prepared_S, ai, po);
  EXPECT_TRUE(plan.plan.ok) << plan.plan.reason;
  if (!plan.plan.ok) return 1e300;
  EXPECT_GT(plan.plan.toolpath.points.size(), 100u);
  const auto sim = tp::simulation::simulate_preparation(plan.plan.toolpath, U, std::vector<tp::TriMesh<double>>{mes, dis},
                                                        tp::simulation::SimulationOptions<double>{.resolution_mm = 0.05, .threads = 2, .extract_surface = false});
  EXPECT_TRUE(sim.removal.neighbours_checked);
  EXPECT_LT(sim.prepared_volume_mm3, sim.stock_volume_mm3);
  EXPECT_TRUE(sim.removal.neighbour_contact_points.empty());
  return double(sim.removal.neighbour_intersection_mm3);
}

/// The checks the issue lists, as the report states them: no undercut, convergence within 1° of the
/// request, the requested axial reduction everywhere above the shoulder ramp, nothing outside the tooth.
void expect_checks_hold(const tp::CrownDesign<double>& d, double convergence_deg = 10, double axial_mm = 1.2) {
  const auto& r = d.report;
  EXPECT_EQ(r.undercut_area_mm2, 0.0);
  EXPECT_NEAR(r.convergence_deg, convergence_deg, 1.0);
  EXPECT_NEAR(r.min_convergence_deg, convergence_deg, 1.0);
  EXPECT_NEAR(r.max_convergence_deg, convergence_deg, 1.0);
  EXPECT_GE(r.min_axial_reduction_mm, axial_mm - 0.02);
  EXPECT_EQ(r.outside_vertices, 0);
}


}  // namespace

TEST(LongAxis, RealMolarIsNearTheDataOcclusalAxis) {
  // SOURCE.md: y is the occlusal–gingival axis, +y occlusal. The estimate is the cervical cap's normal,
  // which on this crown leans ~20° from y (the cut is inclined), but must point occlusally.
  const auto U = real(36);
  const Eigen::Vector3d z = tp::estimate_long_axis(U, tp::ToothKind::molar);
  EXPECT_NEAR(z.norm(), 1.0, 1e-12);
  EXPECT_GT(z.y(), std::cos(30.0 * std::numbers::pi / 180));
}

TEST(LongAxis, RealCrownsPointOcclusally) {
  // Every real crown of the case (FDI 31–37, 41), with its kind: the estimate points to the occlusal
  // or incisal end. It follows the cervical cap, which on these segmented crowns leans 9–39° from the
  // arch's occlusal axis (the tests below therefore give that axis as the insertion axis of the
  // non-molars, as a clinician picks the path of insertion parallel to the neighbours).
  const std::vector<std::pair<int, tp::ToothKind>> teeth = {{31, tp::ToothKind::incisor}, {32, tp::ToothKind::incisor}, {33, tp::ToothKind::canine},
                                                            {34, tp::ToothKind::premolar}, {35, tp::ToothKind::premolar}, {36, tp::ToothKind::molar},
                                                            {37, tp::ToothKind::molar}, {41, tp::ToothKind::incisor}};
  for (const auto& [fdi, kind] : teeth) {
    const Eigen::Vector3d z = tp::estimate_long_axis(real(fdi), kind);
    EXPECT_GT(z.dot(kDataOcclusal), std::cos(42.0 * std::numbers::pi / 180)) << "FDI " << fdi << ": " << z.transpose();
  }
}

TEST(DesignCrown, RejectsBadOptions) {
  const auto U = real(36);
  EXPECT_THROW(tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.axial_reduction_mm = 0}), tp::InputError);
  EXPECT_THROW(tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.convergence_deg = 45}), tp::InputError);
  EXPECT_THROW(tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.angular_samples = 4}), tp::InputError);
  EXPECT_THROW(tp::design_crown_preparation(tp::TriMesh<double>{}, tp::CrownDesignOptions<double>{}), tp::InputError);
}

TEST(DesignCrown, AxisOutsideTheToothIsAReportedFailure) {
  // Geometry: the real molar with an insertion axis lying in its occlusal plane (along x): horizontal
  // rays around that axis leave through the cusps and the cap; no closed stump can be built.
  const auto U = real(36);
  const auto d = tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.insertion_axis_S = Eigen::Vector3d(1, 0, 0), .angular_samples = 36});
  EXPECT_FALSE(d.ok && d.report.warnings.empty());
}

TEST(DesignCrown, RealMolarDesignPlannedAndSimulated) {
  // Geometry: the real lower-left first molar FDI 36 (closed crown, flat-ish cervical cap) with the
  // default clinical parameters (axial 1.2 mm, occlusal 1.8 mm, shoulder 1.0 mm, 10° convergence,
  // margin 0.5 mm above the scalloped cervical end, slope-limited to 30°), insertion axis from the
  // shape, and its real neighbours FDI 35 and 37 (interproximal gaps 0.11 and 0.16 mm).
  const auto U = real(36), n35 = real(35), n37 = real(37);
  tp::CrownDesignOptions<double> o{.angular_samples = 96, .profile_step_mm = 0.2};
  o.neighbours_S = {n35, n37};
  const auto d = tp::design_crown_preparation(U, o);
  expect_well_formed(d, U);
  expect_checks_hold(d);
  const auto& r = d.report;
  EXPECT_GE(r.min_shoulder_width_mm, 1.0 - 1e-9);
  EXPECT_LT(r.mean_shoulder_width_mm, 1.6);
  // The scallop is slope-limited: the shoulder's slope along the margin stays near 30° (measured on
  // the faces, at the inner shoulder edge).
  EXPECT_LT(r.max_shoulder_tilt_rad, 35.0 * std::numbers::pi / 180);
  EXPECT_GE(r.min_margin_height_mm, 0.05 - 1e-9);
  EXPECT_LE(r.max_margin_height_mm, 1.2);
  // The footprint of the finishing line along the insertion axis keeps the requested 0.02 mm from
  // both neighbours (the margin is lowered locally at the contacts, by at most 0.5 mm).
  EXPECT_GE(r.min_neighbour_clearance_mm, 0.02);
  EXPECT_GT(r.max_margin_lowering_mm, 0.0);
  EXPECT_LE(r.max_margin_lowering_mm, 0.5 + 1e-9);
  EXPECT_FALSE(design_test::has_warning(d, "footprint"));
  // This crown is short above its interproximal margins (scallop ~2 mm, fossa ~1.6 mm above the
  // highest margin): part of the occlusal surface is raised to keep a 0.5 mm wall (warned);
  // elsewhere the occlusal reduction holds to sampling accuracy.
  EXPECT_GE(r.min_unraised_occlusal_reduction_mm, 1.8 - 0.05);
  EXPECT_GT(r.raised_occlusal_fraction, 0.0);
  EXPECT_LT(r.raised_occlusal_fraction, 0.45);
  EXPECT_TRUE(design_test::has_warning(d, "raised"));
  EXPECT_GE(r.min_occlusal_reduction_mm, 0.0);
  EXPECT_TRUE(r.thin_points_S.empty());

  // Planned and simulated end to end: the planner keeps the bur inside the finishing line's
  // footprint, which is clear of the neighbours, so the swept bur never enters them.
  const double v = plan_and_simulate(d, U, n35, n37, tp::ToothKind::molar);
  RecordProperty("neighbour_intersection_mm3", std::to_string(v));
  EXPECT_EQ(v, 0.0);
}

TEST(DesignCrown, SlopeLimitFlattensTheShoulderAlongTheMargin) {
  // Geometry: FDI 36 with the scallop followed as detected (90°) and slope-limited (default 30°).
  // The shoulder is flat across the margin either way (each radial shoulder segment is perpendicular
  // to the axis); along the margin it tilts with the scallop: ~61° unlimited, ≤ ~31° limited, at the
  // cost of a margin lowered on the interproximal peaks (height above the cervical end no longer
  // constant), which also leaves more crown above it (fewer raised occlusal samples).
  const auto U = real(36);
  const auto d90 = tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.max_margin_slope_deg = 90, .angular_samples = 96, .profile_step_mm = 0.2});
  const auto d30 = tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.angular_samples = 96, .profile_step_mm = 0.2});
  expect_well_formed(d90, U);
  expect_well_formed(d30, U);
  EXPECT_NEAR(d90.report.min_margin_height_mm, 0.5, 1e-9);
  EXPECT_NEAR(d90.report.max_margin_height_mm, 0.5, 1e-9);
  EXPECT_GT(d90.report.max_shoulder_tilt_rad, 50.0 * std::numbers::pi / 180);
  EXPECT_LT(d30.report.max_shoulder_tilt_rad, 35.0 * std::numbers::pi / 180);
  EXPECT_LT(d30.report.min_margin_height_mm, 0.5);
  EXPECT_LE(d30.report.max_margin_height_mm, 0.5 + 1e-9);
  EXPECT_LT(d30.report.raised_occlusal_fraction, d90.report.raised_occlusal_fraction);
}

TEST(DesignCrown, FloatScalar) {
  // The same design in float (mesh, options and neighbours in float): it builds and clears FDI 35.
  const auto U = real(36), n = real(35);
  tp::TriMesh<float> f, nf;
  f.V = U.V.cast<float>();
  f.F = U.F;
  nf.V = n.V.cast<float>();
  nf.F = n.F;
  tp::CrownDesignOptions<float> o{.angular_samples = 96, .profile_step_mm = 0.2f};
  o.neighbours_S = {nf};
  const auto d = tp::design_crown_preparation(f, o);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.report.undercut_area_mm2, 0.0f);
  EXPECT_NEAR(d.report.convergence_deg, 10.0f, 1.0f);
  EXPECT_GE(d.report.min_neighbour_clearance_mm, 0.02f);
}

TEST(DesignCrown, WithoutNeighboursTheRealMolarFootprintOverlapsThem) {
  // Geometry: FDI 36 designed without its neighbours: the finishing line's footprint then overlaps
  // FDI 35/37 by ~0.02 mm (their contact bulges overhang the margin along the insertion axis), which
  // is what made the planned bur graze them. Measured after the fact with the neighbours given but
  // a clearance of 0 and no lowering possible (a given margin = the neighbour-free design's).
  const auto U = real(36), n35 = real(35), n37 = real(37);
  const auto free = tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.angular_samples = 96, .profile_step_mm = 0.2});
  ASSERT_TRUE(free.ok) << free.reason;
  EXPECT_TRUE(std::isinf(free.report.min_neighbour_clearance_mm));
  tp::CrownDesignOptions<double> o{.insertion_axis_S = free.insertion_axis_S, .angular_samples = 96, .profile_step_mm = 0.2};
  o.margin_S = free.finishing_line_S;
  o.neighbours_S = {n35, n37};
  const auto d = tp::design_crown_preparation(U, o);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_LT(d.report.min_neighbour_clearance_mm, 0.02);
  EXPECT_TRUE(design_test::has_warning(d, "footprint"));
}

TEST(DesignCrown, RealPremolarDesignPlannedAndSimulated) {
  // Geometry: the real lower-left first premolar FDI 34 between the canine FDI 33 and the second
  // premolar FDI 35, insertion axis = the data's occlusal axis, default clinical parameters.
  const auto U = real(34), n33 = real(33), n35 = real(35);
  tp::CrownDesignOptions<double> o{.tooth = tp::ToothKind::premolar, .insertion_axis_S = kDataOcclusal, .angular_samples = 96, .profile_step_mm = 0.2};
  o.neighbours_S = {n33, n35};
  const auto d = tp::design_crown_preparation(U, o);
  expect_well_formed(d, U);
  expect_checks_hold(d);
  const auto& r = d.report;
  EXPECT_GE(r.min_shoulder_width_mm, 1.0 - 1e-9);
  EXPECT_LT(r.max_shoulder_tilt_rad, 35.0 * std::numbers::pi / 180);
  EXPECT_GE(r.min_neighbour_clearance_mm, 0.02);
  EXPECT_GE(r.min_unraised_occlusal_reduction_mm, 1.8 - 0.05);
  EXPECT_LT(r.raised_occlusal_fraction, 0.1);
  EXPECT_TRUE(r.thin_points_S.empty());
  const double v = plan_and_simulate(d, U, n33, n35, tp::ToothKind::premolar);
  RecordProperty("neighbour_intersection_mm3", std::to_string(v));
  EXPECT_EQ(v, 0.0);
}

TEST(DesignCrown, RealCanine) {
  // Geometry: the real lower-left canine FDI 33 between FDI 32 and 34, insertion axis = the data's
  // occlusal axis, incisal reduction 1.8 mm.
  const auto U = real(33);
  tp::CrownDesignOptions<double> o{.tooth = tp::ToothKind::canine, .insertion_axis_S = kDataOcclusal, .angular_samples = 96, .profile_step_mm = 0.2};
  o.neighbours_S = {real(32), real(34)};
  const auto d = tp::design_crown_preparation(U, o);
  expect_well_formed(d, U);
  expect_checks_hold(d);
  const auto& r = d.report;
  EXPECT_GE(r.min_neighbour_clearance_mm, 0.02);
  EXPECT_GE(r.min_unraised_occlusal_reduction_mm, 1.8 - 0.05);
  EXPECT_LT(r.max_shoulder_tilt_rad, 35.0 * std::numbers::pi / 180);
  RecordProperty("raised_occlusal_fraction", std::to_string(r.raised_occlusal_fraction));
}

TEST(DesignCrown, RealIncisorReportsThinStructure) {
  // Geometry: the real lower-left central incisor FDI 31 between FDI 41 and 32, insertion axis = the
  // data's occlusal axis. A lower incisor is ~1 mm thick in its incisal third, less than twice the
  // 1.2 mm axial reduction: the single-plane walls converge onto the long axis, the incisal surface
  // is held up to keep a 0.5 mm wall, and both are reported as warnings (the design stays valid).
  const auto U = real(31);
  tp::CrownDesignOptions<double> o{.tooth = tp::ToothKind::incisor, .insertion_axis_S = kDataOcclusal, .angular_samples = 96, .profile_step_mm = 0.2};
  o.neighbours_S = {real(41), real(32)};
  const auto d = tp::design_crown_preparation(U, o);
  expect_well_formed(d, U);
  const auto& r = d.report;
  EXPECT_EQ(r.undercut_area_mm2, 0.0);
  EXPECT_NEAR(r.convergence_deg, 10.0, 1.0);
  EXPECT_EQ(r.outside_vertices, 0);
  EXPECT_GE(r.min_neighbour_clearance_mm, 0.02);
  EXPECT_FALSE(r.thin_points_S.empty());
  EXPECT_TRUE(design_test::has_warning(d, "thin remaining structure"));
  EXPECT_TRUE(design_test::has_warning(d, "raised"));
  EXPECT_GT(r.min_axial_reduction_mm, 1.0);
}

namespace {

/// One phantom kind against its known preparation: the design gets the phantom's unprepared crown,
/// insertion axis, finishing line (as the margin) and neighbours, with the phantom's shoulder and
/// convergence. `max_mean_mm` bounds the mean distance from the design's vertices to the phantom's
/// prepared mesh (anterior phantoms are prepared in two planes with an incisal ridge, the design in
/// one tapered plane with an offset incisal surface, so they differ more).
void phantom_against_truth(tp::ToothKind kind, double max_mean_mm) {
  SCOPED_TRACE(std::string(tp::to_string(kind)));
  const auto pc = tp::phantom::make_phantom(tp::phantom::PhantomOptions{.kind = kind, .resolution_mm = 0.3});
  tp::CrownDesignOptions<double> o{.tooth = kind, .insertion_axis_S = pc.insertion_axis_S, .angular_samples = 96, .profile_step_mm = 0.2};
  o.margin_S = pc.finishing_line_S;
  o.neighbours_S = pc.neighbours;
  const auto d = tp::design_crown_preparation(pc.unprepared, o);
  expect_well_formed(d, pc.unprepared);
  expect_checks_hold(d, pc.options.convergence_deg);
  // Designed finishing line vs the phantom's (closest vertex distance, both on the same surface).
  double worst = 0;
  for (Eigen::Index i = 0; i < d.finishing_line_S.rows(); ++i) {
    double best = 1e300;
    for (Eigen::Index k = 0; k < pc.finishing_line_S.rows(); ++k) best = std::min(best, (d.finishing_line_S.row(i) - pc.finishing_line_S.row(k)).norm());
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.3);
  const auto& r = d.report;
  EXPECT_GE(r.min_unraised_occlusal_reduction_mm, 1.8 - 0.05);
  EXPECT_EQ(r.raised_occlusal_fraction, 0.0);
  EXPECT_GE(r.min_shoulder_width_mm, pc.options.shoulder_width_mm - 1e-9);
  EXPECT_LT(r.mean_shoulder_width_mm, 2.0 * pc.options.shoulder_width_mm);
  EXPECT_TRUE(r.thin_points_S.empty());
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  // The phantom's neighbours are ≥ 0.2 mm away: the footprint clears them.
  EXPECT_GE(r.min_neighbour_clearance_mm, 0.2);
  // The phantom's preparation and ours: mean and largest distance from our vertices to theirs.
  const tp::AabbTree<double> truth(pc.prepared);
  double sum = 0, mx = 0;
  for (Eigen::Index i = 0; i < d.prepared_S.V.rows(); ++i) {
    const double e = std::sqrt(truth.closest_point(Eigen::Vector3d(d.prepared_S.V.row(i).transpose())).sq_distance);
    sum += e;
    mx = std::max(mx, e);
  }
  const double mean = sum / double(d.prepared_S.V.rows());
  EXPECT_LT(mean, max_mean_mm);
  EXPECT_LT(mx, 4 * max_mean_mm);
  // The phantom's own preparation is at least as deep: its axial wall is ~1.0–1.35 mm inside the
  // unprepared crown, ours ≥ the requested 1.2 mm; so is its occlusal surface (1.4–1.8 mm vs ≥ 1.8).
  EXPECT_GE(r.mean_axial_reduction_mm, 1.2);
}

}  // namespace

TEST(DesignCrown, PhantomMolarAgainstItsKnownPreparation) { phantom_against_truth(tp::ToothKind::molar, 0.25); }
TEST(DesignCrown, PhantomPremolarAgainstItsKnownPreparation) { phantom_against_truth(tp::ToothKind::premolar, 0.25); }
TEST(DesignCrown, PhantomCanineAgainstItsKnownPreparation) { phantom_against_truth(tp::ToothKind::canine, 0.6); }
TEST(DesignCrown, PhantomIncisorAgainstItsKnownPreparation) { phantom_against_truth(tp::ToothKind::incisor, 0.6); }

TEST(DesignCrown, OpenAtTheCervicalEndMatchesTheClosedCrown) {
  // Geometry: FDI 36 with its cervical cap removed (every face turned > 60° away from the axis, then
  // the largest remaining component): the crown is open at the cervical end only. The design must
  // match the closed crown's: same cervical end (the side faces start at the same height), so the
  // same finishing line to sampling accuracy.
  const auto U = real(36);
  const Eigen::Vector3d z = tp::estimate_long_axis(U, tp::ToothKind::molar);
  const auto g = tp::face_geometry(U);
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < U.F.rows(); ++f)
    if (g.N.row(f).dot(z.transpose()) > -0.5) keep.push_back(int(f));
  tp::TriMesh<double> open;
  open.V = U.V;
  open.F.resize(Eigen::Index(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) open.F.row(Eigen::Index(i)) = U.F.row(keep[i]);
  {
    const tp::Topology t = tp::build_topology(open);
    std::vector<int> count(std::size_t(t.num_components), 0);
    for (int c : t.face_component) ++count[std::size_t(c)];
    const int big = int(std::max_element(count.begin(), count.end()) - count.begin());
    tp::TriMesh<double> one;
    one.V = open.V;
    std::vector<int> rows;
    for (Eigen::Index f = 0; f < open.F.rows(); ++f)
      if (t.face_component[std::size_t(f)] == big) rows.push_back(int(f));
    one.F.resize(Eigen::Index(rows.size()), 3);
    for (std::size_t i = 0; i < rows.size(); ++i) one.F.row(Eigen::Index(i)) = open.F.row(rows[i]);
    open = one;
  }
  ASSERT_FALSE(tp::build_topology(open).boundary_loops.empty());
  const tp::CrownDesignOptions<double> o{.insertion_axis_S = z, .angular_samples = 96, .profile_step_mm = 0.2};
  const auto closed_d = tp::design_crown_preparation(U, o);
  const auto open_d = tp::design_crown_preparation(open, o);
  expect_well_formed(open_d, open);
  expect_checks_hold(open_d);
  ASSERT_TRUE(closed_d.ok);
  ASSERT_EQ(open_d.finishing_line_S.rows(), closed_d.finishing_line_S.rows());
  double worst = 0;
  for (Eigen::Index i = 0; i < open_d.finishing_line_S.rows(); ++i) worst = std::max(worst, (open_d.finishing_line_S.row(i) - closed_d.finishing_line_S.row(i)).norm());
  EXPECT_LT(worst, 0.1);
}

TEST(DesignCrown, BadInputMeshesThrowClearErrors) {
  const auto U = real(36);
  const auto expect_error = [](const tp::TriMesh<double>& m, const std::string& part) {
    try {
      (void)tp::design_crown_preparation(m, tp::CrownDesignOptions<double>{.insertion_axis_S = Eigen::Vector3d(0, 1, 0), .angular_samples = 32});
      ADD_FAILURE() << "no InputError; expected one mentioning \"" << part << "\"";
    } catch (const tp::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  {  // a NaN vertex
    auto m = U;
    m.V(7, 1) = std::numeric_limits<double>::quiet_NaN();
    expect_error(m, "not finite");
  }
  {  // an infinite vertex, and the same without a given axis (the axis estimate must not see it)
    auto m = U;
    m.V(3, 0) = std::numeric_limits<double>::infinity();
    expect_error(m, "not finite");
    EXPECT_THROW((void)tp::design_crown_preparation(m), tp::InputError);
  }
  {  // a single triangle (tiny)
    tp::TriMesh<double> m;
    m.V.resize(3, 3);
    m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
    m.F.resize(1, 3);
    m.F << 0, 1, 2;
    expect_error(m, "at least 4 faces");
  }
  {  // a flat square of four triangles (degenerate: no volume, no height)
    tp::TriMesh<double> m;
    m.V.resize(5, 3);
    m.V << 0, 0, 0, 5, 0, 0, 5, 0, 5, 0, 0, 5, 2.5, 0, 2.5;
    m.F.resize(4, 3);
    m.F << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
    expect_error(m, "flat or degenerate");
  }
  {  // an out-of-range face index
    auto m = U;
    m.F(5, 2) = int(m.V.rows()) + 3;
    expect_error(m, "invalid vertex index");
  }
  {  // two crowns in one mesh
    const auto n = real(37);
    tp::TriMesh<double> m;
    m.V.resize(U.V.rows() + n.V.rows(), 3);
    m.V << U.V, n.V;
    m.F.resize(U.F.rows() + n.F.rows(), 3);
    m.F << U.F, (n.F.array() + int(U.V.rows())).matrix();
    expect_error(m, "connected components");
  }
  {  // a hole in the occlusal surface: drop the face with the highest centroid along +y
    Eigen::Index top = 0;
    double best = -1e300;
    for (Eigen::Index f = 0; f < U.F.rows(); ++f) {
      const double y = U.V(U.F(f, 0), 1) + U.V(U.F(f, 1), 1) + U.V(U.F(f, 2), 1);
      if (y > best) { best = y; top = f; }
    }
    tp::TriMesh<double> m;
    m.V = U.V;
    m.F.resize(U.F.rows() - 1, 3);
    for (Eigen::Index f = 0, k = 0; f < U.F.rows(); ++f)
      if (f != top) m.F.row(k++) = U.F.row(f);
    expect_error(m, "hole away from the cervical end");
  }
  // Non-finite options.
  EXPECT_THROW((void)tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.insertion_axis_S = Eigen::Vector3d(0, std::nan(""), 1)}), tp::InputError);
  EXPECT_THROW((void)tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.axial_reduction_mm = std::nan("")}), tp::InputError);
  {
    tp::CrownDesignOptions<double> o;
    o.margin_S = tp::MatX3<double>::Constant(4, 3, std::nan(""));
    EXPECT_THROW((void)tp::design_crown_preparation(U, o), tp::InputError);
  }
  EXPECT_THROW((void)tp::design_crown_preparation(U, tp::CrownDesignOptions<double>{.max_margin_slope_deg = 0}), tp::InputError);
}

TEST(DesignCrown, TinyButValidCrownIsAReportedFailure) {
  // Geometry: FDI 36 scaled to 1/10 (a 1.2 mm crown): valid input, but the 1.2 mm reductions consume
  // it; the design comes back with ok = false and a reason (or, if built, with warnings), never UB.
  auto m = real(36);
  m.V *= 0.1;
  const auto d = tp::design_crown_preparation(m, tp::CrownDesignOptions<double>{.angular_samples = 32});
  EXPECT_TRUE(!d.ok ? !d.reason.empty() : !d.report.warnings.empty());
}
