// Material-removal simulation of a plan directory and the predicted deviation table (the paper's Table I).

#include "simulate_job.hpp"

#include <chrono>
#include <cstdlib>
#include <optional>
#include <fstream>

#include <unistd.h>

#include "cli_util.hpp"
#include "plan_job.hpp"
#include "safety_report.hpp"
#include "toothprep/io.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/planning/toolpath_io.hpp"
#include "toothprep/simulation.hpp"

namespace toothprep::cli {

namespace {
std::optional<TriMesh<double>> read_optional(const std::filesystem::path& p, const char* role) {
  if (!std::filesystem::exists(p)) return std::nullopt;
  return read_checked_mesh(p, role);
}

DeviationRows rows_of(const simulation::DeviationStats<double>& a, const simulation::DeviationStats<double>& b) {
  DeviationRows t;
  t.min_in_situ = a.min_mm;
  t.max_in_situ = a.max_mm;
  t.rmse_in_situ = a.rmse_mm;
  t.p90_in_situ = a.p90_abs_mm;
  t.min_best_fit = b.min_mm;
  t.max_best_fit = b.max_mm;
  t.rmse_best_fit = b.rmse_mm;
  t.p90_best_fit = b.p90_abs_mm;
  return t;
}

nlohmann::json rows_json(const DeviationRows& t) {
  return {{"in_situ", {{"min", t.min_in_situ}, {"max", t.max_in_situ}, {"rmse", t.rmse_in_situ}, {"p90_abs", t.p90_in_situ}}},
          {"best_fit", {{"min", t.min_best_fit}, {"max", t.max_best_fit}, {"rmse", t.rmse_best_fit}, {"p90_abs", t.p90_best_fit}}}};
}

nlohmann::json verdict_json(const SimulateOutcome& o) {
  nlohmann::json j = to_json(o.verdict);
  j["safe"] = o.safe;
  return j;
}

/// The files a simulation writes into a plan folder.
const char* const kSimulationFiles[] = {"simulated.stl", "deviation_map.ply", "deviation_map.ply.legend.txt", "simulation.json"};
}  // namespace

namespace {
/// Share of the design's area (a third of each face per vertex) whose simulated deviation is at most `tol`.
double simulated_coverage(const TriMesh<double>& design, const std::vector<double>& vertex_mm, double tol) {
  const auto g = face_geometry(design);
  double total = 0, within = 0;
  for (Eigen::Index f = 0; f < design.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t>(design.F(f, k));
      total += g.A(f) / 3;
      if (v < vertex_mm.size() && vertex_mm[v] <= tol) within += g.A(f) / 3;
    }
  return total > 0 ? within / total : 1.0;
}
}  // namespace

SimulateOutcome simulate_plan_dir(const Context& ctx, const std::filesystem::path& dir, const SimulateOptions& opt) {
  namespace fs = std::filesystem;
  const double resolution_mm = opt.resolution_mm;
  if (!(resolution_mm > 0.001 && resolution_mm <= 1.0))
    throw InputError("--resolution " + std::to_string(resolution_mm) + ": expected a dexel spacing in (0.001, 1] mm");
  if (!(opt.max_over_reduction_mm >= 0) || !std::isfinite(opt.max_over_reduction_mm))
    throw InputError("--max-over-reduction " + std::to_string(opt.max_over_reduction_mm) + ": expected a depth >= 0 mm");
  const auto tp_file = dir / "toolpath.json";
  if (!fs::exists(tp_file)) {
    if (fs::exists(dir / "plan.json"))
      throw IoError(tp_file.string() + ": no such file: the safety gate blocked this plan, so its toolpath was not written "
                                       "(plan again with --allow-unsafe to study it)");
    throw IoError(tp_file.string() + ": no such file (is " + dir.string() + " a plan directory?)");
  }
  // The plan's summary (for the report) is checked before anything is removed or computed.
  std::optional<nlohmann::json> plan_json;
  if (fs::exists(dir / "plan.json")) plan_json = read_versioned_json(dir / "plan.json", "the plan's summary");
  // No stale results: an earlier simulation's files go before anything is computed.
  for (const char* f : kSimulationFiles) fs::remove(dir / f);
  const Toolpath<double> tp = read_toolpath_json(tp_file.string());
  const TriMesh<double> design = read_checked_mesh(dir / "design.stl", "design");
  const auto original = read_optional(dir / "original.stl", "original tooth");
  const auto neighbours = read_optional(dir / "neighbours.stl", "neighbouring teeth");
  const auto scan = read_optional(dir / "scan.stl", "scan");
  const std::vector<double> rest_mm = read_rest_csv(dir / "rest_material.csv", static_cast<std::size_t>(design.V.rows()));
  std::vector<TriMesh<double>> nb;
  if (neighbours) nb.push_back(*neighbours);

  simulation::SimulationOptions<double> so;
  so.resolution_mm = resolution_mm;
  so.threads = opt.threads;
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

  // Deviation over all design samples (the paper's Table I), then the same rows without the samples
  // near the protection points (where the plan trades conformity for the neighbours' safety).
  const auto rep = simulation::evaluate_deviation<double>(design, prepared_S, Isometry3<double>::Identity());
  std::vector<Vec3<double>> protect;
  for (const auto& pp : tp.protection_points) protect.push_back(tp.p_S(pp.index));
  const double exclude_r = tp.cutter.radius_mm + 0.2;
  std::vector<char> used(rep.in_situ.signed_mm.size(), 1);
  for (std::size_t s = 0; s < used.size(); ++s) {
    const Vec3<double> p = rep.in_situ.points.row(static_cast<Eigen::Index>(s)).transpose();
    for (const auto& q : protect)
      if ((q - p).squaredNorm() <= exclude_r * exclude_r) { used[s] = 0; break; }
  }
  const simulation::DeviationOptions<double> dopt{};
  const auto ex_in = simulation::deviation_stats(rep.in_situ.signed_mm, used, dopt.histogram_range_mm, dopt.histogram_bins);
  const auto ex_bf = simulation::deviation_stats(rep.best_fit.signed_mm, used, dopt.histogram_range_mm, dopt.histogram_bins);
  SimulateOutcome out;
  static_cast<DeviationRows&>(out.table) = rows_of(rep.in_situ.stats, rep.best_fit.stats);
  out.table.samples = rep.in_situ.stats.count;
  const auto& hist = rep.best_fit.stats.histogram;
  out.table.histogram_edges_mm.assign(hist.edges_mm.begin(), hist.edges_mm.end());
  for (auto c : hist.counts) out.table.histogram_counts.push_back(static_cast<double>(c));
  DeviationTable::Variant ex;
  static_cast<DeviationRows&>(ex) = rows_of(ex_in, ex_bf);
  ex.samples = ex_in.count;
  ex.label = "without samples within " + std::to_string(exclude_r).substr(0, 4) + " mm of the " + std::to_string(protect.size()) +
             " protection points";
  out.table.variants.push_back(ex);
  const AabbTree<double> tree(prepared_S);
  const auto map = simulation::deviation_map<double>(design, tree);

  // The simulation's verdict: nothing cut in the neighbours, no over-reduction beyond the limit away
  // from the protection points.
  const auto& rm = sim.removal;
  {
    safety::SafetyCheck c;
    c.id = "neighbour_intersection";
    c.title = "the swept bur cuts nothing of the neighbouring teeth";
    c.unit = "mm3";
    c.threshold = 0;
    c.value = rm.neighbour_intersection_mm3;
    c.num_points = rm.neighbour_contact_points.size();
    if (!rm.neighbours_checked) {
      c.status = safety::CheckStatus::not_checked;
      c.message = "not checked: the plan folder has no neighbours.stl";
    } else if (rm.neighbour_intersection_mm3 > 0) {
      c.status = safety::CheckStatus::failed;
      c.message = "the bur cuts " + std::to_string(rm.neighbour_intersection_mm3) + " mm3 of the neighbouring teeth";
      if (!rm.neighbour_contact_points.empty()) {
        const std::size_t i = rm.neighbour_contact_points.front();
        safety::SafetyLocation w;
        w.first = w.last = w.at = i;
        w.p_tip_S = tp.p_S(i);
        w.segment = std::string(to_string(tp.points[i].segment));
        w.part = "flute";
        w.touches = "the neighbouring teeth";
        w.collision = true;
        c.where.push_back(w);
        c.message += ", first at point " + std::to_string(i) + " (" + w.segment + ")";
      }
    } else {
      c.status = safety::CheckStatus::passed;
      c.message = "0 mm3 of the neighbouring teeth cut";
    }
    out.verdict.checks.push_back(c);
  }
  {
    safety::SafetyCheck c;
    c.id = "over_reduction";
    c.title = "the prepared tooth lies no deeper inside the design than the limit (in situ, away from protection points)";
    c.unit = "mm";
    c.threshold = opt.max_over_reduction_mm;
    c.value = std::max(0.0, -ex_in.min_mm);
    std::size_t worst = 0;
    double worst_v = 0;
    for (std::size_t s = 0; s < used.size(); ++s)
      if (used[s] && rep.in_situ.signed_mm[s] < -opt.max_over_reduction_mm) {
        ++c.num_points;
        if (rep.in_situ.signed_mm[s] < worst_v) worst_v = rep.in_situ.signed_mm[s], worst = s;
      }
    if (c.num_points == 0) {
      c.status = safety::CheckStatus::passed;
      c.message = "deepest over-reduction " + std::to_string(c.value).substr(0, 5) + " mm away from protection points (limit " +
                  std::to_string(opt.max_over_reduction_mm).substr(0, 5) + " mm)";
    } else {
      c.status = safety::CheckStatus::failed;
      const Vec3<double> p = rep.in_situ.points.row(static_cast<Eigen::Index>(worst)).transpose();
      safety::SafetyLocation w;
      w.value = -worst_v;
      w.p_tip_S = p;
      w.part = "prepared surface";
      w.touches = "the design";
      w.segment = "simulation";
      c.where.push_back(w);
      char buf[256];
      std::snprintf(buf, sizeof buf, "%zu design samples lie more than %.3f mm under the prepared surface, the deepest %.3f mm at (%.2f, %.2f, %.2f) mm",
                    c.num_points, opt.max_over_reduction_mm, -worst_v, p.x(), p.y(), p.z());
      c.message = buf;
    }
    out.verdict.checks.push_back(c);
  }
  // Unsafe when a check finds something; a check without its input (no neighbours.stl) is reported as
  // not checked but does not make the simulation unsafe (the plan's gate already required obstacles).
  out.safe = true;
  for (const auto& c : out.verdict.checks) out.safe = out.safe && c.status != safety::CheckStatus::failed;

  // The share of the design the simulated tooth meets within the rest-material tolerance (the plan's
  // tolerance, 0.05 mm without one): the simulated counterpart of the plan's rest-material coverage.
  double rest_tol = 0.05;
  if (plan_json && plan_json->contains("rest_material") && (*plan_json)["rest_material"].is_object())
    rest_tol = (*plan_json)["rest_material"].value("tolerance_mm", rest_tol);
  const double coverage = simulated_coverage(design, map.vertex_mm, rest_tol);
  double max_mrr = 0;
  for (double r : rm.mrr_mm3_s) max_mrr = std::max(max_mrr, r);
  nlohmann::json removed = nlohmann::json::object();
  for (int s = 0; s < 7; ++s)
    if (rm.removed_by_segment_mm3[std::size_t(s)] > 0)
      removed[std::string(to_string(static_cast<Segment>(s)))] = rm.removed_by_segment_mm3[std::size_t(s)];
  std::vector<std::string> sim_warnings;
  if (!rm.neighbours_checked) sim_warnings.push_back("the plan folder has no neighbours.stl: the swept bur was not checked against the neighbours");
  if (!original) sim_warnings.push_back("the plan folder has no original.stl: the stock is a box around the design, so removal volumes are not the tooth's");
  for (const auto& c : out.verdict.checks)
    if (c.status == safety::CheckStatus::failed) sim_warnings.push_back(c.message);
  out.summary = {{"format_version", kJsonFormatVersion},
                 {"plan", dir.string()},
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
                 {"coverage", {{"tolerance_mm", rest_tol}, {"share_of_design", coverage}}},
                 {"deviation_mm", rows_json(out.table)},
                 {"deviation_mm_without_protection",
                  {{"label", ex.label}, {"samples", ex.samples}, {"exclude_radius_mm", exclude_r}, {"rows", rows_json(ex)}}},
                 {"max_over_reduction_mm", opt.max_over_reduction_mm},
                 {"safe", out.safe},
                 {"warnings", sim_warnings},
                 {"simulation_safety", verdict_json(out)}};

  // Write everything into a temporary folder, then move each file into place.
  const fs::path tmp = dir / (".simulate.tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  struct Cleanup {
    fs::path p;
    ~Cleanup() { std::error_code ec; fs::remove_all(p, ec); }
  } cleanup{tmp};
  write_mesh(tmp / "simulated.stl", prepared_S);
  simulation::write_deviation_map_ply(tmp / "deviation_map.ply", design, map);
  {
    std::ofstream f(tmp / "simulation.json");
    f << out.summary.dump(2) << "\n";
    if (!f) throw IoError((dir / "simulation.json").string() + ": cannot write");
  }
  nlohmann::json report_summary = out.summary;
  report_summary.erase("warnings");
  report_summary["simulation_warnings"] = sim_warnings;
  std::vector<double> clearance;
  if (plan_json) {
    report_summary = *plan_json;
    report_summary["simulation_warnings"] = sim_warnings;
    report_summary["removed_mm3"] = rm.removed_total_mm3;
    report_summary["neighbour_intersection_mm3"] = rm.neighbour_intersection_mm3;
    report_summary["simulation_resolution_mm"] = resolution_mm;
    report_summary["simulated_coverage"] = coverage;
    report_summary["simulation_safety"] = verdict_json(out);
  }
  // A 0.02 mm simulation has millions of triangles: the report shows it only when it stays light.
  const TriMesh<double>* shown = prepared_S.F.rows() <= 400000 ? &prepared_S : nullptr;
  // The removal rate at the plan's own feeds: the feed schedule's smoothed engagement (removal per mm of
  // path over ±0.1 mm) times each point's feed.
  std::vector<double> rate = simulation::schedule_feeds(tp, rm).engagement_mm2;
  for (std::size_t i = 0; i < rate.size(); ++i) rate[i] *= tp.points[i].feed_mm_s;
  // The gate's clearance along the path, as plan wrote it (the report keeps its plot after simulate).
  if (fs::exists(dir / "clearance.csv")) {
    std::ifstream f(dir / "clearance.csv");
    std::string line;
    std::getline(f, line);
    while (std::getline(f, line)) {
      const auto comma = line.find(',');
      if (comma == std::string::npos) break;
      clearance.push_back(std::strtod(line.c_str() + comma + 1, nullptr));
    }
    if (clearance.size() != tp.points.size()) clearance.clear();  // not this toolpath's: no plot rather than a wrong one
  }
  write_report(tmp, "toothprep plan and simulation: " + dir.string(), design, scan ? &*scan : nullptr, shown, tp, clearance, report_summary,
               &out.table, &map.vertex_mm, rest_mm.empty() ? nullptr : &rest_mm, &rate);
  for (const char* f : kSimulationFiles) fs::rename(tmp / f, dir / f);
  fs::rename(tmp / "report.html", dir / "report.html");

  say(ctx, "simulated %s at %.3f mm in %.2f s: removed %.2f mm3; neighbour intersection %.4f mm3%s\n", dir.string().c_str(),
      resolution_mm, sim_s, rm.removed_total_mm3, rm.neighbour_intersection_mm3, rm.neighbours_checked ? "" : " (no neighbours given)");
  say(ctx, "predicted deviation (%s):\n%s", rep.convention.c_str(), format_deviation_table(out.table).c_str());
  say(ctx, "coverage: %.1f %% of the design within %.2f mm of the simulated tooth\n", 100 * coverage, rest_tol);
  print_verdict(ctx, "simulation", out.verdict, out.safe);
  // A plan whose simulated preparation fails a check keeps no robot program (`plan` wrote it when its
  // own gate passed): run it again only after the cause is fixed and the plan made anew.
  if (!out.safe && fs::exists(dir / "program.script")) {
    fs::remove(dir / "program.script");
    say(ctx, "  program.script removed: the simulated preparation fails a safety check\n");
  }
  // The executor reads plan.json's verdict: a failed simulation makes the plan unsafe there too.
  if (!out.safe && plan_json && plan_json->value("safe", false)) {
    nlohmann::json j = *plan_json;
    j["safe"] = false;
    j["program_written"] = false;
    j["blocked_by_simulation"] = true;
    const fs::path tmp_plan = dir / ".plan.json.tmp";
    std::ofstream(tmp_plan) << j.dump(2) << "\n";
    fs::rename(tmp_plan, dir / "plan.json");
  }
  return out;
}

}  // namespace toothprep::cli
