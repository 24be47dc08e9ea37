#pragma once
/// \file
/// Private: Fibonacci sphere points, cube-map binning of unit vectors, tangent bases.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include <Eigen/Core>

namespace toothprep::analysis::detail {

/// n points spread evenly over the unit sphere (the golden-angle spiral), deterministic.
inline std::vector<Eigen::Vector3d> fibonacci_sphere(int n) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(static_cast<std::size_t>(std::max(n, 0)));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    p.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return p;
}

/// Cell of a unit vector on a cube map with R×R cells per cube face (6R² cells in all).
inline int cube_cell(const Eigen::Vector3d& n, int R) {
  int a = 0;
  if (std::abs(n.y()) > std::abs(n[a])) a = 1;
  if (std::abs(n.z()) > std::abs(n[a])) a = 2;
  const double m = std::abs(n[a]);
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  auto idx = [&](double t) { return std::clamp(static_cast<int>((t / m + 1.0) * 0.5 * R), 0, R - 1); };
  const int side = 2 * a + (n[a] < 0 ? 1 : 0);
  return (side * R + idx(n[b])) * R + idx(n[c]);
}

/// An orthonormal pair spanning the plane orthogonal to unit z (deterministic, continuous away from ±x).
inline void tangent_basis(const Eigen::Vector3d& z, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d ref = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  e1 = (ref - ref.dot(z) * z).normalized();
  e2 = z.cross(e1);
}

}  // namespace toothprep::analysis::detail
