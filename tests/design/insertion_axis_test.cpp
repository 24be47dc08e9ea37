// Tests of design/insertion_axis.hpp: the insertion axis is searched so that the finishing line's
// footprint along it clears the neighbours' contact bulges, as near the reference as that allows —
// on a synthetic crown between two copies whose reference leans toward one of them (hand-computed
// overlap), and on the real crowns of both arches whose occlusal-plane normal alone overlaps a
// neighbour (lower lateral incisor 42, upper lateral incisor 12, lower premolar 45).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "design/test_shapes.hpp"
#include "toothprep/design.hpp"
#include "design/design_test_support.hpp"
#include "toothprep/io/read_mesh.hpp"

namespace tp = toothprep;
namespace dd = toothprep::design::detail;

namespace {

double deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / std::numbers::pi; }


tp::CrownDesignOptions<double> arch_options(int fdi) {
  const auto& a = design_test::real_arch(tp::fdi_jaw(fdi));
  tp::CrownDesignOptions<double> o{.tooth = tp::fdi_tooth_kind(fdi), .angular_samples = 96, .profile_step_mm = 0.2};
  o.occlusal_normal_S = a.occlusal_S;
  for (const auto* n : a.neighbours(fdi)) o.neighbours_S.push_back(n->mesh_S);
  return o;
}

}  // namespace

TEST(InsertionAxis, LeaningReferenceIsCorrectedUntilTheFootprintClears) {
  // Geometry: the synthetic capped crown (cervical radius 4.4 × 3.8, bulge 5.5 × 4.75 at 3 mm)
  // between two copies along x with 0.2 mm between the bulges. Along the crown's axis z the
  // finishing line (r = 1.1·(4 + sin(π·0.5/6)) ≈ 4.69 at 0.5 mm) clears their footprint (5.7) by
  // ≈ 1.01 mm. A reference leaning 25° toward +x drags the +x neighbour's bulge (3 mm up)
  // 3·tan 25° ≈ 1.4 mm across: the footprint overlaps it there. The search must tilt back toward z
  // until it clears, and of the clearing axes take the one nearest the tooth's own long axis (z).
  const auto U = design_test::capped_crown();
  tp::CrownDesignOptions<double> o{.tooth = tp::ToothKind::premolar, .angular_samples = 72, .profile_step_mm = 0.2};
  o.neighbours_S = {design_test::moved(U, Eigen::Isometry3d(Eigen::Translation3d(-11.2, 0, 0))), design_test::moved(U, Eigen::Isometry3d(Eigen::Translation3d(11.2, 0, 0)))};
  const Eigen::Vector3d ref = Eigen::AngleAxisd(25 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ();
  const auto topo = dd::validate_crown_input(U, o);
  const auto along_ref = dd::footprint_clearance_along(U, topo, ref, o, 72);
  ASSERT_TRUE(along_ref.has_value());
  EXPECT_LT(*along_ref, 0.0);
  const auto along_z = dd::footprint_clearance_along(U, topo, Eigen::Vector3d::UnitZ(), o, 72);
  EXPECT_NEAR(*along_z, 5.7 - 1.1 * (4 + std::sin(std::numbers::pi * 0.5 / 6)), 0.05);
  o.axis_search.reference_S = ref;
  o.axis_search.max_tilt_deg = 30;
  const auto ax = tp::choose_insertion_axis(U, o);
  const double target = o.neighbour_clearance_mm + o.axis_search.clearance_margin_mm;
  EXPECT_TRUE(ax.clears);
  EXPECT_GE(ax.clearance_mm, target);
  EXPECT_GT(ax.tilt_deg, 0.0);
  EXPECT_LE(ax.tilt_deg, 25.0 + 1e-9);
  EXPECT_NEAR(deg(ax.axis_S, ref), ax.tilt_deg, 1e-9);
  // The reference overlapped; the tooth's own axis (z, inside the 30° cone) clears: it is chosen.
  EXPECT_LT(deg(ax.axis_S, Eigen::Vector3d::UnitZ()), 1.0);
  // Nearest the preferred direction: no clearing candidate lies nearer z.
  for (const auto& c : ax.ranked) {
    if (c.clearance_mm >= target) {
      EXPECT_GE(deg(c.axis_S, Eigen::Vector3d::UnitZ()) + 1e-9, deg(ax.axis_S, Eigen::Vector3d::UnitZ()));
    }
  }
  // The design made on it keeps the clearance at its finer sampling.
  o.angular_samples = 96;
  const auto d = tp::design_crown_preparation(U, o);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.axis.source, "searched");
  EXPECT_GE(d.report.min_neighbour_clearance_mm, o.neighbour_clearance_mm);
  EXPECT_NEAR(deg(d.insertion_axis_S, ax.axis_S), 0.0, 1e-9);
}

