#pragma once
/// \file
/// Private helper: a conservative polar envelope of a mesh about a pole in the tooth frame's XY
/// plane, to prove cheaply that a cutter placed somewhere holds none of the mesh (so no contact
/// query is needed there).
///
/// The XY plane around the pole c is cut into `sectors` equal angular sectors and the heights into
/// slabs `slab_mm` thick. Each cell keeps the largest polar radius (about c) of any face reaching
/// into it; a face's points lie within the angular arc of its vertices (when that arc is below π;
/// otherwise, or when a vertex sits on the pole, the face counts in every sector) and no further
/// from c than its farthest vertex (distance is convex), so every cell bounds the true radius from
/// above. For one window height `window_mm` (the cutter's flute length), the slab maxima are
/// reduced once over every window of slabs (van Herk / Gil-Werman), so a query reads one value per
/// sector it spans.
///
/// Degenerate cases: an empty mesh is clear everywhere, a default-constructed envelope nowhere; queries whose disc reaches the pole are
/// never clear; every comparison keeps a margin (1e-9 in angle, height and radius) far above
/// rounding, so "clear" is a proof, never a near miss.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/planning/detail/polar.hpp"

namespace toothprep::planning::detail {

template <class S>
class PolarEnvelope {
 public:
  PolarEnvelope() = default;

