#pragma once
/// \file
/// `plan_safety`: the safety verdict of a planned toolpath — one structured result, the same for the
/// C++ library, the Python module, the CLI (`toothprep plan` writes no robot program unless every check
/// passes) and the report. It is computed from the plan's output only (the design, the toolpath, the
/// obstacles, the handpiece and the reachability report), never from the planner's own bookkeeping
/// beyond the protection depths it records, so it catches an unsafe plan whatever the planner believed.
///
/// The collision model (docs/safety.md): the target tooth's stock above the design may be cut by the
/// flute only; the design (the stump that must stay) may be touched by the flute where the plan cuts
/// along it and nowhere deeper than the recorded protection depth; everything else — the obstacles of
/// safety/obstacles.hpp (neighbours, gingiva, cheek, the target tooth below its finishing line) — may
/// not be touched by anything, and each solid keeps a clearance from it.
///
/// Checks, in order (ids in `check_id`):
/// 1. `plan_size`: at most `max_points` points (a larger plan is refused at once; the checks below are
///    then not run).
/// 2. `reachable`: the arm reaches every pose within its limits (the given ReachabilityReport; its
///    first problem pose and causes are reported).
/// 3. `non_cutting_moves`: at entry, link and exit points the bur is out of the design: the overlap
///    depth (contact/overlap_depth.hpp) of the flute and of the shank with the design, and the depth of
///    the tip under the design along the bur axis (the tip inside the stump, where no face is near
///    the flute), are at most `design_tolerance_mm`.
/// 4. `cutting_depth`: at every cutting point (pre-finishing, axial, transition, occlusal) the flute's
///    overlap with the design (or the tip's depth under it) is at most the recorded protection depth
///    there + `design_tolerance_mm`. Points the planner interpolated between two cutter locations
///    (not contacts, no record) are allowed the larger recorded depth of the nearest cutter locations
///    of the same stage before and after them.
/// 5. `shank_design`: the shank (a cylinder of the shank radius over the exposed length above the
///    flute) overlaps the design by at most `design_tolerance_mm` at every point.
/// 6. `bur_clearance`: the flute and the shank keep `bur_clearance_mm` from the obstacles (FCL,
///    safety/path_clearance.hpp) at every pose; where the bur overlaps an obstacle the overlap depth is
///    measured with the contact kernels.
/// 7. `handpiece_clearance`: the head, neck, body and extras keep `handpiece_clearance_mm` from the
///    obstacles and from the design.
/// Straight moves between consecutive points longer than `sample_spacing_mm` are sampled in between
/// for checks 3–5; for 6–7 a step between two poses across which a solid could have passed through a
/// thin obstacle unseen (PathClearance::gaps) is resampled, and one that stays ambiguous fails.
/// Flagged clearance runs are confirmed by exact distances (the grown-solid test can flag poses up to
/// √2·c away near flat rims); a run that cannot be confirmed within `max_confirm_queries` counts as a
/// failure. A check whose input is missing (no obstacles, no reachability report) is `not_checked`,
/// which blocks like a failure: a plan is safe only when every check passed.
///
/// Frames and units: the design in the scan frame S; the toolpath in its tooth frame T (X_ST) with
/// yaw-framed points (pose/yaw_frame.hpp); positions in reports are in S; mm throughout.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutter_profile.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/contact/drop_cutter.hpp"
#include "toothprep/contact/overlap_depth.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/planning/toolpath.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/pose/reachability.hpp"
#include "toothprep/pose/yaw_frame.hpp"
#include "toothprep/safety/collision_world.hpp"
#include "toothprep/safety/obstacles.hpp"
#include "toothprep/safety/path_clearance.hpp"

