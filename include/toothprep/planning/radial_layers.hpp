#pragma once
/// \file
/// Axial surfaces (paper §IV-B, §IV-C): the radial push directions, the first layer (the finishing
/// line offset inward by the cutter radius: the shoulder pass and the safety boundary), and the
/// bottom-up layers that follow the finishing line's shape, with adjacent-teeth protection.
///
/// Frames: everything is in the tooth frame T (z = tool axis). Rays leave the centre c (the tooth
/// frame's axis, XY origin by default) at angles θ_j; the push along ray j runs from outside the
/// design toward c. Each layer is one sample per ray, so "inside the layer beneath" is the exact
/// radial comparison ρ_k(θ_j) ≤ ρ_{k−1}(θ_j): with the rays including every reflex vertex of the
/// first-layer polygon, the straight chords of each layer then lie inside the polygon of the layer
/// beneath (inside a triangle fan of it), so no interpolated point leaves the footprint either.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <concepts>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/planning/detail/polar.hpp"
#include "toothprep/planning/offset.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

template <class S>
struct RaySetOptions {
  int num_directions = 0;          ///< uniform push directions; 0 = as many as `max_spacing_mm` needs
  S max_spacing_mm = S(0.05);      ///< largest 3D distance between the rays' crossings with the finishing line
  int min_directions = 360;        ///< at least this many uniform directions (auto mode)
  int max_directions = 20000;      ///< give up refining beyond this (reported in `max_fl_spacing_mm`)
  Vec2<S> centre = Vec2<S>::Zero();   ///< pole of the rays, tooth frame XY
  /// Angle of ray 0, where the axial spiral and the posterior pre-finishing start and end: +y, the
  /// outward side, where there is no neighbour to protect (so the links to and from them stay clear).
  S start_angle_rad = S(std::numbers::pi / 2);
  OffsetOptions<S> offset = {};    ///< Clipper offset of the first layer
};

/// The push directions and the first layer, in the tooth frame.
template <class S>
struct RaySet {
  bool ok = false;
  std::string reason;                 ///< why not ok: offset vanished, a ray misses the finishing line
  Vec2<S> centre = Vec2<S>::Zero();
  std::vector<S> angle;               ///< ray angles, increasing, in [θ0, θ0 + 2π)
  int uniform_directions = 0;         ///< rays of the uniform family; the rest are reflex vertices of the offset
  MatX3<S> finishing_line;            ///< the finishing line, tooth frame (counter-clockwise)
  MatX3<S> fl_at_ray;                 ///< #rays×3: the finishing line's outermost crossing with each ray
  MatX3<S> first_layer_loop;          ///< the offset polygon itself (heights re-attached), counter-clockwise
  MatX3<S> first_layer;               ///< #rays×3: its crossing with each ray; z = finishing line's z on the ray
  std::vector<S> rho_first;           ///< polar radius of `first_layer` per ray
  S max_fl_spacing_mm = 0;            ///< realised largest spacing of `fl_at_ray` (3D, consecutive rays)
  int offset_pieces = 0;

  std::size_t size() const { return angle.size(); }
  Vec2<S> dir(std::size_t j) const { return Vec2<S>(std::cos(angle[j]), std::sin(angle[j])); }
};

