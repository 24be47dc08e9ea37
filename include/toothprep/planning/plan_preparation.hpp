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
/// Cost and threads: one contact mesh (AABB tree) of the design, built once and shared by every
/// stage (on the calling thread, while a second thread builds the rays, the first layer and the
/// design's polar envelope, which proves most pre-finishing points clear without a query); then
/// every stage runs its push- and drop-cutter queries in parallel over `threads` threads, each
/// writing per-ray or per-point results, so the plan is identical for any thread count. The queries
/// per stage are counted in `PlanDiagnostics` (see docs/performance.md for the figures).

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
#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/contact/drop_cutter.hpp"
#include "toothprep/contact/overlap_depth.hpp"
#include "toothprep/contact/push_cutter.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tolerances.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/topology.hpp"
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
};

template <class S>
struct PlanOptions {
  CutterSpec cutter = {};                 ///< default: flat end, d = 1.0 mm, flutes 4 mm (SF-10)
  RaySetOptions<S> rays = {};             ///< push directions (≥ 360, ≤ 0.05 mm apart on the finishing line)
  AxialLayerOptions<S> axial = {};        ///< layer count or max step (0.1 mm)
  OcclusalOptions<S> occlusal = {};       ///< step-over 0.1 mm, 3 transition layers
  PrefinishingOptions<S> prefinishing = {};
  bool prefinish = true;                  ///< plan the pre-finishing stage
  FeedOptions<S> feeds = {};
  S max_step_mm = S(0.05);                ///< largest distance between consecutive points
  S safe_clearance_mm = S(5);             ///< safe point this far above the stock's top
  S link_clearance_mm = S(0.5);           ///< links leaving the footprint pass this far above the stock
  bool drop_first_layer = true;           ///< first-layer heights by drop-cutter onto the shoulder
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
  int missed_push_contacts = 0, missed_drops = 0, clamped_occlusal_points = 0;
  S first_layer_max_raise_mm = 0;         ///< largest lift of the first layer by the drop onto the shoulder
  std::vector<std::string> warnings;
  double ms_setup = 0, ms_prefinishing = 0, ms_axial = 0, ms_occlusal = 0, ms_assembly = 0, ms_total = 0;
  double ms_contact_mesh = 0;             ///< part of ms_setup: building the contact mesh (AABB tree) of the design
  /// Contact queries per stage (setup = the first layer's drops; occlusal includes the transition;
  /// assembly = drops of interpolated transition and occlusal points).
  struct Queries {
    long long push = 0, drop = 0, overlap = 0;
    long long proved_clear = 0;           ///< points shown free of the design by the polar envelope (no query)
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

template <class C, class S>
PlanResult<S> plan_with_cutter(const C& cutter, const ContactMesh<S>& cm, const PlanInputs<S>& in, const PlanOptions<S>& opt,
                               RaySet<S> rays, const planning::detail::PolarEnvelope<S>& envelope, S design_top,
                               S r_max_xy, double ms_contact_mesh,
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
  res.rays = std::move(rays);
  const RaySet<S>& rs = res.rays;
  dg.offset_pieces = rs.offset_pieces;
  if (!rs.ok) return fail(rs.reason);
  const int N = int(rs.size());
  dg.rays = N;
  dg.uniform_directions = rs.uniform_directions;
  dg.max_fl_spacing_mm = rs.max_fl_spacing_mm;
  if (rs.offset_pieces > 1)
    dg.warnings.push_back("the first layer split into " + std::to_string(rs.offset_pieces) + " pieces; the largest is kept");
  const S r_out = r_max_xy + S(cutter.max_radius()) + S(1);
  const Tolerances<S> tol = opt.tol;
  // The contact queries, counted (relaxed atomics: the counts are sums, the same for any thread count).
  std::atomic<long long> n_push{0}, n_drop{0}, n_overlap{0}, n_clear{0};
  auto push = [&](const Vec2<S>& from, const Vec2<S>& to, S z) -> std::optional<S> {
    n_push.fetch_add(1, std::memory_order_relaxed);
    const auto c = push_cutter(cutter, cm, from, to, z, tol);
    if (!c) return std::nullopt;
    return c->lambda;
  };
  auto overlap = [&](const Vec3<S>& cl) -> S {
    n_overlap.fetch_add(1, std::memory_order_relaxed);
    return cutter_overlap_depth(cutter, cm, cl, tol);
  };
  auto drop = [&](const Vec2<S>& xy) -> std::optional<S> {
    n_drop.fetch_add(1, std::memory_order_relaxed);
    const auto c = drop_cutter(cutter, cm, xy, tol);
    if (!c) return std::nullopt;
    return c->cl.z();
  };
  typename PlanDiagnostics<S>::Queries q_before{};
  auto take_queries = [&](typename PlanDiagnostics<S>::Queries& q) {
    const typename PlanDiagnostics<S>::Queries now{n_push.load(), n_drop.load(), n_overlap.load(), n_clear.load()};
    q = {now.push - q_before.push, now.drop - q_before.drop, now.overlap - q_before.overlap,
         now.proved_clear - q_before.proved_clear};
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
  // First layer heights: dropped onto the shoulder (in parallel; the largest raise is taken after).
  std::vector<S> z_first(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) z_first[std::size_t(j)] = rs.fl_at_ray(j, 2);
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
    const S R = S(cutter.max_radius());
    auto clear = [&](const Vec3<S>& cl) {
      const bool c = envelope.disc_clear(Vec2<S>(cl.x(), cl.y()), cl.z(), R);
      if (c) n_clear.fetch_add(1, std::memory_order_relaxed);
      return c;
    };
    pre = plan_prefinishing(in.tooth, rs, res.stock_top_z_T, r_out, push, overlap, clear, po);
    if (!pre.ok) dg.warnings.push_back(pre.reason);
    dg.prefinishing_layers = pre.layers;
    dg.prefinishing_runs = int(pre.runs.size());
  }
  take_queries(dg.q_prefinishing);
  dg.ms_prefinishing = ms_since(t0);
  // Axial layers.
  t0 = std::chrono::steady_clock::now();
  AxialLayerOptions<S> ao = opt.axial;
  ao.threads = opt.threads;
  ao.max_step_mm = opt.max_step_mm;
  res.axial = plan_axial_layers(rs, z_top, r_out, push, overlap, drop, ao, &z_first);
  const AxialLayers<S>& ax = res.axial;
  dg.axial_turns = ax.turns;
  dg.axial_max_height_step_mm = ax.max_height_step_mm;
  dg.missed_push_contacts = ax.missed_contacts;
  take_queries(dg.q_axial);
  dg.ms_axial = ms_since(t0);
  // Occlusal.
  t0 = std::chrono::steady_clock::now();
  OcclusalPlan<S> occ;
  if (posterior) {
    OcclusalOptions<S> oo = opt.occlusal;
    oo.threads = opt.threads;
    const MatX3<S> top = ax.points.block(Eigen::Index(ax.turns + 1) * N, 0, N, 3);
    occ = plan_occlusal(rs, top, res.occlusal_axial_loop_T, drop, oo);
    if (!occ.ok) return fail(occ.reason);
    dg.transition_layers = std::max(0, oo.transition_layers);
    dg.occlusal_turns = occ.turns;
    dg.occlusal_max_step_over_mm = occ.max_step_over_mm;
    dg.missed_drops = occ.missed_drops;
    dg.clamped_occlusal_points = occ.clamped_points;
  }
  take_queries(dg.q_occlusal);
  dg.ms_occlusal = ms_since(t0);
  // Assembly.
  t0 = std::chrono::steady_clock::now();
  const S z_safe = res.stock_top_z_T + opt.safe_clearance_mm;
  const S z_clear = res.stock_top_z_T + opt.link_clearance_mm;
  Toolpath<S>& tp = res.toolpath;
  tp.tooth = in.tooth;
  tp.cutter = opt.cutter;
  tp.X_ST = in.X_ST;
  tp.safe_point_T = Vec3<S>(rs.centre.x(), rs.centre.y(), z_safe);
  PathBuilder<S> b(opt.max_step_mm);
  b.add(tp.safe_point_T, Segment::entry);
  const Vec3<S> first = (pre.ok && !pre.runs.front().empty()) ? pre.runs.front().front().p : ax.at(0, 0);
  b.add(Vec3<S>(first.x(), first.y(), z_safe), Segment::entry);
  b.add(first, Segment::entry);
  if (pre.ok)
    for (const auto& run : pre.runs) {
      if (run.empty()) continue;
      b.link(run.front().p, Segment::link, rs.first_layer_loop, z_clear);
      for (const auto& q : run) b.add(q, Segment::prefinishing);
    }
  b.link(ax.at(0, 0), Segment::link, rs.first_layer_loop, z_clear);
  const int blocks = ax.turns + 2;
  for (int blk = 0; blk < blocks; ++blk)
    for (int j = 0; j < N; ++j) {
      const std::size_t row = std::size_t(blk) * std::size_t(N) + std::size_t(j);
      b.add(ax.at(blk, j), Segment::axial, blk, ax.contact[row] != 0, ax.penetration_mm[row]);
      for (const auto& e : ax.extra[row]) b.add(e.p, Segment::axial, blk, e.contact, e.penetration_mm);
    }
  {
    const std::size_t row = std::size_t(blocks - 1) * std::size_t(N);
    b.add(ax.at(blocks - 1, 0), Segment::axial, blocks - 1, ax.contact[row] != 0, ax.penetration_mm[row]);
  }
  if (posterior) {
    const std::function<std::optional<S>(const Vec2<S>&)> dropf = drop;
    for (const auto& q : occ.transition) b.add(q, Segment::transition, &dropf);
    for (const auto& q : occ.occlusal) b.add(q, Segment::occlusal, &dropf);
  }
  const Vec3<S> last = b.last();
  b.add(Vec3<S>(last.x(), last.y(), z_safe), Segment::exit);
  b.add(tp.safe_point_T, Segment::exit);
  b.finish(tp);
  assign_feeds(tp, opt.feeds);
  res.summary = summarize(tp);
  res.feed_profile = feed_profile(tp);
  dg.protection_points = int(tp.protection_points.size());
  for (const auto& p : tp.protection_points) dg.max_penetration_mm = std::max(dg.max_penetration_mm, p.penetration_mm);
  if (dg.missed_push_contacts > 0)
    dg.warnings.push_back(std::to_string(dg.missed_push_contacts) + " axial pushes found no design (kept on the layer beneath)");
  take_queries(dg.q_assembly);
  dg.ms_assembly = ms_since(t0);
  dg.ms_total = ms_since(t_start);
  res.ok = true;
  return res;
}

}  // namespace planning::detail

/// Plans the preparation of `prepared_S` (the designed prepared tooth, open at its finishing line,
/// scan frame, mm) from finished analysis results. See the file comment for the stages. Throws
/// InputError for bad options (non-positive step or feeds, a bad cutter); returns ok = false with a
/// reason for infeasible geometry.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
PlanResult<S> plan_preparation(const M& prepared_S, const PlanInputs<S>& in, const PlanOptions<S>& opt = {}) {
  const auto t_start = std::chrono::steady_clock::now();
  if (!(opt.max_step_mm > 0)) throw InputError("plan_preparation: max_step_mm must be positive");
  if (!(opt.cutter.radius_mm > 0) || !(opt.cutter.flute_length_mm > 0)) throw InputError("plan_preparation: bad cutter dimensions");
  for (Segment s : kAllSegments)
    if (!(opt.feeds.feed(s) > 0)) throw InputError("plan_preparation: the feed for '" + std::string(to_string(s)) + "' must be positive");
  if (num_faces(prepared_S) == 0) throw InputError("plan_preparation: the prepared mesh has no faces");
  if (in.finishing_line_S.rows() < 3) {
    PlanResult<S> r;
    r.reason = "the finishing line has fewer than 3 points";
    return r;
  }
  const Isometry3<S> X_TS = in.X_ST.inverse();
  // The contact mesh (the one expensive part of the setup, shared by every stage) is built on this
  // thread while a second one builds the rays and the first layer, which need only the finishing
  // line, and the polar envelope that spares pre-finishing most of its queries. (This way round:
  // the mesh's large allocations stay in the calling thread's heap, which a repeated caller has
  // already paged in.)
  using Envelope = planning::detail::PolarEnvelope<S>;
  const auto make_rays = [&] {
    return make_ray_set(planning::detail::to_frame(in.finishing_line_S, X_TS), S(opt.cutter.radius_mm), opt.rays);
  };
  const auto make_envelope = [&] {
    return opt.prefinish ? Envelope(prepared_S, X_TS, opt.rays.centre, S(opt.cutter.flute_length_mm)) : Envelope();
  };
  std::future<std::pair<RaySet<S>, Envelope>> side;
  if (opt.threads > 1) {
    try {
      side = std::async(std::launch::async, [&] { return std::pair<RaySet<S>, Envelope>(make_rays(), make_envelope()); });
    } catch (const std::system_error&) {   // no thread to be had: do the side work here, after the mesh
    }
  }
  const auto t_cm = std::chrono::steady_clock::now();
  const ContactMesh<S> cm(prepared_S, X_TS);   // if this throws, the future's destructor waits for the side work
  const double ms_cm = planning::detail::ms_since(t_cm);
  std::pair<RaySet<S>, Envelope> side_work = side.valid() ? side.get() : std::pair<RaySet<S>, Envelope>(make_rays(), make_envelope());
  const Envelope& envelope = side_work.second;
  S top = -std::numeric_limits<S>::infinity(), rxy = 0;
  for (const auto& f : cm.faces())
    for (const Vec3<S>* v : {&f.a, &f.b, &f.c}) {
      top = std::max(top, v->z());
      rxy = std::max(rxy, v->template head<2>().norm());
    }
  return visit_cutter<S>(opt.cutter, [&](const auto& cutter) {
    return planning::detail::plan_with_cutter(cutter, cm, in, opt, std::move(side_work.first), envelope, top, rxy, ms_cm, t_start);
  });
}

/// What the analysis needs besides the prepared mesh.
template <class S>
struct AnalysisInputs {
  ToothKind tooth = ToothKind::molar;
  std::optional<Vec3<S>> outward_S;        ///< out of the mouth (the GUI's pick); else suggested from `scan_S`
  const TriMesh<S>* scan_S = nullptr;      ///< the intraoral scan (for the outward suggestion)
  const TriMesh<S>* unprepared_S = nullptr;   ///< the original tooth: the stock's top for pre-finishing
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
/// and plans on its results. Throws InputError for inputs the analysis rejects (a closed mesh, no
/// outward direction given and none suggested); infeasible plans come back with ok = false.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
PreparationPlan<S> plan_preparation(const M& prepared_S, const AnalysisInputs<S>& ai, const PlanOptions<S>& opt = {}) {
  PreparationPlan<S> out;
  auto& an = out.analysis;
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
  out.plan = plan_preparation(prepared_S, in, opt);
  if (is_posterior(ai.tooth) && !(an.occlusal_axial && an.occlusal_axial->found) && !out.plan.ok)
    out.plan.reason = "the occluso-axial separation found no loop: " + out.plan.reason;
  return out;
}

}  // namespace toothprep