TEST(InsertionAxis, WithoutNeighboursTheReferenceIsTheAxis) {
  const auto U = design_test::capped_crown();
  tp::CrownDesignOptions<double> o{.angular_samples = 48};
  o.occlusal_normal_S = Eigen::Vector3d(0, 0.1, 1);
  const auto ax = tp::choose_insertion_axis(U, o);
  EXPECT_NEAR(deg(ax.axis_S, Eigen::Vector3d(0, 0.1, 1)), 0.0, 1e-9);
  EXPECT_EQ(ax.tilt_deg, 0.0);
  EXPECT_EQ(ax.reference, "the occlusal-plane normal");
  o.axis_search.max_tilt_deg = 90;
  EXPECT_THROW(tp::choose_insertion_axis(U, o), tp::InputError);
}

TEST(InsertionAxis, RealCrownsWhoseOcclusalNormalOverlapsANeighbour) {
  // The real crowns on which the arch's occlusal-plane normal alone lets a neighbour's bulge
  // overhang the finishing line (clearance along it, at 96 half-planes: 42 −0.62, 12 −0.26,
  // 45 0.00 mm): designed between their real neighbours with the arch normal as the reference, the
  // axis found clears them by at least the gate's 0.05 mm within 20° of the normal.
  for (int fdi : {42, 12, 45}) {
    SCOPED_TRACE("FDI " + std::to_string(fdi));
    const auto o = arch_options(fdi);
    const auto& t = design_test::real_arch(tp::fdi_jaw(fdi)).at(fdi);
    const auto d = tp::design_crown_preparation(t.mesh_S, o);
    ASSERT_TRUE(d.ok) << d.reason;
    EXPECT_EQ(d.axis.source, "searched");
    // At least the plan gate's bur clearance; the requested 0.08 mm, or a warning naming the axis
    // search's best (the search samples 72 half-planes and seeks 0.03 mm more: it may fall short of
    // its own target on an axis where the design, at 96, reaches the requested clearance).
    EXPECT_GE(d.report.min_neighbour_clearance_mm, 0.05);
    bool warned = false;
    for (const auto& w : d.report.warnings) warned = warned || w.find("footprint") != std::string::npos;
    EXPECT_TRUE(d.report.min_neighbour_clearance_mm >= o.neighbour_clearance_mm || warned) << d.report.min_neighbour_clearance_mm;
    ASSERT_TRUE(d.axis_to_occlusal_normal_deg.has_value());
    EXPECT_GT(*d.axis_to_occlusal_normal_deg, 0.0);
    EXPECT_LE(*d.axis_to_occlusal_normal_deg, 20.0 + 1e-9);
    EXPECT_NEAR(*d.axis_to_occlusal_normal_deg, deg(d.insertion_axis_S, design_test::real_arch(tp::fdi_jaw(fdi)).occlusal_S), 1e-9);
    EXPECT_EQ(d.report.outside_vertices, 0);
    RecordProperty("axis_to_occlusal_normal_deg_" + std::to_string(fdi), std::to_string(*d.axis_to_occlusal_normal_deg));
  }
}

TEST(InsertionAxis, RobustLongAxisAveragesAWholeToothWithItsNeighbours) {
  // Three synthetic whole teeth (long axis +z) side by side; the middle one tilted 12° about y: its
  // own long axis is 12° from z, the average with its two upright neighbours about 4°.
  const auto W = design_test::whole_tooth(64);
  const Eigen::Isometry3d tilt(Eigen::AngleAxisd(12 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()));
  const auto T = design_test::moved(W, tilt);
  const std::vector<tp::TriMesh<double>> nb{design_test::moved(W, Eigen::Isometry3d(Eigen::Translation3d(-11.5, 0, 0))),
                                            design_test::moved(W, Eigen::Isometry3d(Eigen::Translation3d(11.5, 0, 0)))};
  const Eigen::Vector3d own = tp::tooth_long_axis(T, tp::ToothKind::premolar);
  EXPECT_NEAR(deg(own, tilt.linear() * Eigen::Vector3d::UnitZ()), 0.0, 1.0);
  const Eigen::Vector3d avg = tp::robust_long_axis(T, nb, tp::ToothKind::premolar);
  EXPECT_NEAR(deg(avg, Eigen::Vector3d::UnitZ()), 4.0, 1.0);
  EXPECT_GT(avg.z(), 0.0);
}
