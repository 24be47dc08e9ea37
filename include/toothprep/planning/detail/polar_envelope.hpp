#pragma once
/// \file
/// Private helper: a conservative polar envelope of a mesh about a pole in the tooth frame's XY
/// plane, to prove cheaply that a cutter placed somewhere holds none of the mesh (so no contact
/// query is needed there).
///
/// The XY plane around the pole c is cut into `sectors` equal angular sectors and the heights into
/// slabs `slab_mm` thick. Each cell keeps a bound of the polar radius (about c) of the faces reaching
/// into it: the *outer* envelope (the design, inside which the cutter must not go) the largest
/// radius, the *inner* envelope (obstacles around the tooth) the smallest. A face's points lie within
/// the angular arc of its vertices (when that arc is below π and the pole lies outside the face seen
/// along z; otherwise the face counts in every sector), no further from c than its farthest vertex
/// (distance is convex) and no nearer than its XY projection's distance to c, so every cell bounds
/// the true radius. For each window height (e.g. the flute length, the shank's length), the slab
/// bounds are reduced once over every window of slabs (van Herk / Gil-Werman), so a query reads one
/// value per sector it spans.
///
/// Degenerate cases: an empty mesh is clear everywhere, a default-constructed envelope nowhere; outer
/// queries whose disc reaches the pole are never clear, inner ones then read the bound over all
/// sectors; every comparison keeps a margin (1e-9 in angle, height and radius) far above rounding, so
/// "clear" is a proof, never a near miss.

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/planning/detail/polar.hpp"

namespace toothprep::planning::detail {

/// Which side of the mesh a query proves clear: `outer` = outside it (the design), `inner` = inside
/// it (obstacles surrounding the pole).
enum class EnvelopeSide { outer, inner };

template <class S>
class PolarEnvelope {
 public:
  PolarEnvelope() = default;

  /// Builds the envelope of `mesh` (frame M) seen in frame T (X_TM) about `pole` (T's XY), for
  /// queries over heights [z, z + window_mm] (one set of window bounds per entry of `windows_mm`).
  /// O(#F + sectors · slabs · windows).
  template <TriangleMesh M>
  PolarEnvelope(const M& mesh, const Isometry3<S>& X_TM, const Vec2<S>& pole, std::initializer_list<S> windows_mm,
                EnvelopeSide side = EnvelopeSide::outer, int sectors = 1024, S slab_mm = S(0.05))
      : pole_(pole.template cast<double>()), sectors_(std::max(8, sectors)), slab_(double(slab_mm)), side_(side) {
    build(mesh, X_TM, std::vector<S>(windows_mm));
  }
  /// One window.
  template <TriangleMesh M>
  PolarEnvelope(const M& mesh, const Isometry3<S>& X_TM, const Vec2<S>& pole, S window_mm, int sectors = 1024,
                S slab_mm = S(0.05))
      : pole_(pole.template cast<double>()), sectors_(std::max(8, sectors)), slab_(double(slab_mm)) {
    build(mesh, X_TM, std::vector<S>{window_mm});
  }