namespace toothprep::safety {

/// Stable ids of the checks (also the keys in plan.json and the Python result).
namespace check_id {
inline constexpr std::string_view plan_size = "plan_size";
inline constexpr std::string_view reachable = "reachable";
inline constexpr std::string_view non_cutting_moves = "non_cutting_moves";
inline constexpr std::string_view cutting_depth = "cutting_depth";
inline constexpr std::string_view shank_design = "shank_design";
inline constexpr std::string_view bur_clearance = "bur_clearance";
inline constexpr std::string_view handpiece_clearance = "handpiece_clearance";
}  // namespace check_id

struct PlanSafetyOptions {
  double bur_clearance_mm = 0.05;        ///< flute and shank to the obstacles (CLI --bur-clearance)
  double handpiece_clearance_mm = 0.5;   ///< head, neck, body, extras to the obstacles and the design (--handpiece-clearance)
  double design_tolerance_mm = 0.05;     ///< overlap with the design read as touching (--design-tolerance)
  std::size_t max_points = 1'000'000;    ///< plan size limit (--max-points)
  double sample_spacing_mm = 0.1;        ///< design checks sample longer straight moves at this spacing
  int max_gap_subdivisions = 256;        ///< resampling of one ambiguous step (tunnelling)
  std::size_t max_confirm_queries = 20000;   ///< exact FCL distances spent confirming flagged runs
  std::size_t max_locations = 5;         ///< runs listed per check (the worst first)
  int threads = 2;                       ///< std::threads for the design and clearance checks
  double abs_resolution_mm = 0.5;        ///< FCL distance sampling (PathCheckOptions)
  double rel_resolution = 0.25;
};

enum class CheckStatus { passed, failed, not_checked };

inline std::string_view to_string(CheckStatus s) {
  switch (s) {
    case CheckStatus::passed: return "passed";
    case CheckStatus::failed: return "failed";
    case CheckStatus::not_checked: return "not checked";
  }
  return "unknown";
}

/// Where a check fails: a run of consecutive points and its worst point.
struct SafetyLocation {
  std::size_t first = 0, last = 0;     ///< point indices (Toolpath::points), inclusive
  std::size_t at = 0;                  ///< the worst point of the run
  double value = 0;                    ///< the check's measure at `at` (mm; a distance or a depth)
  Vec3<double> p_tip_S = Vec3<double>::Zero();   ///< bur tip centre at `at`, scan frame
  bool has_contact_point = false;
  Vec3<double> p_contact_S = Vec3<double>::Zero();   ///< nearest point of what is touched, when known
  std::string part;                    ///< flute, shank, tip, head, neck, body or an extra's name
  std::string segment;                 ///< stage of point `at`
  std::string touches;                 ///< what it comes close to: "the design", "the neighbouring teeth", …
  bool collision = false;              ///< the part overlaps it (distance 0)
  double depth_mm = 0;                 ///< with collision, for the flute and shank: overlap depth (0 if unknown)
};

/// One check of the verdict.
struct SafetyCheck {
  std::string id;                      ///< one of `check_id`
  std::string title;                   ///< what is checked, in words
  CheckStatus status = CheckStatus::not_checked;
  double value = 0;                    ///< the worst measured value (see `unit`)
  double threshold = 0;
  std::string unit = "mm";
  bool upper_limit = true;             ///< true: passes when value ≤ threshold; false: when value ≥ threshold
  std::size_t num_points = 0;          ///< points in violation
  std::vector<SafetyLocation> where;   ///< the worst runs first (at most max_locations)
  std::size_t num_runs = 0;            ///< runs in violation (where may list fewer)
  std::string message;                 ///< one sentence: what passed, or what failed, where and by how much
  bool passed() const { return status == CheckStatus::passed; }
};

/// The verdict: safe only when every check passed.
struct PlanSafety {
  std::vector<SafetyCheck> checks;
  /// Per path point: the smallest distance of any bur or handpiece solid to the obstacles (a certified
  /// lower bound, exact where sampled; mm). Empty when the clearance was not checked.
  std::vector<double> clearance_mm;
  bool safe() const {
    if (checks.empty()) return false;
    for (const auto& c : checks)
      if (!c.passed()) return false;
    return true;
  }
  const SafetyCheck* find(std::string_view id) const {
    for (const auto& c : checks)
      if (c.id == id) return &c;
    return nullptr;
  }
  /// The checks that block the plan (failed or not checked), in order.
  std::vector<const SafetyCheck*> blocking() const {
    std::vector<const SafetyCheck*> out;
    for (const auto& c : checks)
      if (!c.passed()) out.push_back(&c);
    return out;
  }
};

namespace detail {

template <class... A>
std::string fmt(const char* f, A... a) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a...);
  return buf;
}

inline std::string where_text(const SafetyLocation& w) {
  std::string s = w.first == w.last ? fmt("at point %zu", w.at) : fmt("at points %zu-%zu (worst %zu)", w.first, w.last, w.at);
  s += " (" + w.segment + "), tip at (" + fmt("%.2f, %.2f, %.2f", w.p_tip_S.x(), w.p_tip_S.y(), w.p_tip_S.z()) + ") mm";
  return s;
}

/// Splits `bad` into runs of consecutive points; each run's worst point maximises (upper) or
/// minimises (!upper) `value`.
inline std::vector<SafetyLocation> runs_of(const std::vector<char>& bad, const std::vector<double>& value, bool upper) {
  std::vector<SafetyLocation> out;
  for (std::size_t i = 0; i < bad.size();) {
    if (!bad[i]) { ++i; continue; }
    SafetyLocation r;
    r.first = i;
    r.at = i;
    r.value = value[i];
    std::size_t j = i;
    for (; j < bad.size() && bad[j]; ++j)
      if (upper ? value[j] > r.value : value[j] < r.value) r.value = value[j], r.at = j;
    r.last = j - 1;
    out.push_back(r);
    i = j;
  }
  return out;
}

/// Sorts locations worst first (ties: earlier first) and keeps `keep`.
inline void keep_worst(std::vector<SafetyLocation>& v, bool upper, std::size_t keep) {
  std::stable_sort(v.begin(), v.end(), [&](const SafetyLocation& a, const SafetyLocation& b) {
    return upper ? a.value > b.value : a.value < b.value;
  });
  if (v.size() > keep) v.resize(keep);
}

template <class F>
void parallel_ranges(std::size_t n, int threads, F&& f) {
  const std::size_t nt = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)),
                                                                        std::max<std::size_t>(1, n / 256)));
  if (nt == 1) {
    f(std::size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < nt; ++t) pool.emplace_back([&, t] { f(n * t / nt, n * (t + 1) / nt); });
  for (auto& th : pool) th.join();
}

inline bool is_cutting(Segment s) {
  return s == Segment::prefinishing || s == Segment::axial || s == Segment::transition || s == Segment::occlusal;
}

