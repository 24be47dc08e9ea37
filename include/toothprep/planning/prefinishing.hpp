#pragma once
/// \file
/// Pre-finishing (paper §IV-E), cut before the precise paths to remove the bulk of the stock so the
/// bur does not bind. Tooth frame throughout.
///
/// - Posterior teeth: the first layer (the finishing line offset inward by r) lifted to several
///   heights above the finishing line, top-down, joined by angular spiral interpolation; every
///   layer is exactly the first layer in XY, so inside the r-shrunk finishing line.
/// - Incisors and canines: top-down zig-zag passes over the proximal sectors (rays within
///   `proximal_half_angle_rad` of ±x, the mesio-distal direction; y points out of the mouth) on the
///   lifted first layer, then a few outside-in passes over the labial (+y) and lingual (−y) sectors,
///   pass i keeping a stock allowance a_i = (passes − i)·`allowance_step_mm` outside the design
///   (ρ = min(ρ_first, ρ_contact + a_i) on each ray), each pass top-down.
/// The stock to remove lies between the unprepared tooth and the design: the lifts run from the top
/// of the unprepared tooth (or, without it, the design's top) down to one layer above the finishing
/// line. Where the design comes closer to the axis' outside than the first layer allows (the cutter
/// at ρ_first would cut the design), the point is kept and recorded with its penetration, as in the
/// axial stage.
///
/// Cost: points an optional clearance proof shows free of the design need no query; the others one
/// push-cutter query each (shared by the anterior passes on the same ray and lift); the far dearer
/// overlap-depth query runs only where that push touches the design before the point (see
/// `planning::detail::depth_given_contact`), so the penetrations are exactly those an overlap query
/// at every point would give. Points are measured in parallel; the plan is the same for any thread
/// count.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/planning/occlusal.hpp"
#include "toothprep/planning/radial_layers.hpp"
#include "toothprep/planning/spiral.hpp"

