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

#include <algorithm>
#include <cmath>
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
  int threads = 1;
};

template <class S>
struct PrefinishingPlan {
  bool ok = false;
  std::string reason;
  /// Contiguous cuts in order; the planner links consecutive runs (posterior: one run).
  std::vector<std::vector<PlannedPoint<S>>> runs;
  int layers = 0;                    ///< lifts
  int protection_points = 0;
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

}  // namespace planning::detail

/// Plans the pre-finishing stage for `tooth` on the rays `rs`. `stock_top_z` is the top of the stock
/// (tooth frame). `push(from_xy, to_xy, z)` is the push-cutter query of `plan_axial_layers` (anterior
/// allowance passes), `r_out` the push start radius, `overlap(cl)` the depth of the design inside
/// the cutter at cl (protection points). Returns ok = false with a reason when there is no stock
/// above the finishing line.
template <class S, class Push, class Overlap>
PrefinishingPlan<S> plan_prefinishing(ToothKind tooth, const RaySet<S>& rs, S stock_top_z, S r_out, Push&& push,
                                      Overlap&& overlap, const PrefinishingOptions<S>& opt = {}) {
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
  // Contact radius (nullopt = no design on the ray at that height).
  auto rho_contact = [&](int j, S z) -> std::optional<S> {
    const auto lam = push(rs.centre + r_out * rs.dir(static_cast<std::size_t>(j)), rs.centre, z);
    if (!lam) return std::nullopt;
    return r_out * (S(1) - *lam);
  };
  auto point_on = [&](int j, S rho, S z, int layer) {
    PlannedPoint<S> q;
    const Vec2<S> xy = rs.centre + rho * rs.dir(static_cast<std::size_t>(j));
    q.p = Vec3<S>(xy.x(), xy.y(), z);
    q.layer = layer;
    const S pen = overlap(q.p);
    if (pen > opt.protection_tolerance_mm) q.penetration_mm = pen;
    return q;
  };
  if (is_posterior(tooth)) {
    std::vector<MatX3<S>> layers(std::size_t(P), rs.first_layer);
    for (int p = 0; p < P; ++p)
      for (int j = 0; j < N; ++j) layers[std::size_t(p)](j, 2) = rs.fl_at_ray(j, 2) + lift[std::size_t(p)];
    const auto sp = spiral_join_layers(layers);
    std::vector<PlannedPoint<S>> run(sp.size());
    auto work = [&](std::size_t a, std::size_t b) {
      for (std::size_t i = a; i < b; ++i)
        run[i] = point_on(sp[i].ray, rs.rho_first[std::size_t(sp[i].ray)], sp[i].p.z(), sp[i].layer);
    };
    const int T = std::max(1, std::min<int>(opt.threads, int(sp.size() / 64) + 1));
    std::vector<std::thread> pool;
    for (int t = 1; t < T; ++t) pool.emplace_back(work, sp.size() * std::size_t(t) / std::size_t(T), sp.size() * std::size_t(t + 1) / std::size_t(T));
    work(0, sp.size() / std::size_t(T));
    for (auto& th : pool) th.join();
    out.runs.push_back(std::move(run));
  } else {
    const double half = double(opt.proximal_half_angle_rad);
    const double pi = std::numbers::pi;
    // Proximal sectors (mesial +x, distal −x): lifted first layer, zig-zag, top-down.
    for (double centre : {0.0, pi}) {
      const auto rays = planning::detail::sector_rays(rs, centre, half);
      if (rays.empty()) continue;
      std::vector<PlannedPoint<S>> run;
      for (int p = 0; p < P; ++p)
        for (std::size_t k = 0; k < rays.size(); ++k) {
          const int j = rays[p % 2 ? rays.size() - 1 - k : k];
          run.push_back(point_on(j, rs.rho_first[std::size_t(j)], rs.fl_at_ray(j, 2) + lift[std::size_t(p)], p));
        }
      out.runs.push_back(std::move(run));
    }
    // Labial (+y) and lingual (−y): outside-in passes with decreasing allowance. Between two lifts
    // on the sector's end ray the cutter steps outward first, then down (or down first, then
    // inward), never diagonally through the design's profile.
    for (double centre : {pi / 2, 3 * pi / 2}) {
      const auto rays = planning::detail::sector_rays(rs, centre, pi / 2 - half);
      if (rays.empty()) continue;
      for (int i = 0; i < opt.anterior_passes; ++i) {
        const S allowance = S(opt.anterior_passes - i) * opt.allowance_step_mm;
        std::vector<PlannedPoint<S>> run;
        for (int p = 0; p < P; ++p)
          for (std::size_t k = 0; k < rays.size(); ++k) {
            const int j = rays[p % 2 ? rays.size() - 1 - k : k];
            const S z = rs.fl_at_ray(j, 2) + lift[std::size_t(p)];
            const S r0 = rs.rho_first[std::size_t(j)];
            const auto rc = rho_contact(j, z);
            const S rho = rc ? std::min(r0, *rc + allowance) : r0;
            if (k == 0 && !run.empty()) {
              const Vec2<S> prev = run.back().p.template head<2>() - rs.centre;
              const S rho_prev = prev.norm();
              if (rho > rho_prev) run.push_back(point_on(j, rho, run.back().p.z(), p));
              else run.push_back(point_on(j, rho_prev, z, p));
            }
            run.push_back(point_on(j, rho, z, p));
          }
        out.runs.push_back(std::move(run));
      }
    }
  }
  for (const auto& run : out.runs)
    for (const auto& q : run) out.protection_points += q.penetration_mm > 0;
  out.ok = !out.runs.empty();
  if (!out.ok) out.reason = "pre-finishing: no rays in any sector";
  return out;
}

}  // namespace toothprep
