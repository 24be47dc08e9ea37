#pragma once
// Small synthetic meshes with analytic truths for the analysis tests (the phantom generator gives
// the realistic cases). Everything in mm.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "toothprep/mesh.hpp"

namespace toothprep::test {

/// A profile point of a surface of revolution: radius r, height z.
struct RZ { double r, z; };

/// Revolves a profile (ordered from the finishing line inward/upward; a last point with r = 0 becomes
/// one apex vertex) about +z with n angular samples. Faces point out of the material.
inline TriMesh<double> revolve(const std::vector<RZ>& prof, int n) {
  const bool apex = prof.back().r == 0.0;
  const int rings = static_cast<int>(prof.size()) - (apex ? 1 : 0);
  TriMesh<double> m;
  m.V.resize(rings * n + (apex ? 1 : 0), 3);
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < n; ++j) {
      const double t = 2 * std::numbers::pi * j / n;
      m.V.row(i * n + j) << prof[i].r * std::cos(t), prof[i].r * std::sin(t), prof[i].z;
    }
  if (apex) m.V.row(rings * n) << 0, 0, prof.back().z;
  std::vector<std::array<int, 3>> F;
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * n + j, b = i * n + (j + 1) % n, c = (i + 1) * n + (j + 1) % n, d = (i + 1) * n + j;
      F.push_back({a, b, c});
      F.push_back({a, c, d});
    }
  if (apex)
    for (int j = 0; j < n; ++j) F.push_back({(rings - 1) * n + j, (rings - 1) * n + (j + 1) % n, rings * n});
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) m.F.row(static_cast<Eigen::Index>(f)) << F[f][0], F[f][1], F[f][2];
  return m;
}

/// A posterior-like preparation: finishing line r = R at z = 0, flat shoulder of width w, an axial wall
/// converging by `taper_deg` per side up to height h, a line angle rounded with radius `fillet`, and a
/// flat occlusal table. `undercut_deg` > 0 flares the wall outward instead (every wall face is an
/// undercut along +z). Profile spacing about `step`.
struct SynthPrep {
  double R = 5.0, w = 1.0, h = 4.0, taper_deg = 5.0, fillet = 1.0, step = 0.2;
  int n = 96;
  double undercut_deg = 0.0;

  /// Centre (r, z) of the fillet and its radius; the 45° point of the line angle is
  /// centre + fillet·(sin 45°, cos 45°) (for undercut_deg = 0).
  RZ fillet_centre() const {
    const double a = (undercut_deg > 0 ? -undercut_deg : taper_deg) * std::numbers::pi / 180.0;
    const double r_top = R - w - h * std::tan(a);
    // Wall direction (−sin a, cos a); its outward normal (cos a, sin a). Fillet centre inside.
    return {r_top - fillet * std::cos(a), h - fillet * std::sin(a) };
  }
  RZ line_angle_45() const {
    const RZ c = fillet_centre();
    return {c.r + fillet * std::sqrt(0.5), c.z + fillet * std::sqrt(0.5)};
  }

  std::vector<RZ> profile() const {
    std::vector<RZ> p;
    auto seg = [&](RZ a, RZ b) {
      const int k = std::max(1, static_cast<int>(std::ceil(std::hypot(b.r - a.r, b.z - a.z) / step)));
      for (int i = 0; i < k; ++i) p.push_back({a.r + (b.r - a.r) * i / k, a.z + (b.z - a.z) * i / k});
    };
    const double a = (undercut_deg > 0 ? -undercut_deg : taper_deg) * std::numbers::pi / 180.0;
    const RZ s0{R, 0}, s1{R - w, 0};
    const RZ c = fillet_centre();
    // Wall ends where the fillet starts: centre + fillet·(cos a, sin a).
    const RZ w1{c.r + fillet * std::cos(a), c.z + fillet * std::sin(a)};
    seg(s0, s1);
    seg(s1, w1);
    // Fillet from normal angle (90° − a) from z to 0 (normal pointing up).
    const double phi0 = std::numbers::pi / 2 - a;
    const int k = std::max(2, static_cast<int>(std::ceil(fillet * phi0 / step)));
    for (int i = 0; i < k; ++i) {
      const double phi = phi0 * (1.0 - static_cast<double>(i) / k);
      p.push_back({c.r + fillet * std::sin(phi), c.z + fillet * std::cos(phi)});
    }
    seg({c.r, c.z + fillet}, {0, c.z + fillet});
    p.push_back({0, c.z + fillet});
    return p;
  }
  TriMesh<double> mesh() const { return revolve(profile(), n); }
};

/// A flat disc of radius r in z = 0 (normals +z), n rim vertices around one centre vertex.
inline TriMesh<double> disc(double r = 3.0, int n = 32) { return revolve({{r, 0}, {0, 0}}, n); }

inline TriMesh<double> single_triangle() {
  TriMesh<double> m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 2, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

/// Removes the faces whose centroid satisfies `pred` (vertices are kept; unused ones are harmless).
template <class P>
TriMesh<double> remove_faces(const TriMesh<double>& m, P pred) {
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d c = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0;
    if (!pred(c)) keep.push_back(static_cast<int>(f));
  }
  TriMesh<double> out{m.V, MatX3i(static_cast<Eigen::Index>(keep.size()), 3)};
  for (std::size_t i = 0; i < keep.size(); ++i) out.F.row(static_cast<Eigen::Index>(i)) = m.F.row(keep[i]);
  return out;
}

/// A rotation taking +z to a direction tilted by `tilt_rad` (about a random horizontal axis), then a
/// random spin about that direction, and a random translation: an arbitrary "scan frame".
inline Isometry3<double> random_frame(std::mt19937_64& rng, double tilt_rad) {
  std::uniform_real_distribution<double> U(0, 2 * std::numbers::pi), T(-20, 20);
  const double az = U(rng), spin = U(rng);
  const Eigen::Vector3d h(std::cos(az), std::sin(az), 0);
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = (Eigen::AngleAxisd(tilt_rad, h) * Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  X.translation() << T(rng), T(rng), T(rng);
  return X;
}

/// Adds i.i.d. Gaussian noise of standard deviation sigma (mm) to every vertex.
inline TriMesh<double> noisy(const TriMesh<double>& m, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, sigma);
  TriMesh<double> out = m;
  for (Eigen::Index i = 0; i < out.V.rows(); ++i)
    for (int c = 0; c < 3; ++c) out.V(i, c) += N(rng);
  return out;
}

inline double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
}

}  // namespace toothprep::test
