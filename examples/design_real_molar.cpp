// Designs a full-crown preparation on the real lower first molar (FDI 36) shipped in tests/data/real,
// between its neighbours 35 and 37 (the margin is lowered where they overhang the footprint), writes
// the prepared tooth to prepared.stl (scan frame, mm) and prints the design report.
// Usage: example_design_real_molar [unprepared.obj|stl|ply [mesial distal]] [out.stl]
#include <cstdio>
#include <string>

#include "toothprep/design.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/io/stl.hpp"

#ifndef TOOTHPREP_EXAMPLE_DATA
#define TOOTHPREP_EXAMPLE_DATA "tests/data"
#endif

int main(int argc, char** argv) {
  namespace tp = toothprep;
  const std::string dir = std::string(TOOTHPREP_EXAMPLE_DATA) + "/real/sjtu-case0-lower-molar36/Ref_Mesh_Tag=0_FDI=";
  const std::string in = argc > 1 ? argv[1] : dir + "36.obj";
  const std::string mesial = argc > 3 ? argv[2] : argc > 1 ? "" : dir + "35.obj";
  const std::string distal = argc > 3 ? argv[3] : argc > 1 ? "" : dir + "37.obj";
  const std::string out = argc == 3 ? argv[2] : argc > 4 ? argv[4] : "prepared.stl";
  try {
    const auto U = tp::read_mesh(in);
    tp::CrownDesignOptions<double> o;
    if (!mesial.empty()) o.neighbours_S = {tp::read_mesh(mesial), tp::read_mesh(distal)};
    const auto d = tp::design_crown_preparation(U, o);
    if (!d.ok) {
      std::fprintf(stderr, "no design: %s\n", d.reason.c_str());
      return 3;
    }
    tp::write_stl(out, d.prepared_S);
    const auto& r = d.report;
    std::printf("insertion axis (scan frame): %.4f %.4f %.4f\n", d.insertion_axis_S.x(), d.insertion_axis_S.y(), d.insertion_axis_S.z());
    std::printf("prepared: %ld vertices, %ld faces -> %s\n", static_cast<long>(d.prepared_S.V.rows()), static_cast<long>(d.prepared_S.F.rows()), out.c_str());
    std::printf("axial reduction    min %.3f mean %.3f mm\n", r.min_axial_reduction_mm, r.mean_axial_reduction_mm);
    std::printf("occlusal reduction min %.3f mean %.3f mm (min where not raised %.3f, raised %.1f%%)\n", r.min_occlusal_reduction_mm,
                r.mean_occlusal_reduction_mm, r.min_unraised_occlusal_reduction_mm, 100 * r.raised_occlusal_fraction);
    std::printf("convergence        %.2f deg [%.2f, %.2f]\n", r.convergence_deg, r.min_convergence_deg, r.max_convergence_deg);
    std::printf("shoulder width     min %.3f mean %.3f max %.3f mm, max tilt %.1f deg\n", r.min_shoulder_width_mm, r.mean_shoulder_width_mm,
                r.max_shoulder_width_mm, r.max_shoulder_tilt_rad * 180 / 3.141592653589793);
    std::printf("undercut area      %.4f mm2; stump radius min %.3f mm; outside vertices %d\n", r.undercut_area_mm2, r.min_stump_radius_mm, r.outside_vertices);
    if (!o.neighbours_S.empty()) std::printf("neighbour clearance %.3f mm (margin lowered by up to %.3f mm)\n", r.min_neighbour_clearance_mm, r.max_margin_lowering_mm);
    for (const auto& w : r.warnings) std::printf("warning: %s\n", w.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
