// toothprep evaluate: signed deviation of a prepared tooth (a post-operative scan) against the design,
// in situ and best fit (the paper's §V-C and Table I).

#include <fstream>

#include "cli_common.hpp"
#include "cli_util.hpp"
#include "report.hpp"
#include "toothprep/io.hpp"
#include "toothprep/pose/registration.hpp"
#include "toothprep/simulation.hpp"

namespace toothprep::cli {

namespace {
/// Faces of the pre-operative scan that belong to the target tooth: within `radius` of the design.
std::vector<int> target_faces_near(const TriMesh<double>& scan, const TriMesh<double>& design, double radius) {
  const AabbTree<double> tree(design);
  std::vector<int> out;
  for (Eigen::Index f = 0; f < scan.F.rows(); ++f) {
    const Vec3<double> c = (scan.V.row(scan.F(f, 0)) + scan.V.row(scan.F(f, 1)) + scan.V.row(scan.F(f, 2))).transpose() / 3.0;
    if (tree.closest_point(c).sq_distance < radius * radius) out.push_back(static_cast<int>(f));
  }
  return out;
}
}  // namespace

Action add_evaluate(CLI::App& app, Context& ctx) {
  struct Args {
    std::string design, prepared, scan, transform, map;
    double target_radius = 1.5;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--design", a->design, "the designed prepared tooth (mm)")->required();
  app.add_option("--prepared", a->prepared, "the prepared tooth: a post-operative scan or a simulated mesh")->required();
  app.add_option("--scan", a->scan, "the pre-operative scan: in situ by aligning the unprepared neighbours onto --prepared");
  app.add_option("--transform", a->transform, "in situ by this 4x4 transform (prepared <- design frame, mm) instead");
  app.add_option("--target-radius", a->target_radius, "pre-op scan faces this close to the design are the target tooth (excluded from the alignment), mm")
      ->capture_default_str();
  app.add_option("--map", a->map, "write the best-fit deviation map as a coloured PLY here");
  return [&ctx, a] {
    const TriMesh<double> design = read_checked_mesh(a->design, "design");
    const TriMesh<double> prepared = read_checked_mesh(a->prepared, "prepared tooth");
    simulation::DeviationReport<double> rep;
    std::string in_situ_by = "identity (both files in one frame)";
    if (!a->transform.empty()) {
      const auto X_PD = pose::read_registration(a->transform);
      rep = simulation::evaluate_deviation<double>(design, prepared, X_PD);
      in_situ_by = "the given transform " + a->transform;
    } else if (!a->scan.empty()) {
      const TriMesh<double> scan = read_checked_mesh(a->scan, "pre-operative scan");
      const auto target = target_faces_near(scan, design, a->target_radius);
      simulation::IcpResult<double> reg;
      rep = simulation::evaluate_scan<double>(design, scan, target, prepared, std::nullopt, {}, {}, &reg);
      in_situ_by = "ICP of the unprepared anatomy (rms " + std::to_string(reg.rms_mm) + " mm)";
    } else {
      rep = simulation::evaluate_deviation<double>(design, prepared, Isometry3<double>::Identity());
    }
    DeviationTable t;
    t.samples = rep.in_situ.stats.count;
    t.min_in_situ = rep.in_situ.stats.min_mm, t.max_in_situ = rep.in_situ.stats.max_mm;
    t.rmse_in_situ = rep.in_situ.stats.rmse_mm, t.p90_in_situ = rep.in_situ.stats.p90_abs_mm;
    t.min_best_fit = rep.best_fit.stats.min_mm, t.max_best_fit = rep.best_fit.stats.max_mm;
    t.rmse_best_fit = rep.best_fit.stats.rmse_mm, t.p90_best_fit = rep.best_fit.stats.p90_abs_mm;
    if (!a->map.empty()) {
      const AabbTree<double> tree(prepared);
      const auto map = simulation::deviation_map<double>(design, tree, rep.best_fit_icp.X_TS);
      simulation::write_deviation_map_ply(a->map, design, map);
    }
    say(ctx, "deviation of %s against %s (%s)\nin situ by %s\n%s", a->prepared.c_str(), a->design.c_str(), rep.convention.c_str(),
        in_situ_by.c_str(), format_deviation_table(t).c_str());
    emit_json(ctx, {{"design", a->design},
                    {"prepared", a->prepared},
                    {"convention", rep.convention},
                    {"in_situ_by", in_situ_by},
                    {"samples", rep.in_situ.stats.count},
                    {"in_situ", {{"min", t.min_in_situ}, {"max", t.max_in_situ}, {"rmse", t.rmse_in_situ}, {"p90_abs", t.p90_in_situ}}},
                    {"best_fit", {{"min", t.min_best_fit}, {"max", t.max_best_fit}, {"rmse", t.rmse_best_fit}, {"p90_abs", t.p90_best_fit}}}});
    return static_cast<int>(Exit::ok);
  };
}

}  // namespace toothprep::cli
