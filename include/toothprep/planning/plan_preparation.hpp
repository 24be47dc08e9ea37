#pragma once
/// \file
/// The whole coverage plan of a full-crown preparation (paper §IV-B..E): pre-finishing, the axial
/// layers with adjacent-teeth protection, the transition and occlusal stages for posterior teeth,
/// entry, links and exit, staged feeds and times. Two entry points:
/// - `plan_preparation(prepared_S, PlanInputs, PlanOptions)`: with the analysis already done (tooth
///   frame, finishing line, occluso-axial loop);
/// - `plan_preparation(prepared_S, AnalysisInputs, PlanOptions)`: runs the analysis first (tool
///   axis, finishing line, tooth frame, occluso-axial split) and returns its results with the plan.
///
/// Frames: the prepared mesh and every input loop are in the scan frame S; planning happens in the
/// tooth frame T (z = tool axis; the bur axis stays parallel to it throughout), and the toolpath
/// stores points in T with X_ST. Infeasible plans (the finishing line offset vanishes, the tooth axis
/// lies outside the footprint, a posterior tooth without an occluso-axial loop, …) come back with
/// `ok = false` and a reason; nothing is thrown for geometric outcomes.
///
/// Stage order: entry → pre-finishing (top-down) → link → axial (the first layer, then bottom-up
/// spiral turns, then the top layer) → transition → occlusal (outside-in) → exit. Every move is at
/// most `max_step_mm` long (interpolated points are inserted).
///
/// The bur is the flute and its shank (`PlanOptions::shank`): every push, drop and overlap query on
/// the design sees both, so where the shank reaches the design first the flute stays off it
/// (material left, never a gouge). The obstacles (`PlanInputs::obstacles_S`: neighbours, gingiva,
/// cheek) are kept at `obstacle_clearance_mm` from the whole bur at every point: a cutting point
/// that would come closer is pulled inward along its ray until the bur clears, cutting into the
/// design instead (a protection point with cause `neighbour`); every non-cutting move is proven
/// clear of the design and the obstacles or lifted over them (see `PathBuilder`). Points are
/// planned with the clearance plus half the step, so the straight moves between them keep it too.
///
/// Size: a design whose largest extent lies outside [`min_design_size_mm`, `max_design_size_mm`] is
/// refused before any work (with the unit it looks like), and a path estimated or growing beyond
/// `max_points` is refused before or during the stage that makes it so.
///
/// Cost and threads: one contact mesh (AABB tree) of the design, built once and shared by every
/// stage (on the calling thread, while a second thread builds the rays, the first layer, the
/// design's polar envelope, which proves most pre-finishing points and shank checks clear without a
/// query, and the obstacles' contact mesh and inner envelope, which prove most points clear of the
/// obstacles); then every stage runs its queries in parallel over `threads` threads, each writing
/// per-ray or per-point results, so the plan is identical for any thread count. The queries per
/// stage are counted in `PlanDiagnostics` (see docs/performance.md for the figures).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "toothprep/analysis/finishing_line.hpp"
#include "toothprep/analysis/occlusal_axial_split.hpp"
#include "toothprep/analysis/suggest_outward.hpp"
#include "toothprep/analysis/tool_axis.hpp"
#include "toothprep/analysis/tooth_frame.hpp"
#include "toothprep/contact/clearance.hpp"
#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutter_profile.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/contact/drop_cutter.hpp"
#include "toothprep/contact/overlap_depth.hpp"
#include "toothprep/contact/push_cutter.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tolerances.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/planning/detail/obstacle_field.hpp"
#include "toothprep/planning/detail/plan_bounds.hpp"
#include "toothprep/planning/detail/polar_envelope.hpp"
#include "toothprep/planning/feeds.hpp"
#include "toothprep/planning/linking.hpp"
#include "toothprep/planning/occlusal.hpp"
#include "toothprep/planning/prefinishing.hpp"
#include "toothprep/planning/radial_layers.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

/// The analysis results the planner needs, in the scan frame.
template <class S>
struct PlanInputs {
  ToothKind tooth = ToothKind::molar;
  Isometry3<S> X_ST = Isometry3<S>::Identity();  ///< tooth frame in the scan frame (z = tool axis)
  MatX3<S> finishing_line_S;                      ///< closed loop, scan frame
  MatX3<S> occlusal_axial_loop_S;                 ///< posterior teeth: closed loop, scan frame
  /// Top of the stock (the unprepared tooth) as a tooth-frame height; unset = the design's top.
  std::optional<S> stock_top_z_T;
  /// Everything the bur must not touch besides the design, scan frame: the neighbouring teeth, the
  /// gingiva, the cheek (the scan with the target tooth removed). Null or empty: none.
  const TriMesh<S>* obstacles_S = nullptr;
};

template <class S>
struct PlanOptions {
  CutterSpec cutter = {};                 ///< default: flat end, d = 1.0 mm, flutes 4 mm (SF-10)
  BurShank shank = {};                    ///< the shank above the flute (default: the default handpiece's FG shank, 1.6 mm × 5 mm)
  S obstacle_clearance_mm = S(0.05);      ///< the bur (flute and shank) keeps at least this from the obstacles
  S touch_tolerance_mm = S(1e-6);         ///< non-cutting moves may reach into the design by at most this
  RaySetOptions<S> rays = {};             ///< push directions (≥ 360, ≤ 0.05 mm apart on the finishing line)
  AxialLayerOptions<S> axial = {};        ///< layer count or max step (0.1 mm)
  OcclusalOptions<S> occlusal = {};       ///< step-over 0.1 mm, 3 transition layers
  PrefinishingOptions<S> prefinishing = {};
  bool prefinish = true;                  ///< plan the pre-finishing stage
  FeedOptions<S> feeds = {};
  S max_step_mm = S(0.05);                ///< largest distance between consecutive points
  S safe_clearance_mm = S(5);             ///< safe point this far above the stock's top
  S link_clearance_mm = S(0.5);           ///< lifted links cross this far above the stock (or higher over obstacles)
  bool drop_first_layer = true;           ///< first-layer heights by drop-cutter onto the shoulder
  /// Refuse a plan estimated (before the stages) or growing (during them) beyond this many points.
  /// The default is about four times the largest tooth plan at default density (a molar ≈ 0.2 M).
  long long max_points = 1000000;
  S min_design_size_mm = S(2);            ///< refuse a design whose largest extent is below this …
  S max_design_size_mm = S(30);           ///< … or above this (bounding box side in the scan frame)
  int threads = 2;                        ///< worker threads for the contact queries (the plan is the same for any count)
  Tolerances<S> tol = Tolerances<S>::for_scalar();
};

