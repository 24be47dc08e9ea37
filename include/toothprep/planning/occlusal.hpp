#pragma once
/// \file
/// Occlusal surfaces of posterior teeth (paper §IV-C "Occlusal Surfaces"): an outside-in spiral
/// guide path over the region inside the occluso-axial loop from which the cutter is dropped along
/// −z onto the design, and the transition layers interpolated between the uppermost axial layer and
/// the outermost occlusal ring, joined by angular spiral interpolation. Tooth frame throughout.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/planning/detail/polar.hpp"
#include "toothprep/planning/radial_layers.hpp"
#include "toothprep/planning/spiral.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

template <class S>
struct OcclusalOptions {
  S step_over_mm = S(0.1);       ///< radial distance between spiral turns
  S spacing_mm = S(0.05);        ///< XY spacing of the guide points
  int transition_layers = 3;     ///< layers interpolated between the top axial layer and the outer ring
  S protection_tolerance_mm = S(1e-6);
  int threads = 1;               ///< worker threads for the drops (the drop functor must be thread-safe)
};

/// One planned point with its bookkeeping.
template <class S>
struct PlannedPoint {
  Vec3<S> p = Vec3<S>::Zero();
  int layer = -1;
  bool contact = false;           ///< the cutter touches the design here (drop or push contact)
  S penetration_mm = 0;           ///< > 0: a protection point
  ProtectionCause cause = ProtectionCause::footprint;   ///< why it cuts into the design (protection points)
};

template <class S>
struct OcclusalPlan {
  bool ok = false;
  std::string reason;
  std::vector<PlannedPoint<S>> transition;   ///< spiral from the top axial layer to the outer ring
  std::vector<PlannedPoint<S>> occlusal;     ///< the dropped guide path, outside-in
  int turns = 0;                             ///< spiral turns of the guide
  S max_step_over_mm = 0;
  int missed_drops = 0;                      ///< guide points with nothing under the cutter (skipped)
  int clamped_points = 0;                    ///< guide points pulled inside the first layer
  int settled_points = 0;                    ///< points `settle` moved (kept clear of the obstacles)
};

/// Plans the transition and occlusal stages. `top_axial` is the uppermost axial layer (#rays×3, one
/// point per ray of `rs`), `oa_loop_T` the occluso-axial loop (closed, star-shaped about the centre).
/// `drop(xy)` returns the tip height at which the cutter, lowered along −z over `xy`, first touches
/// the design, or nullopt when nothing lies under it. Transition layer m of M sits at the blend t =
/// m/(M+1) between the top axial point and the loop on each ray (XY), dropped onto the design; the
/// layers are joined by spirals, the last turn ending on the guide's first point. Guide points
/// outside the first layer are pulled back onto it along their ray (and re-dropped).
/// `settle(p)` (thread-safe) is given every dropped point and returns where it goes instead (p
/// itself, or a point moved so the bur keeps the clearance from the obstacles, re-dropped), or
/// nullopt when there is no such point: then the plan fails with a reason naming it.
template <class S, class Drop, class Settle>
  requires std::invocable<Settle&, const Vec3<S>&>
