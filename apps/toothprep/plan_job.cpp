// The plan job: from a design (and scan) to a timed, yaw-framed, checked 6-DOF toolpath and its files.

#include "plan_job.hpp"

#include "toothprep/pose/robot_spec.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <span>

#include "cli_util.hpp"
#include "out_dir.hpp"
#include "report.hpp"
#include "safety_report.hpp"
#include "toothprep/io.hpp"
#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/pose.hpp"
#include "toothprep/robot/urscript.hpp"
#include "toothprep/safety.hpp"
#include "toothprep/simulation/feed_schedule.hpp"
#include "toothprep/simulation/simulate.hpp"
#include "toothprep/version.hpp"

namespace toothprep::cli {

/// Without a measured registration the program is written for the nominal set-up of
/// safety::nominal_X_BS (documented in docs/cli.md). Such a program is for the simulator, never a patient.
using safety::nominal_X_BS;

void write_report(const std::filesystem::path& dir, const std::string& title, const TriMesh<double>& design,
                  const TriMesh<double>* scan, const TriMesh<double>* simulated, const Toolpath<double>& path,
                  const std::vector<double>& clearance_mm, const nlohmann::json& summary, const DeviationTable* deviation,
                  const std::vector<double>* design_deviation_mm, const std::vector<double>* rest_mm,
                  const std::vector<double>* removal_rate_mm3_s) {
  ReportInput in;
  in.title = title;
  in.design_S = &design;
  in.scan_S = scan;
  in.simulated_S = simulated;
  in.path = &path;
  in.clearance_mm = clearance_mm;
  in.summary = summary;
  if (deviation) in.deviation = *deviation;
  if (design_deviation_mm) in.design_deviation_mm = *design_deviation_mm;
  if (rest_mm) in.rest_mm = *rest_mm;
  if (removal_rate_mm3_s) in.removal_rate_mm3_s = *removal_rate_mm3_s;
  if (summary.contains("rest_material") && summary["rest_material"].is_object())
    in.rest_tolerance_mm = summary["rest_material"].value("tolerance_mm", in.rest_tolerance_mm);
  const auto hp = pose::default_handpiece();
  in.handpiece_head_diameter_mm = hp.head.diameter_mm;
  in.handpiece_head_height_mm = hp.head.height_mm;
  in.bur_length_mm = hp.exposed_bur_length_mm();
  const std::string html = render_report(in);
  const auto file = dir / "report.html";
  std::ofstream f(file, std::ios::binary);
  f << html;
  if (!f) throw IoError(file.string() + ": cannot write the report");
}

nlohmann::json rest_json(const RestMaterial<double>& rest, bool bounded_by_original) {
  nlohmann::json regions = nlohmann::json::array();
  constexpr std::size_t kListed = 20;  // the largest; the totals count every region
  for (std::size_t i = 0; i < rest.regions.size() && i < kListed; ++i) {
    const auto& r = rest.regions[i];
    regions.push_back({{"max_mm", r.max_mm},
                       {"mean_mm", r.mean_mm},
                       {"area_mm2", r.area_mm2},
                       {"vertices", r.vertices.size()},
                       {"location", r.location},
                       {"at", to_json(r.deepest_S)},
                       {"cause", std::string(to_string(r.cause))},
                       {"concave_radius_mm", r.concave_radius_mm},
                       {"reason", r.reason}});
  }
  return {{"tolerance_mm", rest.tolerance_mm},
          {"bounded_by_original", bounded_by_original},
          {"design_area_mm2", rest.design_area_mm2},
          {"area_mm2", rest.rest_area_mm2},
          {"coverage", rest.coverage()},
          {"max_mm", rest.max_mm},
          {"regions_total", rest.regions.size()},
          {"regions", regions},
          {"per_vertex_file", "rest_material.csv"},
          {"time_ms", rest.time_ms}};
}

void write_rest_csv(const std::filesystem::path& path, const TriMesh<double>& design, const std::vector<double>& residual_mm) {
  std::ofstream f(path);
  f << "vertex,x,y,z,residual_mm\n";
  char line[160];
  for (Eigen::Index v = 0; v < design.V.rows(); ++v) {
    std::snprintf(line, sizeof line, "%lld,%.6f,%.6f,%.6f,%.5f\n", static_cast<long long>(v), design.V(v, 0), design.V(v, 1), design.V(v, 2),
                  residual_mm[static_cast<std::size_t>(v)]);
    f << line;
  }
  if (!f) throw IoError(path.string() + ": cannot write");
}

std::vector<double> read_rest_csv(const std::filesystem::path& path, std::size_t design_vertices) {
  std::vector<double> out;
  std::ifstream f(path);
  if (!f) return out;
  std::string line;
  std::getline(f, line);
  if (line.rfind("vertex,x,y,z,residual_mm", 0) != 0) throw IoError(path.string() + ": not a rest_material.csv (bad header)");
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    const auto comma = line.rfind(',');
    char* end = nullptr;
    const char* field = comma == std::string::npos ? nullptr : line.c_str() + comma + 1;
    const double r = field ? std::strtod(field, &end) : NAN;
    if (!field || end == field || !std::isfinite(r) || r < 0) throw IoError(path.string() + ": line " + std::to_string(out.size() + 2) + ": expected a residual >= 0 mm");
    out.push_back(r);
  }
  if (out.size() != design_vertices)
    throw IoError(path.string() + ": " + std::to_string(out.size()) + " residuals for a design of " + std::to_string(design_vertices) + " vertices");
  return out;
}