  /// Builds the envelope of `mesh` (frame M) seen in frame T (X_TM) about `pole` (T's XY), for
  /// queries over heights [z, z + window_mm]. O(#F + sectors · slabs).
  template <TriangleMesh M>
  PolarEnvelope(const M& mesh, const Isometry3<S>& X_TM, const Vec2<S>& pole, S window_mm, int sectors = 1024,
                S slab_mm = S(0.05))
      : pole_(pole.template cast<double>()), sectors_(std::max(8, sectors)), slab_(double(slab_mm)) {
    const std::size_t nv = toothprep::num_vertices(mesh), nf = toothprep::num_faces(mesh);
    if (!(slab_ > 0)) return;
    if (nf == 0) {
      state_ = State::empty_mesh;
      return;
    }
    // Vertices in T: polar radius, angle, height.
    std::vector<double> rad(nv), ang(nv), z(nv);
    zmin_ = std::numeric_limits<double>::infinity();
    double zmax = -zmin_;
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3<S> p = X_TM * Vec3<S>(toothprep::vertex(mesh, i).template cast<S>());
      const double x = double(p.x()) - pole_.x(), y = double(p.y()) - pole_.y();
      rad[i] = std::hypot(x, y);
      ang[i] = std::atan2(y, x);
      z[i] = double(p.z());
    }
    for (std::size_t f = 0; f < nf; ++f)
      for (const int v : toothprep::face(mesh, f)) {
        zmin_ = std::min(zmin_, z[std::size_t(v)]);
        zmax = std::max(zmax, z[std::size_t(v)]);
      }
    zmin_ -= kMargin;
    zmax_ = zmax + kMargin;
    slabs_ = int(std::floor((zmax_ - zmin_) / slab_)) + 1;
    std::vector<double> E(std::size_t(sectors_) * std::size_t(slabs_), -1.0);   // row per sector
    const double to_sector = double(sectors_) / kTwoPi;
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = toothprep::face(mesh, f);
      const std::size_t a = std::size_t(t[0]), b = std::size_t(t[1]), c = std::size_t(t[2]);
      const double rmax = std::max({rad[a], rad[b], rad[c]});
      const double rmin = std::min({rad[a], rad[b], rad[c]});
      const double db = std::remainder(ang[b] - ang[a], kTwoPi), dc = std::remainder(ang[c] - ang[a], kTwoPi);
      const double lo = std::min({0.0, db, dc}) - kMargin, hi = std::max({0.0, db, dc}) + kMargin;
      long s0 = 0, s1 = sectors_ - 1;
      if (hi - lo < kPi - 1e-6 && rmin > 1e-9 * (1 + rmax)) {
        s0 = long(std::floor((ang[a] + lo) * to_sector));
        s1 = long(std::floor((ang[a] + hi) * to_sector));
      }
      const int z0 = slab_of(std::min({z[a], z[b], z[c]}) - kMargin), z1 = slab_of(std::max({z[a], z[b], z[c]}) + kMargin);
      for (long s = s0; s <= s1; ++s) {
        double* row = &E[std::size_t(wrap_sector(s)) * std::size_t(slabs_)];
        for (int k = z0; k <= z1; ++k) row[k] = std::max(row[k], rmax);
      }
    }
    // Window maxima: W[s][k] = max E[s][k .. k + w − 1], w slabs covering any [z, z + window].
    const int w = std::max(1, int(std::floor(double(window_mm) / slab_)) + 3);
    window_ = double(window_mm);
    W_.assign(E.size(), -1.0);
    std::vector<double> pre(static_cast<std::size_t>(slabs_)), suf(static_cast<std::size_t>(slabs_));
    for (int s = 0; s < sectors_; ++s) {
      const double* e = &E[std::size_t(s) * std::size_t(slabs_)];
      for (int k = 0; k < slabs_; ++k) pre[std::size_t(k)] = (k % w == 0) ? e[k] : std::max(pre[std::size_t(k - 1)], e[k]);
      for (int k = slabs_ - 1; k >= 0; --k)
        suf[std::size_t(k)] = (k == slabs_ - 1 || (k + 1) % w == 0) ? e[k] : std::max(suf[std::size_t(k + 1)], e[k]);
      double* out = &W_[std::size_t(s) * std::size_t(slabs_)];
      for (int k = 0; k < slabs_; ++k) out[k] = std::max(suf[std::size_t(k)], pre[std::size_t(std::min(slabs_ - 1, k + w - 1))]);
    }
    state_ = State::ready;
  }

  /// True when no point of the mesh with height in [z, z + window_mm] lies within `radius` (XY) of
  /// `p` — provably, never for a near miss. False whenever that cannot be shown.
  bool disc_clear(const Vec2<S>& p, S z, S radius) const {
    if (state_ != State::ready) return state_ == State::empty_mesh;
    const double zl = double(z), r = double(radius);
    if (zl > zmax_ || zl + window_ < zmin_) return true;
    const double x = double(p.x()) - pole_.x(), y = double(p.y()) - pole_.y();
    const double rho = std::hypot(x, y);
    if (!(rho > r + kMargin)) return false;
    // Points outside the angular window ±asin(r/ρ) about p's angle are further than r from p.
    const double th = std::atan2(y, x), al = std::asin(std::min(1.0, r / rho)) + kMargin;
    const double to_sector = double(sectors_) / kTwoPi;
    const long s0 = long(std::floor((th - al) * to_sector)), s1 = long(std::floor((th + al) * to_sector));
    const int k = slab_of(zl - kMargin);
    double e = -1;
    for (long s = s0; s <= s1 && s - s0 < sectors_; ++s) e = std::max(e, W_[std::size_t(wrap_sector(s)) * std::size_t(slabs_) + std::size_t(k)]);
    return rho - r > e + kMargin;
  }

  /// False for a default-constructed envelope (which proves nothing).
  bool built() const { return state_ != State::none; }

 private:
  static constexpr double kMargin = 1e-9;
  Eigen::Vector2d pole_ = Eigen::Vector2d::Zero();
  int sectors_ = 0, slabs_ = 0;
  double slab_ = 0.05, zmin_ = 0, zmax_ = 0, window_ = 0;
  enum class State { none, empty_mesh, ready } state_ = State::none;
  std::vector<double> W_;

  int slab_of(double z) const { return std::clamp(int(std::floor((z - zmin_) / slab_)), 0, slabs_ - 1); }
  long wrap_sector(long s) const { return ((s % sectors_) + sectors_) % sectors_; }
};

}  // namespace toothprep::planning::detail
