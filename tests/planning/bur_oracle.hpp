#pragma once
// An independent check of a plan against the meshes it must respect, sharing nothing with the
// planner's machinery (no contact mesh, no AABB tree, no kernel): the bur is a union of exact
// cylinders (the flat flute, the shank), and every triangle near it is subdivided until its pieces
// are either provably far enough or smaller than δ.
//
// - `min_distance(bur, tip, threshold)`: a rigorous lower bound of the distance from the bur to the
//   mesh, refined until it is at least `threshold` or the pieces are smaller than δ (a piece with
//   centre m and radius r is at least d(m) − r away: distance is 1-Lipschitz). So a plan that keeps
//   c + δ passes a check against c, and a plan that comes nearer than c fails it.
// - `max_depth(bur, tip)`: the largest radial depth R(h) − ρ of a point of the mesh inside the bur
//   found on the pieces' centres and corners (a lower bound of the overlap: a positive value is a
//   real intrusion).
// Candidate triangles come from a uniform grid of their boxes.

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::test {

struct BurSolid {
  double r_flute = 0.5, l_flute = 4.0;
  double r_shank = 0.8, l_shank = 5.0;
  double length() const { return l_flute + (r_shank > 0 ? l_shank : 0.0); }
  double max_radius() const { return std::max(r_flute, l_shank > 0 ? r_shank : 0.0); }
  /// Exact distance from q to the bur with its tip at `tip` (0 inside).
  double distance(const Eigen::Vector3d& tip, const Eigen::Vector3d& q) const {
    const double h = q.z() - tip.z(), rho = std::hypot(q.x() - tip.x(), q.y() - tip.y());
    auto cyl = [&](double R, double h0, double h1) {
      const double dz = std::max({0.0, h0 - h, h - h1}), dr = std::max(0.0, rho - R);
      return std::hypot(dz, dr);
    };
    double d = cyl(r_flute, 0, l_flute);
    if (l_shank > 0 && r_shank > 0) d = std::min(d, cyl(r_shank, l_flute, l_flute + l_shank));
    return d;
  }
  /// Radial depth of q inside the bur (negative outside).
  double depth(const Eigen::Vector3d& tip, const Eigen::Vector3d& q) const {
    const double h = q.z() - tip.z(), rho = std::hypot(q.x() - tip.x(), q.y() - tip.y());
    double R = -1;
    if (h > 1e-9 && h <= l_flute) R = r_flute;
    if (h > l_flute + 1e-9 && h <= l_flute + l_shank && r_shank > 0) R = std::max(R, r_shank);   // its lower face touches
    return R < 0 ? -1.0 : R - rho;
  }
};

class MeshOracle {
 public:
  /// `m` in the frame of the tips that will be queried (the tooth frame).
  explicit MeshOracle(const TriMesh<double>& m, double delta = 0.01, double cell = 1.0) : m_(m), delta_(delta), cell_(cell) {
    stamp_.assign(std::size_t(m.F.rows()), 0);
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      Eigen::Vector3d lo = m.V.row(m.F(f, 0)).transpose(), hi = lo;
      for (int k = 1; k < 3; ++k) {
        lo = lo.cwiseMin(Eigen::Vector3d(m.V.row(m.F(f, k)).transpose()));
        hi = hi.cwiseMax(Eigen::Vector3d(m.V.row(m.F(f, k)).transpose()));
      }
      for (long i = lfloor(lo.x()); i <= lfloor(hi.x()); ++i)
        for (long j = lfloor(lo.y()); j <= lfloor(hi.y()); ++j)
          for (long k = lfloor(lo.z()); k <= lfloor(hi.z()); ++k) cells_[pack(i, j, k)].push_back(int(f));
    }
  }
  double delta() const { return delta_; }

  /// Lower bound of the distance from the bur at `tip` to the mesh; at least `threshold` when the mesh
  /// keeps `threshold` + δ (the search reaches only that far).
  double min_distance(const BurSolid& bur, const Eigen::Vector3d& tip, double threshold) {
    double best = threshold + delta_;
    const double r = bur.max_radius() + threshold + delta_;
    each_face(tip, r, tip.z() - threshold - delta_, tip.z() + bur.length() + threshold + delta_, [&](int f) {
      best = std::min(best, tri_min(bur, tip, corner(f, 0), corner(f, 1), corner(f, 2), threshold, 0));
    });
    return best;
  }
  /// Largest radial depth of a point of the mesh inside the bur at `tip` (0 when none is found).
  double max_depth(const BurSolid& bur, const Eigen::Vector3d& tip) {
    double best = 0;
    each_face(tip, bur.max_radius(), tip.z(), tip.z() + bur.length(),
              [&](int f) { best = std::max(best, tri_depth(bur, tip, corner(f, 0), corner(f, 1), corner(f, 2), 0)); });
    return best;
  }

 private:
  const TriMesh<double>& m_;
  double delta_, cell_;
  std::unordered_map<long long, std::vector<int>> cells_;
  std::vector<unsigned> stamp_;
  unsigned now_ = 0;

  Eigen::Vector3d corner(int f, int k) const { return m_.V.row(m_.F(f, k)).transpose(); }
  long lfloor(double v) const { return long(std::floor(v / cell_)); }
  static long long pack(long i, long j, long k) {
    return ((long long)(i + (1 << 20)) << 42) ^ ((long long)(j + (1 << 20)) << 21) ^ (long long)(k + (1 << 20));
  }
  template <class F>
  void each_face(const Eigen::Vector3d& tip, double r, double z0, double z1, F&& f) {
    ++now_;
    for (long i = lfloor(tip.x() - r); i <= lfloor(tip.x() + r); ++i)
      for (long j = lfloor(tip.y() - r); j <= lfloor(tip.y() + r); ++j)
        for (long k = lfloor(z0); k <= lfloor(z1); ++k) {
          const auto it = cells_.find(pack(i, j, k));
          if (it == cells_.end()) continue;
          for (const int t : it->second)
            if (stamp_[std::size_t(t)] != now_) {
              stamp_[std::size_t(t)] = now_;
              f(t);
            }
        }
  }
  static double radius_about(const Eigen::Vector3d& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return std::max({(a - m).norm(), (b - m).norm(), (c - m).norm()});
  }
  double tri_min(const BurSolid& bur, const Eigen::Vector3d& tip, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c, double threshold, int depth) const {
    const Eigen::Vector3d m = (a + b + c) / 3;
    const double r = radius_about(m, a, b, c);
    const double lb = bur.distance(tip, m) - r;
    if (lb >= threshold || r < delta_ || depth > 24) return std::max(0.0, lb);
    const Eigen::Vector3d ab = (a + b) / 2, bc = (b + c) / 2, ca = (c + a) / 2;
    double best = tri_min(bur, tip, a, ab, ca, threshold, depth + 1);
    best = std::min(best, tri_min(bur, tip, ab, b, bc, threshold, depth + 1));
    best = std::min(best, tri_min(bur, tip, ca, bc, c, threshold, depth + 1));
    return std::min(best, tri_min(bur, tip, ab, bc, ca, threshold, depth + 1));
  }
  double tri_depth(const BurSolid& bur, const Eigen::Vector3d& tip, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c, int depth) const {
    const Eigen::Vector3d m = (a + b + c) / 3;
    const double r = radius_about(m, a, b, c);
    if (bur.distance(tip, m) > r) return 0;   // no point of the piece is inside
    double best = std::max({0.0, bur.depth(tip, m), bur.depth(tip, a), bur.depth(tip, b), bur.depth(tip, c)});
    if (r < delta_ || depth > 24) return best;
    const Eigen::Vector3d ab = (a + b) / 2, bc = (b + c) / 2, ca = (c + a) / 2;
    best = std::max(best, tri_depth(bur, tip, a, ab, ca, depth + 1));
    best = std::max(best, tri_depth(bur, tip, ab, b, bc, depth + 1));
    best = std::max(best, tri_depth(bur, tip, ca, bc, c, depth + 1));
    return std::max(best, tri_depth(bur, tip, ab, bc, ca, depth + 1));
  }
};

}  // namespace toothprep::test
