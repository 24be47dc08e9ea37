// The plan job: from a design (and scan) to a timed, yaw-framed, checked 6-DOF toolpath and its files.

#include "plan_job.hpp"

#include <fstream>
#include <limits>
#include <span>

#include "cli_util.hpp"
#include "report.hpp"
#include "toothprep/io.hpp"
#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/pose.hpp"
#include "toothprep/robot/urscript.hpp"
#include "toothprep/safety.hpp"

namespace toothprep::cli {

namespace {

/// Without a measured registration the program is written for a nominal set-up (documented in
/// docs/cli.md): the tooth 400 mm in front of the UR3e base along −y and 100 mm up, its outward
/// direction pointing at the robot. Such a program is for the simulator, never a patient.
Isometry3<double> nominal_X_BS(const Isometry3<double>& X_ST) {
  Isometry3<double> X_BT = Isometry3<double>::Identity();
  X_BT.translation() << 0, -400, 100;
  return X_BT * X_ST.inverse();
}

}  // namespace

void write_report(const std::filesystem::path& dir, const std::string& title, const TriMesh<double>& design,
                  const TriMesh<double>* scan, const TriMesh<double>* simulated, const Toolpath<double>& path,
                  const std::vector<double>& clearance_mm, const nlohmann::json& summary, const DeviationTable* deviation) {
  ReportInput in;
  in.title = title;
  in.design_S = &design;
  in.scan_S = scan;
  in.simulated_S = simulated;
  in.path = &path;
  in.clearance_mm = clearance_mm;
  in.summary = summary;
  if (deviation) in.deviation = *deviation;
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

PlanOutcome run_plan(const Context& ctx, const PlanJob& job) {
  PlanOutcome res;
  AnalysisInputs<double> ai;
  ai.tooth = job.tooth;
  ai.outward_S = job.outward;
  ai.scan_S = job.scan ? &*job.scan : nullptr;
  ai.unprepared_S = job.original ? &*job.original : nullptr;
  PlanOptions<double> po;
  po.cutter = job.bur;
  // The planner keeps the bur (flute and the handpiece's shank) clear of the obstacles: the scan
  // without the target tooth, and the neighbours given apart.
  const auto hp = job.handpiece_path ? pose::read_handpiece(*job.handpiece_path) : pose::default_handpiece();
  po.shank = {hp.bur.shank_diameter_mm / 2, hp.bur.shank_exposed_length_mm};
  std::optional<TriMesh<double>> obstacles;
  if (job.scan && (job.original || !job.scan_target_faces.empty())) {
    safety::TargetExclusion target;
    target.target_faces = job.scan_target_faces;
    target.target_mesh = job.original ? &*job.original : nullptr;
    obstacles = safety::obstacle_mesh(*job.scan, target).mesh;
  }
  if (job.neighbours) obstacles = obstacles ? concatenate(*obstacles, *job.neighbours) : *job.neighbours;
  ai.obstacles_S = obstacles ? &*obstacles : nullptr;
  Progress progress("planning");
  progress.update(0);
  res.plan = plan_preparation(job.prep, ai, po);
  progress.update(1);
  auto& plan = res.plan.plan;
  if (!plan.ok) throw Infeasible(job.prep_name + ": " + plan.reason);
  Toolpath<double>& tp = plan.toolpath;
  pose::yaw_frame(tp);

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
  const auto robot = pose::ur3e<double>();
  const auto reach = pose::check_reachability(robot, std::span<const Isometry3<double>>(X_BF), std::span<const double>(times));

  // Explicit collision check of the handpiece (bur, head, neck, body) against the scan, target excluded.
  nlohmann::json collision = nullptr;
  if (job.scan) {
    safety::TargetExclusion ex;
    ex.target_faces = job.scan_target_faces;
    ex.target_mesh = job.original ? &*job.original : nullptr;
    ex.finishing_line_S = res.plan.analysis.finishing_line.points;
    ex.X_ST = tp.X_ST;
    const auto obstacles = safety::obstacle_mesh(*job.scan, ex);
    if (obstacles.mesh.F.rows() > 0) {
      Progress cp("collisions");
      cp.update(0);
      const safety::CollisionWorld world(obstacles.mesh, hp);
      const auto X_SH = pose::tool_poses_S(tp);
      const auto clear = safety::check_path(world, std::span<const Isometry3<double>>(X_SH));
      cp.update(1);
      res.clearance_mm = clear.profile_mm;
      double min_clear = std::numeric_limits<double>::infinity();
      std::size_t at = 0;
      for (std::size_t i = 0; i < clear.profile_mm.size(); ++i)
        if (clear.profile_mm[i] < min_clear) min_clear = clear.profile_mm[i], at = i;
      const auto solids = pose::handpiece_solids(hp);
      nlohmann::json runs = nlohmann::json::array();
      for (const auto& v : clear.violations)
        runs.push_back({{"part", v.part < solids.size() ? solids[v.part].name : std::to_string(v.part)}, {"first", v.first}, {"last", v.last},
                        {"min_distance_mm", v.min_distance_mm}, {"at", v.at}, {"collision", v.collision}});
      collision = {{"collision_free", clear.collision_free()}, {"min_clearance_mm", min_clear}, {"at_point", at}, {"violations", runs},
                   {"obstacle_faces", obstacles.mesh.F.rows()}};
    }
  }

  std::filesystem::create_directories(job.out);
  write_toolpath_json((job.out / "toolpath.json").string(), tp);
  write_toolpath_csv((job.out / "toolpath.csv").string(), tp);
  write_mesh(job.out / "design.stl", job.prep);
  if (job.scan) write_mesh(job.out / "scan.stl", *job.scan);
  if (job.original) write_mesh(job.out / "original.stl", *job.original);
  if (job.neighbours) write_mesh(job.out / "neighbours.stl", *job.neighbours);
  {
    std::ofstream f(job.out / "registration.txt");
    f << "# X_BS: robot base <- scan, 4x4, translation in mm" << (nominal ? " (NOMINAL set-up, not a measured registration)" : "") << "\n";
    for (int r = 0; r < 4; ++r)
      f << X_BS.matrix()(r, 0) << " " << X_BS.matrix()(r, 1) << " " << X_BS.matrix()(r, 2) << " " << X_BS.matrix()(r, 3) << "\n";
  }
  if (reach.ok() && !reach.poses.empty()) {
    robot::StandaloneProgramOptions so;
    so.X_FC = hp.X_FH();
    so.header_comment = nominal ? "NOMINAL registration (tooth 400 mm in front of the base): for the simulator only" : "registration: " + *job.registration_path;
    robot::write_script((job.out / "program.script").string(), robot::standalone_program(X_BH, feeds, reach.poses.front().q, so));
  }

  const auto& s = plan.summary;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& st : s.stages)
    if (st.points > 0) stages[std::string(to_string(st.segment))] = {{"points", st.points}, {"length_mm", st.length_mm}, {"time_s", st.time_s}};
  const auto& dg = plan.diagnostics;
  res.summary = {{"design", job.prep_name},
                 {"tooth", std::string(to_string(job.tooth))},
                 {"bur", std::string(to_string(job.bur.kind)) + " d=" + std::to_string(2 * job.bur.radius_mm) + " mm"},
                 {"tool_axis", to_json(res.plan.analysis.tool_axis.axis)},
                 {"outward_source", res.plan.analysis.tooth_frame.outward_source == OutwardSource::given ? "given" : "suggested"},
                 {"points", tp.points.size()},
                 {"length_mm", s.length_mm},
                 {"time_s", s.time_s},
                 {"time_min", s.time_s / 60.0},
                 {"stages", stages},
                 {"protection_points", tp.protection_points.size()},
                 {"max_penetration_mm", dg.max_penetration_mm},
                 {"warnings", dg.warnings},
                 {"registration", nominal ? "nominal (no --registration given)" : *job.registration_path},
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
                 {"collision_check", collision},
                 {"out", job.out.string()}};
  {
    std::ofstream f(job.out / "plan.json");
    f << res.summary.dump(2) << "\n";
  }
  write_report(job.out, "toothprep plan: " + job.prep_name, job.prep, job.scan ? &*job.scan : nullptr, nullptr, tp, res.clearance_mm,
               res.summary, nullptr);

  say(ctx, "plan for %s (%s), bur %s\n", job.prep_name.c_str(), std::string(to_string(job.tooth)).c_str(),
      res.summary["bur"].get<std::string>().c_str());
  say(ctx, "  %-14s %8s %12s %10s\n", "stage", "points", "length (mm)", "time (s)");
  for (const auto& st : s.stages)
    if (st.points > 0)
      say(ctx, "  %-14s %8zu %12.1f %10.1f\n", std::string(to_string(st.segment)).c_str(), st.points, st.length_mm, st.time_s);
  say(ctx, "  %-14s %8zu %12.1f %10.1f   (%.1f min)\n", "total", tp.points.size(), s.length_mm, s.time_s, s.time_s / 60.0);
  say(ctx, "  protection points: %zu (max penetration %.3f mm)\n", tp.protection_points.size(), dg.max_penetration_mm);
  say(ctx, "  UR3e: %s%s\n", reach.ok() ? "every pose reachable within limits" : "NOT reachable everywhere",
      nominal ? " (nominal registration)" : "");
  if (!collision.is_null()) {
    if (collision["collision_free"].get<bool>())
      say(ctx, "  handpiece vs scan: collision-free, min clearance %.3f mm at point %zu\n", collision["min_clearance_mm"].get<double>(),
          collision["at_point"].get<std::size_t>());
    else
      for (const auto& v : collision["violations"])
        if (v["collision"].get<bool>())
          say(ctx, "  WARNING: the %s touches the scan at points %zu..%zu (min distance %.3f mm at point %zu)\n",
              v["part"].get<std::string>().c_str(), v["first"].get<std::size_t>(), v["last"].get<std::size_t>(),
              v["min_distance_mm"].get<double>(), v["at"].get<std::size_t>());
  }
  if (!reach.ok()) {
    // Say why, with counts: a user moves the set-up or the registration differently for each cause.
    std::string why;
    const std::pair<const char*, std::size_t> causes[] = {
        {"no IK solution", reach.num_unreachable},  {"joint limit", reach.num_joint_limit}, {"wrist singular", reach.num_wrist_singular},
        {"joint speed", reach.num_speed},           {"joint acceleration", reach.num_acceleration},
        {"joint jump", reach.num_jumps},            {"IK branch change", reach.num_solution_changes}};
    for (const auto& [name, n] : causes)
      if (n > 0) why += (why.empty() ? "" : ", ") + std::string(name) + " at " + std::to_string(n) + " poses";
    say(ctx, "  program.script was not written: first problem at pose %zu (%s)\n", reach.first_problem, why.c_str());
  }
  say(ctx, "  wrote %s/{toolpath.json,toolpath.csv,%sreport.html,plan.json}\n", job.out.string().c_str(),
      reach.ok() ? "program.script," : "");
  return res;
}

}  // namespace toothprep::cli