/// Builds the rays and the first layer from the finishing line `fl_T` (#P×3, tooth frame, closed)
/// and the cutter radius r: offset inward by r with Clipper, crossings of every ray with the line and
/// with the offset. Uniform directions: `num_directions`, or the least n ≥ `min_directions` whose
/// consecutive finishing-line crossings are ≤ `max_spacing_mm` apart (n grown by the observed ratio,
/// capped at `max_directions`). The angles of the offset polygon's reflex vertices are added as rays.
/// Not ok (with a reason) when the offset vanishes or some ray from the centre misses the offset or
/// the line (the centre lies outside the footprint). Throws InputError for r ≤ 0 or a bad loop.
template <class S>
RaySet<S> make_ray_set(const MatX3<S>& fl_T, S cutter_radius, const RaySetOptions<S>& opt = {}) {
  if (!(cutter_radius > 0)) throw InputError("make_ray_set: the cutter radius must be positive");
  RaySet<S> rs;
  rs.centre = opt.centre;
  MatX3<S> fl = fl_T;
  if (planning::detail::signed_area_xy(fl) < 0) fl = fl.colwise().reverse().eval();
  rs.finishing_line = fl;
  OffsetOptions<S> oo = opt.offset;
  oo.centre = opt.centre;
  const auto off = offset_loop_inward(fl, cutter_radius, oo);
  rs.offset_pieces = off.pieces;
  if (!off.ok) {
    rs.reason = "first layer: " + off.reason;
    return rs;
  }
  rs.first_layer_loop = off.loop;
  const Eigen::Vector2d c = opt.centre.template cast<double>();
  const double th0 = double(opt.start_angle_rad);
  auto crossings = [&](const std::vector<double>& ang, MatX3<S>& out, const MatX3<S>& P) -> bool {
    out.resize(static_cast<Eigen::Index>(ang.size()), 3);
    for (std::size_t j = 0; j < ang.size(); ++j) {
      const Eigen::Vector2d d(std::cos(ang[j]), std::sin(ang[j]));
      const auto h = planning::detail::outermost_crossing(P, c, d);
      if (!h) return false;
      const auto r = static_cast<Eigen::Index>(j);
      out(r, 0) = S(c.x() + h->rho * d.x());
      out(r, 1) = S(c.y() + h->rho * d.y());
      out(r, 2) = S(h->z);
    }
    return true;
  };
  auto max_gap = [](const MatX3<S>& X) {
    double g = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i)
      g = std::max(g, double((X.row((i + 1) % X.rows()) - X.row(i)).norm()));
    return g;
  };
  int n = opt.num_directions;
  const bool automatic = n <= 0;
  if (automatic) {
    double L = 0;
    for (Eigen::Index i = 0; i < fl.rows(); ++i) L += double((fl.row((i + 1) % fl.rows()) - fl.row(i)).norm());
    n = std::max(opt.min_directions, int(std::ceil(L / double(opt.max_spacing_mm))));
  }
  n = std::max(n, 3);
  std::vector<double> uni;
  MatX3<S> fl_uni;
  for (int iter = 0;; ++iter) {
    uni = planning::detail::ray_angles(n, th0);
    if (!crossings(uni, fl_uni, fl)) {
      rs.reason = "a push direction from the tooth axis misses the finishing line (the axis is outside the footprint)";
      return rs;
    }
    const double g = max_gap(fl_uni);
    rs.max_fl_spacing_mm = S(g);
    if (!automatic || g <= double(opt.max_spacing_mm) || n >= opt.max_directions || iter > 8) break;
    n = std::min(opt.max_directions, int(std::ceil(n * g / double(opt.max_spacing_mm) * 1.02)) + 1);
  }
  rs.uniform_directions = n;
  // Reflex vertices of the offset polygon (counter-clockwise: cross < 0) become extra rays.
  std::vector<double> ang = uni;
  const MatX3<S>& Q = off.loop;
  const Eigen::Index m = Q.rows();
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Vector2d a(double(Q((i + m - 1) % m, 0)), double(Q((i + m - 1) % m, 1)));
    const Eigen::Vector2d b(double(Q(i, 0)), double(Q(i, 1)));
    const Eigen::Vector2d e(double(Q((i + 1) % m, 0)), double(Q((i + 1) % m, 1)));
    const Eigen::Vector2d u = b - a, v = e - b;
    if (u.x() * v.y() - u.y() * v.x() < 0) {
      const Eigen::Vector2d w = b - c;
      if (w.norm() < 1e-12) continue;
      ang.push_back(th0 + planning::detail::wrap_angle(std::atan2(w.y(), w.x()) - th0));
    }
  }
  std::sort(ang.begin(), ang.end());
  std::vector<double> merged;
  merged.reserve(ang.size());
  for (double a : ang)
    if (merged.empty() || a - merged.back() > 1e-9) merged.push_back(a);
  if (merged.size() > 1 && merged.back() - merged.front() > planning::detail::kTwoPi - 1e-9) merged.pop_back();
  if (!crossings(merged, rs.fl_at_ray, fl)) {
    rs.reason = "a push direction from the tooth axis misses the finishing line";
    return rs;
  }
  MatX3<S> layer;
  if (!crossings(merged, layer, off.loop)) {
    rs.reason = "a push direction from the tooth axis misses the first layer (the axis is outside the offset footprint)";
    return rs;
  }
  rs.angle.assign(merged.begin(), merged.end());
  rs.first_layer = layer;
  rs.first_layer.col(2) = rs.fl_at_ray.col(2);   // the finishing line's height along the push direction
  rs.rho_first.resize(rs.angle.size());
  for (std::size_t j = 0; j < rs.angle.size(); ++j)
    rs.rho_first[j] = S((Eigen::Vector2d(double(layer(Eigen::Index(j), 0)), double(layer(Eigen::Index(j), 1))) - c).norm());
  rs.ok = true;
  return rs;
}