/// Counts and figures of a plan, for reports and tests. Times in milliseconds of wall clock.
template <class S>
struct PlanDiagnostics {
  int rays = 0, uniform_directions = 0, offset_pieces = 0;
  S max_fl_spacing_mm = 0;
  int axial_turns = 0;
  S axial_max_height_step_mm = 0;
  int prefinishing_layers = 0, prefinishing_runs = 0;
  int transition_layers = 0, occlusal_turns = 0;
  S occlusal_max_step_over_mm = 0;
  int protection_points = 0;
  S max_penetration_mm = 0;
  int protection_points_footprint = 0, protection_points_neighbour = 0;   ///< by cause
  S max_penetration_footprint_mm = 0, max_penetration_neighbour_mm = 0;
  int missed_push_contacts = 0, missed_drops = 0, clamped_occlusal_points = 0;
  S first_layer_max_raise_mm = 0;         ///< largest lift of the first layer by the drop onto the shoulder
  S design_size_mm = 0;                   ///< largest extent of the design (bounding box side, scan frame)
  int touched_chord_points = 0;           ///< interpolated cutting points that cut the design, moved out onto it
  long long estimated_points = 0;         ///< the path size estimated before the stages
  int obstacle_faces = 0;                 ///< obstacle triangles within the bur's reach (after cropping)
  int pulled_points = 0;                  ///< cutting points moved inward to keep the clearance (every stage)
  int straight_links = 0, lifted_links = 0;
  std::vector<std::string> warnings;
  double ms_setup = 0, ms_prefinishing = 0, ms_axial = 0, ms_occlusal = 0, ms_assembly = 0, ms_total = 0;
  double ms_contact_mesh = 0;             ///< part of ms_setup: building the contact mesh (AABB tree) of the design
  /// Contact queries per stage (setup = the first layer's drops; occlusal includes the transition;
  /// assembly = drops of interpolated transition and occlusal points).
  struct Queries {
    long long push = 0, drop = 0, overlap = 0;
    long long proved_clear = 0;           ///< points shown free of the design by the polar envelope (no query)
    long long shank_push = 0;             ///< pushes of the shank alone (where the envelope could not clear it)
    long long obstacle = 0;               ///< exact clearance tests against the obstacles
    long long obstacle_proved_clear = 0;  ///< placements shown clear of the obstacles by their envelope (no query)
    long long obstacle_push = 0;          ///< pushes of the grown bur against the obstacles (pulls inward)
  };
  Queries q_setup, q_prefinishing, q_axial, q_occlusal, q_assembly;
};

template <class S>
struct PlanResult {
  bool ok = false;
  std::string reason;                     ///< why the plan is infeasible (the CLI exits with 3)
  Toolpath<S> toolpath;
  PathSummary<S> summary;
  std::vector<FeedRun<S>> feed_profile;   ///< the feed over time (the paper's Fig. 7)
  PlanDiagnostics<S> diagnostics;
  // Intermediate results in the tooth frame (for checks and displays).
  RaySet<S> rays;
  AxialLayers<S> axial;
  MatX3<S> occlusal_axial_loop_T;
  S stock_top_z_T = 0;
  S design_top_z_T = 0;
};

