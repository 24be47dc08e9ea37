#pragma once
/// \file
/// Stage 5 of `design_crown_preparation`: the wall profiles. In each half-plane θ_j an (r, z)
/// profile from the finishing line inward: the flat shoulder, the straight axial wall leaning inward
/// by half the convergence from the inner shoulder edge r_b, a circular fillet (the line angle) and
/// the occlusal surface to the axis. r_b starts from the horizontal reduction constraint and moves
/// inward in refinement passes until every wall sample whose closest unprepared point lies beside it
/// is at least the axial reduction (+ safety) away.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "toothprep/design/crown_design.hpp"
#include "toothprep/design/detail/crown_frame.hpp"
#include "toothprep/design/detail/crown_margin.hpp"
#include "toothprep/design/detail/crown_occlusal.hpp"

namespace toothprep::design::detail {

/// A (r, z) point of a half-plane profile.
struct P2 {
  double r, z;
};

/// One half-plane's profile, margin → apex (the apex itself excluded). Index ranges: shoulder
/// [0, wall_begin), wall [wall_begin, wall_end), fillet [wall_end, occ_begin), occlusal [occ_begin, end).
struct Profile {
  std::vector<P2> pts;
  int wall_begin = 0, wall_end = 0, occ_begin = 0, fillet_mid = 0;
};

/// The profiles of every half-plane (all the same length) and the inner shoulder edges.
struct CrownWalls {
  std::vector<Profile> prof;
  std::vector<double> rb;                ///< inner shoulder edge radius per half-plane
  int n_sh = 0, n_w = 0, n_f = 0, n_o = 0;  ///< segments of shoulder, wall, fillet, occlusal
  std::string failure;                   ///< non-empty: no profile (the design's reason)
};

/// A closest point "beside" (not above) a sample x at distance d: the axial walls answer for it.
inline bool lateral_closest_point(const Eigen::Vector3d& x, const Eigen::Vector3d& c, double d) { return std::abs(c.z() - x.z()) <= 0.7 * d; }

/// Wall-profile stage (docs/design.md, Construction 4–5).
template <class S>
CrownWalls design_walls(const CrownFrame& fr, const CrownMargin& mg, const CrownOcclusal& oc, const CrownDesignOptions<S>& opt) {
  using std::numbers::pi;
  CrownWalls wp;
  const int nt = fr.num_angles();
  const std::vector<double>& th = fr.th;
  const std::vector<double>& zm = mg.zm;
  const std::vector<double>& rm = mg.rm;
  const double zmax = fr.zmax;
  const double a_red = double(opt.axial_reduction_mm);
  const double w_sh = double(opt.shoulder_width_mm), safety = double(opt.safety_mm);
  const double alpha = double(opt.convergence_deg) / 2 * pi / 180, tan_a = std::tan(alpha);
  const double dz = double(opt.profile_step_mm);
  std::vector<Profile>& prof = wp.prof;
  prof.resize(static_cast<std::size_t>(nt));
  int &n_sh = wp.n_sh, &n_w = wp.n_w, &n_f = wp.n_f, &n_o = wp.n_o;
  const auto lateral = lateral_closest_point;
  // ---- 2. Inner shoulder edge from the horizontal reduction constraint.
  const auto req = [&](double zrel) { return w_sh >= a_red ? a_red : std::min(a_red, w_sh + std::max(0.0, zrel)); };
  std::vector<double>& rb = wp.rb;
  rb.resize(static_cast<std::size_t>(nt));
  for (int j = 0; j < nt; ++j) {
    double r = rm[std::size_t(j)] - w_sh;
    for (double z = zm[std::size_t(j)]; z <= zmax; z += dz) {
      const auto ro = fr.outer(j, z);
      if (!ro) continue;
      const double zr = z - zm[std::size_t(j)];
      if (z > oc.z(j, std::max(0.0, r - zr * tan_a))) break;  // the wall has met the occlusal surface
      r = std::min(r, *ro - req(zr) - safety + zr * tan_a);
    }
    rb[std::size_t(j)] = r;
  }

  // ---- 4./5. Profiles and mesh; refined until the closest-point reductions hold.
  const double rho_req = double(opt.line_angle_radius_mm);
    auto build_profiles = [&]() -> std::string {
    // Corners and fillet ends per θ, then common segment counts.
    struct Corner { P2 p1, a, b, c; double rho; P2 centre; };
    std::vector<Corner> cs(static_cast<std::size_t>(nt));
    double l_sh = 0, l_w = 0, l_f = 0, l_o = 0;
    for (int j = 0; j < nt; ++j) {
      const std::size_t J = std::size_t(j);
      const double r_b = rb[J], z_b = zm[J];
      if (!(r_b > 0)) return "the axial wall reaches the insertion axis (the tooth is too thin for the reductions)";
      auto z_wall = [&](double r) { return tan_a > 0 ? z_b + (r_b - r) / tan_a : (r < r_b ? std::numeric_limits<double>::infinity() : z_b); };
      // Outermost r (marching inward) where the wall reaches the occlusal surface.
      double r_out = r_b, r_in = -1;
      const double step = 0.02;
      for (double r = r_b; r >= 0; r -= step) {
        const double zw = tan_a > 0 ? z_wall(r) : z_b + 1e9 * (r_b - r);
        if (zw >= oc.z(j, r)) { r_in = r; break; }
        r_out = r;
      }
      if (r_in < 0) return "the axial wall at θ = " + std::to_string(th[J]) + " rad never meets the occlusal surface";
      double zc = 0, rc = 0;
      if (tan_a > 0) {
        double lo = r_in, hi = r_out;  // f(lo) ≥ 0 (wall above), f(hi) < 0
        for (int it = 0; it < 40; ++it) {
          const double mid = (lo + hi) / 2;
          (z_wall(mid) >= oc.z(j, mid) ? lo : hi) = mid;
        }
        rc = (lo + hi) / 2;
        zc = std::min(z_wall(rc), oc.z(j, rc));
      } else {
        rc = r_b;
        zc = oc.z(j, r_b);
      }
      if (!(zc > z_b + 1e-3) || !std::isfinite(zc)) return "the occlusal surface is not above the margin at θ = " + std::to_string(th[J]) + " rad";
      Corner& k = cs[J];
      k.p1 = {r_b, z_b};
      k.c = {rc, zc};
      const Eigen::Vector2d dw(-std::sin(alpha), std::cos(alpha));
      const double del = std::min(0.2, 0.5 * rc);
      Eigen::Vector2d dd(-del, oc.z(j, rc - del) - oc.z(j, rc));
      if (!std::isfinite(dd.y())) dd.y() = 0;
      const Eigen::Vector2d dov = dd.normalized();
      const double phi = std::acos(std::clamp(dw.dot(dov), -1.0, 1.0));
      double t = rho_req * std::tan(phi / 2);
      const double wall_len = std::hypot(rc - r_b, zc - z_b);
      t = std::min({t, 0.8 * wall_len, 0.8 * rc / std::max(1e-9, -dov.x())});
      k.rho = phi > 1e-3 && rho_req > 0 ? t / std::tan(phi / 2) : 0.0;
      if (k.rho <= 1e-6) t = 0;
      const Eigen::Vector2d C(rc, zc), A = C - t * dw, B = C + t * dov;
      k.a = {A.x(), A.y()};
      k.b = {B.x(), B.y()};
      const Eigen::Vector2d nrm(-std::cos(alpha), -std::sin(alpha));
      const Eigen::Vector2d cen = A + k.rho * nrm;
      k.centre = {cen.x(), cen.y()};
      l_sh = std::max(l_sh, rm[J] - r_b);
      l_w = std::max(l_w, (A - Eigen::Vector2d(r_b, z_b)).norm());
      l_f = std::max(l_f, k.rho * phi);
      l_o = std::max(l_o, B.x());
    }
    n_sh = std::max(1, static_cast<int>(std::ceil(l_sh / dz)));
    n_w = std::max(2, static_cast<int>(std::ceil(l_w / dz)));
    n_f = std::max(2, static_cast<int>(std::ceil(l_f / dz)));
    n_o = std::max(2, static_cast<int>(std::ceil(l_o / dz)));
    for (int j = 0; j < nt; ++j) {
      const std::size_t J = std::size_t(j);
      const Corner& k = cs[J];
      Profile& p = prof[J];
      p.pts.clear();
      for (int i = 0; i < n_sh; ++i) p.pts.push_back({rm[J] + (k.p1.r - rm[J]) * i / n_sh, zm[J]});
      p.wall_begin = int(p.pts.size());
      for (int i = 0; i < n_w; ++i) p.pts.push_back({k.p1.r + (k.a.r - k.p1.r) * i / n_w, k.p1.z + (k.a.z - k.p1.z) * i / n_w});
      p.wall_end = int(p.pts.size());
      const double a0 = std::atan2(k.a.z - k.centre.z, k.a.r - k.centre.r);
      double a1 = std::atan2(k.b.z - k.centre.z, k.b.r - k.centre.r);
      while (a1 < a0) a1 += 2 * pi;  // the arc turns counter-clockwise in (r, z)
      for (int i = 0; i < n_f; ++i) {
        if (k.rho <= 0) { p.pts.push_back({k.a.r + (k.b.r - k.a.r) * i / n_f, k.a.z + (k.b.z - k.a.z) * i / n_f}); continue; }
        const double a = a0 + (a1 - a0) * i / n_f;
        P2 q{k.centre.r + k.rho * std::cos(a), k.centre.z + k.rho * std::sin(a)};
        q.z = std::min(q.z, oc.z(j, q.r));
        p.pts.push_back(q);
      }
      p.fillet_mid = p.wall_end + n_f / 2;
      p.occ_begin = int(p.pts.size());
      for (int i = 0; i < n_o; ++i) {
        const double r = k.b.r * (1.0 - double(i) / n_o);
        p.pts.push_back({r, std::min(oc.z(j, r), i == 0 ? k.b.z : 1e300)});
      }
    }
    return {};
  };

  for (int pass = 0;; ++pass) {
    const std::string why = build_profiles();
    if (!why.empty()) {
      wp.failure = why;
      return wp;
    }
    if (pass >= opt.refine_iterations) break;
    bool changed = false;
    for (int j = 0; j < nt; ++j) {
      const Profile& p = prof[std::size_t(j)];
      double deficit = 0;
      for (int i = p.wall_begin; i < p.occ_begin; ++i) {
        const P2& q = p.pts[std::size_t(i)];
        const double zr = q.z - zm[std::size_t(j)];
        if (zr < std::max(0.0, a_red - w_sh)) continue;
        const Eigen::Vector3d x = fr.point(j, q.r, q.z);
        const auto cp = fr.tree.closest_point(x);
        const double d = std::sqrt(cp.sq_distance);
        if (!lateral(x, cp.point, d) || fr.ug.N(cp.face, 2) < -0.5) continue;  // close to the occlusal surface: not the wall's business
        deficit = std::max(deficit, a_red + safety - d);
      }
      if (deficit > 1e-4) {
        rb[std::size_t(j)] -= 1.2 * deficit + 1e-3;
        changed = true;
      }
    }
    if (!changed) break;
  }

  return wp;
}

}  // namespace toothprep::design::detail