OcclusalPlan<S> plan_occlusal(const RaySet<S>& rs, const MatX3<S>& top_axial, const MatX3<S>& oa_loop_T, Drop&& drop,
                              Settle&& settle, const OcclusalOptions<S>& opt = {}) {
  OcclusalPlan<S> out;
  const int N = int(rs.size());
  if (top_axial.rows() != N) {
    out.reason = "occlusal: the top axial layer does not match the rays";
    return out;
  }
  SpiralGuideOptions<S> go;
  go.step_over_mm = opt.step_over_mm;
  go.spacing_mm = opt.spacing_mm;
  // The spiral turns about the tooth axis, or about a point of the table when the table lies beside it.
  const auto pole = spiral_centre(oa_loop_T, rs.centre);
  if (!pole) {
    out.reason = "occlusal: the occluso-axial loop encloses no area";
    return out;
  }
  go.centre = *pole;
  go.start_angle_rad = rs.angle.front();
  go.outer_loop = true;
  auto guide = spiral_guide_path(oa_loop_T, go);
  if (!guide.ok) {
    out.reason = "occlusal: " + guide.reason;
    return out;
  }
  out.turns = guide.turns;
  out.max_step_over_mm = guide.max_step_over_mm;
  const Eigen::Vector2d c = rs.centre.template cast<double>();
  // Is the loop safely inside the first layer? Then no guide point needs clamping.
  bool inside = true;
  for (Eigen::Index i = 0; i < oa_loop_T.rows() && inside; ++i) {
    const Eigen::Vector2d q(double(oa_loop_T(i, 0)), double(oa_loop_T(i, 1)));
    inside = planning::detail::inside_xy(rs.first_layer_loop, q) &&
             planning::detail::distance_xy(rs.first_layer_loop, q) > 1e-3;
  }
  auto clamp_xy = [&](Vec2<S>& xy) -> bool {
    if (inside) return false;
    const Eigen::Vector2d v = xy.template cast<double>() - c;
    const double r = v.norm();
    if (r < 1e-12) return false;
    const auto h = planning::detail::outermost_crossing(rs.first_layer_loop, c, v / r);
    if (h && r > h->rho) {
      xy = (c + v / r * h->rho).template cast<S>();
      return true;
    }
    return false;
  };
  // Occlusal: drop every guide point (in parallel chunks, order kept).
  const std::size_t G = guide.points.size();
  std::vector<PlannedPoint<S>> occ(G);
  std::vector<char> keep(G, 0), clamped(G, 0), moved(G, 0), stuck(G, 0);
  auto work = [&](std::size_t a, std::size_t b) {
    for (std::size_t i = a; i < b; ++i) {
      Vec2<S> xy = guide.points[i].xy;
      clamped[i] = clamp_xy(xy) ? 1 : 0;
      const auto z = drop(xy);
      if (!z) continue;
      const Vec3<S> p(xy.x(), xy.y(), *z);
      const std::optional<Vec3<S>> q = settle(p);
      if (!q) {
        stuck[i] = 1;
        continue;
      }
      moved[i] = *q != p;
      keep[i] = 1;
      occ[i] = PlannedPoint<S>{*q, guide.points[i].ring, true, S(0)};
    }
  };
  const int T = std::max(1, std::min<int>(opt.threads, int(G / 64) + 1));
  if (T == 1) {
    work(0, G);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < T; ++t) pool.emplace_back(work, G * std::size_t(t) / std::size_t(T), G * std::size_t(t + 1) / std::size_t(T));
    for (auto& th : pool) th.join();
  }
  for (std::size_t i = 0; i < G; ++i) {
    if (stuck[i]) {
      const auto& g = guide.points[i].xy;
      out.reason = "occlusal: no position near (" + std::to_string(double(g.x())) + ", " + std::to_string(double(g.y())) +
                   ") keeps the bur clear of the obstacles";
      return out;
    }
    out.clamped_points += clamped[i];
    out.settled_points += moved[i];
    if (keep[i]) out.occlusal.push_back(occ[i]);
    else ++out.missed_drops;
  }
  if (out.occlusal.empty()) {
    out.reason = "occlusal: the cutter dropped onto nothing inside the occluso-axial loop";
    return out;
  }
  // Transition: per ray, A = top axial XY, B = the loop's crossing with the ray.
  std::vector<Vec2<S>> A(static_cast<std::size_t>(N)), B(static_cast<std::size_t>(N));
  for (int j = 0; j < N; ++j) {
    const Eigen::Vector2d d(std::cos(double(rs.angle[std::size_t(j)])), std::sin(double(rs.angle[std::size_t(j)])));
    A[std::size_t(j)] = Vec2<S>(top_axial(j, 0), top_axial(j, 1));
    const auto h = planning::detail::outermost_crossing(oa_loop_T, c, d);
    const double rho_a = (A[std::size_t(j)].template cast<double>() - c).norm();
    const double rho_b = h ? std::min(h->rho, rho_a) : rho_a;
    B[std::size_t(j)] = (c + rho_b * d).template cast<S>();
  }
  const int M = std::max(0, opt.transition_layers);
  const int turns = M + 1;
  std::vector<PlannedPoint<S>> tr(std::size_t(turns) * std::size_t(N));
  std::vector<char> tstuck(tr.size(), 0), tmoved(tr.size(), 0);
  auto twork = [&](int a, int b) {
    for (int idx = a; idx < b; ++idx) {
      const int m = idx / N, j = idx % N;
      const S t = (S(m) + S(j) / S(N)) / S(turns);
      if (m == 0 && j == 0) {  // the start is the top axial point itself (already planned)
        tr[std::size_t(idx)] = PlannedPoint<S>{top_axial.row(0).transpose(), 0, false, S(0)};
        continue;
      }
      const Vec2<S> xy = A[std::size_t(j)] + t * (B[std::size_t(j)] - A[std::size_t(j)]);
      const auto z = drop(xy);
      const S zb = top_axial(j, 2);
      const Vec3<S> p(xy.x(), xy.y(), z ? *z : zb);
      const std::optional<Vec3<S>> q = settle(p);
      if (!q) {
        tstuck[std::size_t(idx)] = 1;
        continue;
      }
      tmoved[std::size_t(idx)] = *q != p;
      tr[std::size_t(idx)] = PlannedPoint<S>{*q, m, bool(z), S(0)};
    }
  };
  const int TT = std::max(1, std::min<int>(opt.threads, turns * N / 64 + 1));
  if (TT == 1) {
    twork(0, turns * N);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < TT; ++t) pool.emplace_back(twork, turns * N * t / TT, turns * N * (t + 1) / TT);
    for (auto& th : pool) th.join();
  }
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (tstuck[i]) {
      out.reason = "transition: no position on ray " + std::to_string(i % std::size_t(N)) + " keeps the bur clear of the obstacles";
      return out;
    }
    out.settled_points += tmoved[i];
  }
  out.transition.assign(tr.begin() + 1, tr.end());   // the first is the axial top's start point
  out.ok = true;
  return out;
}

/// `plan_occlusal` without obstacles (every dropped point stays where it is).
template <class S, class Drop>
OcclusalPlan<S> plan_occlusal(const RaySet<S>& rs, const MatX3<S>& top_axial, const MatX3<S>& oa_loop_T, Drop&& drop,
                              const OcclusalOptions<S>& opt = {}) {
  return plan_occlusal(rs, top_axial, oa_loop_T, drop, [](const Vec3<S>& p) { return std::optional<Vec3<S>>(p); }, opt);
}

}  // namespace toothprep