template <class S>
struct AxialLayerOptions {
  int layers = 0;                  ///< spiral turns between the finishing line and the top; 0 = from max_layer_step_mm
  S max_layer_step_mm = S(0.1);    ///< largest height step between layers on any ray
  S protection_tolerance_mm = S(1e-6);  ///< clamps shorter than this are not protection points
  int threads = 1;                 ///< worker threads over the rays (the push functor must be thread-safe)
  S max_step_mm = S(0.05);         ///< rows further apart than this are refined (see AxialLayers::extra)
  long long max_points = 0;        ///< > 0: stop (ok = false) once the layers hold more points than this
};

/// The axial layers as a grid of blocks × rays. Block 0 is the first layer (the finishing line
/// offset by r at its height: the shoulder pass), blocks 1..K the spiral turns (on ray j of block b
/// the height parameter is u = b − 1 + j/N, z = z_0 + u/K (z_top − z_0) with z_0 the first layer's
/// height on the ray), block K+1 the top layer
/// (u = K) traversed once more to close the spiral. The path is the blocks in order, then ray 0 of
/// block K+1 again.
template <class S>
struct AxialLayers {
  int rays = 0;
  int turns = 0;                    ///< K
  MatX3<S> points;                  ///< (K+2)·rays × 3, row b·rays + j
  std::vector<S> penetration_mm;    ///< per row: > 0 where the clamp moved the cutter into the design (overlap depth)
  std::vector<char> contact;        ///< per row: 1 where the point is the push-cutter contact
  std::vector<char> cause;          ///< per row: the ProtectionCause where penetration_mm > 0
  std::vector<char> pulled;         ///< per row: 1 where the obstacle limit moved the point inward
  std::vector<S> z_top;             ///< per ray: the top height used
  /// Refinement points after each row (row R is followed by extra[R], then row R+1; the row after
  /// the last is row (K+1)·rays again, closing the top layer): inserted where consecutive rows are
  /// more than the step apart, at intermediate angles (and at every angle refined in the layer
  /// beneath, so each piece of a layer lies in a sector where the layer beneath is straight), each
  /// a push-cutter CL clamped to the layer beneath (first layer: on the offset, dropped onto the
  /// shoulder).
  struct Extra {
    Vec3<S> p = Vec3<S>::Zero();
    S angle = 0;
    bool contact = false;
    S penetration_mm = 0;
    ProtectionCause cause = ProtectionCause::footprint;
    bool pulled = false;   ///< moved inward by the obstacle limit
  };
  std::vector<std::vector<Extra>> extra;
  bool ok = true;                   ///< false: no clear position for some point, or too many points
  std::string reason;
  int missed_contacts = 0;          ///< pushes that found no design (point kept at the layer beneath)
  int pulled_points = 0;            ///< points the obstacle limit moved inward
  int protection_points = 0;
  S max_penetration_mm = 0;
  S max_height_step_mm = 0;         ///< realised largest height step between turns

  Vec3<S> at(int block, int ray) const { return points.row(Eigen::Index(block) * rays + ray).transpose(); }
};

