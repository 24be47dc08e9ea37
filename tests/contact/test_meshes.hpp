#pragma once
// Meshes for the contact tests and benchmarks: hand-made analytic pieces and seeded random meshes.
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::testing {

template <class S>
TriMesh<S> from_lists(const std::vector<std::array<double, 3>>& V, const std::vector<std::array<int, 3>>& F) {
  TriMesh<S> m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) << S(V[i][0]), S(V[i][1]), S(V[i][2]);
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) << F[i][0], F[i][1], F[i][2];
  return m;
}

/// A quad (two triangles) with corners p0, p1, p2, p3 in order.
template <class S>
TriMesh<S> quad(std::array<double, 3> p0, std::array<double, 3> p1, std::array<double, 3> p2, std::array<double, 3> p3) {
  return from_lists<S>({p0, p1, p2, p3}, {{0, 1, 2}, {0, 2, 3}});
}

/// A closed surface of revolution-like grid: f(theta, phi) -> point; theta ∈ [0, π] pole to pole.
template <class S, class Fn>
TriMesh<S> polar_grid(int nu, int nv, Fn&& f) {
  std::vector<std::array<double, 3>> V;
  std::vector<std::array<int, 3>> F;
  const double pi = 3.14159265358979323846;
  V.push_back(f(0.0, 0.0));
  V.push_back(f(pi, 0.0));
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) V.push_back(f(pi * j / nv, 2 * pi * i / nu));
  auto id = [&](int j, int i) { return 2 + (j - 1) * nu + (i % nu); };
  for (int i = 0; i < nu; ++i) F.push_back({0, id(1, i), id(1, i + 1)});
  for (int j = 1; j < nv - 1; ++j)
    for (int i = 0; i < nu; ++i) {
      F.push_back({id(j, i), id(j + 1, i), id(j + 1, i + 1)});
      F.push_back({id(j, i), id(j + 1, i + 1), id(j, i + 1)});
    }
  for (int i = 0; i < nu; ++i) F.push_back({1, id(nv - 1, i + 1), id(nv - 1, i)});
  return from_lists<S>(V, F);
}

template <class S>
TriMesh<S> sphere(double radius, std::array<double, 3> c, int nu, int nv) {
  return polar_grid<S>(nu, nv, [&](double th, double ph) {
    return std::array<double, 3>{c[0] + radius * std::sin(th) * std::cos(ph), c[1] + radius * std::sin(th) * std::sin(ph),
                                 c[2] + radius * std::cos(th)};
  });
}

/// A synthetic molar-like closed crown about the z axis: an ellipsoid 10 × 9 × 8 mm with four cusps on
/// top and a lobed waist. ~2·nu·(nv−1) faces.
template <class S>
TriMesh<S> synthetic_tooth(int nu, int nv) {
  return polar_grid<S>(nu, nv, [](double th, double ph) {
    const double s = 1 + 0.06 * std::sin(4 * ph) * std::pow(std::sin(2 * th), 2);
    const double cusp = std::max(0.0, std::cos(th));
    return std::array<double, 3>{5 * s * std::sin(th) * std::cos(ph), 4.5 * s * std::sin(th) * std::sin(ph),
                                 4 * std::cos(th) + 0.8 * std::cos(4 * ph) * cusp * cusp * cusp + 4};
  });
}

/// Seeded random triangle soup in a 10 mm cube.
template <class S>
TriMesh<S> soup(int nf, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> c(-5, 5), d(-1, 1);
  std::vector<std::array<double, 3>> V;
  std::vector<std::array<int, 3>> F;
  for (int f = 0; f < nf; ++f) {
    const double cx = c(rng), cy = c(rng), cz = c(rng) + 4;
    for (int k = 0; k < 3; ++k) V.push_back({cx + d(rng), cy + d(rng), cz + d(rng)});
    F.push_back({3 * f, 3 * f + 1, 3 * f + 2});
  }
  return from_lists<S>(V, F);
}

}  // namespace toothprep::testing
