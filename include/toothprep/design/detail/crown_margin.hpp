#pragma once
/// \file
/// Stage 3 of `design_crown_preparation`: the margin. Per half-plane θ_j the cervical end z_c (the
/// lowest height at which a horizontal ray from outside meets a side face), the margin height z_m
/// (slope-limited along the margin, lowered where the finishing line's footprint along the axis
/// comes too close to a neighbour's) and the finishing-line radius r_m (the ray hit at z_m); and the
/// 2D footprint geometry it is measured with (design frame XY).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "toothprep/design/crown_design.hpp"
#include "toothprep/design/detail/crown_frame.hpp"

namespace toothprep::design::detail {

/// A 2D segment of a neighbour's footprint (design frame XY).
struct Seg2 {
  Eigen::Vector2d a, b;
};


inline double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double l2 = e.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(e) / l2, 0.0, 1.0) : 0.0;
  return (a + t * e - p).norm();
}

inline double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return 0.0;  // proper crossing
  return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d), point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

/// The neighbours' footprint segments with a uniform 2D grid over their boxes, so that the
/// segments near a query box are found without visiting all of them.
struct FootprintIndex {
  std::vector<Seg2> segs;
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();
  double cell = 1.0;
  int nx = 0, ny = 0;
  std::vector<std::vector<int>> cells;  ///< segment ids whose box meets each cell (row-major)
  mutable std::vector<int> stamp;       ///< per segment: the last query that visited it
  mutable int query = 0;

  FootprintIndex() = default;
  explicit FootprintIndex(std::vector<Seg2> s, double cell_mm = 1.0) : segs(std::move(s)), cell(cell_mm) {
    if (segs.empty()) return;
    Eigen::Vector2d hi = Eigen::Vector2d::Constant(-1e300);
    lo = Eigen::Vector2d::Constant(1e300);
    for (const Seg2& g : segs) {
      lo = lo.cwiseMin(g.a).cwiseMin(g.b);
      hi = hi.cwiseMax(g.a).cwiseMax(g.b);
    }
    nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1);
    ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1);
    cells.assign(std::size_t(nx) * std::size_t(ny), {});
    for (std::size_t k = 0; k < segs.size(); ++k) {
      const auto [i0, j0, i1, j1] = range(segs[k].a.cwiseMin(segs[k].b), segs[k].a.cwiseMax(segs[k].b));
      for (int jj = j0; jj <= j1; ++jj)
        for (int ii = i0; ii <= i1; ++ii) cells[std::size_t(jj) * std::size_t(nx) + std::size_t(ii)].push_back(int(k));
    }
    stamp.assign(segs.size(), -1);
  }
  /// Cell index range covering the box [a, b] (clamped to the grid).
  std::array<int, 4> range(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    const auto ix = [&](double x) { return std::clamp(static_cast<int>(std::floor((x - lo.x()) / cell)), 0, nx - 1); };
    const auto iy = [&](double y) { return std::clamp(static_cast<int>(std::floor((y - lo.y()) / cell)), 0, ny - 1); };
    return {ix(a.x()), iy(a.y()), ix(b.x()), iy(b.y())};
  }
  /// Calls f(segment) once for every segment whose box may meet the box [a, b] (a superset: the
  /// caller tests the boxes itself).
  template <class F>
  void near(const Eigen::Vector2d& a, const Eigen::Vector2d& b, F&& f) const {
    if (segs.empty()) return;
    if (b.x() < lo.x() - cell || b.y() < lo.y() - cell || a.x() > lo.x() + nx * cell + cell || a.y() > lo.y() + ny * cell + cell) return;
    ++query;
    const auto [i0, j0, i1, j1] = range(a, b);
    for (int jj = j0; jj <= j1; ++jj)
      for (int ii = i0; ii <= i1; ++ii)
        for (int k : cells[std::size_t(jj) * std::size_t(nx) + std::size_t(ii)]) {
          if (stamp[std::size_t(k)] == query) continue;
          stamp[std::size_t(k)] = query;
          f(segs[std::size_t(k)]);
        }
  }
};

