// toothprep demo: the main job on bundled sample data — a phantom molar is generated, planned,
// simulated and reported, and the plan summary and the predicted deviation table are printed.

#include "cli_common.hpp"
#include "cli_util.hpp"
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
  return [&ctx, out, res] {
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
    say(ctx, "== plan\n");
    const auto plan = run_plan(ctx, job);
    say(ctx, "== simulate\n");
    const auto sim = simulate_plan_dir(ctx, job.out, *res);
    say(ctx, "== report: %s/plan/report.html\n", dir.string().c_str());
    emit_json(ctx, {{"plan", plan.summary}, {"simulation", sim.summary}});
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
