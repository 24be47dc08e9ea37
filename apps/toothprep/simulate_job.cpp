// Material-removal simulation of a plan directory and the predicted deviation table (the paper's Table I).

#include "simulate_job.hpp"

#include <chrono>
#include <fstream>

#include "cli_util.hpp"
#include "plan_job.hpp"
#include "toothprep/io.hpp"
#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/simulation.hpp"

namespace toothprep::cli {

namespace {
std::optional<TriMesh<double>> read_optional(const std::filesystem::path& p, const char* role) {
  if (!std::filesystem::exists(p)) return std::nullopt;
  return read_checked_mesh(p, role);
}

DeviationTable table_of(const simulation::DeviationReport<double>& rep) {
  DeviationTable t;
  const auto& a = rep.in_situ.stats;
  const auto& b = rep.best_fit.stats;
  t.min_in_situ = a.min_mm;
  t.max_in_situ = a.max_mm;
  t.rmse_in_situ = a.rmse_mm;
  t.p90_in_situ = a.p90_abs_mm;
  t.min_best_fit = b.min_mm;
  t.max_best_fit = b.max_mm;
  t.rmse_best_fit = b.rmse_mm;
  t.p90_best_fit = b.p90_abs_mm;
  t.histogram_edges_mm.assign(b.histogram.edges_mm.begin(), b.histogram.edges_mm.end());
  for (auto c : b.histogram.counts) t.histogram_counts.push_back(static_cast<double>(c));
  return t;
}
}  // namespace

SimulateOutcome simulate_plan_dir(const Context& ctx, const std::filesystem::path& dir, double resolution_mm) {
  if (!(resolution_mm > 0.001 && resolution_mm <= 1.0))
    throw InputError("--resolution " + std::to_string(resolution_mm) + ": expected a dexel spacing in (0.001, 1] mm");
  const auto tp_file = dir / "toolpath.json";
  if (!std::filesystem::exists(tp_file)) throw IoError(tp_file.string() + ": no such file (is " + dir.string() + " a plan directory?)");
  const Toolpath<double> tp = read_toolpath_json(tp_file.string());
  const TriMesh<double> design = read_checked_mesh(dir / "design.stl", "design");
  const auto original = read_optional(dir / "original.stl", "original tooth");
  const auto neighbours = read_optional(dir / "neighbours.stl", "neighbouring teeth");
  const auto scan = read_optional(dir / "scan.stl", "scan");
  std::vector<TriMesh<double>> nb;
  if (neighbours) nb.push_back(*neighbours);

  simulation::SimulationOptions<double> so;
  so.resolution_mm = resolution_mm;
  const auto t0 = std::chrono::steady_clock::now();
  Progress progress("simulating");
  progress.update(0);
  simulation::SimulationResult<double> sim;
  if (original) {
    sim = simulation::simulate_preparation(tp, *original, nb, so);
  } else {
    // No original tooth: a box stock around the design (everything the path reaches is removed).
    Eigen::AlignedBox<double, 3> box_T;
    const Isometry3<double> X_TS = tp.X_ST.inverse();
    for (Eigen::Index i = 0; i < design.V.rows(); ++i) box_T.extend(X_TS * Vec3<double>(design.V.row(i).transpose()));
    box_T.max().z() += 1.0;
    box_T.min().x() -= 1.0, box_T.min().y() -= 1.0, box_T.max().x() += 1.0, box_T.max().y() += 1.0;
    sim = simulation::simulate_preparation_box(tp, box_T, nb, so);
  }
  progress.update(1);
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const TriMesh<double> prepared_S = transformed(sim.prepared_T, tp.X_ST);
  write_mesh(dir / "simulated.stl", prepared_S);

  // Deviation: design samples against the simulated prepared tooth; protection points excluded.
  simulation::EvaluationOptions<double> eo;
  for (const auto& pp : tp.protection_points) eo.deviation.exclude_points.push_back(tp.p_S(pp.index));
  eo.deviation.exclude_radius_mm = tp.cutter.radius_mm + 0.2;
  const auto rep = simulation::evaluate_deviation<double>(design, prepared_S, Isometry3<double>::Identity(), eo);
  SimulateOutcome out;
  out.table = table_of(rep);
  const AabbTree<double> tree(prepared_S);
  const auto map = simulation::deviation_map<double>(design, tree);
  simulation::write_deviation_map_ply(dir / "deviation_map.ply", design, map);

  const auto& rm = sim.removal;
  nlohmann::json removed = nlohmann::json::object();
  for (int s = 0; s < 7; ++s)
    if (rm.removed_by_segment_mm3[std::size_t(s)] > 0)
      removed[std::string(to_string(static_cast<Segment>(s)))] = rm.removed_by_segment_mm3[std::size_t(s)];
  double max_mrr = 0;
  for (double r : rm.mrr_mm3_s) max_mrr = std::max(max_mrr, r);
  out.summary = {{"plan", dir.string()},
                 {"resolution_mm", resolution_mm},
                 {"stock", original ? "original tooth" : "box around the design"},
                 {"removed_mm3", rm.removed_total_mm3},
                 {"removed_by_stage_mm3", removed},
                 {"max_removal_rate_mm3_s", max_mrr},
                 {"neighbours_checked", rm.neighbours_checked},
                 {"neighbour_intersection_mm3", rm.neighbour_intersection_mm3},
                 {"neighbour_contact_points", rm.neighbour_contact_points.size()},
                 {"simulation_s", sim_s},
                 {"deviation_convention", rep.convention},
                 {"samples_used", rep.in_situ.stats.count},
                 {"deviation_mm",
                  {{"in_situ", {{"min", out.table.min_in_situ}, {"max", out.table.max_in_situ}, {"rmse", out.table.rmse_in_situ}, {"p90_abs", out.table.p90_in_situ}}},
                   {"best_fit", {{"min", out.table.min_best_fit}, {"max", out.table.max_best_fit}, {"rmse", out.table.rmse_best_fit}, {"p90_abs", out.table.p90_best_fit}}}}}};
  std::ofstream(dir / "simulation.json") << out.summary.dump(2) << "\n";

  nlohmann::json report_summary = out.summary;
  if (std::filesystem::exists(dir / "plan.json")) {
    std::ifstream f(dir / "plan.json");
    report_summary = nlohmann::json::parse(f, nullptr, false);
    if (report_summary.is_discarded()) report_summary = nlohmann::json::object();
    report_summary["removed_mm3"] = rm.removed_total_mm3;
    report_summary["neighbour_intersection_mm3"] = rm.neighbour_intersection_mm3;
    report_summary["simulation_resolution_mm"] = resolution_mm;
  }
  // A 0.02 mm simulation has millions of triangles: the report shows it only when it stays light.
  const TriMesh<double>* shown = prepared_S.F.rows() <= 400000 ? &prepared_S : nullptr;
  write_report(dir, "toothprep plan and simulation: " + dir.string(), design, scan ? &*scan : nullptr, shown, tp, {}, report_summary,
               &out.table);

  say(ctx, "simulated %s at %.3f mm in %.2f s: removed %.2f mm3; neighbour intersection %.4f mm3%s\n", dir.string().c_str(),
      resolution_mm, sim_s, rm.removed_total_mm3, rm.neighbour_intersection_mm3, rm.neighbours_checked ? "" : " (no neighbours given)");
  say(ctx, "predicted deviation (%s):\n%s", rep.convention.c_str(), format_deviation_table(out.table).c_str());
  return out;
}

}  // namespace toothprep::cli