/// Clearance of each edge (θ_j → θ_j+1) of the star-shaped footprint polygon (radius r_j > 0 at θ_j)
/// from the neighbour segments: the smallest distance to any of them, negative (minus the depth)
/// where a segment end lies inside the polygon. Edges further than 2 mm from everything report 2.
inline std::vector<double> footprint_edge_clearance(const std::vector<double>& r, const std::vector<double>& th, const FootprintIndex& index) {
  const std::vector<Seg2>& segs = index.segs;
  const std::size_t n = r.size();
  std::vector<Eigen::Vector2d> P(n);
  for (std::size_t j = 0; j < n; ++j) P[j] = r[j] * Eigen::Vector2d(std::cos(th[j]), std::sin(th[j]));
  std::vector<double> c(n, 2.0);
  Eigen::Vector2d plo = P[0], phi = P[0];
  for (const auto& q : P) {
    plo = plo.cwiseMin(q);
    phi = phi.cwiseMax(q);
  }
  const double sector = 2 * std::numbers::pi / double(n);
  const auto inside = [&](const Eigen::Vector2d& p) {
    // Outside the polygon's box (by more than rounding): outside, as the crossing test finds.
    if (p.x() < plo.x() - 1e-9 || p.y() < plo.y() - 1e-9 || p.x() > phi.x() + 1e-9 || p.y() > phi.y() + 1e-9) return false;
    // Star-shaped about the origin: a point in the angular sector of edge j is inside iff it lies to
    // the left of that edge. Decided here when clearly so (away from the sector's bounds and the
    // edge's line); the crossing test below decides the rest.
    {
      double ang = std::atan2(p.y(), p.x());
      if (ang < 0) ang += 2 * std::numbers::pi;
      const double u = ang / sector;
      const double fl = std::floor(u);
      if (u - fl > 1e-6 && fl + 1 - u > 1e-6 && p.norm() > 1e-6) {
        const std::size_t j = static_cast<std::size_t>(fl) % n;
        const Eigen::Vector2d e = P[(j + 1) % n] - P[j], w = p - P[j];
        const double cr = e.x() * w.y() - e.y() * w.x();
        if (std::abs(cr) > 1e-6 * e.norm()) return cr > 0;
      }
    }
    bool in = false;
    for (std::size_t i = 0, k = n - 1; i < n; k = i++)
      if ((P[i].y() > p.y()) != (P[k].y() > p.y()) && p.x() < (P[k].x() - P[i].x()) * (p.y() - P[i].y()) / (P[k].y() - P[i].y()) + P[i].x()) in = !in;
    return in;
  };
  // c_j = min(2, distance to the nearest segment). A segment at distance < d has its box within d of
  // the edge's box (L∞), so a first pass over the segments within 0.3 mm, then one within the
  // distance found (if larger), gives the same minimum as testing every segment within 2 mm.
  const auto meets = [](const Seg2& g, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    return !(std::max(g.a.x(), g.b.x()) < lo.x() || std::min(g.a.x(), g.b.x()) > hi.x() || std::max(g.a.y(), g.b.y()) < lo.y() || std::min(g.a.y(), g.b.y()) > hi.y());
  };
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector2d &a = P[j], &b = P[(j + 1) % n];
    const double near_mm = 0.3;
    const Eigen::Vector2d lo1 = a.cwiseMin(b).array() - near_mm, hi1 = a.cwiseMax(b).array() + near_mm;
    index.near(lo1, hi1, [&](const Seg2& g) {
      if (meets(g, lo1, hi1)) c[j] = std::min(c[j], segment_distance(a, b, g.a, g.b));
    });
    if (c[j] <= near_mm) continue;
    const double reach = std::min(2.0, c[j]);
    const Eigen::Vector2d lo = a.cwiseMin(b).array() - reach, hi = a.cwiseMax(b).array() + reach;
    index.near(lo, hi, [&](const Seg2& g) {
      if (meets(g, lo, hi) && !meets(g, lo1, hi1)) c[j] = std::min(c[j], segment_distance(a, b, g.a, g.b));
    });
  }
  for (const Seg2& g : segs)
    for (const Eigen::Vector2d* p : {&g.a, &g.b}) {
      if (!inside(*p)) continue;
      std::size_t best = 0;
      double bd = 1e300;
      for (std::size_t j = 0; j < n; ++j) {
        const double d = point_segment_distance(*p, P[j], P[(j + 1) % n]);
        if (d < bd) { bd = d; best = j; }
      }
      c[best] = std::min(c[best], -bd);
    }
  return c;
}

