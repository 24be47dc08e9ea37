// Tests of design/clinical_crown.hpp and of designs on whole teeth: a synthetic single-rooted tooth
// (tests/design/test_shapes.hpp: cemento-enamel junction at z = 0, crown 7.2 mm tall above it, root
// 12.5 mm below) is told from a crown, cut at its cervical line and designed on its crown; a whole
// "tooth" with no cervical constriction is refused with the reason; crowns from scans are left alone.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "design/test_shapes.hpp"
#include "toothprep/design.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/phantom/make_phantom.hpp"

namespace tp = toothprep;
using design_test::whole_tooth;

namespace {

tp::TriMesh<double> real_crown(int fdi) {
  return tp::read_mesh(std::string(TOOTHPREP_TEST_DATA) + "/real/sjtu-case0-lower-molar36/Ref_Mesh_Tag=0_FDI=" + std::to_string(fdi) + ".obj");
}

/// A rotation taking +z far from every coordinate axis (so that nothing depends on the input frame).
Eigen::Isometry3d tilted_frame() {
  return Eigen::Isometry3d(Eigen::Translation3d(12, -4, 30) * Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 0.5).normalized()));
}

}  // namespace

TEST(ClinicalCrown, FindsTheCervicalLineOfAWholeTooth) {
  // Geometry: the synthetic whole tooth, moved into a tilted frame. Its widest section is at the
  // height of contour, 4.2 mm below the cusp ridge; the profile narrows at up to ~0.5 mm/mm over the
  // crown's cervical third and at 0.25 mm/mm along the root: the knee is the CEJ, 7.2 mm below the
  // top. The cut is found within a slice or two of it, across the long axis, and the crown above it
  // is open in one loop lying on the cut plane.
  const Eigen::Isometry3d X = tilted_frame();
  const auto T = design_test::moved(whole_tooth(), X);
  const auto cc = tp::find_clinical_crown(T);
  ASSERT_TRUE(cc.whole_tooth) << cc.reason;
  ASSERT_TRUE(cc.found) << cc.reason;
  EXPECT_EQ(cc.method, "cervical constriction");
  const Eigen::Vector3d z = X.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(cc.long_axis_S.dot(z), std::cos(1.0 * std::numbers::pi / 180));
  EXPECT_NEAR(cc.tooth_length_mm, 19.7, 0.01);
  EXPECT_NEAR(cc.height_of_contour_mm, 4.2, 0.3);
  EXPECT_NEAR(cc.crown_height_mm, 7.2, 0.5);
  EXPECT_GT(cc.elongation, 1.4);
  EXPECT_EQ(cc.roots, 1);
  EXPECT_TRUE(std::isnan(cc.furcation_depth_mm));
  // The cut plane passes through the axis at the CEJ (z = 0 in the tooth's own frame), ± 0.5 mm.
  EXPECT_NEAR((X.inverse() * Eigen::Vector3d(cc.cut_point_S)).z(), 0.0, 0.5);
  const tp::Topology t = tp::build_topology(cc.crown_S);
  EXPECT_EQ(t.num_components, 1);
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  for (int v : t.boundary_loops[0]) EXPECT_NEAR((Eigen::Vector3d(cc.crown_S.V.row(v).transpose()) - Eigen::Vector3d(cc.cut_point_S)).dot(cc.long_axis_S), 0.0, 1e-9);
  for (Eigen::Index i = 0; i < cc.crown_S.V.rows(); ++i)
    EXPECT_GE((Eigen::Vector3d(cc.crown_S.V.row(i).transpose()) - Eigen::Vector3d(cc.cut_point_S)).dot(cc.long_axis_S), -1e-9);
}

TEST(ClinicalCrown, CrownsFromScansAreLeftAlone) {
  // A crown segmented from a scan is capped flat at the cervical cut (the real FDI 36 and the
  // synthetic capped crown) or open there (the phantom's unprepared crown): not whole teeth.
  for (const auto& m : {real_crown(36), design_test::capped_crown()}) {
    const auto cc = tp::find_clinical_crown(m);
    EXPECT_FALSE(cc.whole_tooth) << cc.reason;
    EXPECT_NE(cc.reason.find("cap"), std::string::npos) << cc.reason;
  }
  const auto pc = tp::phantom::make_phantom(tp::phantom::PhantomOptions{.kind = tp::ToothKind::premolar, .resolution_mm = 0.3});
  EXPECT_FALSE(tp::find_clinical_crown(pc.unprepared).whole_tooth);
  // The clinical crown found above is itself open: a crown.
  const auto cc = tp::find_clinical_crown(whole_tooth());
  ASSERT_TRUE(cc.found);
  EXPECT_FALSE(tp::find_clinical_crown(cc.crown_S).whole_tooth);
  // The search switched off.
  EXPECT_FALSE(tp::find_clinical_crown(whole_tooth(), tp::ClinicalCrownOptions<double>{.mode = tp::ClinicalCrownMode::crown}).whole_tooth);
}

