#pragma once
// Shared helpers of the safety tests: synthetic toolpaths (rings around a tooth) and small meshes.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/planning/toolpath.hpp"
#include "toothprep/pose/yaw_frame.hpp"

namespace safety_test {

using namespace toothprep;

/// A square sheet z = 0, [-L, L]², n×n cells, normals +z.
inline TriMesh<double> sheet(double L, int n, double z = 0) {
  TriMesh<double> m;
  m.V.resize((n + 1) * (n + 1), 3);
  m.F.resize(2 * n * n, 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) m.V.row(i * (n + 1) + j) << -L + 2 * L * i / n, -L + 2 * L * j / n, z;
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
      m.F.row(f++) << a, c, b;
      m.F.row(f++) << b, c, d;
    }
  return m;
}

/// A ring toolpath in the tooth frame of `prepared_T` (a mesh already in the tooth frame): at height z,
/// `n` points at the prepared surface's largest radius in each direction (±0.4 mm in z) plus `offset`,
/// feed mm/s, several turns. Yaw framed (outward).
inline Toolpath<double> ring_around(const TriMesh<double>& prepared_T, const Isometry3<double>& X_ST, double z,
                                    double offset, int n, int turns = 1, double feed = 1.0) {
  const int bins = 72;
  std::vector<double> rmax(bins, 0.0);
  for (Eigen::Index i = 0; i < prepared_T.V.rows(); ++i) {
    const Vec3<double> p = prepared_T.V.row(i).transpose();
    if (std::abs(p.z() - z) > 0.4) continue;
    double a = std::atan2(p.y(), p.x());
    if (a < 0) a += 2 * std::numbers::pi;
    const int b = std::min(bins - 1, static_cast<int>(a / (2 * std::numbers::pi) * bins));
    rmax[static_cast<std::size_t>(b)] = std::max(rmax[static_cast<std::size_t>(b)], std::hypot(p.x(), p.y()));
  }
  Toolpath<double> path;
  path.X_ST = X_ST;
  double t = 0;
  for (int k = 0; k < n * turns; ++k) {
    const double a = 2 * std::numbers::pi * (k % n) / n;
    const double u = a / (2 * std::numbers::pi) * bins;
    const int b0 = static_cast<int>(std::floor(u)) % bins, b1 = (b0 + 1) % bins;
    const double w = u - std::floor(u);
    const double r = (1 - w) * rmax[static_cast<std::size_t>(b0)] + w * rmax[static_cast<std::size_t>(b1)] + offset;
    ToolpathPoint<double> p;
    p.p_T << r * std::cos(a), r * std::sin(a), z;
    if (!path.points.empty()) t += (p.p_T - path.points.back().p_T).norm() / feed;
    p.time_s = t;
    p.feed_mm_s = feed;
    p.segment = Segment::axial;
    path.points.push_back(p);
  }
  pose::yaw_frame(path);
  return path;
}

}  // namespace safety_test