/// The neighbours' footprint along the axis of `fr`: the edges (projected on D's XY plane) of their
/// faces that reach above `zlow` and come within 2 mm of the tooth's largest radius.
template <class S>
std::vector<Seg2> neighbour_footprint(const CrownFrame& fr, const std::vector<TriMesh<S>>& neighbours_S, double zlow) {
  std::vector<Seg2> nb_segments;
  const Eigen::Isometry3d X_DS = fr.X_SD.inverse();
  for (const auto& n : neighbours_S) {
    std::vector<Eigen::Vector3d> q(static_cast<std::size_t>(n.V.rows()));
    for (Eigen::Index i = 0; i < n.V.rows(); ++i) q[std::size_t(i)] = X_DS * Eigen::Vector3d(n.V.row(i).transpose().template cast<double>());
    for (Eigen::Index f = 0; f < n.F.rows(); ++f) {
      const Eigen::Vector3d &a = q[std::size_t(n.F(f, 0))], &b = q[std::size_t(n.F(f, 1))], &c = q[std::size_t(n.F(f, 2))];
      if (std::max({a.z(), b.z(), c.z()}) < zlow) continue;
      if (std::min({a.head<2>().norm(), b.head<2>().norm(), c.head<2>().norm()}) > fr.rmax + 2) continue;
      nb_segments.push_back({a.head<2>(), b.head<2>()});
      nb_segments.push_back({b.head<2>(), c.head<2>()});
      nb_segments.push_back({c.head<2>(), a.head<2>()});
    }
  }
  return nb_segments;
}

/// The margin: z_c, z_m and r_m per half-plane, and what the report says of it.
struct CrownMargin {
  std::vector<double> zc;  ///< cervical end (0 for a given margin)
  std::vector<double> zm;  ///< margin height
  std::vector<double> rm;  ///< finishing-line radius
  double zm_max = 0;
  double min_height_mm = 0, max_height_mm = 0;  ///< z_m − z_c (automatic margin only)
  double max_lowering_mm = 0;                   ///< largest lowering for neighbour clearance
  double min_neighbour_clearance_mm = std::numeric_limits<double>::infinity();  ///< +inf without neighbours
  std::string failure;                          ///< non-empty: no margin (the design's reason)
};

/// Cervical end of half-plane j: the lowest height (bisected to ~1e-9 of the 0.05 mm scan step) at
/// which a horizontal ray meets a side face; nullopt if none does below `zmax`.
inline std::optional<double> cervical_end(const CrownFrame& fr, int j) {
  double lo = 0, hi = -1;
  for (double z = 1e-3; z < fr.zmax; z += 0.05)
    if (fr.side(j, z)) { hi = z; break; } else lo = z;
  if (hi < 0) return std::nullopt;
  for (int it = 0; it < 30; ++it) {
    const double mid = (lo + hi) / 2;
    (fr.side(j, mid) ? hi : lo) = mid;
  }
  return hi;
}