namespace toothprep {

template <class S>
struct PrefinishingOptions {
  S depth_per_layer_mm = S(0.5);     ///< height between pre-finishing layers
  int anterior_passes = 3;           ///< outside-in passes on the labial and lingual sectors
  S allowance_step_mm = S(0.2);      ///< stock allowance step between those passes
  S proximal_half_angle_rad = S(std::numbers::pi / 4);   ///< half width of the proximal sectors about ±x
  S protection_tolerance_mm = S(1e-6);
  int threads = 1;                   ///< worker threads for the queries (the functors must be thread-safe)
};

template <class S>
struct PrefinishingPlan {
  bool ok = false;
  std::string reason;
  /// Contiguous cuts in order; the planner links consecutive runs (posterior: one run).
  std::vector<std::vector<PlannedPoint<S>>> runs;
  int layers = 0;                    ///< lifts
  int protection_points = 0;
  int pulled_points = 0;             ///< points the obstacle limit moved inward
  bool blocked = false;              ///< some point has no position clear of the obstacles (reason says where)
};

namespace planning::detail {

/// Rays of `rs` whose angle lies in the sector (centre ± half), in increasing angle from the
/// sector's start (wrapping through 2π).
template <class S>
std::vector<int> sector_rays(const RaySet<S>& rs, double centre, double half) {
  std::vector<std::pair<double, int>> v;
  for (std::size_t j = 0; j < rs.size(); ++j) {
    const double off = wrap_angle(double(rs.angle[j]) - (centre - half));
    if (off <= 2 * half) v.push_back({off, int(j)});
  }
  std::sort(v.begin(), v.end());
  std::vector<int> out;
  for (const auto& p : v) out.push_back(p.second);
  return out;
}

/// Depth of the design inside the cutter at `cl` (radius ρ on a ray, tip height z), given the
/// contact radius ρ_c of a push along that ray at that height from a start clear of the design
/// (nullopt: no contact). The push reaches every point of the design it would overlap at ρ before
/// reaching ρ, so where it first touches at ρ_c ≤ ρ (or never) nothing lies inside the cutter at ρ
/// and the depth is 0 without an overlap query; otherwise `overlap(cl)` measures it.
template <class S, class Overlap>
S depth_given_contact(const std::optional<S>& rho_c, S rho, const Vec3<S>& cl, Overlap& overlap) {
  if (!rho_c || *rho_c <= rho) return S(0);
  return overlap(cl);
}

/// `depth_given_contact` with the push (from radius `r_out` on ray j toward the centre at height z) done here.
template <class S, class Push, class Overlap>
S depth_on_ray(const RaySet<S>& rs, int j, S rho, S z, S r_out, Push& push, Overlap& overlap) {
  const Vec2<S> d = rs.dir(static_cast<std::size_t>(j));
  const auto lam = push(Vec2<S>(rs.centre + r_out * d), rs.centre, z);
  const std::optional<S> rho_c = lam ? std::optional<S>(r_out * (S(1) - *lam)) : std::nullopt;
  const Vec2<S> xy = rs.centre + rho * d;
  return depth_given_contact(rho_c, rho, Vec3<S>(xy.x(), xy.y(), z), overlap);
}

}  // namespace planning::detail

/// Plans the pre-finishing stage for `tooth` on the rays `rs`. `stock_top_z` is the top of the stock
/// (tooth frame). `push(from_xy, to_xy, z)` is the push-cutter query of `plan_axial_layers` (anterior
/// allowance passes and the proof that a point is clear), `r_out` the push start radius (the cutter
/// must be clear of the design there, e.g. outside its bounding circle by the cutter radius),
/// `overlap(cl)` the depth of the design inside the cutter at cl (protection points). Both must be
/// safe to call from `opt.threads` threads at once. Returns ok = false with a reason when there is
/// no stock above the finishing line.
/// `clear(cl)` (optional) returns true only when the design certainly lies nowhere inside the cutter
/// at cl (e.g. from a conservative envelope); such points need no query at all.
/// `limit(dir, ρ, z)` (optional, thread-safe) bounds every point by the obstacles as in
/// `plan_axial_layers`: a point it moves inward keeps its height and ray, and is a protection point
/// with cause `neighbour` where the design then reaches into the cutter; where it finds no position
/// the plan is `blocked` (not ok, with the reason).
template <class S, class Push, class Overlap, class Clear, class Limit>
  requires std::predicate<Clear&, const Vec3<S>&> && std::invocable<Limit&, const Vec2<S>&, S, S>
PrefinishingPlan<S> plan_prefinishing(ToothKind tooth, const RaySet<S>& rs, S stock_top_z, S r_out, Push&& push,
                                      Overlap&& overlap, Clear&& clear, Limit&& limit, const PrefinishingOptions<S>& opt = {}) {
  PrefinishingPlan<S> out;
  const int N = int(rs.size());
  if (N < 3) {
    out.reason = "pre-finishing: no rays";
    return out;
  }
  S zmin = rs.fl_at_ray(0, 2);
  for (int j = 0; j < N; ++j) zmin = std::min(zmin, rs.fl_at_ray(j, 2));
  const S H = stock_top_z - zmin;
  if (!(H > opt.depth_per_layer_mm)) {
    out.reason = "pre-finishing: less than one layer of stock above the finishing line";
    return out;
  }
  const int P = std::max(1, int(std::ceil(double(H / opt.depth_per_layer_mm) - 1e-9)) - 1);
  out.layers = P;
  // Lifts from H − depth... down to one layer above the finishing line: h_p = H (P − p) / (P + 1).
  std::vector<S> lift(static_cast<std::size_t>(P));
  for (int p = 0; p < P; ++p) lift[std::size_t(p)] = H * S(P - p) / S(P + 1);
  const Vec2<S> c = rs.centre;
  auto dir = [&](int j) { return rs.dir(static_cast<std::size_t>(j)); };
  // Contact radius (nullopt = no design on the ray at that height).
  auto rho_contact = [&](int j, S z) -> std::optional<S> {
    const auto lam = push(c + r_out * dir(j), c, z);
    if (!lam) return std::nullopt;
    return r_out * (S(1) - *lam);
  };
  // Points are planned first (positions only, with the push on their ray at their height when it is
  // already known), then their penetrations are measured in parallel: see
  // planning::detail::depth_on_ray for why a push settles most of them without an overlap query.
  struct Pending {
    int ray = 0, layer = 0;
    S rho = 0, z = 0;
    bool pushed = false;
    std::optional<S> rho_c;
  };
  std::vector<std::vector<Pending>> pending;
  if (is_posterior(tooth)) {
    std::vector<MatX3<S>> layers(std::size_t(P), rs.first_layer);
    for (int p = 0; p < P; ++p)
      for (int j = 0; j < N; ++j) layers[std::size_t(p)](j, 2) = rs.fl_at_ray(j, 2) + lift[std::size_t(p)];
    const auto sp = spiral_join_layers(layers);
    std::vector<Pending> run(sp.size());
    for (std::size_t i = 0; i < sp.size(); ++i)
      run[i] = Pending{sp[i].ray, sp[i].layer, rs.rho_first[std::size_t(sp[i].ray)], sp[i].p.z(), false, std::nullopt};
    pending.push_back(std::move(run));
  } else {
    const double half = double(opt.proximal_half_angle_rad);
    const double pi = std::numbers::pi;
    auto on_lift = [&](int j, S rho, int p) {
      return Pending{j, p, rho, rs.fl_at_ray(j, 2) + lift[std::size_t(p)], false, std::nullopt};
    };
    // Proximal sectors (mesial +x, distal −x): lifted first layer, zig-zag, top-down.
    for (double centre : {0.0, pi}) {
      const auto rays = planning::detail::sector_rays(rs, centre, half);
      if (rays.empty()) continue;
      std::vector<Pending> run;
      run.reserve(std::size_t(P) * rays.size());
      for (int p = 0; p < P; ++p)
        for (std::size_t k = 0; k < rays.size(); ++k) {
          const int j = rays[p % 2 ? rays.size() - 1 - k : k];
          run.push_back(on_lift(j, rs.rho_first[std::size_t(j)], p));
        }
      pending.push_back(std::move(run));
    }
    // Labial (+y) and lingual (−y): outside-in passes with decreasing allowance. Between two lifts
    // on the sector's end ray the cutter steps outward first, then down (or down first, then
    // inward), never diagonally through the design's profile. The contact radius on each ray and
    // lift is pushed once (in parallel) and shared by all passes.
    for (double centre : {pi / 2, 3 * pi / 2}) {
      const auto rays = planning::detail::sector_rays(rs, centre, pi / 2 - half);
      if (rays.empty()) continue;
      const std::size_t nr = rays.size();
      std::vector<std::optional<S>> rc(std::size_t(P) * nr);
      planning::detail::run_parallel(int(rc.size()), opt.threads, [&](int a, int b) {
        for (int i = a; i < b; ++i) {
          const int p = i / int(nr), j = rays[std::size_t(i) % nr];
          rc[std::size_t(i)] = rho_contact(j, rs.fl_at_ray(j, 2) + lift[std::size_t(p)]);
        }
      });
      for (int i = 0; i < opt.anterior_passes; ++i) {
        const S allowance = S(opt.anterior_passes - i) * opt.allowance_step_mm;
        std::vector<Pending> run;
        for (int p = 0; p < P; ++p)
          for (std::size_t k = 0; k < nr; ++k) {
            const std::size_t kk = p % 2 ? nr - 1 - k : k;
            const int j = rays[kk];
            const auto& rcj = rc[std::size_t(p) * nr + kk];
            const S r0 = rs.rho_first[std::size_t(j)];
            const S rho = rcj ? std::min(r0, *rcj + allowance) : r0;
            Pending q = on_lift(j, rho, p);
            q.pushed = true;
            q.rho_c = rcj;
            if (k == 0 && !run.empty()) {
              const Vec2<S> prev = (c + run.back().rho * dir(run.back().ray)) - c;
              const S rho_prev = prev.norm();
              if (rho > rho_prev) run.push_back(Pending{j, p, rho, run.back().z, false, std::nullopt});
              else run.push_back(Pending{j, p, rho_prev, q.z, true, rcj});
            }
            run.push_back(q);
          }
        pending.push_back(std::move(run));
      }
    }
  }
  std::string blocked_at;
  for (auto& run : pending) {
    std::vector<PlannedPoint<S>> done(run.size());
    std::vector<char> stuck(run.size(), 0), moved(run.size(), 0);
    planning::detail::run_parallel(int(run.size()), opt.threads, [&](int a, int b) {
      for (int i = a; i < b; ++i) {
        const Pending& q = run[std::size_t(i)];
        PlannedPoint<S>& d = done[std::size_t(i)];
        S rho = q.rho;
        const std::optional<S> lim = limit(dir(q.ray), q.rho, q.z);
        if (!lim) stuck[std::size_t(i)] = 1;
        else if (*lim < rho) {
          rho = *lim;
          moved[std::size_t(i)] = 1;
        }
        const Vec2<S> xy = c + rho * dir(q.ray);
        d.p = Vec3<S>(xy.x(), xy.y(), q.z);
        d.layer = q.layer;
        const S pen = clear(d.p) ? S(0)
                      : q.pushed ? planning::detail::depth_given_contact(q.rho_c, rho, d.p, overlap)
                                 : planning::detail::depth_on_ray(rs, q.ray, rho, q.z, r_out, push, overlap);
        if (pen > opt.protection_tolerance_mm) {
          d.penetration_mm = pen;
          d.cause = moved[std::size_t(i)] ? ProtectionCause::neighbour : ProtectionCause::footprint;
        }
      }
    });
    for (std::size_t i = 0; i < run.size(); ++i) {
      out.pulled_points += moved[i];
      if (stuck[i] && blocked_at.empty())
        blocked_at = "pre-finishing: no position on ray " + std::to_string(run[i].ray) + " at height " + std::to_string(double(run[i].z)) +
                     " mm keeps the bur clear of the obstacles";
    }
    out.runs.push_back(std::move(done));
  }
  for (const auto& run : out.runs)
    for (const auto& q : run) out.protection_points += q.penetration_mm > 0;
  out.ok = !out.runs.empty();
  if (!out.ok) out.reason = "pre-finishing: no rays in any sector";
  if (!blocked_at.empty()) {
    out.ok = false;
    out.blocked = true;
    out.reason = blocked_at;
  }
  return out;
}

/// `plan_prefinishing` without obstacles.
template <class S, class Push, class Overlap, class Clear>
  requires std::predicate<Clear&, const Vec3<S>&>
PrefinishingPlan<S> plan_prefinishing(ToothKind tooth, const RaySet<S>& rs, S stock_top_z, S r_out, Push&& push,
                                      Overlap&& overlap, Clear&& clear, const PrefinishingOptions<S>& opt = {}) {
  return plan_prefinishing(tooth, rs, stock_top_z, r_out, push, overlap, clear,
                           [](const Vec2<S>&, S rho, S) { return std::optional<S>(rho); }, opt);
}

/// `plan_prefinishing` without a clearance proof (every point is settled by its push).
template <class S, class Push, class Overlap>
PrefinishingPlan<S> plan_prefinishing(ToothKind tooth, const RaySet<S>& rs, S stock_top_z, S r_out, Push&& push,
                                      Overlap&& overlap, const PrefinishingOptions<S>& opt = {}) {
  return plan_prefinishing(tooth, rs, stock_top_z, r_out, push, overlap, [](const Vec3<S>&) { return false; }, opt);
}

}  // namespace toothprep