/// Radial depth of the mesh inside a cylinder of radius r over heights (h0 + tol, h1] above `base` (tool
/// frame, axis +z): max over mesh points q in the slab of r − ρ(q), ρ the horizontal distance from the
/// axis; 0 when nothing is inside. The same measure as `cutter_overlap_depth` for a flat-end cylinder
/// placed at height h0 (material from h > tol.length_mm on), computed exactly per face by clipping it to
/// the slab and measuring the distance from the axis to the clipped polygon's projection (no search).
inline double cylinder_overlap_depth(double r, double h0, double h1, const ContactMesh<double>& cm, const Vec3<double>& base,
                                     const Tolerances<double>& tol) {
  const double lo = base.z() + h0 + tol.length_mm, hi = base.z() + h1;
  if (!(lo <= hi)) return 0;
  const Eigen::AlignedBox<double, 3> box(Vec3<double>(base.x() - r, base.y() - r, lo), Vec3<double>(base.x() + r, base.y() + r, hi));
  double best = 0;
  const Vec2<double> o = base.head<2>();
  cm.tree().visit_box(box, [&](int f) {
    const auto& fc = cm.faces()[static_cast<std::size_t>(cm.position_of(f))];
    // Clip the triangle to lo <= z <= hi (Sutherland-Hodgman, two planes): at most 5 vertices.
    std::array<Vec3<double>, 8> a{fc.a, fc.b, fc.c}, b{};
    int na = 3, nb = 0;
    for (int side = 0; side < 2; ++side) {
      nb = 0;
      for (int i = 0; i < na; ++i) {
        const Vec3<double>& P = a[static_cast<std::size_t>(i)];
        const Vec3<double>& Q = a[static_cast<std::size_t>((i + 1) % na)];
        const double dp = side == 0 ? P.z() - lo : hi - P.z(), dq = side == 0 ? Q.z() - lo : hi - Q.z();
        if (dp >= 0) b[static_cast<std::size_t>(nb++)] = P;
        if ((dp >= 0) != (dq >= 0)) b[static_cast<std::size_t>(nb++)] = P + (dp / (dp - dq)) * (Q - P);
      }
      a = b;
      na = nb;
      if (na == 0) return;
    }
    // Distance from the axis to the clipped polygon, projected on xy (0 inside it).
    double d = std::numeric_limits<double>::infinity();
    bool pos = false, neg = false;
    for (int i = 0; i < na; ++i) {
      const Vec2<double> P = a[static_cast<std::size_t>(i)].head<2>(), Q = a[static_cast<std::size_t>((i + 1) % na)].head<2>();
      const Vec2<double> e = Q - P, w = o - P;
      const double cr = e.x() * w.y() - e.y() * w.x();
      pos = pos || cr > 0;
      neg = neg || cr < 0;
      const double ee = e.squaredNorm();
      const double t = ee > 0 ? std::clamp(w.dot(e) / ee, 0.0, 1.0) : 0.0;
      d = std::min(d, (P + t * e - o).norm());
    }
    if ((pos || neg) && !(pos && neg)) d = 0;   // inside the (convex) polygon's projection, or on its boundary
    // (a polygon degenerate to a segment or a point has no inside: its edge distance stands)
    best = std::max(best, r - d);
  });
  return best;
}

/// Per point: how deep the design reaches into the flute, the shank, and how far the tip lies under
/// the design along the axis (max over the samples of the move that ends at the point).
struct DesignDepths {
  std::vector<double> flute, shank, under;
};

template <class C>
DesignDepths design_depths(const C& cutter, const ContactMesh<double>& cm, const Toolpath<double>& path,
                           double shank_radius, double shank_length, const PlanSafetyOptions& opt) {
  const std::size_t n = path.points.size();
  DesignDepths d;
  d.flute.assign(n, 0.0);
  d.shank.assign(n, 0.0);
  d.under.assign(n, 0.0);
  const double L = cutter.flute_length();
  const Tolerances<double> tol = Tolerances<double>::for_scalar();
  const bool shank = shank_radius > 0 && shank_length > 0;
  // A flat-end flute is a cylinder: its overlap has the exact closed form (the general kernel searches).
  const bool cylindrical = std::is_same_v<C, FlatEndCutter<double>>;
  const FlatEndCutter<double> needle(1e-3, 1e-3);   // the bur axis: the surface directly above or below the tip
  const double spacing = std::max(opt.sample_spacing_mm, 1e-3);
  parallel_ranges(n, opt.threads, [&](std::size_t a, std::size_t b) {
    for (std::size_t i = a; i < b; ++i) {
      const Vec3<double> q = path.points[i].p_T;
      const Vec3<double> p = i > 0 ? path.points[i - 1].p_T : q;
      const double len = (q - p).norm();
      const int k = len > spacing ? static_cast<int>(std::ceil(len / spacing)) : 1;
      for (int s = 1; s <= k; ++s) {
        const Vec3<double> x = p + (double(s) / double(k)) * (q - p);
        const double fd = cylindrical ? cylinder_overlap_depth(cutter.max_radius(), 0, L, cm, x, tol) : double(cutter_overlap_depth(cutter, cm, x, tol));
        d.flute[i] = std::max(d.flute[i], fd);
        if (shank) d.shank[i] = std::max(d.shank[i], cylinder_overlap_depth(shank_radius, L, L + shank_length, cm, x, tol));
        const auto up = drop_cutter(needle, cm, Vec2<double>(x.x(), x.y()), tol);
        if (up && up->cl.z() > x.z()) d.under[i] = std::max(d.under[i], up->cl.z() - x.z());
      }
    }
  });
  return d;
}