/// Feeds from the removal each point makes (simulation/feed_schedule.hpp): the plan swept through
/// the original tooth at 0.05 mm, each point's feed the highest its stage cap, the light-cut feed and
/// the removal-rate cap allow. Without the original the removal is unknown and the staged feeds stay.
nlohmann::json schedule_plan_feeds(const PlanJob& job, Toolpath<double>& tp) {
  if (!job.removal_rate_feeds) return {{"schedule", "staged"}, {"reason", "--feeds staged"}};
  if (!job.original) return {{"schedule", "staged"}, {"reason", "no original tooth: the removal along the path is unknown"}};
  simulation::SimulationOptions<double> so;
  so.resolution_mm = 0.05;
  so.threads = job.threads;
  so.extract_surface = false;
  const auto sim = simulation::simulate_preparation(tp, *job.original, {}, so);
  simulation::FeedScheduleOptions<double> fo;
  fo.rate_limit_mm3_s = job.max_removal_rate_mm3_s;
  auto fs = simulation::schedule_feeds(tp, sim.removal, fo);
  tp.points = std::move(fs.path.points);
  return {{"schedule", "removal_rate"},
          {"rate_limit_mm3_s", fs.rate_limit_mm3_s},
          {"light_engagement_mm2", fo.light_engagement_mm2},
          {"light_feed_mm_s", fo.light_feed_mm_s},
          {"staged_time_s", fs.staged_time_s},
          {"scheduled_time_s", fs.scheduled_time_s},
          {"staged_max_rate_mm3_s", fs.staged_max_rate_mm3_s},
          {"scheduled_max_rate_mm3_s", fs.scheduled_max_rate_mm3_s},
          {"light_points", fs.light_points},
          {"floored_points", fs.floored_points}};
}

/// The CLI summary's rest-material lines: the totals, then the three deepest regions.
void print_rest(const Context& ctx, const RestMaterial<double>& rest) {
  say(ctx, "  rest material: %zu region%s, %.2f mm2 of %.1f mm2 (%.1f %% of the design within %.2f mm), max %.3f mm\n", rest.regions.size(),
      rest.regions.size() == 1 ? "" : "s", rest.rest_area_mm2, rest.design_area_mm2, 100 * rest.coverage(), rest.tolerance_mm, rest.max_mm);
  for (std::size_t i = 0; i < rest.regions.size() && i < 3; ++i) {
    const auto& r = rest.regions[i];
    say(ctx, "    %.3f mm over %.2f mm2 at the %s: %s\n", r.max_mm, r.area_mm2, r.location.c_str(), r.reason.c_str());
  }
}

