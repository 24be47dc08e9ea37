#pragma once
// Synthetic prepared teeth for the planning tests: surfaces of revolution (optionally stretched into
// an ellipse) with a shoulder, a tapered axial wall and an occlusal table, open at the finishing line.

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::test {

/// Profile points (r, z) from the finishing line (first) inward to the axis (last, r = 0).
/// The surface is x = sx·r cos θ, y = sy·r sin θ, z, with n_theta segments around; the last
/// profile point (on the axis) becomes a single apex vertex. Faces wind so normals point outward.
inline TriMesh<double> revolved(const std::vector<std::array<double, 2>>& prof, int n_theta, double sx = 1, double sy = 1) {
  TriMesh<double> m;
  const int np = int(prof.size());
  const int rings = np - 1;  // the last point is the apex
  m.V.resize(rings * n_theta + 1, 3);
  for (int k = 0; k < rings; ++k)
    for (int j = 0; j < n_theta; ++j) {
      const double t = 2 * std::numbers::pi * j / n_theta;
      m.V.row(k * n_theta + j) << sx * prof[std::size_t(k)][0] * std::cos(t), sy * prof[std::size_t(k)][0] * std::sin(t),
          prof[std::size_t(k)][1];
    }
  const int apex = rings * n_theta;
  m.V.row(apex) << 0, 0, prof.back()[1];
  std::vector<std::array<int, 3>> F;
  for (int k = 0; k + 1 < rings; ++k)
    for (int j = 0; j < n_theta; ++j) {
      const int a = k * n_theta + j, b = k * n_theta + (j + 1) % n_theta;
      const int c = (k + 1) * n_theta + j, d = (k + 1) * n_theta + (j + 1) % n_theta;
      // Ring k is outside/below ring k+1; outward normal for counter-clockwise θ.
      F.push_back({a, b, d});
      F.push_back({a, d, c});
    }
  for (int j = 0; j < n_theta; ++j) F.push_back({(rings - 1) * n_theta + j, (rings - 1) * n_theta + (j + 1) % n_theta, apex});
  m.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) m.F.row(Eigen::Index(f)) << F[f][0], F[f][1], F[f][2];
  return m;
}

/// A molar-like preparation: finishing line radius 4 at z = 0, a 1 mm shoulder, an axial wall
/// tapering from r = 3 to r = 2.6 over 4 mm (z = 0.02 … 4), a 45° bevel to r = 2.2 at z = 4.4 and a
/// flat occlusal table with a shallow central fossa (z 4.4 → 4.2 at the centre).
inline std::vector<std::array<double, 2>> molar_profile() {
  std::vector<std::array<double, 2>> p{{4.0, 0.0}, {3.5, 0.0}, {3.0, 0.0}};
  for (int i = 1; i <= 20; ++i) p.push_back({3.0 - 0.4 * i / 20.0, 4.0 * i / 20.0});
  p.push_back({2.4, 4.2});
  p.push_back({2.2, 4.4});
  for (int i = 1; i <= 10; ++i) p.push_back({2.2 * (1 - i / 10.0), 4.4 - 0.2 * i / 10.0});
  return p;
}

/// A closed axis-aligned box from `lo` to `hi`, faces wound outward.
inline TriMesh<double> box(std::array<double, 3> lo, std::array<double, 3> hi) {
  TriMesh<double> m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << (i & 1 ? hi[0] : lo[0]), (i & 2 ? hi[1] : lo[1]), (i & 4 ? hi[2] : lo[2]);
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,   // z = lo
      4, 5, 6, 5, 7, 6,      // z = hi
      0, 1, 4, 1, 5, 4,      // y = lo
      2, 6, 3, 3, 6, 7,      // y = hi
      0, 4, 2, 2, 4, 6,      // x = lo
      1, 3, 5, 3, 7, 5;      // x = hi
  return m;
}

}  // namespace toothprep::test