/// Margin stage (see the file comment and docs/design.md, Construction 2).
template <class S>
CrownMargin design_margin(const CrownFrame& fr, const CrownDesignOptions<S>& opt) {
  using std::numbers::pi;
  CrownMargin mg;
  const int nt = fr.num_angles();
  const std::vector<double>& th = fr.th;
  const double w_sh = double(opt.shoulder_width_mm);
  std::vector<double>& zm = mg.zm;
  std::vector<double>& rm = mg.rm;
  std::vector<double>& zc = mg.zc;
  zm.assign(static_cast<std::size_t>(nt), 0.0);
  rm.assign(static_cast<std::size_t>(nt), 0.0);
  zc.assign(static_cast<std::size_t>(nt), 0.0);
  const auto fail = [&](std::string why) {
    mg.failure = std::move(why);
    return mg;
  };
  if (opt.margin_S) {
    // Height of the given polyline as a function of θ (linear between its vertices, sorted by θ).
    std::vector<std::pair<double, double>> tz;
    for (Eigen::Index i = 0; i < opt.margin_S->rows(); ++i) {
      const Eigen::Vector3d p = fr.X_SD.inverse() * Eigen::Vector3d(opt.margin_S->row(i).transpose().template cast<double>());
      tz.push_back({std::atan2(p.y(), p.x()), p.z()});
    }
    std::sort(tz.begin(), tz.end());
    for (int j = 0; j < nt; ++j) {
      double t = th[std::size_t(j)];
      if (t > pi) t -= 2 * pi;
      std::size_t k = 0;
      while (k < tz.size() && tz[k].first < t) ++k;
      const auto& b = tz[k % tz.size()];
      const auto& a = tz[(k + tz.size() - 1) % tz.size()];
      double ta = a.first, tb = b.first;
      if (k == 0) ta -= 2 * pi;
      if (k == tz.size()) tb += 2 * pi;
      const double f = tb - ta > 1e-12 ? (t - ta) / (tb - ta) : 0.0;
      zm[std::size_t(j)] = a.second + f * (b.second - a.second);
    }
  } else {
    for (int j = 0; j < nt; ++j) {
      const auto c = cervical_end(fr, j);
      if (!c) return fail("no side surface of the tooth at θ = " + std::to_string(th[std::size_t(j)]) + " rad");
      zc[std::size_t(j)] = *c;
      zm[std::size_t(j)] = *c + double(opt.margin_height_mm);
    }
  }
  // Neighbour footprints: edges of the neighbour faces that reach above the lowest possible margin
  // and come near the tooth, projected along the insertion axis.
  double zlow = 1e300;
  for (int j = 0; j < nt; ++j) zlow = std::min(zlow, opt.margin_S ? zm[std::size_t(j)] : zc[std::size_t(j)]);
  const FootprintIndex nb_segments(neighbour_footprint(fr, opt.neighbours_S, zlow));
  const auto set_radii = [&]() -> std::string {
    for (int j = 0; j < nt; ++j) {
      const auto r = fr.outer(j, zm[std::size_t(j)]);
      if (!r) return "the margin at θ = " + std::to_string(th[std::size_t(j)]) + " rad is not on the tooth surface";
      rm[std::size_t(j)] = *r;
    }
    return {};
  };
  if (const std::string why = set_radii(); !why.empty()) return fail(why);
  if (!opt.margin_S) {
    // Slope limit along the margin (arc length at the inner shoulder radius r_ref): the largest
    // s-Lipschitz function below the requested margin, raised to the smallest s-Lipschitz function
    // above the cervical end (+ the floor). Both envelopes are s-Lipschitz, so is their maximum.
    const double s_max = opt.max_margin_slope_deg >= 90 ? 0.0 : std::tan(double(opt.max_margin_slope_deg) * pi / 180);
    const double r_ref = std::max(0.25 * *std::min_element(rm.begin(), rm.end()), *std::min_element(rm.begin(), rm.end()) - w_sh);
    const double floor_h = std::min(double(opt.margin_height_mm), 0.05);
    auto arc = [&](int a, int b) {
      const int d = std::abs(a - b);
      return 2 * pi * std::min(d, nt - d) / nt * r_ref;
    };
    std::vector<double> z0 = zm, floor_env(static_cast<std::size_t>(nt));
    if (s_max > 0) {
      for (int j = 0; j < nt; ++j) {
        double L = 1e300, Mf = -1e300;
        for (int k = 0; k < nt; ++k) {
          L = std::min(L, z0[std::size_t(k)] + s_max * arc(j, k));
          Mf = std::max(Mf, zc[std::size_t(k)] + floor_h - s_max * arc(j, k));
        }
        floor_env[std::size_t(j)] = Mf;
        zm[std::size_t(j)] = std::max(L, Mf);
      }
      z0 = zm;
    } else {
      for (int j = 0; j < nt; ++j) floor_env[std::size_t(j)] = zc[std::size_t(j)] + floor_h;
    }
    if (const std::string why = set_radii(); !why.empty()) return fail(why);
    // Neighbour clearance: lower the margin (spread with the same slope limit) where the finishing
    // line's footprint comes closer than the clearance to a neighbour's.
    if (!opt.neighbours_S.empty()) {
      std::vector<double> lowering(static_cast<std::size_t>(nt), 0.0);
      const double step = 0.05;
      for (int it = 0; it < 60; ++it) {
        const auto ec = footprint_edge_clearance(rm, th, nb_segments);
        bool progress = false, violated = false;
        for (int j = 0; j < nt; ++j) {
          if (ec[std::size_t(j)] >= double(opt.neighbour_clearance_mm)) continue;
          violated = true;
          for (int k : {j, (j + 1) % nt})
            if (zm[std::size_t(k)] > floor_env[std::size_t(k)] + 1e-9) {
              lowering[std::size_t(k)] += step;
              progress = true;
            }
        }
        if (!violated || !progress) break;
        for (int j = 0; j < nt; ++j) {
          double spread = 0;
          for (int k = 0; k < nt; ++k) spread = std::max(spread, lowering[std::size_t(k)] - (s_max > 0 ? s_max * arc(j, k) : (j == k ? 0.0 : 1e300)));
          zm[std::size_t(j)] = z0[std::size_t(j)] - spread;
        }
        if (s_max > 0) {  // back to s-Lipschitz (only lowers further), then the floor (also s-Lipschitz)
          const std::vector<double> zl = zm;
          for (int j = 0; j < nt; ++j) {
            double L = 1e300;
            for (int k = 0; k < nt; ++k) L = std::min(L, zl[std::size_t(k)] + s_max * arc(j, k));
            zm[std::size_t(j)] = L;
          }
        }
        for (int j = 0; j < nt; ++j) zm[std::size_t(j)] = std::max(zm[std::size_t(j)], floor_env[std::size_t(j)]);
        if (const std::string why = set_radii(); !why.empty()) return fail(why);
      }
      for (int j = 0; j < nt; ++j) mg.max_lowering_mm = std::max(mg.max_lowering_mm, z0[std::size_t(j)] - zm[std::size_t(j)]);
    }
    double hmn = 1e300, hmx = -1e300;
    for (int j = 0; j < nt; ++j) {
      hmn = std::min(hmn, zm[std::size_t(j)] - zc[std::size_t(j)]);
      hmx = std::max(hmx, zm[std::size_t(j)] - zc[std::size_t(j)]);
    }
    mg.min_height_mm = hmn;
    mg.max_height_mm = hmx;
  }
  if (!opt.neighbours_S.empty()) {
    const auto ec = footprint_edge_clearance(rm, th, nb_segments);
    mg.min_neighbour_clearance_mm = *std::min_element(ec.begin(), ec.end());
  }
  mg.zm_max = *std::max_element(zm.begin(), zm.end());
  return mg;
}

}  // namespace toothprep::design::detail
