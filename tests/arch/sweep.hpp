#pragma once
// The arch sweep harness: one tooth through the whole pipeline, through the library, the way the CLI
// runs it (design → analysis + plan → yaw framing → reachability on the nominal set-up → safety
// verdict → simulation → deviation), returning one row of figures. Used by the arch test
// (tests/arch/arch_sweep_test.cpp), by `scripts/validation` (docs/validation.md) and by
// `scripts/campaign` (randomised phantoms).
//
// The verdict is the library's gate, `safety::plan_safety`, run exactly as `toothprep plan` runs it
// (obstacles from `safety::scene_obstacles`, reachability on the nominal set-up): an accepted row is a
// plan for which the CLI writes program.script. The harness adds what the gate does not compute: the
// simulated bur's intersection with the neighbours and the deviation of the simulated prepared tooth
// from the design, so the arch test can hold every accepted plan to them independently.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "toothprep/design/arch_direction.hpp"
#include "toothprep/design/dental_arch.hpp"
#include "toothprep/design/prepare_crown.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/safety/obstacles.hpp"
#include "toothprep/safety/plan_safety.hpp"
#include "toothprep/simulation/evaluation.hpp"
#include "toothprep/simulation/simulate.hpp"

namespace toothprep::sweep {

namespace detail {
inline std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
}  // namespace detail

// ---------------------------------------------------------------------------------------------------
// The verdict: the library's gate, as `toothprep plan` runs it.

/// The obstacles of a case the way `toothprep plan` builds them (apps/toothprep/plan_job.cpp): the
/// scan (the unprepared tooth and the rest) without the target tooth's crown, told apart by the scan
/// faces lying on the unprepared tooth, the target kept below its finishing line, plus the neighbour
/// crowns appended whole.
inline safety::SceneObstacles case_obstacles(const TriMesh<double>& scan_S, const TriMesh<double>& unprepared_S,
                                             const TriMesh<double>& neighbours_S, const MatX3<double>& finishing_line_S,
                                             const Isometry3<double>& X_ST) {
  safety::ObstacleScene scene;
  scene.scan = &scan_S;
  scene.target = &unprepared_S;
  scene.neighbours = neighbours_S.F.rows() > 0 ? &neighbours_S : nullptr;
  scene.finishing_line_S = finishing_line_S;
  scene.X_ST = X_ST;
  return safety::scene_obstacles(scene);
}

inline bool is_clearance_check(std::string_view id) {
  return id == safety::check_id::bur_clearance || id == safety::check_id::handpiece_clearance;
}

/// The gate's reason: each failed check's message, joined by "; " (the checks not checked only when
/// none failed).
inline std::string gate_reasons(const safety::PlanSafety& s) {
  std::string r;
  for (const auto* c : s.blocking())
    if (c->status == safety::CheckStatus::failed) r += (r.empty() ? "" : "; ") + c->id + ": " + c->message;
  if (r.empty())
    for (const auto* c : s.blocking()) r += (r.empty() ? "" : "; ") + c->id + ": " + c->message;
  return r;
}

// The sweep.

/// One tooth to run. Meshes in the scan frame S, mm.
struct SweepCase {
  std::string name;                               ///< "36", "phantom molar, 2 roots"
  int fdi = 0;                                    ///< 0 when not an arch tooth
  ToothKind kind = ToothKind::molar;
  TriMesh<double> unprepared_S;                   ///< the tooth as it is: crown, or whole tooth with roots (the stock)
  std::vector<TriMesh<double>> neighbours_S;      ///< closed crowns next to it (mesial, distal): designer, gate and simulation
  TriMesh<double> rest_S;                         ///< everything else in the scan (other teeth, neighbours, gingiva, cheek)
  std::optional<TriMesh<double>> design_S;        ///< a given design (a phantom's truth); else designed from `unprepared_S`
  std::optional<Vec3<double>> outward_S;          ///< given outward; else from the arch, else the neighbours' chord
  const DentalArch<double>* arch = nullptr;       ///< the arch the tooth belongs to (outward, occlusal normal)
};

struct SweepOptions {
  CrownDesignOptions<double> design = {};         ///< `tooth` and `neighbours_S` are set from the case
  PlanOptions<double> plan = {};                  ///< the CLI's defaults unless changed
  safety::PlanSafetyOptions gate = {};            ///< the CLI's defaults (bur 0.05 mm, handpiece 0.5 mm)
  /// A design whose bounding-box diagonal exceeds this is no crown: refused before planning (a guard
  /// of the harness, so one bad design cannot stall a sweep).
  double max_design_extent_mm = 20.0;
  bool simulate = true;
  /// Skip the clearance checks of a plan the gate's design or reachability checks already refuse, and
  /// the simulation and deviation of a refused plan: the row then names the refusal but lacks those
  /// figures (the arch test runs so).
  bool stop_at_first_refusal = false;
  double simulation_resolution_mm = 0.05;
  std::size_t deviation_samples = 20000;
  int threads = 2;
};

/// The outcome of one tooth.
struct SweepRow {
  std::string name;
  int fdi = 0;
  ToothKind kind = ToothKind::molar;
  std::string stage;            ///< where it stopped: "design", "outward", "plan", "gate", "simulation", or "planned"
  bool accepted = false;        ///< a plan exists and passes the gate: the CLI writes its program.script
  std::string reason;           ///< why refused (empty when accepted)
  // Design.
  double axis_to_occlusal_deg = std::numeric_limits<double>::quiet_NaN();   ///< design axis vs the arch's occlusal normal
  double design_neighbour_clearance_mm = std::numeric_limits<double>::quiet_NaN();
  int design_outside_vertices = 0;
  std::size_t design_warnings = 0;
  // Plan.
  std::size_t points = 0, protection_points = 0;
  double planned_time_s = 0;
  double max_penetration_mm = 0;
  double tool_axis_to_design_axis_deg = std::numeric_limits<double>::quiet_NaN();
  // The gate and its figures (NaN where the check did not run).
  bool gated = false;           ///< the gate ran (a plan existed)
  safety::PlanSafety gate;
  std::string target_rule;      ///< how the obstacles told the target tooth apart in the scan
  double min_bur_clearance_mm = std::numeric_limits<double>::quiet_NaN();
  double min_handpiece_clearance_mm = std::numeric_limits<double>::quiet_NaN();
  bool reachable = false;
  // Simulation: the extras the gate does not compute.
  bool simulated = false;
  double neighbour_intersection_mm3 = std::numeric_limits<double>::quiet_NaN();
  double rmse_best_fit_mm = std::numeric_limits<double>::quiet_NaN(), p90_best_fit_mm = std::numeric_limits<double>::quiet_NaN();
  double rmse_in_situ_mm = std::numeric_limits<double>::quiet_NaN(), p90_in_situ_mm = std::numeric_limits<double>::quiet_NaN();
  double min_in_situ_mm = std::numeric_limits<double>::quiet_NaN();       ///< deepest over-reduction, all samples
  double min_in_situ_excl_mm = std::numeric_limits<double>::quiet_NaN();  ///< the same away from protection points
  double p01_in_situ_mm = std::numeric_limits<double>::quiet_NaN();       ///< 1st percentile of the signed in-situ deviation, all samples
  double over_reduced_fraction = std::numeric_limits<double>::quiet_NaN(); ///< samples more than 0.05 mm inside the design, in situ
  double wall_s = 0;            ///< whole row, wall clock (reported, never asserted)
  /// Wall clock per stage: design, plan, reachability, gate, simulation, deviation.
  double design_s = 0, plan_s = 0, reach_s = 0, gate_s = 0, sim_s = 0, deviation_s = 0;
};

namespace detail {

inline Vec3<double> centroid(const TriMesh<double>& m) { return Vec3<double>(m.V.colwise().mean().transpose()); }

inline double angle_deg(const Vec3<double>& a, const Vec3<double>& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

inline TriMesh<double> concatenate_all(const std::vector<TriMesh<double>>& ms) {
  TriMesh<double> out;
  for (const auto& m : ms) out = out.F.rows() ? concatenate(out, m) : m;
  return out;
}

}  // namespace detail

/// Runs one tooth through the pipeline and fills its row; never throws for a tooth the pipeline
/// rejects (bad input and infeasible stages become refusals naming the stage and the reason).
inline SweepRow run_sweep_case(const SweepCase& c, const SweepOptions& opt = {}) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  SweepRow row;
  row.name = c.name;
  row.fdi = c.fdi;
  row.kind = c.kind;
  std::string stage = "design";
  auto lap = clock::now();
  const auto split = [&](double& into) {
    const auto now = clock::now();
    into = std::chrono::duration<double>(now - lap).count();
    lap = now;
  };
  const auto done = [&](std::string at, std::string reason) {
    row.stage = std::move(at);
    row.reason = std::move(reason);
    row.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
    return row;
  };
  try {
    // 1. Design.
    TriMesh<double> design;
    Vec3<double> design_axis = Vec3<double>::Zero();
    if (c.design_S) {
      design = *c.design_S;
    } else {
      CrownDesignOptions<double> dop = opt.design;
      dop.tooth = c.kind;
      dop.neighbours_S = c.neighbours_S;
      if (c.arch) dop.occlusal_normal_S = c.arch->occlusal_S;   // as `toothprep design --arch --fdi`
      const auto d = design_crown_preparation(c.unprepared_S, dop);
      if (!d.ok) return done("design", "no preparation can be designed: " + d.reason);
      design = d.prepared_S;
      design_axis = d.insertion_axis_S;
      row.design_neighbour_clearance_mm = d.report.min_neighbour_clearance_mm;
      row.design_outside_vertices = d.report.outside_vertices;
      row.design_warnings = d.report.warnings.size();
      if (c.arch) row.axis_to_occlusal_deg = detail::angle_deg(design_axis, c.arch->occlusal_S);
    }
    split(row.design_s);
    {
      Eigen::AlignedBox3d box;
      for (Eigen::Index i = 0; i < design.V.rows(); ++i) box.extend(Vec3<double>(design.V.row(i).transpose()));
      const double diag = box.diagonal().norm();
      if (!(diag <= opt.max_design_extent_mm))
        return done("design", "the design spans " + detail::fmt(diag, 1) + " mm (bounding-box diagonal), more than a crown's " +
                                  detail::fmt(opt.max_design_extent_mm, 0) + " mm");
    }

    stage = "outward";
    // 2. Outward: given, else the arch curve's outward normal, else the neighbours' chord.
    std::optional<Vec3<double>> outward = c.outward_S;
    const Vec3<double> axis_for_outward = design_axis.squaredNorm() > 0 ? design_axis : Vec3<double>(0, 0, 1);
    if (!outward && c.arch && c.fdi) outward = arch_outward(*c.arch, c.fdi, axis_for_outward);
    if (!outward && c.neighbours_S.size() == 2)
      outward = buccal_from_neighbours(axis_for_outward, detail::centroid(c.unprepared_S), detail::centroid(c.neighbours_S[0]),
                                       detail::centroid(c.neighbours_S[1])).outward;
    if (!outward) return done("outward", "no outward direction: give it, or the arch, or both neighbours");

    stage = "plan";
    // 3. Analysis and plan, as `toothprep plan --design` (with --scan, --original and --neighbours):
    // the bur along the design's insertion axis, the handpiece's shank part of the bur, and the
    // planner keeping it clear of the gate's own obstacles at the gate's bur clearance.
    const TriMesh<double> scan = c.rest_S.F.rows() > 0 ? concatenate(c.unprepared_S, c.rest_S) : c.unprepared_S;
    const TriMesh<double> neighbours = detail::concatenate_all(c.neighbours_S);
    const auto hp = pose::default_handpiece();
    AnalysisInputs<double> ai;
    ai.tooth = c.kind;
    ai.outward_S = outward;
    ai.scan_S = &scan;
    ai.unprepared_S = &c.unprepared_S;
    if (design_axis.squaredNorm() > 0) ai.tool_axis_S = design_axis;
    PlanOptions<double> po = opt.plan;
    po.threads = opt.threads;
    po.shank = {hp.bur.shank_diameter_mm / 2, hp.bur.shank_exposed_length_mm};
    po.obstacle_clearance_mm = opt.gate.bur_clearance_mm;
    auto pp = analyse_preparation(design, ai, po);
    std::optional<safety::SceneObstacles> ob;
    if (pp.plan.reason.empty()) {
      ob = case_obstacles(scan, c.unprepared_S, neighbours, pp.analysis.finishing_line.points, pp.inputs.X_ST);
      pp.inputs.obstacles_S = ob->any ? &ob->obstacles.mesh : nullptr;
    }
    plan_analysed(design, pp, po);
    split(row.plan_s);
    if (!pp.plan.ok) return done("plan", "plan infeasible: " + pp.plan.reason);
    Toolpath<double>& tp = pp.plan.toolpath;
    row.points = tp.points.size();
    row.protection_points = tp.protection_points.size();
    row.planned_time_s = tp.total_time_s();
    row.max_penetration_mm = pp.plan.diagnostics.max_penetration_mm;
    if (design_axis.squaredNorm() > 0) row.tool_axis_to_design_axis_deg = detail::angle_deg(tp.axis_S(), design_axis);
    pose::yaw_frame(tp);
    stage = "gate";

    // 4. Reachability on the nominal set-up (as the CLI without --registration).
    const auto X_BH = pose::tool_poses_B(tp, safety::nominal_X_BS(tp.X_ST));
    const auto X_BF = pose::flange_poses<double>(X_BH, hp.X_HF);
    std::vector<double> times;
    for (const auto& p : tp.points) times.push_back(p.time_s);
    const auto reach = pose::check_reachability(pose::ur3e<double>(), std::span<const Isometry3<double>>(X_BF), std::span<const double>(times));
    row.reachable = reach.ok();
    split(row.reach_s);

    // 5. The gate, on the CLI's obstacles.
    row.target_rule = ob->target_rule;
    safety::PlanSafetyOptions gopt = opt.gate;
    gopt.threads = opt.threads;
    // The design and reachability checks do not depend on the obstacles: with stop_at_first_refusal a
    // plan they already refuse is not put through the (costly) clearance checks, which are then
    // reported as not checked.
    bool refused_before_clearance = false;
    if (opt.stop_at_first_refusal) {
      safety::PlanSafety pre = safety::plan_safety(design, tp, nullptr, hp, &reach, gopt);
      for (const auto& k : pre.checks)
        refused_before_clearance |= !k.passed() && !is_clearance_check(k.id);
      if (refused_before_clearance) {
        for (auto& k : pre.checks)
          if (is_clearance_check(k.id)) k.message = "not checked: the plan is already refused by the checks before it";
        row.gate = std::move(pre);
      }
    }
    if (!refused_before_clearance) row.gate = safety::plan_safety(design, tp, ob->any ? &ob->obstacles : nullptr, hp, &reach, gopt);
    row.gated = true;
    row.accepted = row.gate.safe();
    for (auto [id, into] : {std::pair{safety::check_id::bur_clearance, &row.min_bur_clearance_mm},
                            std::pair{safety::check_id::handpiece_clearance, &row.min_handpiece_clearance_mm}})
      if (const auto* k = row.gate.find(id); k && k->status != safety::CheckStatus::not_checked) *into = k->value;
    split(row.gate_s);

    // 6. Simulation and deviation (the extras).
    if (opt.simulate && !(opt.stop_at_first_refusal && !row.accepted)) {
      simulation::SimulationOptions<double> so;
      so.resolution_mm = opt.simulation_resolution_mm;
      so.threads = opt.threads;
      const auto sim = simulation::simulate_preparation(tp, c.unprepared_S, c.neighbours_S, so);
      split(row.sim_s);
      row.simulated = true;
      row.neighbour_intersection_mm3 = c.neighbours_S.empty() ? 0.0 : sim.removal.neighbour_intersection_mm3;
      const TriMesh<double> prepared_S = sim.prepared_S(tp);
      // Over all design samples (the paper's Table I); the best fit stops at 1e-6 mm pose updates or 20 iterations.
      simulation::EvaluationOptions<double> eo;
      eo.sampling.samples = opt.deviation_samples;
      eo.best_fit.max_iterations = 20;
      eo.best_fit.convergence_mm = 1e-6;
      eo.best_fit.threads = opt.threads;
      eo.deviation.threads = opt.threads;
      const auto all = simulation::evaluate_deviation<double>(design, prepared_S, Isometry3<double>::Identity(), eo);
      row.rmse_best_fit_mm = all.best_fit.stats.rmse_mm;
      row.p90_best_fit_mm = all.best_fit.stats.p90_abs_mm;
      row.rmse_in_situ_mm = all.in_situ.stats.rmse_mm;
      row.p90_in_situ_mm = all.in_situ.stats.p90_abs_mm;
      row.min_in_situ_mm = all.in_situ.stats.min_mm;
      // The same in situ, without the samples within r + 0.2 mm of a protection point's tip (as `toothprep simulate`).
      std::vector<char> keep(all.in_situ.signed_mm.size(), 1);
      const double ex = tp.cutter.radius_mm + 0.2;
      for (const auto& p : tp.protection_points) {
        const Vec3<double> q = tp.p_S(p.index);
        for (std::size_t s = 0; s < keep.size(); ++s)
          if ((Vec3<double>(all.in_situ.points.row(Eigen::Index(s)).transpose()) - q).squaredNorm() <= ex * ex) keep[s] = 0;
      }
      row.min_in_situ_excl_mm = simulation::deviation_stats(all.in_situ.signed_mm, keep, 0.5, 50).min_mm;
      {
        std::vector<double> v = all.in_situ.signed_mm;
        std::size_t deep = 0;
        for (double x : v) deep += x < -0.05;
        row.over_reduced_fraction = v.empty() ? 0.0 : double(deep) / double(v.size());
        if (!v.empty()) {
          const std::size_t k = v.size() / 100;
          std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
          row.p01_in_situ_mm = v[k];
        }
      }
      split(row.deviation_s);
      // As `toothprep plan` does after its gate: the simulated preparation must cut nothing of the
      // neighbours and over-reduce the design by at most 0.1 mm away from the protection points.
      if (row.accepted && (row.neighbour_intersection_mm3 > 0 || row.min_in_situ_excl_mm < -0.1)) {
        row.accepted = false;
        char why[200];
        std::snprintf(why, sizeof why, "refused by the simulation: %.3f mm3 of the neighbours cut, deepest over-reduction %.3f mm (limit 0.1 mm)",
                      row.neighbour_intersection_mm3, -row.min_in_situ_excl_mm);
        return done("simulation", why);
      }
    }
    return done(row.accepted ? "planned" : "gate", row.accepted ? "" : "refused by the safety gate: " + gate_reasons(row.gate));
  } catch (const InputError& e) {
    return done(stage, std::string("bad input: ") + e.what());
  }
}

}  // namespace toothprep::sweep