/// Pushes the cutter along every ray at every layer height and clamps against the layer beneath.
/// `overlap(cl)` returns how deep the design reaches into the cutter placed at `cl` (0 when it only
/// touches); it measures the penetration of clamped points, so a clamp that only slides the tip over
/// material level with it (the shoulder under the first turns) is not a protection point.
/// `push(from_xy, to_xy, z)` returns the path parameter λ ∈ [0, 1] of the first contact of the cutter
/// (tip at height z) moving from `from_xy` to `to_xy`, or nullopt for none; it must be safe to call
/// from `threads` threads at once. The push on ray j starts at radius `r_out` (outside the design)
/// and ends at the centre. `z_top` gives the top height per ray (the occluso-axial loop's height for
/// posterior teeth, the top of the tooth for anterior ones). `first_layer_z` (per ray) replaces the
/// first layer's heights when given (e.g. dropped onto the shoulder). Throws InputError for sizes
/// that disagree with the ray set.
namespace planning::detail {

/// Crossing of the ray c + ρ (cos θ, sin θ) with the open polyline P (XY), largest ρ; nullopt if none.
template <class S>
std::optional<double> ray_open_polyline(const std::vector<Vec3<S>>& P, const Eigen::Vector2d& c, double theta) {
  const Eigen::Vector2d d(std::cos(theta), std::sin(theta));
  std::optional<double> best;
  for (std::size_t i = 0; i + 1 < P.size(); ++i) {
    const Eigen::Vector2d a = P[i].template head<2>().template cast<double>() - c;
    const Eigen::Vector2d e = (P[i + 1] - P[i]).template head<2>().template cast<double>();
    const double det = -d.x() * e.y() + d.y() * e.x();
    if (std::abs(det) < 1e-300) continue;
    const double rho = (-a.x() * e.y() + a.y() * e.x()) / det;
    const double t = (d.x() * a.y() - d.y() * a.x()) / det;
    if (t < -1e-9 || t > 1 + 1e-9 || rho < 0) continue;
    if (!best || rho > *best) best = rho;
  }
  return best;
}

template <class F>
void run_parallel(int n, int threads, F&& f) {
  const int T = std::max(1, std::min(threads, n / 8 + 1));
  if (T == 1) {
    f(0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 1; t < T; ++t) pool.emplace_back(f, n * t / T, n * (t + 1) / T);
  f(0, n / T);
  for (auto& th : pool) th.join();
}

}  // namespace planning::detail

/// `drop(xy)` (optional tip height of the cutter lowered onto the design at xy) places the first
/// layer's refinement points on the shoulder. `limit(dir, ρ, z)` (thread-safe) bounds every point by
/// the obstacles around the tooth: it returns the largest ρ' ≤ ρ at which the cutter on the ray from
/// the centre along `dir` at tip height z keeps the clearance from them (ρ itself where nothing is
/// near), or nullopt when no point of the ray does; a point it moves inward is a protection point
/// with cause `neighbour` where the design then reaches into the cutter. The first layer goes through
/// it too, and every layer stays inside the (limited) layer beneath. Where `limit` finds no position,
/// `ok` is false with the reason.
template <class S, class Push, class Overlap, class Drop, class Limit>
  requires std::invocable<Limit&, const Vec2<S>&, S, S>
AxialLayers<S> plan_axial_layers(const RaySet<S>& rs, const std::vector<S>& z_top, S r_out, Push&& push, Overlap&& overlap,
                                 Drop&& drop, Limit&& limit, const AxialLayerOptions<S>& opt = {},
                                 const std::vector<S>* first_layer_z = nullptr) {
  const int N = int(rs.size());
  if (N < 3 || z_top.size() != rs.size()) throw InputError("plan_axial_layers: z_top must hold one height per ray");
  if (first_layer_z && first_layer_z->size() != rs.size()) throw InputError("plan_axial_layers: first_layer_z size");
  AxialLayers<S> L;
  L.rays = N;
  L.z_top = z_top;
  S span = 0;
  // The layers start on the first layer's heights (the finishing line's, or the shoulder's where the
  // first layer was dropped onto it), so the first turns never dip below the shoulder.
  auto base = [&](int j) { return first_layer_z ? (*first_layer_z)[std::size_t(j)] : rs.fl_at_ray(j, 2); };
  for (int j = 0; j < N; ++j) span = std::max(span, z_top[std::size_t(j)] - base(j));
  int K = opt.layers;
  if (K <= 0) K = std::max(1, int(std::ceil(double(span) / double(opt.max_layer_step_mm) - 1e-9)));
  L.turns = K;
  L.max_height_step_mm = span / S(K);
  const Eigen::Index rows = Eigen::Index(K + 2) * N;
  L.points.resize(rows, 3);
  L.penetration_mm.assign(std::size_t(rows), S(0));
  L.contact.assign(std::size_t(rows), 0);
  L.cause.assign(std::size_t(rows), char(ProtectionCause::footprint));
  L.pulled.assign(std::size_t(rows), 0);
  const S ptol = opt.protection_tolerance_mm;
  // The smallest row id (grid rows, then refinement points after row q as rows + q) where `limit`
  // found no position; kNone = none. A minimum, so the same for any thread count.
  constexpr long long kNone = std::numeric_limits<long long>::max();
  std::atomic<long long> stuck{kNone};
  std::atomic<int> pulled{0};
  auto note_stuck = [&](long long row) {
    long long cur = stuck.load();
    while (row < cur && !stuck.compare_exchange_weak(cur, row)) {
    }
  };
  // Applies `limit` to the point at radius rho on direction d, height z. Returns the radius kept;
  // sets `was_pulled`.
  auto bounded = [&](const Vec2<S>& d, S rho, S z, long long row, bool& was_pulled) -> S {
    was_pulled = false;
    const std::optional<S> lim = limit(d, rho, z);
    if (!lim) {
      note_stuck(row);
      return rho;
    }
    if (*lim < rho) {
      was_pulled = true;
      return *lim;
    }
    return rho;
  };
  // Block 0: the first layer, limited by the obstacles (measured where it moves into the design).
  std::vector<S> rho0(static_cast<std::size_t>(N));
  planning::detail::run_parallel(N, opt.threads, [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j) {
      const auto js = std::size_t(j);
      const Vec2<S> d = rs.dir(js);
      const S z = base(j);
      bool moved = false;
      const S rho = bounded(d, rs.rho_first[js], z, j, moved);
      rho0[js] = rho;
      const Vec2<S> xy = rs.centre + rho * d;
      L.points.row(j) << xy.x(), xy.y(), z;
      if (moved) {
        pulled.fetch_add(1, std::memory_order_relaxed);
        L.pulled[js] = 1;
        const S pen = overlap(Vec3<S>(xy.x(), xy.y(), z));
        if (pen > ptol) {
          L.penetration_mm[js] = pen;
          L.cause[js] = char(ProtectionCause::neighbour);
        }
      }
    }
  });
  std::atomic<int> missed{0};
  auto work = [&](int j0, int j1) {
    int miss = 0;
    for (int j = j0; j < j1; ++j) {
      const auto js = std::size_t(j);
      const Vec2<S> d = rs.dir(js);
      const Vec2<S> from = rs.centre + r_out * d;
      const S zfl = base(j);
      const S ztop = std::max(z_top[js], zfl);
      S rho_beneath = rho0[js];
      for (int b = 1; b <= K + 1; ++b) {
        const S u = b <= K ? S(b - 1) + S(j) / S(N) : S(K);
        const S z = zfl + u / S(K) * (ztop - zfl);
        const auto lam = push(from, rs.centre, z);
        S rho = rho_beneath;
        const Eigen::Index row = Eigen::Index(b) * N + j;
        bool clamped = false;
        std::optional<S> rho_c;
        if (lam) {
          rho_c = r_out * (S(1) - *lam);
          if (*rho_c <= rho_beneath) {
            rho = *rho_c;
            L.contact[std::size_t(row)] = 1;
          } else if (*rho_c - rho_beneath > ptol) {
            clamped = true;
          } else {
            L.contact[std::size_t(row)] = 1;   // touching within the tolerance
          }
        } else {
          ++miss;
        }
        bool moved = false;
        rho = bounded(d, rho, z, row, moved);
        if (moved) {
          L.contact[std::size_t(row)] = 0;
          L.pulled[std::size_t(row)] = 1;
          pulled.fetch_add(1, std::memory_order_relaxed);
        }
        // The design reaches into the cutter only where the push touched it further out.
        if ((clamped || moved) && rho_c && *rho_c - rho > ptol) {
          const Vec2<S> xy = rs.centre + rho * d;
          const S pen = overlap(Vec3<S>(xy.x(), xy.y(), z));
          if (pen > ptol) {
            L.penetration_mm[std::size_t(row)] = pen;
            L.cause[std::size_t(row)] = char(moved ? ProtectionCause::neighbour : ProtectionCause::footprint);
          }
        }
        const Vec2<S> xy = rs.centre + rho * d;
        L.points.row(row) << xy.x(), xy.y(), z;
        rho_beneath = rho;
      }
    }
    missed += miss;
  };
  const int T = std::max(1, std::min(opt.threads, N / 16 + 1));
  if (T == 1) {
    work(0, N);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < T; ++t) pool.emplace_back(work, N * t / T, N * (t + 1) / T);
    for (auto& th : pool) th.join();
  }
  // Refinement, block by block (block b reads block b − 1's refinement).
  const Eigen::Vector2d c = rs.centre.template cast<double>();
  const std::size_t R = std::size_t(rows);
  L.extra.assign(R, {});
  auto row_point = [&](std::size_t q) -> Vec3<S> {
    return q < R ? Vec3<S>(L.points.row(Eigen::Index(q)).transpose()) : Vec3<S>(L.points.row(Eigen::Index(K + 1) * N).transpose());
  };
  auto angle_of = [&](std::size_t q, bool next) {
    const std::size_t j = q % std::size_t(N);
    return double(rs.angle[j]) + (next && j == 0 ? planning::detail::kTwoPi : 0.0);
  };
  std::atomic<int> missed2{0};
  std::atomic<long long> extras{0};
  for (int b = 0; b <= K + 1; ++b) {
    planning::detail::run_parallel(N, opt.threads, [&](int j0, int j1) {
      int miss = 0;
      for (int j = j0; j < j1; ++j) {
        const std::size_t q = std::size_t(b) * std::size_t(N) + std::size_t(j);
        const Vec3<S> A = row_point(q), B = row_point(q + 1);
        const double ta = angle_of(q, false), tb = angle_of(q + 1, true);
        std::vector<double> fr;
        const double gap = double((B - A).norm());
        const int n = int(std::ceil(gap / double(opt.max_step_mm) - 1e-12));
        for (int k = 1; k < n; ++k) fr.push_back(double(k) / n);
        if (b > 0)
          for (const auto& e : L.extra[q - std::size_t(N)]) fr.push_back((double(e.angle) - ta) / (tb - ta));
        if (fr.empty()) continue;
        std::sort(fr.begin(), fr.end());
        std::vector<Vec3<S>> beneath;
        if (b > 0) {
          beneath.push_back(row_point(q - std::size_t(N)));
          for (const auto& e : L.extra[q - std::size_t(N)]) beneath.push_back(e.p);
          beneath.push_back(row_point(q - std::size_t(N) + 1));
        }
        auto& out = L.extra[q];
        double last = -1;
        for (const double f : fr) {
          if (!(f > 1e-12 && f < 1 - 1e-12) || f - last < 1e-12) continue;
          last = f;
          typename AxialLayers<S>::Extra e;
          const double th = ta + f * (tb - ta);
          e.angle = S(th);
          const Eigen::Vector2d d(std::cos(th), std::sin(th));
          const Vec2<S> dd = d.template cast<S>();
          const S z = A.z() + S(f) * (B.z() - A.z());
          // Rows of refinement points are numbered after the grid's for the "first failure" report.
          const long long row_id = static_cast<long long>(rows) + static_cast<long long>(q);
          if (b == 0) {
            // On the shoulder: dropped onto it, unless the obstacles pulled a row it lies between
            // inward (into the wall, where a drop would land on the wall's top): then at the rows' height.
            const Vec2<S> xy = A.template head<2>() + S(f) * (B.template head<2>() - A.template head<2>());
            const bool rows_pulled = L.pulled[q] || L.pulled[q + 1];
            const auto zd = rows_pulled ? std::optional<S>() : std::optional<S>(drop(xy));
            const S ze = zd ? *zd : z;
            const Vec2<S> v = xy - rs.centre;
            const S rho_e = v.norm();
            bool moved = false;
            const S rho = rho_e > S(0) ? bounded(Vec2<S>(v / rho_e), rho_e, ze, row_id, moved) : rho_e;
            const Vec2<S> xy2 = moved ? Vec2<S>(rs.centre + rho * (v / rho_e)) : xy;
            e.p = Vec3<S>(xy2.x(), xy2.y(), ze);
            e.contact = bool(zd) && !moved;
            e.pulled = moved || rows_pulled;
            if (moved) pulled.fetch_add(1, std::memory_order_relaxed);
            if (moved || rows_pulled) {   // between pulled rows the chord may lie in the wall too
              const S pen = overlap(e.p);
              if (pen > ptol) {
                e.penetration_mm = pen;
                e.cause = ProtectionCause::neighbour;
              }
            }
          } else {
            const auto rb = planning::detail::ray_open_polyline(beneath, c, th);
            const double rho_b = rb ? *rb
                                    : (1 - f) * (A.template head<2>().template cast<double>() - c).norm() +
                                          f * (B.template head<2>().template cast<double>() - c).norm();
            const auto lam = push(Vec2<S>(rs.centre + r_out * dd), rs.centre, z);
            double rho = rho_b;
            bool clamped = false;
            std::optional<S> rho_c;
            if (lam) {
              rho_c = r_out * (S(1) - *lam);
              if (double(*rho_c) <= rho_b) {
                rho = double(*rho_c);
                e.contact = true;
              } else if (double(*rho_c) - rho_b > double(ptol)) {
                clamped = true;
              } else {
                e.contact = true;
              }
            } else {
              ++miss;
            }
            bool moved = false;
            rho = double(bounded(dd, S(rho), z, row_id, moved));
            if (moved) {
              e.contact = false;
              e.pulled = true;
              pulled.fetch_add(1, std::memory_order_relaxed);
            }
            if ((clamped || moved) && rho_c && double(*rho_c) - rho > double(ptol)) {
              const Vec2<S> xy = (c + rho * d).template cast<S>();
              const S pen = overlap(Vec3<S>(xy.x(), xy.y(), z));
              if (pen > ptol) {
                e.penetration_mm = pen;
                e.cause = moved ? ProtectionCause::neighbour : ProtectionCause::footprint;
              }
            }
            const Eigen::Vector2d xy = c + rho * d;
            e.p = Vec3<S>(S(xy.x()), S(xy.y()), z);
          }
          out.push_back(e);
        }
        extras.fetch_add(static_cast<long long>(out.size()), std::memory_order_relaxed);
      }
      missed2 += miss;
    });
    // A plan whose refinement runs away (points inherited layer after layer) stops here.
    if (opt.max_points > 0 && static_cast<long long>(rows) + extras.load() > opt.max_points) {
      L.ok = false;
      L.reason = "the axial layers exceed " + std::to_string(opt.max_points) + " points (" + std::to_string(rows + extras.load()) +
                 " after " + std::to_string(b + 1) + " of " + std::to_string(K + 2) + " layers)";
      return L;
    }
  }
  L.missed_contacts = missed.load() + missed2.load();
  L.pulled_points = pulled.load();
  if (stuck.load() != kNone) {
    const long long r = stuck.load();
    const long long grid = r < static_cast<long long>(rows) ? r : r - static_cast<long long>(rows);
    const int blk = int(grid / N), ray = int(grid % N);
    L.ok = false;
    L.reason = "no position on ray " + std::to_string(ray) + " (" + std::to_string(double(rs.angle[std::size_t(ray)]) * 180 / planning::detail::kPi) +
               " deg) of axial layer " + std::to_string(blk) + " keeps the bur clear of the obstacles (they reach over the tooth axis)";
  }
  auto count = [&](S p) {
    if (p > 0) {
      ++L.protection_points;
      L.max_penetration_mm = std::max(L.max_penetration_mm, p);
    }
  };
  for (const S p : L.penetration_mm) count(p);
  for (const auto& ex : L.extra)
    for (const auto& e : ex) count(e.penetration_mm);
  return L;
}

/// `plan_axial_layers` without obstacles.
template <class S, class Push, class Overlap, class Drop>
AxialLayers<S> plan_axial_layers(const RaySet<S>& rs, const std::vector<S>& z_top, S r_out, Push&& push, Overlap&& overlap,
                                 Drop&& drop, const AxialLayerOptions<S>& opt = {},
                                 const std::vector<S>* first_layer_z = nullptr) {
  return plan_axial_layers(rs, z_top, r_out, push, overlap, drop,
                           [](const Vec2<S>&, S rho, S) { return std::optional<S>(rho); }, opt, first_layer_z);
}

}  // namespace toothprep
