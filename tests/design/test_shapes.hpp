#pragma once
// Synthetic teeth for the design tests: closed surfaces of revolution with elliptical sections,
// built from a profile (r, z) running from a bottom pole (r = 0) to a top pole (r = 0).
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"

namespace design_test {

namespace tp = toothprep;

/// Closed surface of revolution about +z: profile points (r_i, z_i) from the bottom pole to the top
/// pole (first and last r must be 0), `n` points per ring, section (a·r cos θ, b·r sin θ). Outward
/// normals (the quads run up and counter-clockwise about +z). Ring vertices at θ = phase + 2πj/n.
inline tp::TriMesh<double> revolve(const std::vector<std::pair<double, double>>& profile, int n, double a = 1.0, double b = 1.0, double phase = 0.0) {
  tp::TriMesh<double> m;
  const int rings = int(profile.size()) - 2;  // without the poles
  m.V.resize(Eigen::Index(rings) * n + 2, 3);
  const int bottom = rings * n, top = rings * n + 1;
  for (int i = 0; i < rings; ++i) {
    const auto [r, z] = profile[std::size_t(i + 1)];
    for (int j = 0; j < n; ++j) {
      const double t = phase + 2 * std::numbers::pi * j / n;
      m.V.row(Eigen::Index(i) * n + j) << a * r * std::cos(t), b * r * std::sin(t), z;
    }
  }
  m.V.row(bottom) << 0, 0, profile.front().second;
  m.V.row(top) << 0, 0, profile.back().second;
  std::vector<std::array<int, 3>> F;
  for (int j = 0; j < n; ++j) {
    const int jn = (j + 1) % n;
    F.push_back({bottom, jn, j});
    for (int i = 0; i + 1 < rings; ++i) {
      const int p = i * n + j, q = i * n + jn, r = (i + 1) * n + jn, s = (i + 1) * n + j;
      F.push_back({p, q, r});
      F.push_back({p, r, s});
    }
    F.push_back({(rings - 1) * n + j, (rings - 1) * n + jn, top});
  }
  m.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) m.F.row(Eigen::Index(f)) << F[f][0], F[f][1], F[f][2];
  return m;
}

/// Samples r(z) on [z0, z1] every `dz` (both ends included), appending (r, z) to `out`.
template <class F>
void sample(std::vector<std::pair<double, double>>& out, double z0, double z1, double dz, F r) {
  const int k = std::max(1, int(std::ceil((z1 - z0) / dz)));
  for (int i = 0; i <= k; ++i) {
    const double z = z0 + (z1 - z0) * i / k;
    if (!out.empty() && std::abs(out.back().second - z) < 1e-12 && std::abs(out.back().first - r(z)) < 1e-12) continue;
    out.push_back({r(z), z});
  }
}

/// The crown part of the profiles below, from the cemento-enamel junction (z = 0, r = 4) up: the
/// cervical third bulges to r = 5 at z = 3 (height of contour), narrows to 4.3 at z = 6.5, then a
/// cusp ridge at z = 7.2 and a fossa at 6.6 on the axis.
inline void crown_profile(std::vector<std::pair<double, double>>& p) {
  sample(p, 0.0, 3.0, 0.2, [](double z) { return 4.0 + std::sin(std::numbers::pi * z / 6); });
  sample(p, 3.0, 6.5, 0.2, [](double z) { return 5.0 - 0.7 * ((z - 3) / 3.5) * ((z - 3) / 3.5); });
  for (const auto& q : std::vector<std::pair<double, double>>{{4.0, 6.85}, {3.5, 7.1}, {3.0, 7.2}, {2.5, 7.1}, {2.0, 6.95}, {1.5, 6.8}, {1.0, 6.7}, {0.5, 6.62}, {0.0, 6.6}}) p.push_back(q);
}

/// A whole single-rooted tooth, long axis +z: a root tapering from r = 4 at the cemento-enamel
/// junction (CEJ, z = 0) to a rounded apex at z = −12.5, the crown of `crown_profile` above (crown
/// height 7.2 mm from the CEJ to the cusp ridge). Sections are ellipses 1.1 × 0.95 (mesiodistal x,
/// buccolingual y): 11 mm × 9.5 mm at the height of contour.
inline tp::TriMesh<double> whole_tooth(int n = 96) {
  std::vector<std::pair<double, double>> p{{0.0, -12.5}};
  sample(p, -12.4, -12.0, 0.1, [](double z) { return std::sqrt(std::max(0.0, 1.0 - (z + 12.0) * (z + 12.0) / 0.25)) * 1.0; });
  sample(p, -12.0, 0.0, 0.25, [](double z) { return 1.0 + 3.0 * (z + 12.0) / 12.0; });
  crown_profile(p);
  return revolve(p, n, 1.1, 0.95);
}

/// The same tooth's crown as a scan segmentation gives it: cut at the CEJ and capped flat there.
inline tp::TriMesh<double> capped_crown(int n = 96) {
  std::vector<std::pair<double, double>> p{{0.0, 0.0}, {2.0, 0.0}, {3.5, 0.0}};
  crown_profile(p);
  return revolve(p, n, 1.1, 0.95);
}

/// A whole "tooth" without a cervical constriction: a straight cylinder r = 4, 20 mm long, with
/// rounded ends (its cross-section profile has no knee).
inline tp::TriMesh<double> peg(int n = 64) {
  std::vector<std::pair<double, double>> p{{0.0, -10.0}};
  sample(p, -9.8, -8.0, 0.2, [](double z) { return 4.0 * std::sqrt(std::max(0.0, 1.0 - (z + 8) * (z + 8) / 4.0)); });
  sample(p, -8.0, 8.0, 0.25, [](double) { return 4.0; });
  sample(p, 8.0, 9.8, 0.2, [](double z) { return 4.0 * std::sqrt(std::max(0.0, 1.0 - (z - 8) * (z - 8) / 4.0)); });
  p.push_back({0.0, 10.0});
  return revolve(p, n);
}

/// Applies X to every vertex.
inline tp::TriMesh<double> moved(tp::TriMesh<double> m, const Eigen::Isometry3d& X) {
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) = (X * Eigen::Vector3d(m.V.row(i).transpose())).transpose();
  return m;
}

}  // namespace design_test
