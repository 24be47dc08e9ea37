#pragma once
// Smooth closed test meshes for the simulation tests: icospheres and a deformed, tooth-sized blob.
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"

namespace sim_test {

using toothprep::TriMesh;
using toothprep::Vec3;

/// Unit icosphere subdivided `levels` times (20·4^levels faces), outward counter-clockwise faces.
inline TriMesh<double> unit_icosphere(int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3<double>> V = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : V) v.normalize();
  std::vector<std::array<int, 3>> F = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                       {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                       {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      V.push_back((V[a] + V[b]).normalized());
      const int id = static_cast<int>(V.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> G;
    for (const auto& f : F) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      G.push_back({f[0], a, c});
      G.push_back({f[1], b, a});
      G.push_back({f[2], c, b});
      G.push_back({a, b, c});
    }
    F.swap(G);
  }
  TriMesh<double> m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) << F[f][0], F[f][1], F[f][2];
  return m;
}

/// The unit icosphere mapped by a smooth radial function: an asymmetric, tooth-sized blob (about
/// 10 × 9 × 7 mm) with bumps, so that no rigid motion maps it onto itself.
inline TriMesh<double> blob(int levels) {
  TriMesh<double> m = unit_icosphere(levels);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Vec3<double> u = m.V.row(i).transpose();
    const double r = 1 + 0.12 * u.x() * u.y() + 0.08 * std::sin(3 * u.x() + 1) * u.z() + 0.05 * u.x() * u.x() * u.x();
    m.V.row(i) = Vec3<double>(5.0 * r * u.x(), 4.5 * r * u.y(), 3.5 * r * u.z() + 4.0).transpose();
  }
  return m;
}

/// Area-weighted vertex normals.
inline toothprep::MatX3<double> vertex_normals(const TriMesh<double>& m) {
  toothprep::MatX3<double> N = toothprep::MatX3<double>::Zero(m.V.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec3<double> a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Vec3<double> n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) N.row(m.F(f, k)) += n.transpose();
  }
  for (Eigen::Index i = 0; i < N.rows(); ++i) N.row(i).normalize();
  return N;
}

/// Signed volume of a closed mesh (divergence theorem), mm³.
inline double mesh_volume(const TriMesh<double>& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec3<double> a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

}  // namespace sim_test
