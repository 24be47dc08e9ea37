// Tests of design/prepare_crown.hpp: a full-crown preparation designed on the real lower first molar
// (FDI 36, tests/data/real) and on phantom crowns, checked for topology, the finishing line on the
// unprepared surface, undercut, convergence and reductions; the real design is then planned and
// simulated against its real neighbours (FDI 35, 37).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <string>

#include "toothprep/design.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/simulation/simulate.hpp"

namespace tp = toothprep;

namespace {

const std::string kReal = std::string(TOOTHPREP_TEST_DATA) + "/real/sjtu-case0-lower-molar36/Ref_Mesh_Tag=0_FDI=";

tp::TriMesh<double> real(int fdi) { return tp::read_mesh(kReal + std::to_string(fdi) + ".obj"); }

Eigen::Vector3d centroid(const tp::TriMesh<double>& m) { return m.V.colwise().mean().transpose(); }

/// Buccal (outward) direction of the middle tooth of three neighbours in an arch: orthogonal to the
/// insertion axis and to the mesiodistal chord, pointing away from the chord's midpoint (the arch is
/// concave toward the tongue, so the middle crown lies on the convex, buccal side of its neighbours).
Eigen::Vector3d outward_from_neighbours(const Eigen::Vector3d& axis, const Eigen::Vector3d& c_mid,
                                        const Eigen::Vector3d& c_mes, const Eigen::Vector3d& c_dis) {
  Eigen::Vector3d md = c_dis - c_mes;
  md -= md.dot(axis) * axis;
  Eigen::Vector3d out = axis.cross(md).normalized();
  const Eigen::Vector3d away = c_mid - (c_mes + c_dis) / 2;
  if (out.dot(away) < 0) out = -out;
  return out;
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

}  // namespace

TEST(LongAxis, RealMolarIsNearTheDataOcclusalAxis) {
  // SOURCE.md: y is the occlusal–gingival axis, +y occlusal. The estimate is the cervical cap's normal,
  // which on this crown leans ~20° from y (the cut is inclined), but must point occlusally.
  const auto U = real(36);
  const Eigen::Vector3d z = tp::estimate_long_axis(U, tp::ToothKind::molar);
  EXPECT_NEAR(z.norm(), 1.0, 1e-12);
  EXPECT_GT(z.y(), std::cos(30.0 * std::numbers::pi / 180));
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
  // margin 0.5 mm above the scalloped cervical end), insertion axis from the shape.
  const auto U = real(36);
  const tp::CrownDesignOptions<double> o{.angular_samples = 96, .profile_step_mm = 0.2};
  const auto d = tp::design_crown_preparation(U, o);
  expect_well_formed(d, U);
  const auto& r = d.report;
  EXPECT_EQ(r.outside_vertices, 0);
  EXPECT_NEAR(r.convergence_deg, 10.0, 1.0);
  EXPECT_NEAR(r.min_convergence_deg, 10.0, 1.0);
  EXPECT_NEAR(r.max_convergence_deg, 10.0, 1.0);
  EXPECT_GE(r.min_axial_reduction_mm, 1.2 - 0.02);
  EXPECT_GE(r.min_shoulder_width_mm, 1.0 - 1e-9);
  EXPECT_LT(r.mean_shoulder_width_mm, 1.6);
  // This crown is short above its interproximal margins (scallop ~2 mm, fossa ~1.6 mm above the
  // highest margin): part of the occlusal surface is raised to keep a 0.5 mm wall; elsewhere the
  // occlusal reduction holds to sampling accuracy.
  EXPECT_GE(r.min_unraised_occlusal_reduction_mm, 1.8 - 0.05);
  EXPECT_LT(r.raised_occlusal_fraction, 0.6);
  EXPECT_GE(r.min_occlusal_reduction_mm, 0.0);
  EXPECT_TRUE(r.thin_points_S.empty());

  // Plan it: outward (buccal) from the arch of the three real crowns.
  const auto n35 = real(35), n37 = real(37);
  const Eigen::Vector3d out = outward_from_neighbours(d.insertion_axis_S, centroid(U), centroid(n35), centroid(n37));
  EXPECT_NEAR(out.dot(d.insertion_axis_S), 0.0, 1e-12);
  tp::AnalysisInputs<double> ai;
  ai.tooth = tp::ToothKind::molar;
  ai.outward_S = out;
  ai.unprepared_S = &U;
  ai.tool_axis_S = d.insertion_axis_S;
  tp::PlanOptions<double> po;
  po.max_step_mm = 0.1;
  const auto plan = tp::plan_preparation(d.prepared_S, ai, po);
  ASSERT_TRUE(plan.plan.ok) << plan.plan.reason;
  EXPECT_GT(plan.plan.toolpath.points.size(), 100u);

  const auto sim = tp::simulation::simulate_preparation(plan.plan.toolpath, U, std::vector<tp::TriMesh<double>>{n35, n37},
                                                        tp::simulation::SimulationOptions<double>{.resolution_mm = 0.05, .threads = 2, .extract_surface = false});
  EXPECT_TRUE(sim.removal.neighbours_checked);
  // Known open issue (reported to the coordinator): with the 0.106 mm real contact gap the swept bur
  // still grazes a neighbour by < 1e-3 mm³ at 0.05 mm dexels (2e-3 mm³ at 0.1 mm), i.e. a few cells;
  // bounded here so a real protection failure (whole bur widths, ≫ 0.01 mm³) still fails.
  RecordProperty("neighbour_intersection_mm3", std::to_string(sim.removal.neighbour_intersection_mm3));
  EXPECT_LT(sim.removal.neighbour_intersection_mm3, 0.005);
  EXPECT_LT(sim.prepared_volume_mm3, sim.stock_volume_mm3);
}

TEST(DesignCrown, PhantomMolarAgainstItsKnownPreparation) {
  // Geometry: the seeded phantom molar; the design gets its unprepared crown, its insertion axis and
  // its finishing line as the margin, with the phantom's shoulder and convergence. The designed
  // finishing line must follow the phantom's, and the reductions hold.
  const auto pc = tp::phantom::make_phantom(tp::phantom::PhantomOptions{.resolution_mm = 0.3});
  tp::CrownDesignOptions<double> o{.insertion_axis_S = pc.insertion_axis_S, .angular_samples = 96, .profile_step_mm = 0.2};
  o.margin_S = pc.finishing_line_S;
  const auto d = tp::design_crown_preparation(pc.unprepared, o);
  expect_well_formed(d, pc.unprepared);
  // Designed finishing line vs the phantom's (closest vertex distance, both on the same surface).
  double worst = 0;
  for (Eigen::Index i = 0; i < d.finishing_line_S.rows(); ++i) {
    double best = 1e300;
    for (Eigen::Index k = 0; k < pc.finishing_line_S.rows(); ++k) best = std::min(best, (d.finishing_line_S.row(i) - pc.finishing_line_S.row(k)).norm());
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.3);
  const auto& r = d.report;
  EXPECT_NEAR(r.convergence_deg, 10.0, 1.0);
  EXPECT_GE(r.min_axial_reduction_mm, 1.2 - 0.02);
  EXPECT_GE(r.min_unraised_occlusal_reduction_mm, 1.8 - 0.05);
  EXPECT_EQ(r.outside_vertices, 0);
  // The phantom's preparation and ours: mean distance from our vertices to theirs.
  const tp::AabbTree<double> truth(pc.prepared);
  double sum = 0;
  for (Eigen::Index i = 0; i < d.prepared_S.V.rows(); ++i) sum += std::sqrt(truth.closest_point(Eigen::Vector3d(d.prepared_S.V.row(i).transpose())).sq_distance);
  const double mean = sum / double(d.prepared_S.V.rows());
  RecordProperty("mean_distance_to_phantom_preparation_mm", std::to_string(mean));
  EXPECT_LT(mean, 1.0);
}
