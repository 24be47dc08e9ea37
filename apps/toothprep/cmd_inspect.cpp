// toothprep inspect: the mesh analysis of a prepared-tooth design (the paper's §IV-A).

#include <cmath>
#include <numbers>
#include <optional>

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "toothprep/analysis.hpp"
#include "toothprep/mesh.hpp"

namespace toothprep::cli {

struct InspectArgs {
  std::string prep, scan, tooth = "molar", outward;
};

/// Runs the analysis and returns its JSON summary; prints the human report through `ctx`.
nlohmann::json inspect_design(const Context& ctx, const TriMesh<double>& prep, const std::string& prep_name,
                              const TriMesh<double>* scan, ToothKind kind, const std::optional<Vec3<double>>& outward) {
  const auto rep = validate(prep);
  const Topology topo = build_topology(prep);
  if (topo.closed())
    throw InputError(prep_name + ": the prepared tooth is a closed surface; a full-crown preparation must be open, with the finishing line as its boundary");
  const auto g = face_geometry(prep);
  Progress progress("tool axis");
  progress.update(0);
  const auto ax = tool_axis(prep, g);
  progress.update(1);
  const auto fl = finishing_line(prep, topo, ax.axis);
  nlohmann::json j = {{"format_version", kJsonFormatVersion},
                      {"prep", prep_name},
                      {"faces", prep.F.rows()},
                      {"vertices", prep.V.rows()},
                      {"validation", rep.summary()},
                      {"tool_axis", to_json(ax.axis)},
                      {"tool_axis_objective", ax.objective},
                      {"covered_faces", ax.covered_faces},
                      {"usable_faces", ax.usable_faces},
                      {"fraction_by_count", ax.fraction_by_count},
                      {"fraction_by_area", ax.fraction_by_area},
                      {"skipped_faces", ax.skipped_faces.size()},
                      {"undercut", {{"faces", ax.undercut.faces.size()}, {"area_mm2", ax.undercut.area_mm2},
                                    {"centroid", to_json(ax.undercut.centroid)}, {"clusters", ax.undercut.clusters.size()}}},
                      {"finishing_line", {{"points", fl.points.rows()}, {"perimeter_mm", fl.perimeter_mm}, {"area_mm2", fl.area_mm2}}}};
  nlohmann::json holes = nlohmann::json::array();
  for (const auto& h : fl.holes)
    holes.push_back({{"vertices", h.vertex_ids.size()}, {"area_mm2", h.projected_area_mm2}, {"perimeter_mm", h.perimeter_mm},
                     {"centroid", to_json(h.centroid)}});
  j["defects"] = holes;
  say(ctx, "%s: %lld faces, %lld vertices; %s\n", prep_name.c_str(), static_cast<long long>(prep.F.rows()),
      static_cast<long long>(prep.V.rows()), rep.summary().c_str());
  say(ctx, "tool axis       %.5f %.5f %.5f   (%d of %d faces reachable, %.2f %% by area)\n", ax.axis.x(), ax.axis.y(), ax.axis.z(),
      ax.covered_faces, ax.usable_faces, 100.0 * ax.fraction_by_area);
  say(ctx, "undercuts       %zu faces, %.4f mm2", ax.undercut.faces.size(), ax.undercut.area_mm2);
  if (!ax.undercut.faces.empty())
    say(ctx, " around (%.2f, %.2f, %.2f) in %zu cluster(s)", ax.undercut.centroid.x(), ax.undercut.centroid.y(), ax.undercut.centroid.z(),
        ax.undercut.clusters.size());
  say(ctx, "\nfinishing line  %lld points, perimeter %.3f mm, enclosed area %.3f mm2\n", static_cast<long long>(fl.points.rows()),
      fl.perimeter_mm, fl.area_mm2);
  for (const auto& h : fl.holes)
    say(ctx, "design defect   a hole of %.4f mm2 (perimeter %.3f mm) at (%.2f, %.2f, %.2f)\n", h.projected_area_mm2, h.perimeter_mm,
        h.centroid.x(), h.centroid.y(), h.centroid.z());
  std::optional<ToothFrame<double>> tf;
  if (outward) {
    tf = tooth_frame(prep, fl, ax.axis, kind, *outward);
  } else if (scan) {
    const auto sug = suggest_outward(prep, *scan, ax.axis);
    j["outward_suggestion"] = {{"found", sug.found}, {"confidence", sug.confidence}, {"reason", sug.reason}};
    if (sug.found) tf = tooth_frame(prep, fl, ax.axis, kind, sug);
  }
  if (tf) {
    const Vec3<double> o = tf->X_ST.translation();
    j["tooth_frame"] = {{"X_ST", to_json(tf->X_ST)},
                        {"outward_source", tf->outward_source == OutwardSource::given ? "given" : "suggested"},
                        {"outward_confidence", tf->outward_confidence}};
    say(ctx, "tooth frame     origin (%.3f, %.3f, %.3f), y (outward, %s) %.4f %.4f %.4f\n", o.x(), o.y(), o.z(),
        tf->outward_source == OutwardSource::given ? "given" : "suggested", tf->X_ST.linear()(0, 1), tf->X_ST.linear()(1, 1),
        tf->X_ST.linear()(2, 1));
    if (is_posterior(kind)) {
      const auto split = occlusal_axial_split(prep, fl, tf->X_ST);
      j["occlusal_axial"] = {{"found", split.found}, {"length_mm", split.length_mm}, {"shoulder_faces", split.shoulder_faces},
                             {"axial_faces", split.axial_faces}, {"occlusal_faces", split.occlusal_faces}};
      say(ctx, "occluso-axial   %s, loop %.3f mm; faces: %d shoulder, %d axial, %d occlusal\n", split.found ? "found" : "NOT FOUND",
          split.length_mm, split.shoulder_faces, split.axial_faces, split.occlusal_faces);
    }
  } else {
    say(ctx, "tooth frame     not set: give --outward X,Y,Z (out of the mouth) or --scan to suggest it\n");
  }
  return j;
}

Action add_inspect(CLI::App& app, Context& ctx) {
  auto a = std::make_shared<InspectArgs>();
  app.add_option("--prep", a->prep, "the designed prepared tooth (STL, PLY or OBJ; mm)")->required();
  app.add_option("--scan", a->scan, "the intraoral scan with the neighbouring teeth (suggests the outward direction)");
  app.add_option("--tooth", a->tooth, "molar, premolar, canine, incisor or an FDI number (11-48, e.g. 36)")->capture_default_str()
      ->check(tooth_validator());
  app.add_option("--outward", a->outward, "out-of-the-mouth direction x,y,z in the mesh frame");
  return [&ctx, a] {
    const TriMesh<double> prep = read_checked_mesh(a->prep, "prepared tooth");
    std::optional<TriMesh<double>> scan;
    if (!a->scan.empty()) scan = read_checked_mesh(a->scan, "scan");
    std::optional<Vec3<double>> outward;
    if (!a->outward.empty()) outward = parse_vec3(a->outward, "--outward");
    emit_json(ctx, inspect_design(ctx, prep, a->prep, scan ? &*scan : nullptr, parse_tooth_arg(a->tooth).kind, outward));
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