TEST(ClinicalCrown, NoConstrictionNoCrown) {
  // A straight peg 20 mm long (r = 4, rounded ends): closed, capless, elongated (a whole tooth by
  // shape) but its section never narrows below a bulge: no cervical line, so no crown, with the
  // reason; the design refuses it (ok = false) instead of designing across it.
  const auto P = design_test::peg();
  const auto cc = tp::find_clinical_crown(P);
  EXPECT_TRUE(cc.whole_tooth);
  EXPECT_FALSE(cc.found);
  EXPECT_NE(cc.reason.find("no cervical line"), std::string::npos) << cc.reason;
  const auto d = tp::design_crown_preparation(P, tp::CrownDesignOptions<double>{.angular_samples = 48, .profile_step_mm = 0.2});
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("whole tooth"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("no cervical line"), std::string::npos) << d.reason;
}

TEST(ClinicalCrown, WholeToothLongAxisIsNotTheCrownsShortAxis) {
  // Why whole teeth need their own long axis: a molar crown's long axis is its direction of least
  // spread (wider than tall); on a whole tooth that direction lies across the tooth.
  const auto T = whole_tooth();
  const Eigen::Vector3d crown_rule = tp::estimate_long_axis(T, tp::ToothKind::molar);
  EXPECT_LT(std::abs(crown_rule.z()), std::cos(60.0 * std::numbers::pi / 180));
  const Eigen::Vector3d whole_rule = tp::tooth_long_axis(T, tp::ToothKind::molar);
  EXPECT_GT(whole_rule.z(), std::cos(1.0 * std::numbers::pi / 180));
}

TEST(ClinicalCrown, DesignOnAWholeToothBetweenWholeNeighbours) {
  // Geometry: the synthetic whole tooth between two copies of itself 0.3 mm away at the height of
  // contour (mesiodistal x), all moved into a tilted frame, no axis given. The design cuts the
  // tooth at its cervical line, searches the insertion axis about the teeth's long axes, and
  // designs on the crown: the finishing line lies above the cut, every prepared vertex inside the
  // tooth, the axial wall ≥ 1.2 mm in, the axis within a few degrees of the long axis (not across
  // it), the footprint clear of the neighbours.
  const Eigen::Isometry3d X = tilted_frame();
  const auto T = whole_tooth();
  const auto T_S = design_test::moved(T, X);
  tp::CrownDesignOptions<double> o{.tooth = tp::ToothKind::molar, .angular_samples = 96, .profile_step_mm = 0.2};
  o.neighbours_S = {design_test::moved(T, X * Eigen::Translation3d(-11.3, 0, 0)), design_test::moved(T, X * Eigen::Translation3d(11.3, 0, 0))};
  const auto d = tp::design_crown_preparation(T_S, o);
  ASSERT_TRUE(d.ok) << d.reason;
  ASSERT_TRUE(d.clinical_crown.found);
  EXPECT_EQ(d.report.outside_vertices, 0);
  EXPECT_GE(d.report.min_axial_reduction_mm, 1.2 - 0.02);
  EXPECT_GE(d.report.min_neighbour_clearance_mm, 0.02);
  const Eigen::Vector3d z = X.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(d.insertion_axis_S.dot(z), std::cos(5.0 * std::numbers::pi / 180)) << d.insertion_axis_S.transpose();
  EXPECT_EQ(d.axis.source, "searched");
  for (Eigen::Index i = 0; i < d.finishing_line_S.rows(); ++i)
    EXPECT_GT((Eigen::Vector3d(d.finishing_line_S.row(i).transpose()) - Eigen::Vector3d(d.clinical_crown.cut_point_S)).dot(d.clinical_crown.long_axis_S), 0.04);
  // Every prepared vertex inside the whole tooth too (the crown is part of it).
  const tp::AabbTree<double> tree(T_S);
  const auto g = tp::face_geometry(T_S);
  int outside = 0;
  for (Eigen::Index i = 0; i < d.prepared_S.V.rows(); ++i) {
    const Eigen::Vector3d x = d.prepared_S.V.row(i).transpose();
    const auto cp = tree.closest_point(x);
    if ((x - cp.point).dot(g.N.row(cp.face).transpose()) > 1e-9 && std::sqrt(cp.sq_distance) > 1e-6) ++outside;
  }
  EXPECT_EQ(outside, 0);
}