  /// True when no point of the mesh with height in [z, z + window] (window `w` of the construction)
  /// lies within `radius` (XY) of `p` — provably, never for a near miss. False whenever that cannot
  /// be shown.
  bool disc_clear(const Vec2<S>& p, S z, S radius, int w = 0) const {
    if (state_ != State::ready) return state_ == State::empty_mesh;
    const Window& win = windows_[std::size_t(w)];
    const double zl = double(z), r = double(radius);
    if (zl > zmax_ || zl + win.height < zmin_) return true;
    const double x = double(p.x()) - pole_.x(), y = double(p.y()) - pole_.y();
    const double rho = std::hypot(x, y);
    const int k = slab_of(zl - kMargin);
    if (!(rho > r + kMargin)) {
      if (side_ == EnvelopeSide::outer) return false;
      return rho + r < win.all[std::size_t(k)] - kMargin;
    }
    // Points outside the angular window ±asin(r/ρ) about p's angle are further than r from p. Within
    // it, a point of a sector whose nearest angle is δ off p's lies within r of p only between the
    // radii ρ cos δ ∓ sqrt(r² − ρ² sin² δ): the outer envelope must stay inside the near one, the
    // inner outside the far one, sector by sector.
    const double th = std::atan2(y, x), al = std::asin(std::min(1.0, r / rho)) + kMargin;
    const double to_sector = double(sectors_) / kTwoPi, width = kTwoPi / double(sectors_);
    const long s0 = long(std::floor((th - al) * to_sector)), s1 = long(std::floor((th + al) * to_sector));
    const bool outer = side_ == EnvelopeSide::outer;
    for (long s = s0; s <= s1 && s - s0 < sectors_; ++s) {
      const double e = win.W[std::size_t(wrap_sector(s)) * std::size_t(slabs_) + std::size_t(k)];
      const double a0 = double(s) * width, a1 = a0 + width;
      const double delta = std::max(0.0, std::max(a0 - th, th - a1) - kMargin);
      const double c = rho * std::cos(delta), h = rho * std::sin(delta);
      if (h > r + kMargin) continue;   // no point of the sector comes within r
      const double half = std::sqrt(std::max(0.0, r * r - h * h)) + kMargin;
      if (outer ? !(e + kMargin < c - half) : !(e - kMargin > c + half)) return false;
    }
    return true;
  }

  /// Outer envelope: a bound of the polar radius of the mesh's points with height in [z, z + window]
  /// in the sectors a disc of radius `radius` about `p` spans (+infinity when that cannot be bounded:
  /// no envelope, or a disc reaching the pole; −1 when no point lies there). A disc of the same
  /// radius further out on the same ray holds none of them while its centre is beyond this plus the
  /// radius.
  double max_radius_near(const Vec2<S>& p, S z, S radius, int w = 0) const {
    constexpr double inf = std::numeric_limits<double>::infinity();
    if (side_ != EnvelopeSide::outer || state_ == State::none) return inf;
    if (state_ == State::empty_mesh) return -1;
    const Window& win = windows_[std::size_t(w)];
    const double zl = double(z), r = double(radius);
    if (zl > zmax_ || zl + win.height < zmin_) return -1;
    const double x = double(p.x()) - pole_.x(), y = double(p.y()) - pole_.y();
    const double rho = std::hypot(x, y);
    if (!(rho > r + kMargin)) return inf;
    const double th = std::atan2(y, x), al = std::asin(std::min(1.0, r / rho)) + kMargin;
    const double to_sector = double(sectors_) / kTwoPi;
    const long s0 = long(std::floor((th - al) * to_sector)), s1 = long(std::floor((th + al) * to_sector));
    const int k = slab_of(zl - kMargin);
    double e = -1;
    for (long s = s0; s <= s1 && s - s0 < sectors_; ++s) e = std::max(e, win.W[std::size_t(wrap_sector(s)) * std::size_t(slabs_) + std::size_t(k)]);
    return e + kMargin;
  }

  /// False for a default-constructed envelope (which proves nothing).
  bool built() const { return state_ != State::none; }

 private:
  static constexpr double kMargin = 1e-9;
  struct Window {
    double height = 0;
    std::vector<double> W;     ///< per sector and slab: the bound over the window starting there
    std::vector<double> all;   ///< inner: per slab, the bound over every sector
  };
  Eigen::Vector2d pole_ = Eigen::Vector2d::Zero();
  int sectors_ = 0, slabs_ = 0;
  double slab_ = 0.05, zmin_ = 0, zmax_ = 0;
  EnvelopeSide side_ = EnvelopeSide::outer;
  enum class State { none, empty_mesh, ready } state_ = State::none;
  std::vector<Window> windows_;

  int slab_of(double z) const { return std::clamp(int(std::floor((z - zmin_) / slab_)), 0, slabs_ - 1); }
  long wrap_sector(long s) const { return ((s % sectors_) + sectors_) % sectors_; }

