// toothprep demo: the main job on bundled sample data — a phantom molar is generated, planned,
// simulated and reported; then a real lower first molar (FDI 36, with its neighbours 35 and 37, from
// the bundled real lower arch, tests/data/real/sjtu-case0-arch) gets a designed preparation that is planned and simulated the same way. The plan
// summaries, the safety verdicts and the predicted deviation tables are printed. The demo replaces its
// own earlier output; a plan the safety gate blocks keeps its toolpath for study (never a program) and
// is still simulated, and the demo then exits 3.

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "design_job.hpp"
#include "plan_job.hpp"
#include "simulate_job.hpp"
#include "toothprep/phantom/make_phantom.hpp"

namespace toothprep::cli {

nlohmann::json write_phantom_case(const phantom::PhantomCase& c, const std::filesystem::path& dir);

Action add_demo(CLI::App& app, Context& ctx) {
  auto out = std::make_shared<std::string>("out/demo");
  auto res = std::make_shared<double>(0.04);
  app.add_option("--out", *out, "output directory")->capture_default_str();
  app.add_option("--resolution", *res, "simulation dexel spacing, mm")->capture_default_str();
  auto data = std::make_shared<std::string>(TOOTHPREP_SAMPLE_DATA);
  app.add_option("--data", *data, "the bundled sample data (tests/data of the source tree)")->capture_default_str();
  auto phantom_only = std::make_shared<bool>(false);
  app.add_flag("--phantom-only", *phantom_only, "skip the real-anatomy case");
  return [&ctx, out, res, data, phantom_only] {
    const std::filesystem::path dir = *out;
    phantom::PhantomOptions po;
    po.kind = ToothKind::molar;
    po.seed = 1;
    const auto c = phantom::make_phantom(po);
    write_phantom_case(c, dir / "case");
    say(ctx, "== phantom molar (seed 1) written to %s/case\n", dir.string().c_str());

    PlanJob job;
    job.prep = c.prepared;
    job.prep_name = (dir / "case" / "prepared.stl").string();
    job.scan = c.scan;
    job.original = c.unprepared;
    job.scan_target_faces = c.scan_target_faces;
    TriMesh<double> nb;
    for (const auto& n : c.neighbours) nb = nb.V.rows() ? concatenate(nb, n) : n;
    if (nb.V.rows()) job.neighbours = nb;
    job.tooth = ToothKind::molar;
    job.outward = c.outward_S;
    job.bur = parse_cutter_spec("flat:d=1.0,l=4.0");
    job.out = dir / "plan";
    job.threads = ctx.threads;
    job.bur_label = "the paper's SF-10: " + describe_cutter(job.bur);
    job.force = true;
    job.allow_unsafe = true;
    SimulateOptions so;
    so.resolution_mm = *res;
    so.threads = ctx.threads;
    say(ctx, "== plan\n");
    const auto plan = run_plan(ctx, job);
    say(ctx, "== simulate\n");
    const auto sim = simulate_plan_dir(ctx, job.out, so);
    bool safe = plan.safe && sim.safe;
    say(ctx, "== report: %s/plan/report.html\n", dir.string().c_str());
    nlohmann::json summary = {{"plan", plan.summary}, {"simulation", sim.summary}};

    if (!*phantom_only) {
      // Real anatomy: no prepared scan exists, so the target is designed from the unprepared crown.
      // The bundled real lower arch (one closed mesh per crown): FDI 36 is designed between 35 and 37,
      // its insertion axis searched near the arch's occlusal-plane normal, its outward direction from
      // the arch curve, as `toothprep design --arch FILE --fdi 36` does.
      const std::filesystem::path arch_file = std::filesystem::path(*data) / "real" / "sjtu-case0-arch" / "Ref_Lower_Mesh_Tag=0.obj";
      if (!std::filesystem::exists(arch_file))
        throw IoError(arch_file.string() + ": the bundled real arch is missing (pass --data DIR, or --phantom-only)");
      DesignJob dj;
      try {
        dj.arch = label_dental_arch<double>(read_checked_mesh(arch_file, "arch"), Jaw::lower);
        dj.unprepared = dj.arch->at(36).mesh_S;
      } catch (const InputError& e) {
        throw InputError(arch_file.string() + ": " + e.what());
      }
      dj.arch_name = arch_file.string();
      dj.fdi = 36;
      dj.unprepared_name = arch_file.string() + " (FDI 36)";
      for (const auto* n : dj.arch->neighbours(36)) dj.neighbours.push_back(n->mesh_S);
      dj.tooth = ToothKind::molar;
      dj.out = dir / "real36" / "design";
      say(ctx, "== real molar FDI 36 (neighbours 35, 37): design\n");
      const auto design = run_design(ctx, dj);
      PlanJob rj;
      rj.prep = design.prepared;
      rj.prep_name = (dj.out / "prepared.stl").string();
      rj.scan = design.scan;
      rj.original = dj.unprepared;
      for (int f = 0; f < design.scan_target_faces; ++f) rj.scan_target_faces.push_back(f);
      rj.neighbours = design.neighbours;
      rj.tooth = ToothKind::molar;
      rj.fdi = 36;
      rj.tool_axis = design.axis;
      rj.outward = design.outward;
      rj.bur = job.bur;
      rj.out = dir / "real36" / "plan";
      rj.threads = ctx.threads;
      rj.bur_label = job.bur_label;
      rj.fdi = 36;
      rj.tool_axis = design.axis;
      for (const auto& w : design.warnings) rj.input_warnings.push_back("design: " + w);
      rj.force = true;
      rj.allow_unsafe = true;
      say(ctx, "== real molar: plan\n");
      const auto rplan = run_plan(ctx, rj);
      say(ctx, "== real molar: simulate\n");
      const auto rsim = simulate_plan_dir(ctx, rj.out, so);
      safe = safe && rplan.safe && rsim.safe;
      say(ctx, "== report: %s/real36/plan/report.html\n", dir.string().c_str());
      summary["real_molar"] = {{"design", design.summary}, {"plan", rplan.summary}, {"simulation", rsim.summary}};
    }
    summary["safe"] = safe;
    if (!safe) say(ctx, "== demo: at least one plan is blocked by the safety gate or unsafe in simulation (see above): exit 3\n");
    emit_json(ctx, summary);
    return static_cast<int>(safe ? Exit::ok : Exit::plan_unsafe);
  };
}

}  // namespace toothprep::cli
