#pragma once
/// \file
/// Private helpers: closed loops seen in polar coordinates about a centre in the tooth frame's XY
/// plane. Rays are θ ↦ c + ρ (cos θ, sin θ); a loop's polar radius at θ is its outermost crossing
/// with the ray (so a loop that is not star-shaped about c is read by its outer envelope).
/// All arithmetic in double.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include "toothprep/core/eigen_types.hpp"

namespace toothprep::planning::detail {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2 * std::numbers::pi;

/// Angle in [0, 2π).
inline double wrap_angle(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a;
}

/// The outermost crossing of the ray c + ρ d (ρ ≥ 0, d unit) with the closed polyline P (rows x, y,
/// z; first point not repeated). `edge` is the index i of the crossed edge P[i] → P[i+1], `t` its
/// parameter; `z` the height interpolated there.
struct RayCrossing {
  double rho = 0;
  double z = 0;
  Eigen::Index edge = -1;
  double t = 0;
};

template <class Derived>
std::optional<RayCrossing> outermost_crossing(const Eigen::MatrixBase<Derived>& P, const Eigen::Vector2d& c,
                                              const Eigen::Vector2d& d) {
  const Eigen::Index n = P.rows();
  std::optional<RayCrossing> best;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = (i + 1) % n;
    const Eigen::Vector2d a(double(P(i, 0)) - c.x(), double(P(i, 1)) - c.y());
    const Eigen::Vector2d b(double(P(j, 0)) - c.x(), double(P(j, 1)) - c.y());
    const Eigen::Vector2d e = b - a;
    // rho d = a + t e  ->  [d, -e] [rho, t]^T = a
    const double det = -d.x() * e.y() + d.y() * e.x();
    if (std::abs(det) < 1e-300) continue;
    const double rho = (-a.x() * e.y() + a.y() * e.x()) / det;
    const double t = (d.x() * a.y() - d.y() * a.x()) / det;
    if (t < -1e-12 || t > 1 + 1e-12 || rho < 0) continue;
    if (!best || rho > best->rho) {
      const double tc = std::clamp(t, 0.0, 1.0);
      best = RayCrossing{rho, (1 - tc) * double(P(i, 2)) + tc * double(P(j, 2)), i, tc};
    }
  }
  return best;
}

/// The point of the closed polyline P nearest to q in XY (its height interpolated), and the XY distance.
template <class Derived>
std::pair<Eigen::Vector3d, double> nearest_xy(const Eigen::MatrixBase<Derived>& P, const Eigen::Vector2d& q) {
  const Eigen::Index n = P.rows();
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d bp = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = (i + 1) % n;
    const Eigen::Vector3d a = P.row(i).transpose().template cast<double>();
    const Eigen::Vector3d b = P.row(j).transpose().template cast<double>();
    const Eigen::Vector2d e = (b - a).template head<2>();
    const double ee = e.squaredNorm();
    const double t = ee > 0 ? std::clamp((q - a.head<2>()).dot(e) / ee, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d p = a + t * (b - a);
    const double dd = (p.head<2>() - q).squaredNorm();
    if (dd < best) {
      best = dd;
      bp = p;
    }
  }
  return {bp, std::sqrt(best)};
}

/// XY distance from q to the closed polyline P (segments), in mm.
template <class Derived>
double distance_xy(const Eigen::MatrixBase<Derived>& P, const Eigen::Vector2d& q) {
  return nearest_xy(P, q).second;
}

/// Even-odd point-in-polygon test of q against the XY projection of the closed polyline P.
template <class Derived>
bool inside_xy(const Eigen::MatrixBase<Derived>& P, const Eigen::Vector2d& q) {
  const Eigen::Index n = P.rows();
  bool in = false;
  for (Eigen::Index i = 0, j = n - 1; i < n; j = i++) {
    const double xi = double(P(i, 0)), yi = double(P(i, 1)), xj = double(P(j, 0)), yj = double(P(j, 1));
    if ((yi > q.y()) != (yj > q.y())) {
      const double x = xj + (q.y() - yj) * (xi - xj) / (yi - yj);
      if (q.x() < x) in = !in;
    }
  }
  return in;
}

/// Signed area of the XY projection (positive when counter-clockwise seen from +z), mm².
template <class Derived>
double signed_area_xy(const Eigen::MatrixBase<Derived>& P) {
  const Eigen::Index n = P.rows();
  double a = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = (i + 1) % n;
    a += double(P(i, 0)) * double(P(j, 1)) - double(P(j, 0)) * double(P(i, 1));
  }
  return 0.5 * a;
}

/// Evenly spaced ray angles θ_j = θ0 + 2π j / n, j = 0..n-1.
inline std::vector<double> ray_angles(int n, double theta0 = 0) {
  std::vector<double> a(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) a[static_cast<std::size_t>(j)] = theta0 + kTwoPi * j / n;
  return a;
}

}  // namespace toothprep::planning::detail