namespace planning::detail {

inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

template <class S>
MatX3<S> to_frame(const MatX3<S>& P_S, const Isometry3<S>& X_TS) {
  MatX3<S> P(P_S.rows(), 3);
  for (Eigen::Index i = 0; i < P_S.rows(); ++i) P.row(i) = (X_TS * Vec3<S>(P_S.row(i).transpose())).transpose();
  return P;
}

/// The side work of the setup: rays and first layer, the design's envelope, the obstacles.
template <class S>
struct SideWork {
  RaySet<S> rays;
  PolarEnvelope<S> envelope;          ///< outer, windows {flute, shank}
  ObstacleField<S> obstacles;
};

/// The plan's size before any query: the axial turns and the pre-finishing lifts each about one
/// first-layer loop at the step (anterior pre-finishing: the proximal sectors once, the labial and
/// lingual ones once per pass), the transition turns, the occlusal guide (the loop's area over
/// step-over × spacing), plus the moves between stages.
template <class S>
long long estimate_points(const RaySet<S>& rs, ToothKind tooth, const std::vector<S>& z_top, const std::vector<S>& z_first, S stock_top,
                          const MatX3<S>& oa_loop_T, const PlanOptions<S>& opt) {
  const int N = int(rs.size());
  const double loop = std::max(double(N), loop_length(rs.first_layer_loop) / double(opt.max_step_mm));
  double span = 0, zmin = std::numeric_limits<double>::infinity();
  for (int j = 0; j < N; ++j) {
    span = std::max(span, double(z_top[std::size_t(j)] - z_first[std::size_t(j)]));
    zmin = std::min(zmin, double(rs.fl_at_ray(j, 2)));
  }
  const double K = opt.axial.layers > 0 ? opt.axial.layers : std::ceil(span / double(opt.axial.max_layer_step_mm));
  double n = (K + 2) * loop;
  if (opt.prefinish) {
    const double P = std::max(0.0, std::ceil((double(stock_top) - zmin) / double(opt.prefinishing.depth_per_layer_mm)) - 1);
    n += P * loop * (is_posterior(tooth) ? 1.0 : 0.5 * (1 + opt.prefinishing.anterior_passes));
  }
  if (is_posterior(tooth) && oa_loop_T.rows() >= 3) {
    n += double(std::max(0, opt.occlusal.transition_layers) + 1) * N;
    n += loop_area_xy(oa_loop_T) / (double(opt.occlusal.step_over_mm) * double(opt.occlusal.spacing_mm)) +
         loop_length(oa_loop_T) / double(opt.occlusal.spacing_mm);
  }
  return static_cast<long long>(std::min(9e18, std::ceil(n)));
}

template <class C, class S>
PlanResult<S> plan_with_cutter(const C& flute, const ContactMesh<S>& cm, const PlanInputs<S>& in, const PlanOptions<S>& opt,
                               SideWork<S>& side, S design_top, S r_max_xy, double ms_contact_mesh,
                               std::chrono::steady_clock::time_point t_start) {
  PlanResult<S> res;
  auto& dg = res.diagnostics;
  dg.ms_contact_mesh = ms_contact_mesh;
  const auto fail = [&](std::string why) {
    res.ok = false;
    res.reason = std::move(why);
    dg.ms_total = ms_since(t_start);
    return res;
  };
  const Isometry3<S> X_TS = in.X_ST.inverse();
  res.design_top_z_T = design_top;
  res.stock_top_z_T = in.stock_top_z_T ? std::max(*in.stock_top_z_T, design_top) : design_top;
  auto t0 = std::chrono::steady_clock::now();
  res.rays = std::move(side.rays);
  const RaySet<S>& rs = res.rays;
  dg.offset_pieces = rs.offset_pieces;
  if (!rs.ok) return fail(rs.reason);
  const int N = int(rs.size());
  dg.rays = N;
  dg.uniform_directions = rs.uniform_directions;
  dg.max_fl_spacing_mm = rs.max_fl_spacing_mm;
  if (rs.offset_pieces > 1)
    dg.warnings.push_back("the first layer split into " + std::to_string(rs.offset_pieces) + " pieces; the largest is kept");
  // The bur: the flute and its shank; the shank alone for the pushes the envelope cannot clear.
  const C bur = with_shank(flute, opt.shank);
  const ShankOnly<S> shank_only(bur);
  const bool has_shank = bur.has_shank();
  const S L_flute = flute.flute_length(), R_flute = flute.max_radius();
  const S R_shank = has_shank ? S(opt.shank.radius_mm) : S(0);
  const S r_out = r_max_xy + bur.max_radius() + S(1);
  const Tolerances<S> tol = opt.tol;
  const S ptol = opt.touch_tolerance_mm;
  const PolarEnvelope<S>& envelope = side.envelope;
  const ObstacleField<S>& obs = side.obstacles;
  const bool has_obstacles = !obs.empty();
  dg.obstacle_faces = int(obs.faces);
  // Planned with the clearance plus half the step: every point of a straight move between two
  // planned points lies within half the step of one of them, so the moves keep the clearance too.
  const S g = opt.obstacle_clearance_mm + opt.max_step_mm / 2;
  const BoundingCylinders<S> grown(bur, g);
  // The contact queries, counted (relaxed atomics: the counts are sums, the same for any thread count).
  std::atomic<long long> n_push{0}, n_drop{0}, n_overlap{0}, n_clear{0}, n_shank{0}, n_obs{0}, n_obs_clear{0}, n_obs_push{0};
  auto push = [&](const Vec2<S>& from, const Vec2<S>& to, S z) -> std::optional<S> {
    n_push.fetch_add(1, std::memory_order_relaxed);
    const auto c = push_cutter(flute, cm, from, to, z, tol);
    std::optional<S> lam;
    if (c) lam = c->lambda;
    if (!has_shank) return lam;
    // The shank: clear when the envelope shows no design within its radius over its heights at the
    // flute's stop (then none in the band it swept either: that lies further out on the ray).
    const Vec2<S> stop = lam ? Vec2<S>(from + *lam * (to - from)) : to;
    if (envelope.disc_clear(stop, z + L_flute, R_shank, 1)) return lam;
    // Otherwise the shank alone, only as far as the flute's stop (a contact after it does not
    // matter), and only from where it can first reach the design (the envelope's largest radius
    // near the stop plus the shank's: further out the shank holds none of it).
    n_shank.fetch_add(1, std::memory_order_relaxed);
    if (lam && !(*lam > S(0))) return lam;
    const S len = (stop - from).norm();
    if (!(len > S(0))) return lam;
    const Vec2<S> u = (stop - from) / len;   // along the push
    const double e = envelope.max_radius_near(stop, z + L_flute, R_shank, 1);
    S skip = 0;   // path length before the shank can meet the design
    if (std::isfinite(e)) {
      const Vec2<S> c0 = from - rs.centre;
      // From `from` the distance to the axis falls along the push; start where it reaches e + R.
      const S target = S(e) + R_shank + S(1e-6);
      const S b = c0.dot(u), cc = c0.squaredNorm() - target * target;
      const S disc = b * b - cc;
      if (cc > S(0) && disc >= S(0)) skip = std::clamp(-b - std::sqrt(disc), S(0), len);
      else if (cc > S(0)) skip = len;   // the path never comes that close
    }
    if (skip >= len) return lam;
    const Vec2<S> start = from + skip * u;
    const auto s = push_cutter(shank_only, cm, start, stop, z, tol);
    if (!s) return lam;
    const S at = (skip + s->lambda * (len - skip)) / (to - from).norm();   // as a parameter of from → to
    return lam ? std::min(*lam, at) : at;
  };
  auto overlap = [&](const Vec3<S>& cl) -> S {
    n_overlap.fetch_add(1, std::memory_order_relaxed);
    return cutter_overlap_depth(bur, cm, cl, tol);
  };
  auto drop = [&](const Vec2<S>& xy) -> std::optional<S> {
    n_drop.fetch_add(1, std::memory_order_relaxed);
    const auto c = drop_cutter(bur, cm, xy, tol);
    if (!c) return std::nullopt;
    return c->cl.z();
  };
  // The design certainly lies nowhere inside the bur at cl (no query).
  auto design_proved_clear = [&](const Vec3<S>& cl) {
    const Vec2<S> xy(cl.x(), cl.y());
    return envelope.disc_clear(xy, cl.z(), R_flute, 0) && (!has_shank || envelope.disc_clear(xy, cl.z() + L_flute, R_shank, 1));
  };
  // The bur at cl keeps the clearance from the obstacles (the envelope first, then the exact test).
  auto obstacle_clear = [&](const Vec3<S>& cl) -> bool {
    if (!has_obstacles) return true;
    const Vec2<S> xy(cl.x(), cl.y());
    if (obs.envelope.disc_clear(xy, cl.z() - g, R_flute + g, 0) &&
        (!has_shank || obs.envelope.disc_clear(xy, cl.z() + L_flute - g, R_shank + g, 1))) {
      n_obs_clear.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    n_obs.fetch_add(1, std::memory_order_relaxed);
    return cutter_clear(bur, obs.mesh, cl, g);
  };
  // The largest ρ' ≤ ρ on the ray from the centre along d (height z) at which the bur keeps the
  // clearance, reached from the centre without meeting an obstacle: the outward push of the grown
  // bur from the centre stops there. nullopt: not even the centre is clear.
  const Vec2<S> centre = rs.centre;
  auto limit = [&](const Vec2<S>& d, S rho, S z) -> std::optional<S> {
    if (!has_obstacles) return rho;
    auto at = [&](S r) { return Vec3<S>(centre.x() + r * d.x(), centre.y() + r * d.y(), z); };
    if (obstacle_clear(at(rho))) return rho;
    if (!obstacle_clear(at(S(0)))) return std::nullopt;
    n_obs_push.fetch_add(1, std::memory_order_relaxed);
    const Vec2<S> to(centre + rho * d);
    const auto c = push_cutter(grown, obs.mesh, centre, to, z - g, tol);
    S r = c ? std::max(S(0), c->lambda * rho - S(1e-6)) : rho;
    if (!obstacle_clear(at(r))) {   // the push and the test see the same cylinders; settle a rounding disagreement
      S lo = 0, hi = r;
      for (int i = 0; i < 48 && hi - lo > S(1e-9); ++i) {
        const S m = (lo + hi) / 2;
        (obstacle_clear(at(m)) ? lo : hi) = m;
      }
      r = lo;
    }
    return r;
  };
  // A dropped point moved so the bur keeps the clearance: pulled inward at its height, dropped
  // again, until clear (nullopt when that does not settle).
  auto settle = [&](const Vec3<S>& p) -> std::optional<Vec3<S>> {
    if (obstacle_clear(p)) return p;
    Vec3<S> x = p;
    for (int it = 0; it < 8; ++it) {
      const Vec2<S> v(x.x() - centre.x(), x.y() - centre.y());
      const S rho = v.norm();
      const Vec2<S> d = rho > S(0) ? Vec2<S>(v / rho) : Vec2<S>(1, 0);
      const auto lim = limit(d, rho, x.z());
      if (!lim) return std::nullopt;
      const Vec2<S> xy(centre + *lim * d);
      const auto z = drop(xy);
      x = Vec3<S>(xy.x(), xy.y(), z ? *z : x.z());
      if (obstacle_clear(x)) return x;
    }
    return std::nullopt;
  };
  typename PlanDiagnostics<S>::Queries q_before{};
  auto take_queries = [&](typename PlanDiagnostics<S>::Queries& q) {
    const typename PlanDiagnostics<S>::Queries now{n_push.load(), n_drop.load(), n_overlap.load(), n_clear.load(),
                                                   n_shank.load(), n_obs.load(), n_obs_clear.load(), n_obs_push.load()};
    q = {now.push - q_before.push, now.drop - q_before.drop, now.overlap - q_before.overlap, now.proved_clear - q_before.proved_clear,
         now.shank_push - q_before.shank_push, now.obstacle - q_before.obstacle,
         now.obstacle_proved_clear - q_before.obstacle_proved_clear, now.obstacle_push - q_before.obstacle_push};
    q_before = now;
  };
  // Top heights per ray.
  std::vector<S> z_top(std::size_t(N), design_top);
  const bool posterior = is_posterior(in.tooth);
  if (posterior) {
    if (in.occlusal_axial_loop_S.rows() < 3) return fail("a posterior tooth needs the occluso-axial loop");
    res.occlusal_axial_loop_T = to_frame(in.occlusal_axial_loop_S, X_TS);
    const Eigen::Vector2d c = rs.centre.template cast<double>();
    for (int j = 0; j < N; ++j) {
      const auto h = outermost_crossing(res.occlusal_axial_loop_T, c, rs.dir(static_cast<std::size_t>(j)).template cast<double>());
      if (!h) return fail("a push direction from the tooth axis misses the occluso-axial loop");
      z_top[std::size_t(j)] = S(h->z);
    }
  }
  for (int j = 0; j < N; ++j) z_top[std::size_t(j)] = std::max(z_top[std::size_t(j)], rs.fl_at_ray(j, 2));
  // The size of the path, before any query.
  std::vector<S> z_first(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) z_first[std::size_t(j)] = rs.fl_at_ray(j, 2);
  dg.estimated_points = estimate_points(rs, in.tooth, z_top, z_first, res.stock_top_z_T, res.occlusal_axial_loop_T, opt);
  if (opt.max_points > 0 && dg.estimated_points > opt.max_points)
    return fail("the plan would have about " + std::to_string(dg.estimated_points) + " points, more than max_points = " +
                std::to_string(opt.max_points) + " (is the design a whole tooth, or far taller than a crown?)");
  // First layer heights: dropped onto the shoulder (in parallel; the largest raise is taken after).
  if (opt.drop_first_layer) {
    run_parallel(N, opt.threads, [&](int j0, int j1) {
      for (int j = j0; j < j1; ++j) {
        const auto zd = drop(Vec2<S>(rs.first_layer(j, 0), rs.first_layer(j, 1)));
        if (zd) z_first[std::size_t(j)] = *zd;
      }
    });
    for (int j = 0; j < N; ++j)
      if (z_first[std::size_t(j)] != rs.fl_at_ray(j, 2))
        dg.first_layer_max_raise_mm = std::max(dg.first_layer_max_raise_mm, z_first[std::size_t(j)] - rs.fl_at_ray(j, 2));
  }
  take_queries(dg.q_setup);
  dg.ms_setup = ms_since(t_start);
  // Pre-finishing.
  t0 = std::chrono::steady_clock::now();
  PrefinishingPlan<S> pre;
  if (opt.prefinish) {
    PrefinishingOptions<S> po = opt.prefinishing;
    po.threads = opt.threads;
    auto clear = [&](const Vec3<S>& cl) {
      const bool c = design_proved_clear(cl);
      if (c) n_clear.fetch_add(1, std::memory_order_relaxed);
      return c;
    };
    pre = plan_prefinishing(in.tooth, rs, res.stock_top_z_T, r_out, push, overlap, clear, limit, po);
    if (pre.blocked) return fail(pre.reason);
    if (!pre.ok) dg.warnings.push_back(pre.reason);
    // A run starts and ends clear of the design (its links must): points at its ends that cut into
    // the design for protection are left to the axial stage.
    for (auto& run : pre.runs) {
      std::size_t a = 0, b = run.size();
      while (a < b && run[a].penetration_mm > 0) ++a;
      while (b > a && run[b - 1].penetration_mm > 0) --b;
      run = std::vector<PlannedPoint<S>>(run.begin() + std::ptrdiff_t(a), run.begin() + std::ptrdiff_t(b));
    }
    dg.prefinishing_layers = pre.layers;
    dg.prefinishing_runs = int(pre.runs.size());
    dg.pulled_points += pre.pulled_points;
  }
  take_queries(dg.q_prefinishing);
  dg.ms_prefinishing = ms_since(t0);
  // Axial layers.
  t0 = std::chrono::steady_clock::now();
  AxialLayerOptions<S> ao = opt.axial;
  ao.threads = opt.threads;
  ao.max_step_mm = opt.max_step_mm;
  ao.max_points = opt.max_points;
  res.axial = plan_axial_layers(rs, z_top, r_out, push, overlap, drop, limit, ao, &z_first);
  const AxialLayers<S>& ax = res.axial;
  if (!ax.ok) return fail(ax.reason);
  dg.axial_turns = ax.turns;
  dg.axial_max_height_step_mm = ax.max_height_step_mm;
  dg.missed_push_contacts = ax.missed_contacts;
  dg.pulled_points += ax.pulled_points;
  take_queries(dg.q_axial);
  dg.ms_axial = ms_since(t0);
  // Occlusal.
  t0 = std::chrono::steady_clock::now();
  OcclusalPlan<S> occ;
  if (posterior) {
    OcclusalOptions<S> oo = opt.occlusal;
    oo.threads = opt.threads;
    const MatX3<S> top = ax.points.block(Eigen::Index(ax.turns + 1) * N, 0, N, 3);
    occ = plan_occlusal(rs, top, res.occlusal_axial_loop_T, drop, settle, oo);
    if (!occ.ok) return fail(occ.reason);
    dg.transition_layers = std::max(0, oo.transition_layers);
    dg.occlusal_turns = occ.turns;
    dg.occlusal_max_step_over_mm = occ.max_step_over_mm;
    dg.missed_drops = occ.missed_drops;
    dg.clamped_occlusal_points = occ.clamped_points;
    dg.pulled_points += occ.settled_points;
  }
  take_queries(dg.q_occlusal);
  dg.ms_occlusal = ms_since(t0);
  // Assembly, every move checked by the guard.
  t0 = std::chrono::steady_clock::now();
  const S z_safe = res.stock_top_z_T + opt.safe_clearance_mm;
  const S z_clear = res.stock_top_z_T + opt.link_clearance_mm;
  PathGuard<S> guard;
  guard.move_clear = [&](const Vec3<S>& p) {
    if (!obstacle_clear(p)) return false;
    if (design_proved_clear(p)) return true;
    return overlap(p) <= ptol;
  };
  // A retract: straight up on its ray from the axis where that is clear, stepping inward along the
  // ray (at the height reached) where an obstacle leans over the way up.
  guard.climb = [&](const Vec3<S>& p, S z_to) -> std::optional<std::vector<Vec3<S>>> {
    std::vector<Vec3<S>> out;
    const Vec2<S> v(p.x() - centre.x(), p.y() - centre.y());
    S rho = v.norm();
    const Vec2<S> d = rho > S(0) ? Vec2<S>(v / rho) : Vec2<S>(1, 0);
    const S h = opt.max_step_mm * S(0.7);
    S z = p.z();
    auto emit = [&](S r, S zz) {
      const Vec3<S> y(centre.x() + r * d.x(), centre.y() + r * d.y(), zz);
      if (!guard.move_clear(y)) return false;
      out.push_back(y);
      return true;
    };
    while (z < z_to) {
      const S z1 = std::min(z_to, z + h);
      const auto lim = limit(d, rho, z1);
      if (!lim) return std::nullopt;
      if (*lim < rho) {
        const int n = std::max(1, int(std::ceil(double((rho - *lim) / h))));
        for (int k = 1; k <= n; ++k)
          if (!emit(rho - (rho - *lim) * S(k) / S(n), z)) return std::nullopt;
        rho = *lim;
      }
      if (!emit(rho, z1)) return std::nullopt;
      z = z1;
    }
    return out;
  };
  // A chord point that cuts the design: moved out along its ray to the nearest position where the
  // bur (flute and shank) only touches the design, found by bisection on the same overlap measure
  // that judges every cutter location. Bisection from the point outward, rather than a push from
  // outside, keeps a point that sits clear under an overhang of the wall where it is, and the point
  // it returns is clear by that measure (a push can stop at a part of the wall the point never meets).
  guard.touch = [&](const Vec3<S>& x) -> std::optional<Vec3<S>> {
    if (design_proved_clear(x)) return std::nullopt;
    if (overlap(x) <= ptol) return std::nullopt;
    const Vec2<S> v(x.x() - centre.x(), x.y() - centre.y());
    const S rho = v.norm();
    if (!(rho > S(0))) return std::nullopt;
    const Vec2<S> d = v / rho;
    const auto at = [&](S s) { return Vec3<S>(x.x() + s * d.x(), x.y() + s * d.y(), x.z()); };
    S lo = 0, hi = std::max(opt.max_step_mm, S(0.01));
    while (overlap(at(hi)) > ptol) {
      lo = hi;
      hi *= 2;
      if (rho + hi > r_out + S(1)) return std::nullopt;
    }
    while (hi - lo > S(1e-6)) {
      const S mid = (lo + hi) / 2;
      (overlap(at(mid)) > ptol ? lo : hi) = mid;
    }
    return at(hi);
  };
  guard.lift = [&](const Vec2<S>& xy) { return drop(xy); };
  guard.max_lift = R_flute;
  guard.depth = [&](const Vec3<S>& p) -> S {
    if (design_proved_clear(p)) return S(0);
    const S d = overlap(p);
    return d > ptol ? d : S(0);
  };
  if (has_obstacles) {
    guard.cut = [&](const Vec3<S>& x, bool dropped) -> std::optional<PlannedPoint<S>> {
      if (obstacle_clear(x)) return PlannedPoint<S>{x, -1, false, S(0)};
      if (dropped) {
        const auto s = settle(x);
        if (!s) return std::nullopt;
        return PlannedPoint<S>{*s, -1, true, S(0)};
      }
      const Vec2<S> v(x.x() - centre.x(), x.y() - centre.y());
      const S rho = v.norm();
      const Vec2<S> d = rho > S(0) ? Vec2<S>(v / rho) : Vec2<S>(1, 0);
      const auto lim = limit(d, rho, x.z());
      if (!lim) return std::nullopt;
      PlannedPoint<S> q{Vec3<S>(centre.x() + *lim * d.x(), centre.y() + *lim * d.y(), x.z()), -1, false, S(0)};
      const S pen = overlap(q.p);
      if (pen > ptol) {
        q.penetration_mm = pen;
        q.cause = ProtectionCause::neighbour;
      }
      return q;
    };
  }
  Toolpath<S>& tp = res.toolpath;
  tp.tooth = in.tooth;
  tp.cutter = opt.cutter;
  tp.X_ST = in.X_ST;
  tp.safe_point_T = Vec3<S>(rs.centre.x(), rs.centre.y(), z_safe);
  PathBuilder<S> b(opt.max_step_mm, &guard);
  b.move(tp.safe_point_T, Segment::entry);
  const bool have_pre = pre.ok && std::any_of(pre.runs.begin(), pre.runs.end(), [](const auto& r) { return !r.empty(); });
  Vec3<S> first = ax.at(0, 0);
  if (have_pre)
    for (const auto& run : pre.runs)
      if (!run.empty()) {
        first = run.front().p;
        break;
      }
  b.move(Vec3<S>(first.x(), first.y(), z_safe), Segment::entry);
  b.link(first, Segment::entry, rs.first_layer_loop, z_clear);
  if (have_pre)
    for (const auto& run : pre.runs) {
      if (run.empty()) continue;
      b.link(run.front().p, Segment::link, rs.first_layer_loop, z_clear);
      for (const auto& q : run) b.add(q, Segment::prefinishing);
    }
  b.link(ax.at(0, 0), Segment::link, rs.first_layer_loop, z_clear);
  const int blocks = ax.turns + 2;
  // The first layer rests on the shoulder: points inserted between two of its points are dropped
  // onto it too, unless one of them was pulled inward by the obstacles (into the wall).
  const std::function<std::optional<S>(const Vec2<S>&)> dropf = drop;
  bool prev_pulled = true;
  auto add_axial = [&](const Vec3<S>& p, int blk, bool contact, S pen, ProtectionCause cause, bool pulled) {
    const bool on_shoulder = blk == 0 && !pulled && !prev_pulled;
    b.add(p, Segment::axial, blk, contact, pen, on_shoulder ? &dropf : nullptr, cause);
    prev_pulled = blk == 0 && pulled;
  };
  for (int blk = 0; blk < blocks; ++blk)
    for (int j = 0; j < N; ++j) {
      const std::size_t row = std::size_t(blk) * std::size_t(N) + std::size_t(j);
      add_axial(ax.at(blk, j), blk, ax.contact[row] != 0, ax.penetration_mm[row], ProtectionCause(ax.cause[row]), ax.pulled[row] != 0);
      for (const auto& e : ax.extra[row]) add_axial(e.p, blk, e.contact, e.penetration_mm, e.cause, e.pulled);
    }
  {
    const std::size_t row = std::size_t(blocks - 1) * std::size_t(N);
    b.add(ax.at(blocks - 1, 0), Segment::axial, blocks - 1, ax.contact[row] != 0, ax.penetration_mm[row], nullptr,
          ProtectionCause(ax.cause[row]));
  }
  if (posterior) {
    for (const auto& q : occ.transition) b.add(q, Segment::transition, &dropf);
    for (const auto& q : occ.occlusal) b.add(q, Segment::occlusal, &dropf);
  }
  b.retract(z_safe, Segment::exit);
  b.move(tp.safe_point_T, Segment::exit);
  dg.straight_links = b.straight_links();
  dg.lifted_links = b.lifted_links();
  dg.pulled_points += b.guarded_points();
  dg.touched_chord_points = b.touched_points();
  const bool moves_ok = b.ok();
  const std::string move_failure = b.failure();
  b.finish(tp);
  assign_feeds(tp, opt.feeds);
  res.summary = summarize(tp);
  res.feed_profile = feed_profile(tp);
  dg.protection_points = int(tp.protection_points.size());
  for (const auto& p : tp.protection_points) {
    dg.max_penetration_mm = std::max(dg.max_penetration_mm, p.penetration_mm);
    if (p.cause == ProtectionCause::neighbour) {
      ++dg.protection_points_neighbour;
      dg.max_penetration_neighbour_mm = std::max(dg.max_penetration_neighbour_mm, p.penetration_mm);
    } else {
      ++dg.protection_points_footprint;
      dg.max_penetration_footprint_mm = std::max(dg.max_penetration_footprint_mm, p.penetration_mm);
    }
  }
  if (dg.missed_push_contacts > 0)
    dg.warnings.push_back(std::to_string(dg.missed_push_contacts) + " axial pushes found no design (kept on the layer beneath)");
  take_queries(dg.q_assembly);
  dg.ms_assembly = ms_since(t0);
  dg.ms_total = ms_since(t_start);
  if (!moves_ok) return fail(move_failure);
  if (opt.max_points > 0 && static_cast<long long>(tp.points.size()) > opt.max_points)
    return fail("the plan has " + std::to_string(tp.points.size()) + " points, more than max_points = " + std::to_string(opt.max_points));
  res.ok = true;
  return res;
}

}  // namespace planning::detail

/// Plans the preparation of `prepared_S` (the designed prepared tooth, open at its finishing line,
/// scan frame, mm) from finished analysis results. See the file comment for the stages. Throws
/// InputError for bad options (non-positive step or feeds, a bad cutter or shank, a negative
/// clearance); returns ok = false with a reason for infeasible geometry, a design far outside tooth
/// size, a path beyond `max_points`, and a move that cannot be kept clear of the design and the
/// obstacles (the toolpath is then returned as far as it was built, for study).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
PlanResult<S> plan_preparation(const M& prepared_S, const PlanInputs<S>& in, const PlanOptions<S>& opt = {}) {
  const auto t_start = std::chrono::steady_clock::now();
  if (!(opt.max_step_mm > 0)) throw InputError("plan_preparation: max_step_mm must be positive");
  if (!(opt.cutter.radius_mm > 0) || !(opt.cutter.flute_length_mm > 0)) throw InputError("plan_preparation: bad cutter dimensions");
  if (!(opt.shank.radius_mm >= 0) || !(opt.shank.length_mm >= 0)) throw InputError("plan_preparation: the shank needs a radius and a length >= 0");
  if (!(opt.obstacle_clearance_mm >= 0)) throw InputError("plan_preparation: obstacle_clearance_mm must be >= 0");
  for (Segment s : kAllSegments)
    if (!(opt.feeds.feed(s) > 0)) throw InputError("plan_preparation: the feed for '" + std::string(to_string(s)) + "' must be positive");
  if (num_faces(prepared_S) == 0) throw InputError("plan_preparation: the prepared mesh has no faces");
  PlanResult<S> early;
  early.diagnostics.design_size_mm = S(planning::detail::largest_extent(prepared_S));
  if (const auto why = planning::detail::size_problem(double(early.diagnostics.design_size_mm), double(opt.min_design_size_mm),
                                                      double(opt.max_design_size_mm))) {
    early.reason = *why;
    return early;
  }
  if (in.finishing_line_S.rows() < 3) {
    early.reason = "the finishing line has fewer than 3 points";
    return early;
  }
  const Isometry3<S> X_TS = in.X_ST.inverse();
  // The contact mesh (the one expensive part of the setup, shared by every stage) is built on this
  // thread while a second one builds the rays and the first layer, which need only the finishing
  // line, the polar envelope of the design, and the obstacles' contact mesh and envelope. (This way
  // round: the mesh's large allocations stay in the calling thread's heap, which a repeated caller
  // has already paged in.)
  using Side = planning::detail::SideWork<S>;
  const S L_flute = S(opt.cutter.flute_length_mm), L_shank = S(opt.shank.length_mm);
  const S g = opt.obstacle_clearance_mm + opt.max_step_mm / 2;
  const auto make_side = [&] {
    Side w;
    w.rays = make_ray_set(planning::detail::to_frame(in.finishing_line_S, X_TS), S(opt.cutter.radius_mm), opt.rays);
    w.envelope = planning::detail::PolarEnvelope<S>(prepared_S, X_TS, opt.rays.centre, {L_flute, std::max(L_shank, S(1e-3))});
    if (in.obstacles_S && in.obstacles_S->F.rows() > 0) {
      // Within reach: every cutter location lies inside the finishing line, no lower than its lowest point.
      S rxy = 0, zlo = std::numeric_limits<S>::infinity();
      for (Eigen::Index i = 0; i < in.finishing_line_S.rows(); ++i) {
        const Vec3<S> p = X_TS * Vec3<S>(in.finishing_line_S.row(i).transpose());
        rxy = std::max(rxy, (p.template head<2>() - opt.rays.centre).norm());
        zlo = std::min(zlo, p.z());
      }
      const S reach = rxy + std::max(S(opt.shank.radius_mm), S(cutter_max_radius<double>(opt.cutter))) + g + S(1);
      w.obstacles = planning::detail::make_obstacle_field(*in.obstacles_S, X_TS, opt.rays.centre, reach, zlo - g - S(1),
                                                          {L_flute + 2 * g, std::max(L_shank, S(1e-3)) + 2 * g});
    }
    return w;
  };
  std::future<Side> side;
  if (opt.threads > 1) {
    try {
      side = std::async(std::launch::async, make_side);
    } catch (const std::system_error&) {   // no thread to be had: do the side work here, after the mesh
    }
  }
  const auto t_cm = std::chrono::steady_clock::now();
  const ContactMesh<S> cm(prepared_S, X_TS);   // if this throws, the future's destructor waits for the side work
  const double ms_cm = planning::detail::ms_since(t_cm);
  Side side_work = side.valid() ? side.get() : make_side();
  S top = -std::numeric_limits<S>::infinity(), rxy = 0;
  for (const auto& f : cm.faces())
    for (const Vec3<S>* v : {&f.a, &f.b, &f.c}) {
      top = std::max(top, v->z());
      rxy = std::max(rxy, v->template head<2>().norm());
    }
  auto res = visit_cutter<S>(opt.cutter, [&](const auto& cutter) {
    return planning::detail::plan_with_cutter(cutter, cm, in, opt, side_work, top, rxy, ms_cm, t_start);
  });
  res.diagnostics.design_size_mm = early.diagnostics.design_size_mm;
  return res;
}

/// What the analysis needs besides the prepared mesh.
template <class S>
struct AnalysisInputs {
  ToothKind tooth = ToothKind::molar;
  std::optional<Vec3<S>> outward_S;        ///< out of the mouth (the GUI's pick); else suggested from `scan_S`
  const TriMesh<S>* scan_S = nullptr;      ///< the intraoral scan (for the outward suggestion)
  const TriMesh<S>* unprepared_S = nullptr;   ///< the original tooth: the stock's top for pre-finishing
  const TriMesh<S>* obstacles_S = nullptr;    ///< what the bur must not touch besides the design (see PlanInputs::obstacles_S)
  std::optional<Vec3<S>> tool_axis_S;      ///< skip the tool-axis optimisation and use this axis
  ToolAxisOptions<S> tool_axis = {};
  OcclusalAxialOptions<S> occlusal_axial = {};
};

/// The analysis results that fed a plan.
template <class S>
struct AnalysisResults {
  ToolAxisResult<S> tool_axis;             ///< axis only (other fields default) when the axis was given
  FinishingLine<S> finishing_line;
  ToothFrame<S> tooth_frame;
  std::optional<OcclusalAxialSplit<S>> occlusal_axial;   ///< posterior teeth
};

template <class S>
struct PreparationPlan {
  AnalysisResults<S> analysis;
  PlanInputs<S> inputs;
  PlanResult<S> plan;
};

/// Runs the analysis (tool axis, finishing line, tooth frame, occluso-axial split) on `prepared_S`
/// and fills the plan's inputs from it, without planning (`plan` holds only an early refusal: a
/// design far outside tooth size is refused before the analysis, `plan.reason` set). Callers that
/// derive the obstacles from the analysis (the scan without the target tooth above its finishing
/// line) set `inputs.obstacles_S` and then call `plan_analysed`. Throws InputError for inputs the
/// analysis rejects (a closed mesh, no outward direction given and none suggested).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
PreparationPlan<S> analyse_preparation(const M& prepared_S, const AnalysisInputs<S>& ai, const PlanOptions<S>& opt = {}) {
  PreparationPlan<S> out;
  auto& an = out.analysis;
  out.plan.diagnostics.design_size_mm = S(planning::detail::largest_extent(prepared_S));
  if (const auto why = planning::detail::size_problem(double(out.plan.diagnostics.design_size_mm), double(opt.min_design_size_mm),
                                                      double(opt.max_design_size_mm))) {
    out.plan.reason = *why;
    return out;
  }
  const Topology topo = build_topology(prepared_S);
  Vec3<S> axis;
  if (ai.tool_axis_S) {
    axis = ai.tool_axis_S->normalized();
    an.tool_axis.axis = axis;
  } else {
    const auto g = face_geometry(prepared_S);
    an.tool_axis = tool_axis(prepared_S, g, ai.tool_axis);
    axis = an.tool_axis.axis;
  }
  an.finishing_line = finishing_line(prepared_S, topo, axis);
  if (ai.outward_S) {
    an.tooth_frame = tooth_frame(prepared_S, an.finishing_line, axis, ai.tooth, *ai.outward_S);
  } else {
    if (!ai.scan_S) throw InputError("plan_preparation: give the outward direction or the scan to suggest it from");
    const auto sug = suggest_outward(prepared_S, *ai.scan_S, axis);
    an.tooth_frame = tooth_frame(prepared_S, an.finishing_line, axis, ai.tooth, sug);
  }
  PlanInputs<S>& in = out.inputs;
  in.tooth = ai.tooth;
  in.X_ST = an.tooth_frame.X_ST;
  in.obstacles_S = ai.obstacles_S;
  in.finishing_line_S = an.finishing_line.points;
  if (is_posterior(ai.tooth)) {
    an.occlusal_axial = occlusal_axial_split(prepared_S, an.finishing_line, in.X_ST, ai.occlusal_axial);
    if (an.occlusal_axial->found) in.occlusal_axial_loop_S = an.occlusal_axial->loop_S;
  }
  if (ai.unprepared_S) {
    const Isometry3<S> X_TS = in.X_ST.inverse();
    S zt = -std::numeric_limits<S>::infinity();
    for (Eigen::Index i = 0; i < ai.unprepared_S->V.rows(); ++i)
      zt = std::max(zt, (X_TS * Vec3<S>(ai.unprepared_S->V.row(i).transpose())).z());
    in.stock_top_z_T = zt;
  }
  return out;
}

/// Plans an analysed preparation (from `analyse_preparation`) on its inputs; an early refusal
/// stays as it is.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
void plan_analysed(const M& prepared_S, PreparationPlan<S>& pp, const PlanOptions<S>& opt = {}) {
  if (!pp.plan.reason.empty()) return;
  pp.plan = plan_preparation(prepared_S, pp.inputs, opt);
  const auto& an = pp.analysis;
  if (is_posterior(pp.inputs.tooth) && !(an.occlusal_axial && an.occlusal_axial->found) && !pp.plan.ok)
    pp.plan.reason = "the occluso-axial separation found no loop: " + pp.plan.reason;
}

/// Runs the analysis (tool axis, finishing line, tooth frame, occluso-axial split) on `prepared_S`
/// and plans on its results (`analyse_preparation` then `plan_analysed`). Throws InputError for
/// inputs the analysis rejects (a closed mesh, no outward direction given and none suggested);
/// infeasible plans come back with ok = false (a design far outside tooth size before the analysis
/// runs).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
PreparationPlan<S> plan_preparation(const M& prepared_S, const AnalysisInputs<S>& ai, const PlanOptions<S>& opt = {}) {
  PreparationPlan<S> out = analyse_preparation(prepared_S, ai, opt);
  plan_analysed(prepared_S, out, opt);
  return out;
}

}  // namespace toothprep
