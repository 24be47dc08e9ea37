// Every tooth of both real arches (tests/data/real/sjtu-case0-arch, MIT: 28 crowns, FDI 11–17,
// 21–27, 31–37, 41–47) designed between its real neighbours with the arch known: the insertion axis
// is searched within 20° of the arch's occlusal-plane normal so that the finishing line's footprint
// clears the neighbours, the outward direction comes from the arch. Prints the per-tooth table of
// docs/design.md (`build/tests/test_design --gtest_filter=ArchDesign.*`).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "toothprep/design.hpp"
#include "design/design_test_support.hpp"
#include "toothprep/io/read_mesh.hpp"

namespace tp = toothprep;

namespace {


}  // namespace

TEST(ArchDesign, EveryToothOfBothRealArchesClearsItsNeighbours) {
  // For each tooth: a design (none refused), no prepared vertex outside the crown, no undercut, the
  // axis within 20° of the occlusal normal, the footprint at least the plan gate's bur clearance
  // (0.05 mm) from both neighbours (the design seeks 0.08 mm), an outward direction from the arch on
  // the tooth's outer side (away from the arch's inside).
  std::printf("| FDI | kind | axis to occlusal normal (°) | footprint clearance (mm) | min axial (mm) | min occlusal (mm) | min occlusal, not raised (mm) | raised | outside vertices | outward (confidence) | warnings |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [file, jaw] : {std::pair{"Ref_Upper_Mesh_Tag=0.obj", tp::Jaw::upper}, std::pair{"Ref_Lower_Mesh_Tag=0.obj", tp::Jaw::lower}}) {
    const auto arch = tp::label_dental_arch<double>(tp::read_mesh(std::string(TOOTHPREP_TEST_DATA) + "/real/sjtu-case0-arch/" + file), jaw);
    Eigen::Vector3d inside = Eigen::Vector3d::Zero();
    for (const auto& t : arch.teeth) inside += t.centroid_S;
    inside /= double(arch.teeth.size());
    for (const auto& t : arch.teeth) {
      SCOPED_TRACE("FDI " + std::to_string(t.fdi));
      tp::CrownDesignOptions<double> o{.tooth = t.kind, .angular_samples = 96, .profile_step_mm = 0.2};
      o.occlusal_normal_S = arch.occlusal_S;
      std::vector<Eigen::Vector3d> nc;
      for (const auto* n : arch.neighbours(t.fdi)) {
        o.neighbours_S.push_back(n->mesh_S);
        nc.push_back(n->centroid_S);
      }
      const auto d = tp::design_crown_preparation(t.mesh_S, o);
      ASSERT_TRUE(d.ok) << d.reason;
      const auto& r = d.report;
      EXPECT_EQ(r.outside_vertices, 0);
      EXPECT_EQ(r.undercut_area_mm2, 0.0);
      ASSERT_TRUE(d.axis_to_occlusal_normal_deg.has_value());
      EXPECT_LE(*d.axis_to_occlusal_normal_deg, 20.0 + 1e-9);
      EXPECT_GE(r.min_neighbour_clearance_mm, 0.05);
      EXPECT_TRUE(r.min_neighbour_clearance_mm >= o.neighbour_clearance_mm || design_test::has_warning(d, "footprint")) << r.min_neighbour_clearance_mm;
      const auto w = tp::suggest_design_outward(d.insertion_axis_S, t.centroid_S, nc, &arch, t.fdi);
      ASSERT_TRUE(w.found) << w.reason;
      EXPECT_GT(w.outward_S.dot(t.centroid_S - inside), 0.0);
      EXPECT_NEAR(w.outward_S.dot(d.insertion_axis_S), 0.0, 1e-9);
      std::string warn;
      for (const auto& s : r.warnings) {
        const std::string k = s.find("raised") != std::string::npos ? "raised occlusal"
                              : s.find("axial reduction") != std::string::npos ? "axial short"
                              : s.find("occlusal reduction") != std::string::npos ? "occlusal short"
                              : s.find("thin") != std::string::npos ? "thin"
                              : s.find("footprint") != std::string::npos ? "footprint"
                              : s.find("insertion axis") != std::string::npos ? "axis search short"
                              : s.find("pulled") != std::string::npos ? "pulled inside"
                              : s.substr(0, 30);
        warn += (warn.empty() ? "" : ", ") + k;
      }
      std::printf("| %d | %s | %.1f | %.3f | %.3f | %.3f | %.3f | %.0f %% | %d | %s (%.2f) | %s |\n", t.fdi, std::string(tp::to_string(t.kind)).c_str(), *d.axis_to_occlusal_normal_deg,
                  r.min_neighbour_clearance_mm, r.min_axial_reduction_mm, r.min_occlusal_reduction_mm, r.min_unraised_occlusal_reduction_mm, 100 * r.raised_occlusal_fraction,
                  r.outside_vertices, w.source.c_str(), w.confidence, warn.c_str());
    }
  }
}