PlanOutcome run_plan(const Context& ctx, const PlanJob& job) {
  // The output folder first: refuse a non-empty one before spending the planning time.
  OutputDir out(job.out, job.force);
  const std::filesystem::path& dir = out.path();
  PlanOutcome res;
  AnalysisInputs<double> ai;
  ai.tooth = job.tooth;
  ai.outward_S = job.outward;
  ai.scan_S = job.scan ? &*job.scan : nullptr;
  ai.unprepared_S = job.original ? &*job.original : nullptr;
  ai.tool_axis_S = job.tool_axis;
  PlanOptions<double> po;
  po.cutter = job.bur;
  po.threads = job.threads;
  // The planner keeps the bur (flute and the handpiece's shank) clear of the same obstacles the gate
  // checks (safety::scene_obstacles below, from the analysis' finishing line and tooth frame).
  const auto hp = job.handpiece_path ? pose::read_handpiece(*job.handpiece_path) : pose::default_handpiece();
  po.shank = {hp.bur.shank_diameter_mm / 2, hp.bur.shank_exposed_length_mm};
  po.obstacle_clearance_mm = job.safety.bur_clearance_mm;
  po.max_points = static_cast<long long>(job.safety.max_points);
  Progress progress("planning");
  progress.update(0);
  res.plan = analyse_preparation(job.prep, ai, po);
  // What may not be touched: the scan without the target tooth's crown (the tooth below its finishing
  // line stays), plus the neighbouring crowns given on their own (docs/safety.md).
  safety::ObstacleScene scene;
  scene.scan = job.scan ? &*job.scan : nullptr;
  scene.target = job.original ? &*job.original : nullptr;
  scene.neighbours = job.neighbours ? &*job.neighbours : nullptr;
  scene.target_faces = job.scan_target_faces;
  scene.finishing_line_S = res.plan.analysis.finishing_line.points;
  scene.X_ST = res.plan.inputs.X_ST;
  scene.margin_band_mm = job.margin_band_mm;
  scene.footprint_margin_mm = job.footprint_margin_mm;
  const safety::SceneObstacles scene_ob = safety::scene_obstacles(scene);
  const safety::ObstacleMesh* obstacles = scene_ob.any ? &scene_ob.obstacles : nullptr;
  const std::string& target_rule = scene_ob.target_rule;

  res.plan.inputs.obstacles_S = scene_ob.any ? &scene_ob.obstacles.mesh : nullptr;
  plan_analysed(job.prep, res.plan, po);
  progress.update(1);
  auto& plan = res.plan.plan;
  if (!plan.ok) throw Infeasible(job.prep_name + ": " + plan.reason);
  Toolpath<double>& tp = plan.toolpath;
  pose::yaw_frame(tp);
  res.feeds = schedule_plan_feeds(job, tp);
  plan.summary = summarize(tp);

  // Robot side: registration, TCP, reachability along the path.
  const bool nominal = !job.registration_path;
  const Isometry3<double> X_BS = nominal ? nominal_X_BS(tp.X_ST) : pose::read_registration(*job.registration_path);
  const auto X_BH = pose::tool_poses_B(tp, X_BS);
  const auto X_BF = pose::flange_poses<double>(X_BH, hp.X_HF);
  std::vector<double> times;
  std::vector<double> feeds;
  for (const auto& p : tp.points) {
    times.push_back(p.time_s);
    feeds.push_back(p.feed_mm_s);
  }
  const pose::AnyRobotModel robot = pose::parse_robot_spec(job.robot);
  const auto reach = pose::check_reachability(robot, std::span<const Isometry3<double>>(X_BF), std::span<const double>(times));

  // The gate.
  Progress cp("safety checks");
  cp.update(0);
  safety::PlanSafetyOptions gate = job.safety;
  gate.threads = job.threads;
  res.safety = safety::plan_safety(job.prep, tp, obstacles, hp, &reach, gate);
  cp.update(1);
  res.safe = res.safety.safe();
  res.clearance_mm = res.safety.clearance_mm;
  // Rest material: what the planned bur leaves on the design, from the plan's envelope, bounded by the
  // unprepared tooth when it is known.
  RestMaterialOptions<double> ro;
  ro.tolerance_mm = job.rest_tolerance_mm;
  ro.threads = job.threads;
  res.rest = job.original ? rest_material(job.prep, tp, *job.original, ro) : rest_material(job.prep, tp, ro);
  write_rest_csv(dir / "rest_material.csv", job.prep, res.rest.residual_mm);
  const bool write_toolpath = res.safe || job.allow_unsafe;

  if (write_toolpath) {
    write_toolpath_json((dir / "toolpath.json").string(), tp);
    write_toolpath_csv((dir / "toolpath.csv").string(), tp);
  }
  write_mesh(dir / "design.stl", job.prep);
  if (job.scan) write_mesh(dir / "scan.stl", *job.scan);
  if (job.original) write_mesh(dir / "original.stl", *job.original);
  if (job.neighbours) write_mesh(dir / "neighbours.stl", *job.neighbours);
  // Per point: the gate's clearance (kept for the report's clearance plot after `simulate`).
  if (!res.clearance_mm.empty()) {
    std::ofstream f(dir / "clearance.csv");
    f << "index,clearance_mm\n";
    char line[64];
    for (std::size_t i = 0; i < res.clearance_mm.size(); ++i) {
      std::snprintf(line, sizeof line, "%zu,%.6g\n", i, res.clearance_mm[i]);
      f << line;
    }
    if (!f) throw IoError((dir / "clearance.csv").string() + ": cannot write");
  }
  {
    std::ofstream f(dir / "registration.txt");
    f << "# X_BS: robot base <- scan, 4x4, translation in mm" << (nominal ? " (NOMINAL set-up, not a measured registration)" : "") << "\n";
    for (int r = 0; r < 4; ++r)
      f << X_BS.matrix()(r, 0) << " " << X_BS.matrix()(r, 1) << " " << X_BS.matrix()(r, 2) << " " << X_BS.matrix()(r, 3) << "\n";
  }
  if (res.safe) {
    robot::StandaloneProgramOptions so;
    so.X_FC = hp.X_FH();
    so.header_comment = nominal ? "NOMINAL registration (tooth 400 mm in front of the base): for the simulator only" : "registration: " + *job.registration_path;
    robot::write_script((dir / "program.script").string(), robot::standalone_program(X_BH, feeds, reach.poses.front().q, so));
  }

  const auto& s = plan.summary;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& st : s.stages)
    if (st.points > 0) stages[std::string(to_string(st.segment))] = {{"points", st.points}, {"length_mm", st.length_mm}, {"time_s", st.time_s}};
  const auto& dg = plan.diagnostics;
  nlohmann::json files = nlohmann::json::array({"plan.json", "report.html", "registration.txt", "design.stl", "rest_material.csv"});
  if (!res.clearance_mm.empty()) files.push_back("clearance.csv");
  if (write_toolpath) files.insert(files.begin(), {"toolpath.json", "toolpath.csv"});
  if (res.safe) files.insert(files.begin(), "program.script");
  for (const auto& [f, has] : {std::pair{"scan.stl", bool(job.scan)}, {"original.stl", bool(job.original)}, {"neighbours.stl", bool(job.neighbours)}})
    if (has) files.push_back(f);
  nlohmann::json obstacle_info = nullptr;
  if (obstacles)
    obstacle_info = {{"faces", obstacles->mesh.F.rows()},
                     {"target_identified_by", target_rule},
                     {"target_faces_removed", obstacles->num_removed},
                     {"target_faces_kept_below_finishing_line", obstacles->num_kept_below_margin},
                     {"margin_band_mm", job.margin_band_mm}};
  const std::string bur_label = job.bur_label.empty() ? describe_cutter(job.bur) : job.bur_label;
  nlohmann::json bur_json = {{"label", bur_label},
                             {"kind", std::string(to_string(job.bur.kind))},
                             {"diameter_mm", 2 * job.bur.radius_mm},
                             {"flute_length_mm", job.bur.flute_length_mm},
                             {"corner_radius_mm", job.bur.corner_radius_mm},
                             {"half_angle_deg", job.bur.half_angle_rad * 180 / 3.14159265358979323846}};
  const bool outward_given = res.plan.analysis.tooth_frame.outward_source == OutwardSource::given;
  res.summary = {{"format_version", kJsonFormatVersion},
                 {"toothprep_version", std::string(toothprep::version_string)},
                 {"design", job.prep_name},
                 {"design_folder", job.design_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(job.design_dir)},
                 {"tooth", std::string(to_string(job.tooth))},
                 {"fdi", job.fdi ? nlohmann::json(*job.fdi) : nlohmann::json(nullptr)},
                 {"bur", bur_json},
                 {"tool_axis", to_json(res.plan.analysis.tool_axis.axis)},
                 {"tool_axis_source", job.tool_axis ? "the design's insertion axis" : "optimised"},
                 {"outward", to_json(res.plan.analysis.tooth_frame.X_ST.linear().col(1).eval())},
                 {"outward_source", outward_given ? (job.outward_from.empty() ? std::string("given") : job.outward_from) : std::string("suggested from the scan")},
                 {"points", tp.points.size()},
                 {"length_mm", s.length_mm},
                 {"time_s", s.time_s},
                 {"time_min", s.time_s / 60.0},
                 {"stages", stages},
                 {"protection_points", tp.protection_points.size()},
                 {"max_penetration_mm", dg.max_penetration_mm},
                 {"rest_material", rest_json(res.rest, bool(job.original))},
                 {"feeds", res.feeds},
                 {"warnings", dg.warnings},
                 {"input_warnings", job.input_warnings},
                 {"registration", nominal ? "nominal (no --registration given)" : *job.registration_path},
                 {"robot", std::string(pose::model_name(robot))},
                 {"reachable", reach.ok()},
                 {"unreachable_poses", reach.num_unreachable},
                 {"reach_problems",
                  {{"first_pose", reach.ok() ? nlohmann::json(nullptr) : nlohmann::json(reach.first_problem)},
                   {"no_ik_solution", reach.num_unreachable}, {"joint_limit", reach.num_joint_limit},
                   {"wrist_singular", reach.num_wrist_singular}, {"joint_speed", reach.num_speed},
                   {"joint_acceleration", reach.num_acceleration}, {"joint_jump", reach.num_jumps},
                   {"branch_change", reach.num_solution_changes}}},
                 {"max_joint_speed_ratio", reach.max_speed_ratio},
                 {"min_wrist_sin", reach.min_wrist_sin},
                 {"obstacles", obstacle_info},
                 {"safe", res.safe},
                 {"safety", to_json(res.safety)},
                 {"thresholds",
                  {{"bur_clearance_mm", job.safety.bur_clearance_mm}, {"handpiece_clearance_mm", job.safety.handpiece_clearance_mm},
                   {"design_tolerance_mm", job.safety.design_tolerance_mm}, {"max_points", job.safety.max_points}}},
                 {"program_written", res.safe},
                 {"files", files},
                 {"out", out.target().string()}};
  {
    std::ofstream f(dir / "plan.json");
    f << res.summary.dump(2) << "\n";
    if (!f) throw IoError((dir / "plan.json").string() + ": cannot write");
  }
  write_report(dir, "toothprep plan: " + job.prep_name, job.prep, job.scan ? &*job.scan : nullptr, nullptr, tp, res.clearance_mm,
               res.summary, nullptr, nullptr, &res.rest.residual_mm);
  out.commit();

  say(ctx, "plan for %s (%s), bur %s\n", job.prep_name.c_str(),
      (job.fdi ? std::to_string(*job.fdi) + ", " + std::string(to_string(job.tooth)) : std::string(to_string(job.tooth))).c_str(), bur_label.c_str());
  for (const auto& w : job.input_warnings) say(ctx, "  warning: %s\n", w.c_str());
  for (const auto& w : dg.warnings) say(ctx, "  warning: %s\n", w.c_str());
  say(ctx, "  %-14s %8s %12s %10s\n", "stage", "points", "length (mm)", "time (s)");
  for (const auto& st : s.stages)
    if (st.points > 0)
      say(ctx, "  %-14s %8zu %12.1f %10.1f\n", std::string(to_string(st.segment)).c_str(), st.points, st.length_mm, st.time_s);
  say(ctx, "  %-14s %8zu %12.1f %10.1f   (%.1f min)\n", "total", tp.points.size(), s.length_mm, s.time_s, s.time_s / 60.0);
  if (res.feeds.value("schedule", "") == "removal_rate")
    say(ctx, "  feeds: by removal rate (cap %.2f mm3/s, light cuts <= %.2f mm2 at %.1f mm/s; the paper's staged feeds: %.1f min)\n",
        res.feeds["rate_limit_mm3_s"].get<double>(), res.feeds["light_engagement_mm2"].get<double>(), res.feeds["light_feed_mm_s"].get<double>(),
        res.feeds["staged_time_s"].get<double>() / 60.0);
  else
    say(ctx, "  feeds: the paper's staged feeds (%s)\n", res.feeds.value("reason", "").c_str());
  say(ctx, "  protection points: %zu (max penetration %.3f mm)\n", tp.protection_points.size(), dg.max_penetration_mm);
  print_rest(ctx, res.rest);
  say(ctx, "  %s: %s%s\n", std::string(pose::model_name(robot)).c_str(), reach.ok() ? "every pose reachable within limits" : "NOT reachable everywhere",
      nominal ? " (nominal registration)" : "");
  if (obstacles)
    say(ctx, "  obstacles: %lld faces (target tooth identified by %s: %zu faces removed, %zu below the finishing line kept)\n",
        static_cast<long long>(obstacles->mesh.F.rows()), target_rule.c_str(), obstacles->num_removed, obstacles->num_kept_below_margin);
  print_verdict(ctx, "safety gate", res.safety, res.safety.safe());
  std::string listed;
  for (const auto& f : files) listed += (listed.empty() ? "" : ",") + f.get<std::string>();
  say(ctx, "  wrote %s/{%s}\n", out.target().string().c_str(), listed.c_str());
  if (!res.safe)
    say_always(ctx, "  program.script was NOT written: the plan fails the safety gate%s\n",
        write_toolpath ? " (toolpath files written for study: --allow-unsafe)" : " (give --allow-unsafe to keep the toolpath files for study)");
  return res;
}

}  // namespace toothprep::cli