  /// Distance from the origin to the triangle a, b, c (2-D), 0 inside.
  static double origin_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
    const double d1 = cross(b - a, -a), d2 = cross(c - b, -b), d3 = cross(a - c, -c);
    const bool neg = d1 < 0 || d2 < 0 || d3 < 0, pos = d1 > 0 || d2 > 0 || d3 > 0;
    if (!(neg && pos)) return 0.0;
    auto seg = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
      const Eigen::Vector2d e = q - p;
      const double ee = e.squaredNorm();
      const double t = ee > 0 ? std::clamp(-p.dot(e) / ee, 0.0, 1.0) : 0.0;
      return (p + t * e).norm();
    };
    return std::min({seg(a, b), seg(b, c), seg(c, a)});
  }

  template <TriangleMesh M>
  void build(const M& mesh, const Isometry3<S>& X_TM, const std::vector<S>& windows_mm) {
    const std::size_t nv = toothprep::num_vertices(mesh), nf = toothprep::num_faces(mesh);
    if (!(slab_ > 0)) return;
    if (nf == 0) {
      state_ = State::empty_mesh;
      return;
    }
    const bool outer = side_ == EnvelopeSide::outer;
    // Vertices in T: position about the pole, polar radius, angle, height.
    std::vector<double> rad(nv), ang(nv), z(nv);
    std::vector<Eigen::Vector2d> q(nv);
    zmin_ = std::numeric_limits<double>::infinity();
    double zmax = -zmin_;
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3<S> p = X_TM * Vec3<S>(toothprep::vertex(mesh, i).template cast<S>());
      q[i] = Eigen::Vector2d(double(p.x()) - pole_.x(), double(p.y()) - pole_.y());
      rad[i] = q[i].norm();
      ang[i] = std::atan2(q[i].y(), q[i].x());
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
    const double none = outer ? -1.0 : std::numeric_limits<double>::infinity();
    std::vector<double> E(std::size_t(sectors_) * std::size_t(slabs_), none);   // row per sector
    const double to_sector = double(sectors_) / kTwoPi;
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = toothprep::face(mesh, f);
      const std::size_t a = std::size_t(t[0]), b = std::size_t(t[1]), c = std::size_t(t[2]);
      const double rmax = std::max({rad[a], rad[b], rad[c]});
      const double rmin = outer ? std::min({rad[a], rad[b], rad[c]}) : origin_distance(q[a], q[b], q[c]);
      const double bound = outer ? rmax : rmin - kMargin;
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
        for (int k = z0; k <= z1; ++k) row[k] = outer ? std::max(row[k], bound) : std::min(row[k], bound);
      }
    }
    const auto pick = [outer](double u, double v) { return outer ? std::max(u, v) : std::min(u, v); };
    for (const S window_mm : windows_mm) {
      // Window bounds: W[s][k] = bound over E[s][k .. k + w − 1], w slabs covering any [z, z + window].
      Window win;
      const int w = std::max(1, int(std::floor(double(window_mm) / slab_)) + 3);
      win.height = double(window_mm);
      win.W.assign(E.size(), none);
      std::vector<double> pre(static_cast<std::size_t>(slabs_)), suf(static_cast<std::size_t>(slabs_));
      for (int s = 0; s < sectors_; ++s) {
        const double* e = &E[std::size_t(s) * std::size_t(slabs_)];
        for (int k = 0; k < slabs_; ++k) pre[std::size_t(k)] = (k % w == 0) ? e[k] : pick(pre[std::size_t(k - 1)], e[k]);
        for (int k = slabs_ - 1; k >= 0; --k)
          suf[std::size_t(k)] = (k == slabs_ - 1 || (k + 1) % w == 0) ? e[k] : pick(suf[std::size_t(k + 1)], e[k]);
        double* out = &win.W[std::size_t(s) * std::size_t(slabs_)];
        for (int k = 0; k < slabs_; ++k) out[k] = pick(suf[std::size_t(k)], pre[std::size_t(std::min(slabs_ - 1, k + w - 1))]);
      }
      if (!outer) {
        win.all.assign(std::size_t(slabs_), none);
        for (int s = 0; s < sectors_; ++s)
          for (int k = 0; k < slabs_; ++k) win.all[std::size_t(k)] = std::min(win.all[std::size_t(k)], win.W[std::size_t(s) * std::size_t(slabs_) + std::size_t(k)]);
      }
      windows_.push_back(std::move(win));
    }
    state_ = State::ready;
  }
};

}  // namespace toothprep::planning::detail
