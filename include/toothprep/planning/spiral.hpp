#pragma once
/// \file
/// Spirals without retracts: (1) the angular spiral interpolation that joins consecutive closed
/// layers sampled on common rays, and (2) the outside-in spiral guide path over a star-shaped region
/// (the occlusal surface inside the occluso-axial loop), from which the cutter is dropped.
///
/// Both run counter-clockwise seen from +z of the tooth frame (increasing polar angle).

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/planning/detail/polar.hpp"

namespace toothprep {

/// One point of a joined spiral: `layer` is the turn's lower layer k (the turn runs k → k+1; the
/// closing loops carry their own layer), `ray` the common ray index j.
template <class S>
struct SpiralPoint {
  Vec3<S> p = Vec3<S>::Zero();
  int layer = 0;
  int ray = 0;
  S blend = 0;   ///< fraction of the way from layer k to layer k+1 (0 on full loops)
};

template <class S>
struct SpiralJoinOptions {
  bool full_first_loop = true;   ///< traverse layer 0 once completely before spiralling up
  bool full_last_loop = true;    ///< close with one complete loop on the last layer
};

/// Joins K layers, each #N×3 with row j on the common ray j (same N for all), into one path: within
/// the turn from layer k to k+1 the point on ray j is L_k[j] + (j/N)(L_{k+1}[j] − L_k[j]), so height
/// and radius blend linearly in angle over one turn and the turn ends exactly on L_{k+1}[0]. Optional
/// full loops on the first and last layers. One layer gives one closed loop (N+1 points, the start
/// repeated at the end); K layers give N·(K−1) + 1 spiral points plus N for each full loop.
/// Throws InputError when the layers differ in size or have fewer than 3 rays.
template <class S>
std::vector<SpiralPoint<S>> spiral_join_layers(const std::vector<MatX3<S>>& layers,
                                               const SpiralJoinOptions<S>& opt = {}) {
  std::vector<SpiralPoint<S>> out;
  if (layers.empty()) return out;
  const Eigen::Index N = layers.front().rows();
  if (N < 3) throw InputError("spiral_join_layers: layers need at least 3 rays");
  for (const auto& L : layers)
    if (L.rows() != N) throw InputError("spiral_join_layers: layers have different ray counts");
  const int K = static_cast<int>(layers.size());
  auto row = [&](int k, Eigen::Index j) -> Vec3<S> { return layers[std::size_t(k)].row(j).transpose(); };
  out.reserve(std::size_t(N) * std::size_t(K + 1) + 1);
  if (opt.full_first_loop || K == 1)
    for (Eigen::Index j = 0; j < N; ++j) out.push_back({row(0, j), 0, int(j), S(0)});
  for (int k = 0; k + 1 < K; ++k)
    for (Eigen::Index j = 0; j < N; ++j) {
      const S t = S(j) / S(N);
      out.push_back({row(k, j) + t * (row(k + 1, j) - row(k, j)), k, int(j), t});
    }
  out.push_back({row(K - 1, 0), K - 1, 0, S(0)});
  if (opt.full_last_loop && K > 1) {
    for (Eigen::Index j = 1; j < N; ++j) out.push_back({row(K - 1, j), K - 1, int(j), S(0)});
    out.push_back({row(K - 1, 0), K - 1, 0, S(0)});
  }
  return out;
}

/// A pole for the spiral over the region enclosed by the closed loop B (#P×3, XY used): `preferred`
/// (the tooth axis) when it lies inside B, else B's area centroid when that does, else the inside point
/// farthest from B on a grid over B's box (the pole of inaccessibility, to within a grid cell). An
/// occlusal table seen along a tilted insertion axis can lie beside the axis of the finishing line: the
/// spiral then turns about a point of the table itself. nullopt when B encloses no area.
template <class S>
std::optional<Vec2<S>> spiral_centre(const MatX3<S>& B, const Vec2<S>& preferred, int grid = 64) {
  using planning::detail::distance_xy;
  using planning::detail::inside_xy;
  if (B.rows() < 3) return std::nullopt;
  const MatX3<double> P = B.template cast<double>();
  const auto inside = [&](const Eigen::Vector2d& q) { return inside_xy(P, q) && distance_xy(P, q) > 1e-6; };
  if (inside(preferred.template cast<double>())) return preferred;
  double a2 = 0;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector2d u = P.row(i).head<2>().transpose(), v = P.row((i + 1) % P.rows()).head<2>().transpose();
    const double cr = u.x() * v.y() - v.x() * u.y();
    a2 += cr;
    m += cr * (u + v);
  }
  if (std::abs(a2) < 1e-12) return std::nullopt;
  const Eigen::Vector2d centroid = m / (3 * a2);
  if (inside(centroid)) return centroid.template cast<S>();
  const Eigen::Vector2d lo = P.colwise().minCoeff().head<2>().transpose(), hi = P.colwise().maxCoeff().head<2>().transpose();
  std::optional<Eigen::Vector2d> best;
  double best_d = 0;
  for (int i = 0; i <= grid; ++i)
    for (int j = 0; j <= grid; ++j) {
      const Eigen::Vector2d q = lo + Eigen::Vector2d(double(i) / grid * (hi.x() - lo.x()), double(j) / grid * (hi.y() - lo.y()));
      if (!inside_xy(P, q)) continue;
      const double d = distance_xy(P, q);
      if (d > best_d) best_d = d, best = q;
    }
  if (!best) return std::nullopt;
  return best->template cast<S>();
}