/// One part's flagged runs against one world, confirmed by exact distances, plus resampled gaps.
struct PartFinding {
  std::size_t part = 0;
  std::size_t first = 0, last = 0, at = 0;
  double distance_mm = 0;
  bool collision = false;
  bool confirmed = true;       ///< false: flagged but not refined within the query budget (counts as failing)
  bool tunnelling = false;     ///< an ambiguous step that resampling could not settle
  int face = -1;
  bool has_point = false;
  Vec3<double> p_obstacle_S = Vec3<double>::Zero();
};

inline Isometry3<double> interpolate_pose(const Isometry3<double>& A, const Isometry3<double>& B, double u) {
  const Eigen::Quaterniond qa(Mat3<double>(A.linear())), qb(Mat3<double>(B.linear()));
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = qa.slerp(u, qb).toRotationMatrix();
  X.translation() = (1 - u) * A.translation() + u * B.translation();
  return X;
}

inline std::vector<PartFinding> clearance_findings(const CollisionWorld& w, std::span<const Isometry3<double>> X,
                                                   const std::vector<std::size_t>& parts, double clearance,
                                                   const PlanSafetyOptions& opt, std::size_t& budget,
                                                   std::size_t& points_in_violation, double& min_distance,
                                                   std::vector<double>* profile = nullptr) {
  std::vector<PartFinding> out;
  if (parts.empty() || X.empty()) return out;
  PathCheckOptions copt;
  copt.clearance_mm = clearance;
  copt.abs_resolution_mm = opt.abs_resolution_mm;
  copt.rel_resolution = opt.rel_resolution;
  copt.threads = opt.threads;
  copt.check_part.assign(w.num_parts(), 0);
  for (std::size_t p : parts) copt.check_part[p] = 1;
  const PathClearance r = check_path(w, X, copt);
  // The smallest exact distance sampled (the per-pose flags are certified everywhere; the sampled
  // distances are true distances, low only by the tessellation error).
  for (std::size_t i = 0; i < X.size(); ++i)
    for (std::size_t p : parts) {
      const auto& e = r.at(i, p);
      if (e.exact || e.collision) min_distance = std::min(min_distance, e.distance_mm);
    }
  if (profile) {
    if (profile->size() != X.size()) profile->assign(X.size(), std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < X.size(); ++i) (*profile)[i] = std::min((*profile)[i], r.profile_mm[i]);
  }
  std::vector<std::vector<char>> in_run(w.num_parts());
  for (const auto& v : r.violations) {
    PartFinding f;
    f.part = v.part;
    f.first = v.first;
    f.last = v.last;
    f.at = v.at;
    f.distance_mm = v.min_distance_mm;
    f.collision = v.collision;
    if (v.collision) {
      for (std::size_t i = v.first; i <= v.last; ++i)
        if (r.at(i, v.part).collision) { f.at = i; break; }
      f.distance_mm = 0;
    } else {
      // Confirm: an exact distance below the clearance somewhere in the run.
      bool found = false;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = v.first; i <= v.last; ++i) {
        const auto& e = r.at(i, v.part);
        if (e.exact && e.distance_mm < clearance && e.distance_mm < best) {
          best = e.distance_mm, f.at = i, found = true;
          f.face = e.face, f.has_point = true, f.p_obstacle_S = e.p_scan_S;
        }
      }
      if (!found) {
        std::vector<std::size_t> order;
        for (std::size_t i = v.first; i <= v.last; ++i) order.push_back(i);
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
          return r.at(a, v.part).distance_mm < r.at(b, v.part).distance_mm;
        });
        bool exhausted = false;
        for (std::size_t i : order) {
          if (budget == 0) { exhausted = true; break; }
          --budget;
          const auto c = w.part_clearance(v.part, X[i]);
          if (c.collision || c.distance_mm < clearance) {
            found = true;
            f.at = i;
            f.distance_mm = c.distance_mm;
            f.collision = c.collision;
            f.face = c.face, f.has_point = !c.collision, f.p_obstacle_S = c.p_scan_S;
            break;
          }
        }
        if (!found && !exhausted) continue;   // every pose refined to ≥ the clearance: a false flag
        if (!found) { f.confirmed = false; f.distance_mm = v.min_distance_mm; }
      } else {
        f.distance_mm = best;
      }
    }
    if (in_run[f.part].empty()) in_run[f.part].assign(X.size(), 0);
    for (std::size_t i = f.first; i <= f.last; ++i) in_run[f.part][i] = 1;
    points_in_violation += f.last - f.first + 1;
    out.push_back(f);
  }
  // Tunnelling: resample the steps the check could not vouch for (outside the runs already failing).
  for (const auto& [i, p] : r.gaps) {
    if (i == 0 || (!in_run[p].empty() && (in_run[p][i] || in_run[p][i - 1]))) continue;
    const double delta = w.motion_bound(p, X[i - 1], X[i]);
    const double s = std::max(0.5 * clearance, 0.01);
    const int k = std::clamp(static_cast<int>(std::ceil(delta / s)), 2, std::max(2, opt.max_gap_subdivisions));
    std::vector<Isometry3<double>> sub;
    for (int j = 0; j <= k; ++j) sub.push_back(interpolate_pose(X[i - 1], X[i], double(j) / double(k)));
    PathCheckOptions so = copt;
    so.threads = 1;
    so.check_part.assign(w.num_parts(), 0);
    so.check_part[p] = 1;
    const PathClearance rs = check_path(w, sub, so);
    PartFinding f;
    f.part = p;
    f.first = i - 1;
    f.last = i;
    f.at = i;
    if (!rs.violations.empty()) {
      f.distance_mm = rs.violations.front().min_distance_mm;
      f.collision = rs.violations.front().collision;
    } else if (!rs.gaps.empty()) {
      f.tunnelling = true;
      f.distance_mm = std::min(r.at(i - 1, p).distance_mm, r.at(i, p).distance_mm);
    } else {
      continue;   // resampled: clear
    }
    if (in_run[p].empty()) in_run[p].assign(X.size(), 0);
    in_run[p][i - 1] = in_run[p][i] = 1;
    points_in_violation += 2;
    out.push_back(f);
  }
  return out;
}

}  // namespace detail

