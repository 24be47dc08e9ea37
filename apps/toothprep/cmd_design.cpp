// toothprep design: a full-crown preparation target derived from an unprepared tooth (and, optionally,
// its two neighbours), written as the files `toothprep plan` takes.

#include "design_job.hpp"

#include <fstream>

#include "cli_util.hpp"
#include "toothprep/design.hpp"
#include "toothprep/io.hpp"

namespace toothprep::cli {

DesignOutcome run_design(const Context& ctx, const DesignJob& job) {
  CrownDesignOptions<double> o;
  o.tooth = job.tooth;
  o.insertion_axis_S = job.axis;
  o.neighbours_S = job.neighbours;
  if (job.axial_mm) o.axial_reduction_mm = *job.axial_mm;
  if (job.occlusal_mm) o.occlusal_reduction_mm = *job.occlusal_mm;
  if (job.convergence_deg) o.convergence_deg = *job.convergence_deg;
  if (job.shoulder_mm) o.shoulder_width_mm = *job.shoulder_mm;
  const auto d = design_crown_preparation(job.unprepared, o);
  if (!d.ok) throw Infeasible(job.unprepared_name + ": no preparation can be designed: " + d.reason);

  DesignOutcome res;
  res.prepared = d.prepared_S;
  res.axis = d.insertion_axis_S;
  std::filesystem::create_directories(job.out);
  write_mesh(job.out / "prepared.stl", d.prepared_S);
  write_mesh(job.out / "unprepared.stl", job.unprepared);
  TriMesh<double>& scan = res.scan;
  scan = job.unprepared;
  if (!job.neighbours.empty()) {
    TriMesh<double> nb = job.neighbours[0];
    for (std::size_t i = 1; i < job.neighbours.size(); ++i) nb = concatenate(nb, job.neighbours[i]);
    write_mesh(job.out / "neighbours.stl", nb);
    res.neighbours = nb;
    scan = concatenate(scan, nb);
  }
  write_mesh(job.out / "scan.stl", scan);

  // Out of the mouth: buccal of the chord through the two neighbours (the plan needs it and these
  // crowns carry no cheek or gingiva to suggest it).
  nlohmann::json outward = nullptr;
  if (job.neighbours.size() == 2) {
    auto centroid = [](const TriMesh<double>& m) { return Vec3<double>(m.V.colwise().mean().transpose()); };
    const auto a = buccal_from_neighbours(d.insertion_axis_S, centroid(job.unprepared), centroid(job.neighbours[0]),
                                          centroid(job.neighbours[1]));
    res.outward = a.outward;
    outward = {{"direction", to_json(a.outward)}, {"offset_from_neighbours_chord_mm", a.offset_mm}};
    if (a.offset_mm < 0.3)
      res.warnings.push_back("the tooth stands only " + std::to_string(a.offset_mm) +
                             " mm buccal of its neighbours' chord: check the suggested outward direction");
  }
  const auto& r = d.report;
  for (const auto& w : r.warnings) res.warnings.push_back(w);
  res.summary = {
      {"format_version", kJsonFormatVersion},
      {"unprepared", job.unprepared_name},
      {"out", job.out.string()},
      {"units", "mm"},
      {"frame", "the input meshes' frame"},
      {"insertion_axis", to_json(d.insertion_axis_S)},
      {"outward", outward},
      {"prepared_faces", d.prepared_S.F.rows()},
      {"finishing_line_points", d.finishing_line_S.rows()},
      {"axial_reduction_mm", {{"min", r.min_axial_reduction_mm}, {"mean", r.mean_axial_reduction_mm}}},
      {"occlusal_reduction_mm",
       {{"min", r.min_occlusal_reduction_mm}, {"mean", r.mean_occlusal_reduction_mm},
        {"min_where_not_raised", r.min_unraised_occlusal_reduction_mm}, {"raised_fraction", r.raised_occlusal_fraction}}},
      {"convergence_deg", {{"mean", r.convergence_deg}, {"min", r.min_convergence_deg}, {"max", r.max_convergence_deg}}},
      {"shoulder_width_mm", {{"min", r.min_shoulder_width_mm}, {"mean", r.mean_shoulder_width_mm}, {"max", r.max_shoulder_width_mm}}},
      {"max_shoulder_tilt_deg", r.max_shoulder_tilt_rad * 180 / 3.14159265358979323846},
      {"undercut_area_mm2", r.undercut_area_mm2},
      {"min_stump_radius_mm", r.min_stump_radius_mm},
      {"margin_height_mm", {{"min", r.min_margin_height_mm}, {"max", r.max_margin_height_mm}}},
      {"min_neighbour_clearance_mm", job.neighbours.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.min_neighbour_clearance_mm)},
      {"thin_points", r.thin_points_S.size()},
      {"warnings", res.warnings},
      {"files", job.neighbours.empty() ? nlohmann::json{"prepared.stl", "unprepared.stl", "scan.stl", "design.json"}
                                       : nlohmann::json{"prepared.stl", "unprepared.stl", "neighbours.stl", "scan.stl", "design.json"}},
  };
  const auto file = job.out / "design.json";
  std::ofstream(file) << res.summary.dump(2) << "\n";
  if (!std::ofstream(file, std::ios::app)) throw IoError(file.string() + ": cannot write");

