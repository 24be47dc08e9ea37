// toothprep design: a full-crown preparation target derived from an unprepared tooth (a crown, or a
// whole tooth with roots) between its neighbours, or taken with its neighbours from a segmented arch,
// written as the files `toothprep plan` takes.

#include "design_job.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>

#include "cli_util.hpp"
#include "toothprep/design.hpp"
#include "toothprep/io.hpp"

namespace toothprep::cli {

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3<double> area_centroid(const TriMesh<double>& m) { return design::detail::area_centroid(m, face_geometry(m)); }

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

}  // namespace

DesignOutcome run_design(const Context& ctx, const DesignJob& job) {
  CrownDesignOptions<double> o;
  o.tooth = job.tooth;
  o.insertion_axis_S = job.axis;
  o.neighbours_S = job.neighbours;
  o.clinical_crown.mode = job.clinical_crown;
  if (job.arch) {
    o.occlusal_normal_S = job.arch->occlusal_S;
    o.axis_search.reference = "the arch's occlusal-plane normal";
  } else if (job.occlusal_normal) {
    o.occlusal_normal_S = job.occlusal_normal->normalized();
    o.axis_search.reference = "the given occlusal-plane normal";
  }
  if (job.neighbour_clearance_mm) o.neighbour_clearance_mm = *job.neighbour_clearance_mm;
  if (job.axial_mm) o.axial_reduction_mm = *job.axial_mm;
  if (job.occlusal_mm) o.occlusal_reduction_mm = *job.occlusal_mm;
  if (job.convergence_deg) o.convergence_deg = *job.convergence_deg;
  if (job.shoulder_mm) o.shoulder_width_mm = *job.shoulder_mm;
  const auto d = design_crown_preparation(job.unprepared, o);
  if (!d.ok) throw Infeasible(job.unprepared_name + ": no preparation can be designed: " + d.reason);
  const auto& cc = d.clinical_crown;

  DesignOutcome res;
  res.prepared = d.prepared_S;
  res.axis = d.insertion_axis_S;

  // Out of the mouth: given, or from the arch and the neighbours' chord (these crowns carry no cheek
  // or gingiva to suggest it); no suggestion when the cues are missing or disagree.
  nlohmann::json outward = nullptr, suggestion = nullptr;
  if (job.outward) {
    Vec3<double> w = *job.outward - job.outward->dot(d.insertion_axis_S) * d.insertion_axis_S;
    if (!(w.norm() > 1e-6)) throw InputError("--outward: the outward direction is parallel to the insertion axis");
    res.outward = w.normalized();
    outward = {{"direction", to_json(*res.outward)}, {"source", "given"}, {"confidence", 1.0}};
  } else {
    const TriMesh<double>& body = cc.found ? cc.crown_S : job.unprepared;
    std::vector<Vec3<double>> nc;
    for (const auto& n : job.neighbours) nc.push_back(area_centroid(n));
    const Vec3<double> tc = job.arch && job.fdi ? job.arch->at(*job.fdi).centroid_S : area_centroid(body);
    const auto s = suggest_design_outward<double>(d.insertion_axis_S, tc, nc, job.arch ? &*job.arch : nullptr, job.fdi.value_or(0));
    suggestion = {{"found", s.found},
                  {"source", s.source},
                  {"confidence", s.confidence},
                  {"arch_direction", s.arch_S ? to_json(*s.arch_S) : nlohmann::json(nullptr)},
                  {"chord_direction", s.chord_S ? to_json(*s.chord_S) : nlohmann::json(nullptr)},
                  {"offset_from_neighbours_chord_mm", optional_json(s.chord_offset_mm)},
                  {"angle_between_cues_deg", optional_json(s.cue_angle_deg)},
                  {"reason", s.reason}};
    if (s.found) {
      res.outward = s.outward_S;
      outward = {{"direction", to_json(s.outward_S)},
                 {"source", s.source},
                 {"confidence", s.confidence},
                 {"offset_from_neighbours_chord_mm", optional_json(s.chord_offset_mm)},
                 {"angle_between_cues_deg", optional_json(s.cue_angle_deg)}};
    } else {
      res.warnings.push_back("no outward direction suggested: " + s.reason + " (--outward)");
    }
  }

  std::filesystem::create_directories(job.out);
  nlohmann::json files = {"prepared.stl", "unprepared.stl"};
  write_mesh(job.out / "prepared.stl", d.prepared_S);
  write_mesh(job.out / "unprepared.stl", job.unprepared);
  if (cc.found) {
    write_mesh(job.out / "crown.stl", cc.crown_S);
    files.push_back("crown.stl");
  }
  TriMesh<double>& scan = res.scan;
  scan = job.unprepared;
  res.scan_target_faces = static_cast<int>(job.unprepared.F.rows());
  if (!job.neighbours.empty()) {
    TriMesh<double> nb = job.neighbours[0];
    for (std::size_t i = 1; i < job.neighbours.size(); ++i) nb = concatenate(nb, job.neighbours[i]);
    write_mesh(job.out / "neighbours.stl", nb);
    files.push_back("neighbours.stl");
    res.neighbours = nb;
    if (!job.arch) scan = concatenate(scan, nb);
  }
  if (job.arch && job.fdi) scan = concatenate(scan, job.arch->others(*job.fdi));
  write_mesh(job.out / "scan.stl", scan);
  files.push_back("scan.stl");
  files.push_back("design.json");

  const auto& r = d.report;
  for (const auto& w : r.warnings) res.warnings.push_back(w);
  const auto& ax = d.axis;
  nlohmann::json crown = {{"whole_tooth", cc.whole_tooth}, {"cut_at_cervical_line", cc.found}, {"reason", cc.reason}};
  if (cc.found) {
    crown.update({{"method", cc.method},
                  {"long_axis", to_json(cc.long_axis_S)},
                  {"cut_point", to_json(cc.cut_point_S)},
                  {"tooth_length_mm", cc.tooth_length_mm},
                  {"crown_height_mm", cc.crown_height_mm},
                  {"height_of_contour_mm", cc.height_of_contour_mm},
                  {"furcation_depth_mm", std::isnan(cc.furcation_depth_mm) ? nlohmann::json(nullptr) : nlohmann::json(cc.furcation_depth_mm)},
                  {"roots", cc.roots},
                  {"file", "crown.stl"}});
  }
  const nlohmann::json fdi_json = job.fdi ? nlohmann::json(*job.fdi) : nlohmann::json(nullptr);
  res.summary = {
      {"unprepared", job.unprepared_name},
      {"arch", job.arch ? nlohmann::json(job.arch_name) : nlohmann::json(nullptr)},
      {"fdi", job.fdi ? nlohmann::json(*job.fdi) : nlohmann::json(nullptr)},
      {"jaw", job.fdi ? nlohmann::json(std::string(to_string(fdi_jaw(*job.fdi)))) : nlohmann::json(nullptr)},
      {"tooth", std::string(to_string(job.tooth))},
      {"out", job.out.string()},
      {"units", "mm"},
      {"frame", "the input meshes' frame"},
      {"insertion_axis", to_json(d.insertion_axis_S)},
      {"insertion_axis_choice",
       {{"source", ax.source},
        {"reference", ax.reference},
        {"reference_direction", to_json(ax.reference_S)},
        {"angle_to_reference_deg", ax.tilt_deg},
        {"angle_to_occlusal_normal_deg", d.axis_to_occlusal_normal_deg ? nlohmann::json(*d.axis_to_occlusal_normal_deg) : nlohmann::json(nullptr)},
        {"predicted_clearance_mm", std::isfinite(ax.clearance_mm) ? nlohmann::json(ax.clearance_mm) : nlohmann::json(nullptr)},
        {"clears_neighbours", ax.clears},
        {"candidates", ax.ranked.size()},
        {"designs_tried", ax.designs_tried}}},
      {"occlusal_normal", o.occlusal_normal_S ? to_json(*o.occlusal_normal_S) : nlohmann::json(nullptr)},
      {"neighbour_clearance_requested_mm", o.neighbour_clearance_mm},
      {"outward", outward},
      {"outward_suggestion", suggestion},
      {"clinical_crown", crown},
      {"prepared_faces", d.prepared_S.F.rows()},
      {"finishing_line_points", d.finishing_line_S.rows()},
      {"axial_reduction_mm", {{"min", r.min_axial_reduction_mm}, {"mean", r.mean_axial_reduction_mm}}},
      {"occlusal_reduction_mm",
       {{"min", r.min_occlusal_reduction_mm}, {"mean", r.mean_occlusal_reduction_mm},
        {"min_where_not_raised", r.min_unraised_occlusal_reduction_mm}, {"raised_fraction", r.raised_occlusal_fraction}}},
      {"convergence_deg", {{"mean", r.convergence_deg}, {"min", r.min_convergence_deg}, {"max", r.max_convergence_deg}}},
      {"shoulder_width_mm", {{"min", r.min_shoulder_width_mm}, {"mean", r.mean_shoulder_width_mm}, {"max", r.max_shoulder_width_mm}}},
      {"max_shoulder_tilt_deg", r.max_shoulder_tilt_rad * 180 / kPi},
      {"undercut_area_mm2", r.undercut_area_mm2},
      {"min_stump_radius_mm", r.min_stump_radius_mm},
      {"margin_height_mm", {{"min", r.min_margin_height_mm}, {"max", r.max_margin_height_mm}}},
      {"min_neighbour_clearance_mm", job.neighbours.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.min_neighbour_clearance_mm)},
      {"outside_vertices", r.outside_vertices},
      {"thin_points", r.thin_points_S.size()},
      {"warnings", res.warnings},
      {"files", files},
      // What `toothprep plan` needs, file names relative to this folder.
      {"plan",
       {{"prep", "prepared.stl"},
        {"scan", "scan.stl"},
        {"scan_target_faces", {{"first", 0}, {"count", res.scan_target_faces}}},
        {"original", "unprepared.stl"},
        {"neighbours", job.neighbours.empty() ? nlohmann::json(nullptr) : nlohmann::json("neighbours.stl")},
        {"tooth", std::string(to_string(job.tooth))},
        {"fdi", fdi_json},
        {"tool_axis", to_json(d.insertion_axis_S)},
        {"outward", res.outward ? to_json(*res.outward) : nlohmann::json(nullptr)}}},
  };
  const auto file = job.out / "design.json";
  std::ofstream(file) << res.summary.dump(2) << "\n";
  if (!std::ofstream(file, std::ios::app)) throw IoError(file.string() + ": cannot write");

  say(ctx, "designed %s -> %s/prepared.stl (%lld faces)\n", job.unprepared_name.c_str(), job.out.string().c_str(),
      static_cast<long long>(d.prepared_S.F.rows()));
  if (cc.found)
    say(ctx, "  whole tooth        cut at its cervical line (%s): crown %.2f mm of %.2f mm, %d root(s) -> crown.stl\n", cc.method.c_str(),
        cc.crown_height_mm, cc.tooth_length_mm, cc.roots);
  say(ctx, "  insertion axis     %.4f %.4f %.4f (%s", d.insertion_axis_S.x(), d.insertion_axis_S.y(), d.insertion_axis_S.z(), ax.source.c_str());
  if (ax.source == "searched") say(ctx, " near %s, %.1f deg from it", ax.reference.c_str(), ax.tilt_deg);
  say(ctx, ")\n");
  if (d.axis_to_occlusal_normal_deg) say(ctx, "  axis to occlusal-plane normal %.1f deg\n", *d.axis_to_occlusal_normal_deg);
  if (res.outward) {
    say(ctx, "  outward            %.4f %.4f %.4f (%s, confidence %.2f)\n", res.outward->x(), res.outward->y(), res.outward->z(),
        outward["source"].get<std::string>().c_str(), outward["confidence"].get<double>());
  } else {
    say(ctx, "  outward            none suggested\n");
  }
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
    std::string unprepared, neighbours, arch, tooth = "molar", axis, outward, whole = "auto", out;
    std::optional<int> fdi;
    std::string occlusal_normal;
    std::optional<double> axial, occlusal, convergence, shoulder, clearance;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--unprepared", a->unprepared, "the unprepared tooth: a crown (closed, or open at the cervical end) or a whole tooth with roots (mm)");
  app.add_option("--neighbours", a->neighbours, "the neighbouring crowns, comma-separated files (mesial,distal; one for a last molar)");
  app.add_option("--arch", a->arch, "a segmented arch (one jaw, one closed mesh per crown): the tooth --fdi and its neighbours are taken from it");
  app.add_option("--fdi", a->fdi, "the tooth's FDI number (11-48); with --arch, which crown to design");
  app.add_option("--tooth", a->tooth, "molar, premolar, canine, incisor, or an FDI number (11-48)")->capture_default_str();
  app.add_option("--axis", a->axis, "insertion axis x,y,z, occlusal (default: searched to clear the neighbours near the occlusal-plane normal or the long axes)");
  app.add_option("--occlusal-normal", a->occlusal_normal, "the arch's occlusal-plane normal x,y,z, occlusal side (the axis is searched near it; --arch gives it)");
  app.add_option("--neighbour-clearance", a->clearance,
                 "footprint clearance sought from the neighbours, mm (default 0.08: the plan gate's 0.05 mm bur clearance + 0.03)");
  app.add_option("--outward", a->outward, "out-of-the-mouth direction x,y,z (default: suggested from the arch or the neighbours' chord)");
  app.add_option("--whole-tooth", a->whole, "auto: cut a whole tooth (with roots) at its cervical line; yes: always look for it; no: design on the mesh as given")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "yes", "no"}));
  app.add_option("--axial", a->axial, "axial reduction, mm (default 1.2)");
  app.add_option("--occlusal", a->occlusal, "occlusal/incisal reduction, mm (default 1.8)");
  app.add_option("--convergence", a->convergence, "total convergence angle, degrees (default 10)");
  app.add_option("--shoulder", a->shoulder, "shoulder width, mm (default 1.0)");
  app.add_option("--out", a->out, "output directory")->required();
  return [&ctx, a] {
    DesignJob job;
    // --tooth: a kind, or an FDI number (which also gives the kind).
    const bool tooth_is_number = !a->tooth.empty() && std::all_of(a->tooth.begin(), a->tooth.end(), [](unsigned char c) { return std::isdigit(c); });
    if (tooth_is_number) {
      const int n = std::stoi(a->tooth);
      if (!is_fdi_tooth(n)) throw InputError("--tooth " + a->tooth + ": not a tooth kind (molar, premolar, canine, incisor) nor an FDI number (11-18, 21-28, 31-38, 41-48)");
      if (a->fdi && *a->fdi != n) throw InputError("--tooth " + a->tooth + " and --fdi " + std::to_string(*a->fdi) + " name different teeth");
      job.fdi = n;
    } else {
      job.tooth = parse_tooth_kind(a->tooth);
      if (a->fdi) {
        if (!is_fdi_tooth(*a->fdi)) throw InputError("--fdi " + std::to_string(*a->fdi) + ": not an FDI tooth number (11-18, 21-28, 31-38, 41-48)");
        job.fdi = *a->fdi;
      }
    }
    if (job.fdi) {
      const ToothKind k = fdi_tooth_kind(*job.fdi);
      if (!tooth_is_number && a->tooth != "molar" && k != job.tooth)
        throw InputError("--tooth " + a->tooth + " but FDI " + std::to_string(*job.fdi) + " is a " + std::string(to_string(k)));
      job.tooth = k;
    }
    if (!a->arch.empty()) {
      if (!a->unprepared.empty()) throw InputError("--arch and --unprepared: give one (the arch holds the tooth)");
      if (!a->neighbours.empty()) throw InputError("--arch and --neighbours: give one (the arch holds the neighbours)");
      if (!job.fdi) throw InputError("--arch needs the tooth's FDI number (--fdi N or --tooth N)");
      const TriMesh<double> m = read_checked_mesh(a->arch, "arch");
      try {
        job.arch = label_dental_arch<double>(m, fdi_jaw(*job.fdi));
      } catch (const InputError& e) {
        throw InputError(a->arch + ": " + e.what());
      }
      job.arch_name = a->arch;
      try {
        job.unprepared = job.arch->at(*job.fdi).mesh_S;
      } catch (const InputError& e) {
        throw InputError(a->arch + ": " + e.what());
      }
      job.unprepared_name = a->arch + " (FDI " + std::to_string(*job.fdi) + ")";
      for (const auto* n : job.arch->neighbours(*job.fdi)) job.neighbours.push_back(n->mesh_S);
    } else {
      if (a->unprepared.empty()) throw InputError("give the tooth: --unprepared FILE, or --arch FILE with --fdi N");
      job.unprepared = read_checked_mesh(a->unprepared, "unprepared tooth");
      job.unprepared_name = a->unprepared;
      for (std::size_t pos = 0; !a->neighbours.empty() && pos <= a->neighbours.size();) {
        const std::size_t end = std::min(a->neighbours.find(',', pos), a->neighbours.size());
        job.neighbours.push_back(read_checked_mesh(a->neighbours.substr(pos, end - pos), "neighbouring tooth"));
        pos = end + 1;
      }
      if (job.neighbours.size() > 2) throw InputError("--neighbours: give at most two crowns (mesial,distal)");
    }
    if (!a->axis.empty()) job.axis = parse_vec3(a->axis, "--axis").normalized();
    if (!a->outward.empty()) job.outward = parse_vec3(a->outward, "--outward");
    if (!a->occlusal_normal.empty()) {
      if (job.arch) throw InputError("--occlusal-normal and --arch: give one (the arch gives its occlusal-plane normal)");
      job.occlusal_normal = parse_vec3(a->occlusal_normal, "--occlusal-normal");
      if (!(job.occlusal_normal->norm() > 0)) throw InputError("--occlusal-normal: the direction must be non-zero");
    }
    if (a->clearance) {
      if (!(std::isfinite(*a->clearance) && *a->clearance >= 0 && *a->clearance <= 2))
        throw InputError("--neighbour-clearance: must be in [0, 2] mm");
      job.neighbour_clearance_mm = a->clearance;
    }
    job.clinical_crown = a->whole == "yes" ? ClinicalCrownMode::whole_tooth : a->whole == "no" ? ClinicalCrownMode::crown : ClinicalCrownMode::automatic;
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