/// Computes the verdict (see the file comment). `design_S`: the designed prepared tooth (scan frame);
/// `path`: the yaw-framed toolpath; `obstacles`: what may not be touched (safety/obstacles.hpp; null or
/// empty: the clearance checks are not checked); `handpiece`: the bur and handpiece solids (its flute
/// is replaced by the path's cutter, its head kept where the model puts it); `reach`: the arm's
/// reachability report for the path (null: not checked). Throws InputError for bad options, an empty
/// design or a reachability report of another length than the path.
template <TriangleMesh M>
PlanSafety plan_safety(const M& design_S, const Toolpath<double>& path, const ObstacleMesh* obstacles,
                       const pose::HandpieceModel& handpiece, const pose::ReachabilityReport<double>* reach,
                       const PlanSafetyOptions& opt = {}) {
  using detail::fmt;
  for (const auto& [v, name] : {std::pair{opt.bur_clearance_mm, "bur_clearance_mm"}, std::pair{opt.handpiece_clearance_mm, "handpiece_clearance_mm"},
                                std::pair{opt.design_tolerance_mm, "design_tolerance_mm"}})
    if (!(v >= 0) || !std::isfinite(v)) throw InputError(std::string("plan_safety: ") + name + " must be a finite number >= 0");
  if (!(opt.sample_spacing_mm > 0)) throw InputError("plan_safety: sample_spacing_mm must be positive");
  if (num_faces(design_S) == 0) throw InputError("plan_safety: the design has no faces");
  const std::size_t n = path.points.size();
  if (reach && reach->poses.size() != n)
    throw InputError("plan_safety: the reachability report has " + std::to_string(reach->poses.size()) + " poses for " +
                     std::to_string(n) + " path points");
  PlanSafety out;
  auto add = [&](std::string_view id, std::string title, double threshold, bool upper, std::string unit = "mm") -> SafetyCheck& {
    SafetyCheck c;
    c.id = std::string(id);
    c.title = std::move(title);
    c.threshold = threshold;
    c.upper_limit = upper;
    c.unit = std::move(unit);
    out.checks.push_back(std::move(c));
    return out.checks.back();
  };
  auto locate = [&](SafetyLocation& w) {
    w.p_tip_S = path.p_S(w.at);
    w.segment = std::string(to_string(path.points[w.at].segment));
  };
  const bool size_ok = n > 0 && n <= opt.max_points;
  {
    auto& c = add(check_id::plan_size, "the plan has at most the allowed number of points", double(opt.max_points), true, "points");
    c.value = double(n);
    c.status = size_ok ? CheckStatus::passed : CheckStatus::failed;
    c.message = n == 0 ? "the path has no points"
                       : size_ok ? fmt("%zu points (limit %zu)", n, opt.max_points)
                                 : fmt("the plan has %zu points, more than the limit of %zu: refused before any further check", n, opt.max_points);
  }
  auto skip_rest = [&](std::string_view id, std::string title, double threshold, bool upper, std::string unit = "mm") {
    auto& c = add(id, std::move(title), threshold, upper, std::move(unit));
    c.status = CheckStatus::not_checked;
    c.message = n == 0 ? "not checked: the path has no points" : "not checked: the plan exceeds the size limit";
  };
  const std::string t_reach = "the robot reaches every pose within its joint, speed and wrist limits";
  const std::string t_noncut = "non-cutting moves (entry, link, exit) stay out of the design";
  const std::string t_cut = "cutting moves go no deeper into the design than their recorded protection depth";
  const std::string t_shank = "the shank does not touch the design";
  const std::string t_bur = "the bur (flute and shank) keeps its clearance from the neighbours, gingiva, cheek and the tooth below the margin";
  const std::string t_hp = "the handpiece (head, neck, body) keeps its clearance from the scan and the design";
  if (!size_ok) {
    skip_rest(check_id::reachable, t_reach, 0, true, "poses");
    skip_rest(check_id::non_cutting_moves, t_noncut, opt.design_tolerance_mm, true);
    skip_rest(check_id::cutting_depth, t_cut, opt.design_tolerance_mm, true);
    skip_rest(check_id::shank_design, t_shank, opt.design_tolerance_mm, true);
    skip_rest(check_id::bur_clearance, t_bur, opt.bur_clearance_mm, false);
    skip_rest(check_id::handpiece_clearance, t_hp, opt.handpiece_clearance_mm, false);
    return out;
  }

  // 2. Reachability.
  {
    auto& c = add(check_id::reachable, t_reach, 0, true, "poses");
    if (!reach) {
      c.status = CheckStatus::not_checked;
      c.message = "not checked: no robot reachability was computed";
    } else {
      std::vector<char> bad(n, 0);
      std::vector<double> one(n, 1.0);
      std::size_t k = 0;
      for (std::size_t i = 0; i < n; ++i) k += (bad[i] = reach->poses[i].ok() ? 0 : 1);
      c.value = double(k);
      c.num_points = k;
      if (reach->ok()) {
        c.status = CheckStatus::passed;
        c.message = fmt("every pose reachable (largest joint speed %.0f %% of the limit, min |sin q5| %.3f)",
                        100 * reach->max_speed_ratio, reach->min_wrist_sin);
      } else {
        c.status = CheckStatus::failed;
        auto runs = detail::runs_of(bad, one, true);
        c.num_runs = runs.size();
        if (runs.size() > opt.max_locations) runs.resize(opt.max_locations);
        for (auto& w : runs) {
          w.at = w.first;
          locate(w);
          w.part = "arm";
        }
        c.where = runs;
        std::string why;
        const std::pair<const char*, std::size_t> causes[] = {
            {"no IK solution", reach->num_unreachable}, {"joint limit", reach->num_joint_limit},
            {"wrist singular", reach->num_wrist_singular}, {"joint speed", reach->num_speed},
            {"joint acceleration", reach->num_acceleration}, {"joint jump", reach->num_jumps}};
        for (const auto& [name, m] : causes)
          if (m > 0) why += (why.empty() ? "" : ", ") + std::string(name) + fmt(" at %zu poses", m);
        c.message = fmt("%zu poses are not reachable, the first at point %zu (", k, reach->first_problem) + why + ")";
      }
    }
  }

  // 3-5. The design: overlap kernels in the tooth frame.
  const pose::HandpieceModel hp = [&] {
    pose::HandpieceModel m = handpiece;
    const double exposed = m.exposed_bur_length_mm();
    m.bur.tip = path.cutter;
    m.bur.shank_exposed_length_mm = std::max(0.0, exposed - path.cutter.flute_length_mm);
    return m;
  }();
  const double shank_r = 0.5 * hp.bur.shank_diameter_mm, shank_len = hp.bur.shank_exposed_length_mm;
  const Isometry3<double> X_TS = path.X_ST.inverse(Eigen::Isometry);
  const ContactMesh<double> cm(design_S, X_TS);
  const detail::DesignDepths dd = visit_cutter<double>(path.cutter, [&](const auto& cutter) {
    return detail::design_depths(cutter, cm, path, shank_r, shank_len, opt);
  });
  // Protection allowance per point: its record; interpolated points inherit their stage neighbours'.
  std::vector<double> rec(n, 0.0), allowed(n, 0.0);
  std::vector<char> has_rec(n, 0);
  for (const auto& pp : path.protection_points)
    if (pp.index < n) rec[pp.index] = std::max(rec[pp.index], pp.penetration_mm), has_rec[pp.index] = 1;
  {
    auto anchor = [&](std::size_t i) { return path.points[i].contact || has_rec[i]; };
    std::vector<double> before(n, 0.0), after(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      if (anchor(i)) before[i] = rec[i];
      else before[i] = i > 0 && path.points[i - 1].segment == path.points[i].segment ? before[i - 1] : 0.0;
    }
    for (std::size_t i = n; i-- > 0;) {
      if (anchor(i)) after[i] = rec[i];
      else after[i] = i + 1 < n && path.points[i + 1].segment == path.points[i].segment ? after[i + 1] : 0.0;
    }
    for (std::size_t i = 0; i < n; ++i) allowed[i] = anchor(i) ? rec[i] : std::max(before[i], after[i]);
  }
  auto design_check = [&](std::string_view id, const std::string& title, auto&& applies, auto&& measure, auto&& part_at,
                          const char* what) {
    auto& c = add(id, title, opt.design_tolerance_mm, true);
    std::vector<char> bad(n, 0);
    std::vector<double> val(n, 0.0);
    std::size_t considered = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!applies(i)) continue;
      ++considered;
      val[i] = measure(i);
      c.value = std::max(c.value, val[i]);
      if (val[i] > opt.design_tolerance_mm) bad[i] = 1, ++c.num_points;
    }
    auto runs = detail::runs_of(bad, val, true);
    c.num_runs = runs.size();
    detail::keep_worst(runs, true, opt.max_locations);
    for (auto& w : runs) {
      locate(w);
      w.part = part_at(w.at);
      w.touches = "the design";
      w.collision = true;
      w.depth_mm = w.value;
    }
    c.where = runs;
    if (c.num_points == 0) {
      c.status = CheckStatus::passed;
      c.message = fmt("%zu points checked, deepest %.4f mm (tolerance %.3f mm)", considered, c.value, opt.design_tolerance_mm);
    } else {
      c.status = CheckStatus::failed;
      const auto& w = c.where.front();
      c.message = fmt("%zu points in %zu runs ", c.num_points, c.num_runs) + what + fmt(" by up to %.3f mm (tolerance %.3f mm); worst: the %s ",
                                                                                        c.value, opt.design_tolerance_mm, w.part.c_str()) +
                  detail::where_text(w);
    }
  };
  const auto cutting = [&](std::size_t i) { return detail::is_cutting(path.points[i].segment); };
  design_check(
      check_id::non_cutting_moves, t_noncut, [&](std::size_t i) { return !cutting(i); },
      [&](std::size_t i) { return std::max({dd.flute[i], dd.shank[i], dd.under[i]}); },
      [&](std::size_t i) {
        const double m = std::max({dd.flute[i], dd.shank[i], dd.under[i]});
        return std::string(m == dd.under[i] && dd.under[i] > dd.flute[i] ? "tip (under the design)" : m == dd.flute[i] ? "flute" : "shank");
      },
      "of entry, link or exit moves pass into the design");
  {
    // The cutting check measures the excess over the allowance, reported as the depth beyond it.
    auto& c = add(check_id::cutting_depth, t_cut, opt.design_tolerance_mm, true);
    std::vector<char> bad(n, 0);
    std::vector<double> val(n, 0.0);
    std::size_t considered = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!cutting(i)) continue;
      ++considered;
      val[i] = std::max(dd.flute[i], dd.under[i]) - allowed[i];
      c.value = std::max(c.value, val[i]);
      if (val[i] > opt.design_tolerance_mm) bad[i] = 1, ++c.num_points;
    }
    auto runs = detail::runs_of(bad, val, true);
    c.num_runs = runs.size();
    detail::keep_worst(runs, true, opt.max_locations);
    for (auto& w : runs) {
      locate(w);
      w.part = dd.under[w.at] > dd.flute[w.at] ? "tip (under the design)" : "flute";
      w.touches = "the design";
      w.collision = true;
      w.depth_mm = std::max(dd.flute[w.at], dd.under[w.at]);
    }
    c.where = runs;
    if (c.num_points == 0) {
      c.status = CheckStatus::passed;
      c.message = fmt("%zu cutting points checked, at most %.4f mm beyond the recorded protection depth (tolerance %.3f mm)", considered,
                      std::max(0.0, c.value), opt.design_tolerance_mm);
    } else {
      c.status = CheckStatus::failed;
      const auto& w = c.where.front();
      c.message = fmt("%zu cutting points in %zu runs cut deeper into the design than recorded, by up to %.3f mm (tolerance %.3f mm); worst: the %s "
                      "%.3f mm deep where %.3f mm is recorded, ",
                      c.num_points, c.num_runs, c.value, opt.design_tolerance_mm, w.part.c_str(), w.depth_mm, allowed[w.at]) +
                  detail::where_text(w);
    }
  }
  design_check(
      check_id::shank_design, t_shank, [](std::size_t) { return true; }, [&](std::size_t i) { return dd.shank[i]; },
      [](std::size_t) { return std::string("shank"); }, "have the shank in the design");

  // 6-7. Clearance to the obstacles (and the handpiece to the design).
  add(check_id::bur_clearance, t_bur, opt.bur_clearance_mm, false);
  add(check_id::handpiece_clearance, t_hp, opt.handpiece_clearance_mm, false);
  const std::size_t i_bur = out.checks.size() - 2, i_hp = out.checks.size() - 1;
  const auto X_SH = pose::tool_poses_S(path);
  std::size_t budget = opt.max_confirm_queries;
  const TriMesh<double> design_mesh = to_trimesh<double>(design_S);
  const CollisionWorld design_world(design_mesh, hp);
  std::vector<std::size_t> bur_parts, hp_parts;
  for (std::size_t p = 0; p < design_world.num_parts(); ++p)
    (design_world.solid(p).name == "flute" || design_world.solid(p).name == "shank" ? bur_parts : hp_parts).push_back(p);
  const bool have_obstacles = obstacles && obstacles->mesh.F.rows() > 0;
  std::optional<CollisionWorld> world;
  if (have_obstacles) world.emplace(obstacles->mesh, hp);
  // Overlap depth of the bur parts in the obstacles, where they collide (the contact kernels).
  std::optional<ContactMesh<double>> obstacle_cm;
  auto bur_depth = [&](std::size_t part, std::size_t first, std::size_t last) {
    if (!obstacle_cm) obstacle_cm.emplace(obstacles->mesh, X_TS);
    const Tolerances<double> tol = Tolerances<double>::for_scalar();
    double best = 0;
    std::size_t at = first;
    const std::string& name = design_world.solid(part).name;
    for (std::size_t i = first; i <= last; ++i) {
      const Vec3<double> x = path.points[i].p_T;
      double d = 0;
      if (name == "flute") {
        d = visit_cutter<double>(path.cutter, [&](const auto& cutter) { return double(cutter_overlap_depth(cutter, *obstacle_cm, x, tol)); });
      } else if (shank_r > 0 && shank_len > 0) {
        d = detail::cylinder_overlap_depth(shank_r, path.cutter.flute_length_mm, path.cutter.flute_length_mm + shank_len, *obstacle_cm, x, tol);
      }
      if (d > best) best = d, at = i;
    }
    return std::pair{best, at};
  };
  auto finish_clearance = [&](SafetyCheck& c, std::vector<SafetyLocation> locs, std::size_t points, const char* parts_text,
                              bool checked, const std::string& not_checked_why, double min_seen) {
    if (!checked) {
      c.status = CheckStatus::not_checked;
      c.message = "not checked: " + not_checked_why;
      return;
    }
    c.num_points = points;
    c.num_runs = locs.size();
    c.value = min_seen;   // the smallest exact distance sampled
    for (const auto& w : locs) c.value = std::min(c.value, w.value);
    detail::keep_worst(locs, false, opt.max_locations);
    c.where = std::move(locs);
    if (c.where.empty()) {
      c.status = CheckStatus::passed;
      c.message = std::isfinite(c.value) ? fmt("the %s keep at least %.3f mm everywhere (closest sampled %.3f mm)", parts_text, c.threshold, c.value)
                                         : fmt("the %s keep at least %.3f mm everywhere (never within the broad phase's margin)", parts_text, c.threshold);
      return;
    }
    c.status = CheckStatus::failed;
    const auto& w = c.where.front();
    const double axis_inside = w.part == "shank" ? shank_r : cutter_max_radius<double>(path.cutter);
    const bool deep = w.collision && w.depth_mm >= axis_inside - 1e-9;
    std::string how = !w.collision      ? fmt("comes within %.3f mm of", w.value)
                      : w.depth_mm <= 0 ? std::string("touches")
                      : deep            ? fmt("cuts at least %.3f mm into", w.depth_mm)
                                        : fmt("cuts %.3f mm into", w.depth_mm);
    c.message = fmt("%zu runs (%zu points) closer than %.3f mm; worst: the %s ", c.num_runs, c.num_points, c.threshold, w.part.c_str()) + how +
                " " + w.touches + (deep ? " (its axis inside)" : "") + " " + detail::where_text(w);
  };
  auto to_locations = [&](const CollisionWorld& w, const std::vector<detail::PartFinding>& fs, bool is_design,
                          std::vector<SafetyLocation>& locs) {
    for (const auto& f : fs) {
      SafetyLocation l;
      l.first = f.first;
      l.last = f.last;
      l.at = f.at;
      l.value = f.distance_mm;
      l.collision = f.collision;
      l.part = w.solid(f.part).name;
      locate(l);
      int face = f.face;
      if (f.collision || !f.has_point) {
        const auto c = w.part_distance(f.part, X_SH[f.at]);
        face = c.face;
        l.p_contact_S = c.p_scan_S;
        l.has_contact_point = true;
      } else {
        l.p_contact_S = f.p_obstacle_S;
        l.has_contact_point = true;
      }
      l.touches = is_design ? std::string("the design") : std::string(to_string(obstacles->source_of(face)));
      if (f.collision && !is_design && (l.part == "flute" || l.part == "shank")) {
        const auto [d, at] = bur_depth(f.part, f.first, f.last);
        l.depth_mm = d;
        if (d > 0) {
          l.at = at;
          locate(l);
        }
      }
      if (f.tunnelling) l.touches += " (possible pass through between two points: the step is too long to vouch for)";
      if (!f.confirmed) l.touches += " (flagged by the grown-solid test, not refined)";
      locs.push_back(l);
    }
  };
  {
    std::vector<SafetyLocation> locs;
    std::size_t points = 0;
    double seen = std::numeric_limits<double>::infinity();
    if (have_obstacles) {
      const auto fs = detail::clearance_findings(*world, X_SH, bur_parts, opt.bur_clearance_mm, opt, budget, points, seen, &out.clearance_mm);
      to_locations(*world, fs, false, locs);
    }
    finish_clearance(out.checks[i_bur], std::move(locs), points, "flute and shank", have_obstacles,
                     "no scan or neighbours were given, so nothing outside the target tooth is known", seen);
  }
  {
    std::vector<SafetyLocation> locs;
    std::size_t points = 0;
    double seen = std::numeric_limits<double>::infinity();
    if (have_obstacles) {
      const auto fs = detail::clearance_findings(*world, X_SH, hp_parts, opt.handpiece_clearance_mm, opt, budget, points, seen, &out.clearance_mm);
      to_locations(*world, fs, false, locs);
    }
    const auto fd = detail::clearance_findings(design_world, X_SH, hp_parts, opt.handpiece_clearance_mm, opt, budget, points, seen);
    to_locations(design_world, fd, true, locs);
    finish_clearance(out.checks[i_hp], std::move(locs), points, "head, neck and body", have_obstacles,
                     "no scan or neighbours were given, so nothing outside the target tooth is known", seen);
  }
  return out;
}

/// The nominal set-up an unregistered plan is checked on (the CLI without --registration, the Python
/// module without X_BS): the tooth frame 400 mm in front of the UR3e base along −y and 100 mm up, axes
/// parallel to the base's, so the outward direction points at the robot. For the simulator, never a patient.
inline Isometry3<double> nominal_X_BS(const Isometry3<double>& X_ST) {
  Isometry3<double> X_BT = Isometry3<double>::Identity();
  X_BT.translation() << 0, -400, 100;
  return X_BT * X_ST.inverse(Eigen::Isometry);
}

/// One line per check: "passed/FAILED/NOT CHECKED  title: message".
inline std::string describe(const PlanSafety& s) {
  std::string o;
  for (const auto& c : s.checks) {
    o += c.passed() ? "  passed       " : c.status == CheckStatus::failed ? "  FAILED       " : "  NOT CHECKED  ";
    o += c.id + ": " + c.message + "\n";
  }
  return o;
}

}  // namespace toothprep::safety