  say(ctx, "designed %s -> %s/prepared.stl (%lld faces)\n", job.unprepared_name.c_str(), job.out.string().c_str(),
      static_cast<long long>(d.prepared_S.F.rows()));
  say(ctx, "  axial reduction    min %.3f mean %.3f mm\n", r.min_axial_reduction_mm, r.mean_axial_reduction_mm);
  say(ctx, "  occlusal reduction min %.3f mean %.3f mm (%.0f %% raised to stay above the margin)\n", r.min_occlusal_reduction_mm,
      r.mean_occlusal_reduction_mm, 100 * r.raised_occlusal_fraction);
  say(ctx, "  convergence        %.2f deg; undercut %.4f mm2\n", r.convergence_deg, r.undercut_area_mm2);
  if (!job.neighbours.empty()) say(ctx, "  neighbour clearance %.3f mm\n", r.min_neighbour_clearance_mm);
  for (const auto& w : res.warnings) say(ctx, "  warning: %s\n", w.c_str());
  return res;
}

Action add_design(CLI::App& app, Context& ctx) {
  struct Args {
    std::string unprepared, neighbours, tooth = "molar", axis, out;
    std::optional<double> axial, occlusal, convergence, shoulder;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--unprepared", a->unprepared, "the unprepared tooth: a closed crown, or open at the cervical end (mm)")->required();
  app.add_option("--neighbours", a->neighbours, "the two neighbouring crowns, comma-separated files (mesial,distal)");
  app.add_option("--tooth", a->tooth, "molar, premolar, canine or incisor")->capture_default_str()
      ->check(CLI::IsMember({"molar", "premolar", "canine", "incisor"}));
  app.add_option("--axis", a->axis, "insertion axis x,y,z, occlusal (default: the tooth's long axis from its shape)");
  app.add_option("--axial", a->axial, "axial reduction, mm (default 1.2)");
  app.add_option("--occlusal", a->occlusal, "occlusal/incisal reduction, mm (default 1.8)");
  app.add_option("--convergence", a->convergence, "total convergence angle, degrees (default 10)");
  app.add_option("--shoulder", a->shoulder, "shoulder width, mm (default 1.0)");
  app.add_option("--out", a->out, "output directory")->required();
  return [&ctx, a] {
    DesignJob job;
    job.unprepared = read_checked_mesh(a->unprepared, "unprepared tooth");
    job.unprepared_name = a->unprepared;
    for (std::size_t pos = 0; !a->neighbours.empty() && pos <= a->neighbours.size();) {
      const std::size_t end = std::min(a->neighbours.find(',', pos), a->neighbours.size());
      job.neighbours.push_back(read_checked_mesh(a->neighbours.substr(pos, end - pos), "neighbouring tooth"));
      pos = end + 1;
    }
    if (job.neighbours.size() > 2) throw InputError("--neighbours: give at most two crowns (mesial,distal)");
    job.tooth = parse_tooth_kind(a->tooth);
    if (!a->axis.empty()) job.axis = parse_vec3(a->axis, "--axis").normalized();
    job.axial_mm = a->axial;
    job.occlusal_mm = a->occlusal;
    job.convergence_deg = a->convergence;
    job.shoulder_mm = a->shoulder;
    job.out = a->out;
    const auto res = run_design(ctx, job);
    emit_json(ctx, res.summary);
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