template <class S>
struct SpiralGuideOptions {
  S step_over_mm = S(0.1);     ///< largest radial distance between consecutive turns
  S spacing_mm = S(0.05);      ///< largest XY distance between consecutive guide points
  Vec2<S> centre = Vec2<S>::Zero();   ///< pole of the spiral, tooth frame XY (the tooth axis)
  S start_angle_rad = S(0);    ///< polar angle of the first point
  bool outer_loop = true;      ///< start with one complete loop on the boundary itself
};

/// A guide point: XY in the tooth frame, its turn (0 = the boundary loop when `outer_loop`), its
/// polar angle and its scale s ∈ [0, 1] of the boundary radius.
template <class S>
struct GuidePoint {
  Vec2<S> xy = Vec2<S>::Zero();
  int ring = 0;
  S angle_rad = 0;
  S scale = 1;
};

template <class S>
struct SpiralGuideResult {
  bool ok = false;
  std::vector<GuidePoint<S>> points;
  int turns = 0;               ///< spiral turns from the boundary to the centre
  S max_step_over_mm = 0;      ///< the largest radial distance between turns actually used
  std::string reason;
};

/// Outside-in spiral over the region enclosed by the closed loop B (#P×3, tooth frame, star-shaped
/// about `centre`; the outer envelope is used otherwise). With ρ_B(θ) the boundary's polar radius,
/// the spiral is c + s(φ) ρ_B(θ0 + φ) (cos, sin), s falling linearly from 1 to 0 over T = ⌈max ρ_B /
/// step_over⌉ turns, so consecutive turns are ρ_B(θ)/T ≤ step_over apart on every ray; it ends at the
/// centre. Turn t has ⌈2π max ρ_B s_t / spacing⌉ samples, so consecutive XY distances are about
/// `spacing` or less (more only where ρ_B changes steeply with angle; the planner's densification
/// enforces its step exactly). ρ_B is read from a table of the exact crossings on ⌈2π max ρ_B /
/// spacing⌉ (≥ 64) rays, linearly interpolated in angle; the outer loop lies exactly on those rays. `ok` is false (with a reason) when the centre lies
/// outside B so that some ray misses it. Throws InputError for non-positive step-over or spacing.
template <class S>
SpiralGuideResult<S> spiral_guide_path(const MatX3<S>& B, const SpiralGuideOptions<S>& opt = {}) {
  if (!(opt.step_over_mm > 0) || !(opt.spacing_mm > 0))
    throw InputError("spiral_guide_path: step_over_mm and spacing_mm must be positive");
  SpiralGuideResult<S> res;
  if (B.rows() < 3) {
    res.reason = "the occlusal boundary has fewer than 3 points";
    return res;
  }
  const Eigen::Vector2d c = opt.centre.template cast<double>();
  // Table of boundary radii on M0 rays.
  double rmax = 0;
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    rmax = std::max(rmax, (Eigen::Vector2d(double(B(i, 0)), double(B(i, 1))) - c).norm());
  const double sp = double(opt.spacing_mm);
  const int M0 = std::max(64, int(std::ceil(planning::detail::kTwoPi * rmax / sp)));
  std::vector<double> table(std::size_t(M0) + 1);
  const double th0 = double(opt.start_angle_rad);
  for (int j = 0; j < M0; ++j) {
    const double th = th0 + planning::detail::kTwoPi * j / M0;
    const auto hit = planning::detail::outermost_crossing(B, c, Eigen::Vector2d(std::cos(th), std::sin(th)));
    if (!hit || !(hit->rho > 0)) {
      res.reason = "the spiral centre lies outside the occlusal boundary (a ray from it misses the boundary)";
      return res;
    }
    table[std::size_t(j)] = hit->rho;
  }
  table[std::size_t(M0)] = table[0];
  rmax = *std::max_element(table.begin(), table.end());
  auto rho_at = [&](double phi) {  // phi in [0, 2π) from th0
    const double u = planning::detail::wrap_angle(phi) / planning::detail::kTwoPi * M0;
    const int j = std::min(M0 - 1, int(std::floor(u)));
    const double f = u - j;
    return (1 - f) * table[std::size_t(j)] + f * table[std::size_t(j + 1)];
  };
  const int T = std::max(1, int(std::ceil(rmax / double(opt.step_over_mm))));
  res.turns = T;
  res.max_step_over_mm = S(rmax / T);
  auto emit = [&](double phi, double s, int ring) {
    const double rho = s * rho_at(phi);
    const double th = th0 + phi;
    res.points.push_back({Vec2<S>(S(c.x() + rho * std::cos(th)), S(c.y() + rho * std::sin(th))), ring,
                          S(planning::detail::wrap_angle(th)), S(s)});
  };
  int ring0 = 0;
  if (opt.outer_loop) {
    for (int j = 0; j < M0; ++j) emit(planning::detail::kTwoPi * j / M0, 1.0, 0);
    ring0 = 1;
  }
  for (int t = 0; t < T; ++t) {
    const double s_t = 1.0 - double(t) / T;
    const int Mt = std::max(8, int(std::ceil(planning::detail::kTwoPi * rmax * s_t / sp)));
    for (int j = 0; j < Mt; ++j) {
      const double f = double(j) / Mt;
      emit(planning::detail::kTwoPi * f, s_t - f / T, ring0 + t);
    }
  }
  res.points.push_back({Vec2<S>(S(c.x()), S(c.y())), ring0 + T, S(th0), S(0)});
  res.ok = true;
  return res;
}

}  // namespace toothprep
