#pragma once
// The arch sweep harness: one tooth through the whole pipeline, through the library, the way the CLI
// runs it (design → analysis + plan → yaw framing → reachability on the nominal set-up → safety
// verdict → simulation → deviation), returning one row of figures. Used by the arch test
// (tests/arch/arch_sweep_test.cpp), by `scripts/validation` (docs/validation.md) and by
// `scripts/campaign` (randomised phantoms).
//
// The safety verdict (`interim_plan_safety`) is computed here, independently of the planner: contact
// kernels of the flute and the shank against the design, FCL distances of every handpiece part to the
// scan outside the target tooth, UR3e reachability, and the simulated bur's intersection with the
// neighbours. It stands in for the library's gate until that exists.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/contact/overlap_depth.hpp"
#include "toothprep/design/arch_direction.hpp"
#include "toothprep/design/dental_arch.hpp"
#include "toothprep/design/prepare_crown.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/safety/collision_world.hpp"
#include "toothprep/safety/obstacles.hpp"
#include "toothprep/safety/path_clearance.hpp"
#include "toothprep/simulation/evaluation.hpp"
#include "toothprep/simulation/simulate.hpp"

namespace toothprep::sweep {

// ---------------------------------------------------------------------------------------------------
// The safety verdict.

/// Thresholds of the verdict. Defaults: the suggested clearances.
struct GateThresholds {
  double bur_clearance_mm = 0.05;        ///< flute and shank: least distance to the scan outside the target
  double handpiece_clearance_mm = 0.5;   ///< head, neck, body: to the scan outside the target and to the design
  /// A non-cutting point (entry, link, exit) whose flute reaches deeper than this into the design, or
  /// any point whose shank does, touches what must stay.
  double design_touch_mm = 0.01;
  /// A cutting point whose flute reaches deeper into the design than its recorded protection
  /// penetration (0 for other points) plus this gouges the stump.
  double gouge_mm = 0.02;
  std::size_t max_points = 600000;       ///< a plan beyond this many points is refused (bounded size)
  double max_design_extent_mm = 20.0;    ///< a design whose bounding box diagonal exceeds this is no crown
};

/// One check of the verdict: pass/fail, how many points fail, the worst value and where.
struct SafetyCheck {
  std::string name;       ///< e.g. "links under the design"
  bool pass = true;
  std::size_t count = 0;  ///< failing points (or 1 for a whole-plan check)
  double worst = 0;       ///< the worst value (mm, mm³), see `detail`
  std::size_t at = std::numeric_limits<std::size_t>::max();   ///< toolpath point of the worst value
  std::string detail;     ///< a sentence naming the value and the threshold
};

inline SafetyCheck named_check(std::string name) {
  SafetyCheck c;
  c.name = std::move(name);
  return c;
}

struct InterimSafetyVerdict {
  std::vector<SafetyCheck> checks;
  std::vector<std::string> not_checked;   ///< checks skipped because earlier ones already refused the plan
  bool safe() const {
    return not_checked.empty() && std::all_of(checks.begin(), checks.end(), [](const SafetyCheck& c) { return c.pass; });
  }
  /// The failing checks' details, joined by "; " (empty when safe).
  std::string reasons() const {
    std::string r;
    for (const auto& c : checks)
      if (!c.pass) r += (r.empty() ? "" : "; ") + c.detail;
    if (r.empty() && !not_checked.empty()) {
      r = "not checked:";
      for (const auto& n : not_checked) r += " " + n;
    }
    return r;
  }
  const SafetyCheck* find(const std::string& name) const {
    for (const auto& c : checks)
      if (c.name == name) return &c;
    return nullptr;
  }
};

/// What the verdict looks at. Pointers are non-owning; all meshes in the scan frame S.
struct GateInputs {
  const Toolpath<double>* path = nullptr;            ///< planned and yaw-framed
  const TriMesh<double>* design_S = nullptr;         ///< the prepared-tooth design
  const TriMesh<double>* obstacles_S = nullptr;      ///< the scan without the target tooth (may be empty)
  const pose::HandpieceModel* handpiece = nullptr;
  const pose::ReachabilityReport<double>* reach = nullptr;
  std::optional<double> neighbour_intersection_mm3;  ///< the simulated bur inside the neighbours, if simulated
};

/// Per-point figures the verdict is built from (also reported by the sweep): for each of the flute
/// and the exposed shank, the points where the design reaches deeper into it than a threshold, and
/// the deepest reach among them.
struct DepthViolations {
  std::vector<std::size_t> points;   ///< toolpath points over their threshold, in order
  double worst_mm = 0;               ///< the deepest reach (exact, `cutter_overlap_depth`) over them
  std::size_t worst_at = std::numeric_limits<std::size_t>::max();
};

struct DesignContact {
  DepthViolations flute_noncutting;  ///< entry, link, exit points deeper than `design_touch_mm`
  DepthViolations flute_cutting;     ///< other points deeper than their protection depth + `gouge_mm`
  DepthViolations shank;             ///< any point, shank deeper than `design_touch_mm`
};

namespace detail {

/// Does the design reach deeper than `t` into the cutter with its tip at `cl` (tool frame)? The same
/// measure as `cutter_overlap_depth` (contact/overlap_depth.hpp), deciding only the threshold: faces
/// whose projection lies no closer to the axis than the cutter's largest radius are skipped, and the
/// search stops at the first face over the threshold.
template <Cutter C>
bool depth_exceeds(const C& cutter, const ContactMesh<double>& cm, const Vec3<double>& cl, double t) {
  const double R = cutter.max_radius(), L = cutter.flute_length();
  const Vec3<double> lo(cl.x() - R, cl.y() - R, cl.z()), hi(cl.x() + R, cl.y() + R, cl.z() + L);
  const Tolerances<double> tol = Tolerances<double>::for_scalar();
  bool hit = false;
  const auto& tree = cm.tree();
  tree.visit(
      [&](const auto& node) {
        if (hit) return false;
        for (int k = 0; k < 3; ++k)
          if (double(node.hi[std::size_t(k)]) < lo[k] || double(node.lo[std::size_t(k)]) > hi[k]) return false;
        return true;
      },
      [&](int i) {
        if (hit) return;
        const auto& fc = cm.faces()[static_cast<std::size_t>(cm.position_of(tree.face_id(static_cast<std::size_t>(i))))];
        const std::array<Vec3<double>, 3> v{Vec3<double>(fc.a - cl), Vec3<double>(fc.b - cl), Vec3<double>(fc.c - cl)};
        for (int k = 0; k < 3; ++k) {
          if (std::max({v[0][k], v[1][k], v[2][k]}) < lo[k] - cl[k] || std::min({v[0][k], v[1][k], v[2][k]}) > hi[k] - cl[k]) return;
        }
        const double d2 = toothprep::detail::dist_point_triangle_2d<double>(Vec2<double>::Zero(), v[0].template head<2>(),
                                                                             v[1].template head<2>(), v[2].template head<2>());
        if (d2 >= R) return;
        if (toothprep::detail::face_overlap_depth(cutter, v, tol) > t) hit = true;
      });
  return hit;
}

}  // namespace detail

/// The design-contact figures of a framed path (contact kernels against the design, in parallel over
/// `threads` threads). The shank is a flat cylinder of the shank diameter from the flutes' top to the
/// head. Only points over their threshold get an exact depth, and only when they may beat the deepest
/// one found so far.
inline DesignContact design_contact(const Toolpath<double>& tp, const TriMesh<double>& design_S, const pose::HandpieceModel& hp,
                                    const GateThresholds& th, int threads = 2) {
  const ContactMesh<double> cm(design_S, Isometry3<double>(tp.X_ST.inverse()));
  const std::size_t n = tp.points.size();
  std::vector<double> allowed(n, 0.0);
  for (const auto& pp : tp.protection_points) allowed[pp.index] = std::max(allowed[pp.index], pp.penetration_mm);
  const double L = tp.cutter.flute_length_mm;
  CutterSpec shank;
  shank.kind = CutterKind::flat;
  shank.radius_mm = 0.5 * hp.bur.shank_diameter_mm;
  shank.flute_length_mm = hp.bur.shank_exposed_length_mm;
  const bool has_shank = shank.flute_length_mm > 0 && shank.radius_mm > 0;
  // Per point: 0 = fine, else the exact depth (or −1: over the threshold, not the deepest).
  std::vector<double> flute(n, 0.0), shk(n, 0.0);
  const int nt = std::max(1, threads);
  std::vector<std::thread> pool;
  for (int t = 0; t < nt; ++t)
    pool.emplace_back([&, t] {
      visit_cutter<double>(tp.cutter, [&](const auto& fc) {
        visit_cutter<double>(has_shank ? shank : tp.cutter, [&](const auto& sc) {
          double worst_cut = 0, worst_noncut = 0, worst_s = 0;
          for (std::size_t i = std::size_t(t); i < n; i += std::size_t(nt)) {
            const Segment s = tp.points[i].segment;
            const bool cutting = !(s == Segment::entry || s == Segment::link || s == Segment::exit);
            const Vec3<double>& p = tp.points[i].p_T;
            const double lim = cutting ? allowed[i] + th.gouge_mm : th.design_touch_mm;
            double& worst_f = cutting ? worst_cut : worst_noncut;
            if (detail::depth_exceeds(fc, cm, p, lim)) {
              flute[i] = -1;
              if (detail::depth_exceeds(fc, cm, p, std::max(lim, worst_f))) worst_f = flute[i] = cutter_overlap_depth(fc, cm, p);
            }
            const Vec3<double> q = p + Vec3<double>(0, 0, L);
            if (has_shank && detail::depth_exceeds(sc, cm, q, th.design_touch_mm)) {
              shk[i] = -1;
              if (detail::depth_exceeds(sc, cm, q, std::max(th.design_touch_mm, worst_s))) worst_s = shk[i] = cutter_overlap_depth(sc, cm, q);
            }
          }
        });
      });
    });
  for (auto& th2 : pool) th2.join();
  DesignContact out;
  auto add = [](DepthViolations& v, std::size_t i, double d) {
    v.points.push_back(i);
    if (d > v.worst_mm) v.worst_mm = d, v.worst_at = i;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Segment s = tp.points[i].segment;
    const bool cutting = !(s == Segment::entry || s == Segment::link || s == Segment::exit);
    if (flute[i] != 0) add(cutting ? out.flute_cutting : out.flute_noncutting, i, flute[i]);
    if (shk[i] != 0) add(out.shank, i, shk[i]);
  }
  return out;
}

/// The clearance of each handpiece part along the path (FCL, `safety::check_path`).
struct PartClearances {
  std::vector<std::string> part;
  std::vector<double> min_mm;           ///< per part, +inf when not checked
  std::vector<std::size_t> at;          ///< per part, point of the minimum
  std::vector<std::size_t> violations;  ///< per part, points closer than the part's threshold
  /// Per part: the figures come from every `stride`-th pose only (the part already fails there; the
  /// whole path was not checked, so `min_mm` is an upper bound and `violations` an estimate).
  std::vector<char> sampled;
  std::size_t gaps = 0;                 ///< steps where tunnelling was possible (resampling needed)
  bool checked = true;                  ///< false: not run (the plan was refused before)
};

namespace detail {

inline bool is_bur_part(const std::string& name) { return name == "flute" || name == "shank"; }

/// Checks the parts (bur or handpiece) against one obstacle mesh: first every `stride`-th pose; parts
/// that already fail there are reported from those poses (they fail either way), the others are
/// then checked at every pose.
inline void clearance_of(const TriMesh<double>& obstacles, const pose::HandpieceModel& hp, std::span<const Isometry3<double>> X_SH,
                         bool bur_parts, double threshold, PartClearances& out, std::size_t stride = 10) {
  if (obstacles.F.rows() == 0 || X_SH.empty()) return;
  const safety::CollisionWorld world(obstacles, hp);
  auto slot = [&](const std::string& name) {
    std::size_t k = 0;
    while (k < out.part.size() && out.part[k] != name) ++k;
    if (k == out.part.size()) {
      out.part.push_back(name);
      out.min_mm.push_back(std::numeric_limits<double>::infinity());
      out.at.push_back(0);
      out.violations.push_back(0);
      out.sampled.push_back(0);
    }
    return k;
  };
  safety::PathCheckOptions o;
  o.clearance_mm = threshold;
  o.check_part.assign(world.num_parts(), 0);
  for (std::size_t p = 0; p < world.num_parts(); ++p) o.check_part[p] = is_bur_part(world.solid(p).name) == bur_parts;
  std::vector<Isometry3<double>> sub;
  for (std::size_t i = 0; i < X_SH.size(); i += stride) sub.push_back(X_SH[i]);
  const auto rs = safety::check_path(world, std::span<const Isometry3<double>>(sub), o);
  bool any_full = false;
  for (std::size_t p = 0; p < world.num_parts(); ++p) {
    if (!o.check_part[p]) continue;
    std::size_t bad = 0;
    for (const auto& v : rs.violations)
      if (v.part == p) bad += v.last - v.first + 1;
    if (bad == 0) {
      any_full = true;
      continue;
    }
    const std::size_t k = slot(world.solid(p).name);
    out.sampled[k] = 1;
    out.violations[k] += bad * stride;
    if (rs.parts[p].min_distance_mm < out.min_mm[k]) out.min_mm[k] = rs.parts[p].min_distance_mm, out.at[k] = rs.parts[p].at * stride;
    o.check_part[p] = 0;
  }
  if (!any_full) return;
  const auto r = safety::check_path(world, X_SH, o);
  out.gaps += r.num_gaps();
  for (std::size_t p = 0; p < world.num_parts(); ++p) {
    if (!o.check_part[p]) continue;
    const std::size_t k = slot(world.solid(p).name);
    if (r.parts[p].min_distance_mm < out.min_mm[k]) out.min_mm[k] = r.parts[p].min_distance_mm, out.at[k] = r.parts[p].at;
    for (const auto& v : r.violations)
      if (v.part == p) out.violations[k] += v.last - v.first + 1;
  }
}

inline std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace detail

/// FCL clearances: flute and shank against the scan outside the target (threshold: bur clearance);
/// head, neck and body against the scan outside the target plus the design, the stump that stays
/// (threshold: handpiece clearance). The target's stock above the design is not an obstacle: it is
/// removed top-down while the path runs, and the stock left at each moment is not modelled here.
inline PartClearances part_clearances(const Toolpath<double>& tp, const TriMesh<double>& obstacles_S, const TriMesh<double>& design_S,
                                      const pose::HandpieceModel& hp, const GateThresholds& th) {
  const auto X_SH = pose::tool_poses_S(tp);
  PartClearances out;
  detail::clearance_of(obstacles_S, hp, X_SH, true, th.bur_clearance_mm, out);
  const TriMesh<double> with_design = obstacles_S.F.rows() > 0 ? concatenate(obstacles_S, design_S) : design_S;
  detail::clearance_of(with_design, hp, X_SH, false, th.handpiece_clearance_mm, out);
  return out;
}

/// The verdict on a planned, framed path. Each check is computed here from the geometry, not taken
/// from the planner: a plan is safe only if every check passes.
///   - "non-cutting moves under the design": entry, link and exit points whose flute reaches into the
///     design deeper than `design_touch_mm`;
///   - "cutting points gouging the design": other points deeper than their protection penetration +
///     `gouge_mm`;
///   - "shank on the design": points whose exposed shank reaches into the design;
///   - "bur clearance" / "handpiece clearance": FCL distances below the thresholds;
///   - "reachable": the UR3e follows the path on the nominal set-up;
///   - "neighbour intersection": the simulated bur removes neighbour volume (when simulated).
/// `contact` and `clear` are the per-point and per-part figures (from `design_contact` and
/// `part_clearances`), passed in so a caller reporting them computes them once.
inline InterimSafetyVerdict interim_plan_safety(const GateInputs& in, const DesignContact& contact, const PartClearances& clear,
                                                const GateThresholds& th = {}) {
  InterimSafetyVerdict v;
  auto from = [](std::string name, const DepthViolations& d) {
    SafetyCheck c = named_check(std::move(name));
    c.count = d.points.size();
    c.pass = c.count == 0;
    c.worst = d.worst_mm;
    c.at = d.worst_at;
    return c;
  };
  SafetyCheck links = from("non-cutting moves under the design", contact.flute_noncutting);
  SafetyCheck gouge = from("cutting points gouging the design", contact.flute_cutting);
  SafetyCheck shank = from("shank on the design", contact.shank);
  links.detail = std::to_string(links.count) + " non-cutting points (entry, link, exit) have the flute up to " + detail::fmt(links.worst) +
                 " mm inside the design (allowed " + detail::fmt(th.design_touch_mm, 2) + " mm)";
  gouge.detail = std::to_string(gouge.count) + " cutting points reach up to " + detail::fmt(gouge.worst) +
                 " mm into the design beyond their recorded protection depth (+" + detail::fmt(th.gouge_mm, 2) + " mm allowed)";
  shank.detail = std::to_string(shank.count) + " points have the shank up to " + detail::fmt(shank.worst) + " mm inside the design";
  v.checks = {links, gouge, shank};

  for (bool bur : {true, false}) {
    if (!clear.checked) {
      v.not_checked.push_back(bur ? "bur clearance" : "handpiece clearance");
      continue;
    }
    SafetyCheck c = named_check(bur ? "bur clearance" : "handpiece clearance");
    const double lim = bur ? th.bur_clearance_mm : th.handpiece_clearance_mm;
    c.worst = std::numeric_limits<double>::infinity();
    std::string which;
    bool sampled = false;
    for (std::size_t k = 0; k < clear.part.size(); ++k) {
      if (detail::is_bur_part(clear.part[k]) != bur) continue;
      c.count += clear.violations[k];
      sampled = sampled || clear.sampled[k];
      if (clear.min_mm[k] < c.worst) c.worst = clear.min_mm[k], c.at = clear.at[k], which = clear.part[k];
    }
    c.pass = c.count == 0 && !(c.worst < lim);
    c.detail = std::string(bur ? "the bur (" : "the handpiece (") + (which.empty() ? "no obstacle" : which) + ") comes within " +
               detail::fmt(c.worst) + " mm of the scan outside the target" + (bur ? "" : " or of the design") + " (threshold " +
               detail::fmt(lim, 2) + " mm; " + (sampled ? "about " : "") + std::to_string(c.count) + " points closer)";
    v.checks.push_back(c);
  }
  // Between two poses a part may tunnel through a thin obstacle only if it moved further than its two
  // clearances: with the clearances above held that cannot happen at 0.05 mm steps, so this matters
  // (and is reported) only when both clearance checks pass.
  if (clear.checked && clear.gaps > 0 && v.find("bur clearance")->pass && v.find("handpiece clearance")->pass) {
    SafetyCheck c = named_check("clearance sampling");
    c.pass = false;
    c.count = clear.gaps;
    c.detail = std::to_string(clear.gaps) + " steps where a part may have passed an obstacle between two points";
    v.checks.push_back(c);
  }
  {
    SafetyCheck c = named_check("reachable");
    const auto& r = *in.reach;
    c.pass = r.ok();
    c.count = r.num_unreachable + r.num_joint_limit + r.num_wrist_singular + r.num_speed + r.num_acceleration + r.num_jumps;
    c.at = r.first_problem;
    c.detail = r.ok() ? "every pose reachable on the nominal set-up"
                      : "not reachable on the nominal set-up: first problem at point " + std::to_string(r.first_problem) + " (" +
                            std::to_string(r.num_unreachable) + " without IK, " + std::to_string(r.num_joint_limit) + " at joint limits, " +
                            std::to_string(r.num_wrist_singular) + " wrist-singular, " +
                            std::to_string(r.num_speed + r.num_acceleration) + " over speed/acceleration, " +
                            std::to_string(r.num_jumps) + " joint jumps)";
    v.checks.push_back(c);
  }
  if (!in.neighbour_intersection_mm3) v.not_checked.push_back("neighbour intersection");
  if (in.neighbour_intersection_mm3) {
    SafetyCheck c = named_check("neighbour intersection");
    c.worst = *in.neighbour_intersection_mm3;
    c.pass = !(c.worst > 0);
    c.count = c.pass ? 0 : 1;
    c.detail = "the simulated bur removes " + detail::fmt(c.worst, 4) + " mm3 of the neighbours";
    v.checks.push_back(c);
  }
  return v;
}

// ---------------------------------------------------------------------------------------------------
// The sweep.

/// One tooth to run. Meshes in the scan frame S, mm.
struct SweepCase {
  std::string name;                               ///< "36", "phantom molar, 2 roots"
  int fdi = 0;                                    ///< 0 when not an arch tooth
  ToothKind kind = ToothKind::molar;
  TriMesh<double> unprepared_S;                   ///< the tooth as it is: crown, or whole tooth with roots (the stock)
  std::vector<TriMesh<double>> neighbours_S;      ///< closed crowns next to it (mesial, distal): designer and simulation
  TriMesh<double> rest_S;                         ///< everything else in the scan (other teeth, neighbours, gingiva, cheek)
  std::optional<TriMesh<double>> design_S;        ///< a given design (a phantom's truth); else designed from `unprepared_S`
  std::optional<Vec3<double>> outward_S;          ///< given outward; else from the arch, else the neighbours' chord
  const DentalArch<double>* arch = nullptr;       ///< the arch the tooth belongs to (outward, occlusal normal)
};

struct SweepOptions {
  CrownDesignOptions<double> design = {};         ///< `tooth` and `neighbours_S` are set from the case
  PlanOptions<double> plan = {};                  ///< the CLI's defaults unless changed
  GateThresholds gate = {};
  bool simulate = true;
  /// Skip the costly stages (FCL clearances, simulation, deviation) once a cheaper check has refused
  /// the plan: the row then names the refusal but lacks those figures (the arch test runs so).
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
  std::string stage;            ///< where it stopped: "design", "outward", "plan", "gate", or "planned"
  bool accepted = false;        ///< a plan exists and passes every check of the verdict
  std::string reason;           ///< why refused (empty when accepted)
  bool program_today = false;   ///< the CLI today would write program.script (plan ok and reachable)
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
  // Verdict figures.
  double min_bur_clearance_mm = std::numeric_limits<double>::quiet_NaN();
  double min_handpiece_clearance_mm = std::numeric_limits<double>::quiet_NaN();
  std::size_t noncutting_under_design = 0;
  double noncutting_max_depth_mm = 0;
  std::size_t gouging_points = 0;
  double max_gouge_mm = 0;
  std::size_t shank_on_design = 0;
  bool reachable = false;
  InterimSafetyVerdict verdict;
  // Simulation.
  bool simulated = false;
  double neighbour_intersection_mm3 = std::numeric_limits<double>::quiet_NaN();
  double rmse_best_fit_mm = std::numeric_limits<double>::quiet_NaN(), p90_best_fit_mm = std::numeric_limits<double>::quiet_NaN();
  double rmse_in_situ_mm = std::numeric_limits<double>::quiet_NaN(), p90_in_situ_mm = std::numeric_limits<double>::quiet_NaN();
  double min_in_situ_mm = std::numeric_limits<double>::quiet_NaN();       ///< deepest over-reduction, all samples
  double min_in_situ_excl_mm = std::numeric_limits<double>::quiet_NaN();  ///< the same away from protection points
  double p01_in_situ_mm = std::numeric_limits<double>::quiet_NaN();       ///< 1st percentile of the signed in-situ deviation, all samples
  double over_reduced_fraction = std::numeric_limits<double>::quiet_NaN(); ///< samples more than 0.05 mm inside the design, in situ
  double wall_s = 0;            ///< whole row, wall clock (reported, never asserted)
  /// Wall clock per stage: design, plan, reachability, verdict figures (contact + FCL), simulation, deviation.
  double design_s = 0, plan_s = 0, reach_s = 0, contact_s = 0, fcl_s = 0, sim_s = 0, deviation_s = 0;
};

namespace detail {

inline Vec3<double> centroid(const TriMesh<double>& m) { return Vec3<double>(m.V.colwise().mean().transpose()); }

inline double angle_deg(const Vec3<double>& a, const Vec3<double>& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

/// The CLI's nominal set-up (apps/toothprep/plan_job.cpp, `nominal_X_BS`): the tooth 400 mm in front
/// of the UR3e base along −y and 100 mm up, tooth frame axes as the base's.
inline Isometry3<double> nominal_X_BS(const Isometry3<double>& X_ST) {
  Isometry3<double> X_BT = Isometry3<double>::Identity();
  X_BT.translation() << 0, -400, 100;
  return X_BT * X_ST.inverse();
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
    Vec3<double> design_axis;
    if (c.design_S) {
      design = *c.design_S;
      design_axis = Vec3<double>::Zero();
    } else {
      CrownDesignOptions<double> dop = opt.design;
      dop.tooth = c.kind;
      dop.neighbours_S = c.neighbours_S;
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
      if (!(diag <= opt.gate.max_design_extent_mm))
        return done("design", "the design spans " + detail::fmt(diag, 1) + " mm (bounding-box diagonal), more than a crown's " +
                                  detail::fmt(opt.gate.max_design_extent_mm, 0) + " mm");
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
    // 3. Analysis and plan (as `toothprep plan`).
    TriMesh<double> scan = c.rest_S.F.rows() > 0 ? concatenate(c.unprepared_S, c.rest_S) : c.unprepared_S;
    AnalysisInputs<double> ai;
    ai.tooth = c.kind;
    ai.outward_S = outward;
    ai.scan_S = &scan;
    ai.unprepared_S = &c.unprepared_S;
    PlanOptions<double> po = opt.plan;
    po.threads = opt.threads;
    auto pp = plan_preparation(design, ai, po);
    split(row.plan_s);
    if (!pp.plan.ok) return done("plan", "plan infeasible: " + pp.plan.reason);
    Toolpath<double>& tp = pp.plan.toolpath;
    row.points = tp.points.size();
    row.protection_points = tp.protection_points.size();
    row.planned_time_s = tp.total_time_s();
    row.max_penetration_mm = pp.plan.diagnostics.max_penetration_mm;
    if (design_axis.squaredNorm() > 0) row.tool_axis_to_design_axis_deg = detail::angle_deg(tp.axis_S(), design_axis);
    if (tp.points.size() > opt.gate.max_points)
      return done("plan", "the plan has " + std::to_string(tp.points.size()) + " points, more than " + std::to_string(opt.gate.max_points));
    pose::yaw_frame(tp);
    stage = "gate";

    // 4. Reachability on the nominal set-up.
    auto hp = pose::default_handpiece();
    hp.bur.tip = tp.cutter;
    const auto X_BH = pose::tool_poses_B(tp, detail::nominal_X_BS(tp.X_ST));
    const auto X_BF = pose::flange_poses<double>(X_BH, hp.X_HF);
    std::vector<double> times;
    for (const auto& p : tp.points) times.push_back(p.time_s);
    const auto reach = pose::check_reachability(pose::ur3e<double>(), std::span<const Isometry3<double>>(X_BF), std::span<const double>(times));
    row.reachable = reach.ok();
    row.program_today = reach.ok() && !reach.poses.empty();
    split(row.reach_s);

    // 5. The verdict's figures.
    const DesignContact contact = design_contact(tp, design, hp, opt.gate, opt.threads);
    split(row.contact_s);
    const bool refused_cheaply = !contact.flute_noncutting.points.empty() || !contact.flute_cutting.points.empty() ||
                                 !contact.shank.points.empty() || !reach.ok();
    PartClearances clear;
    if (opt.stop_at_first_refusal && refused_cheaply) clear.checked = false;
    else clear = part_clearances(tp, c.rest_S, design, hp, opt.gate);
    split(row.fcl_s);
    const auto cleared = [&] {
      if (!clear.checked) return false;
      for (std::size_t k = 0; k < clear.part.size(); ++k)
        if (clear.violations[k] > 0) return false;
      return true;
    };

    // 6. Simulation and deviation.
    std::optional<double> nb_mm3;
    if (opt.simulate && !(opt.stop_at_first_refusal && (refused_cheaply || !cleared()))) {
      simulation::SimulationOptions<double> so;
      so.resolution_mm = opt.simulation_resolution_mm;
      so.threads = opt.threads;
      const auto sim = simulation::simulate_preparation(tp, c.unprepared_S, c.neighbours_S, so);
      split(row.sim_s);
      row.simulated = true;
      row.neighbour_intersection_mm3 = c.neighbours_S.empty() ? 0.0 : sim.removal.neighbour_intersection_mm3;
      nb_mm3 = row.neighbour_intersection_mm3;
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
    }

    // 7. The verdict.
    GateInputs gi;
    gi.path = &tp;
    gi.design_S = &design;
    gi.obstacles_S = &c.rest_S;
    gi.handpiece = &hp;
    gi.reach = &reach;
    gi.neighbour_intersection_mm3 = nb_mm3;
    row.verdict = interim_plan_safety(gi, contact, clear, opt.gate);
    if (const auto* k = row.verdict.find("non-cutting moves under the design")) row.noncutting_under_design = k->count, row.noncutting_max_depth_mm = k->worst;
    if (const auto* k = row.verdict.find("cutting points gouging the design")) row.gouging_points = k->count, row.max_gouge_mm = k->worst;
    if (const auto* k = row.verdict.find("shank on the design")) row.shank_on_design = k->count;
    if (const auto* k = row.verdict.find("bur clearance")) row.min_bur_clearance_mm = k->worst;
    if (const auto* k = row.verdict.find("handpiece clearance")) row.min_handpiece_clearance_mm = k->worst;
    row.accepted = row.verdict.safe();
    return done(row.accepted ? "planned" : "gate", row.accepted ? "" : "refused by the safety verdict: " + row.verdict.reasons());
  } catch (const InputError& e) {
    return done(stage, std::string("bad input: ") + e.what());
  }
}

}  // namespace toothprep::sweep
