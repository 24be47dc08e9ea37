#pragma once
/// \file
/// Exact intersections of the volume swept by a vertical axisymmetric bur with single dexel lines.
///
/// A move is the straight motion of the tip point from p0 to p1 with the axis fixed to +z. The bur
/// solid is convex (contact/cutter_profile.hpp), so the swept volume — the Minkowski sum of the solid
/// and the segment — is convex and meets every line in at most one interval. Two move kinds are
/// computed in closed form:
/// - horizontal moves (p0.z = p1.z) of any profile: every horizontal slice of the sweep is a stadium
///   (the slice disk swept along the segment), and the vertical extent over a point at distance ρ from
///   the segment is [z + tip_height(ρ), z + L];
/// - sloped moves of a flat-end bur: the slice at height z is the stadium of the sub-segment whose
///   tip heights lie in [z − L, z], and a vertical line meets the sweep over the parameter range
///   where the axis passes within R.
/// `split_move` turns a sloped move of any other profile into horizontal steps whose heights differ
/// from the true motion by at most a tolerance ε; since every tool position moves by at most ε, the
/// Hausdorff distance between the true and the stepped swept volume is at most ε.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "toothprep/contact/cutter_profile.hpp"
#include "toothprep/core/eigen_types.hpp"

namespace toothprep::simulation {

/// A closed interval; empty when lo > hi.
template <class S>
struct Interval {
  S lo = S(1), hi = S(-1);
  bool empty() const { return !(lo <= hi); }
};

/// Intersection of the stadium {p : dist(p, segment ab) ≤ r} with the line v = c, as an interval
/// of u. 2D coordinates (u, v). Degenerate segments give the disk's chord; r ≤ 0 gives empty except
/// for a line through the segment itself when r == 0.
template <class S>
Interval<S> stadium_chord(S au, S av, S bu, S bv, S r, S c) {
  Interval<S> out;
  if (r < 0) return out;
  const auto add = [&](S lo, S hi) {
    if (out.empty()) { out.lo = lo; out.hi = hi; }
    else { out.lo = std::min(out.lo, lo); out.hi = std::max(out.hi, hi); }
  };
  const auto disk = [&](S pu, S pv) {
    const S dv = c - pv, q = r * r - dv * dv;
    if (q < 0) return;
    const S h = std::sqrt(q);
    add(pu - h, pu + h);
  };
  disk(au, av);
  disk(bu, bv);
  const S du = bu - au, dv = bv - av, len = std::sqrt(du * du + dv * dv);
  if (len > 0) {
    const S eu = du / len, ev = dv / len;   // along the segment
    const S mu = -ev, mv = eu;              // normal
    // Points (u, c): normal offset m·(p − a) = mu (u − au) + mv (c − av) ∈ [−r, r],
    // along offset e·(p − a) = eu (u − au) + ev (c − av) ∈ [0, len].
    S ulo = -std::numeric_limits<S>::infinity(), uhi = std::numeric_limits<S>::infinity();
    const auto clip = [&](S alpha, S beta, S lo, S hi) {
      if (alpha == 0) {
        if (beta < lo || beta > hi) { ulo = S(1); uhi = S(-1); }
        return;
      }
      S t0 = (lo - beta) / alpha, t1 = (hi - beta) / alpha;
      if (t0 > t1) std::swap(t0, t1);
      ulo = std::max(ulo, t0);
      uhi = std::min(uhi, t1);
    };
    clip(mu, mv * (c - av) - mu * au, -r, r);
    clip(eu, ev * (c - av) - eu * au, S(0), len);
    if (ulo <= uhi) add(ulo, uhi);
  }
  return out;
}

/// Horizontal distance from (qx, qy) to the segment (ax, ay)–(bx, by).
template <class S>
S segment_distance_2d(S ax, S ay, S bx, S by, S qx, S qy) {
  const S du = bx - ax, dv = by - ay, l2 = du * du + dv * dv;
  S t = 0;
  if (l2 > 0) t = std::clamp(((qx - ax) * du + (qy - ay) * dv) / l2, S(0), S(1));
  const S ex = ax + t * du - qx, ey = ay + t * dv - qy;
  return std::sqrt(ex * ex + ey * ey);
}

/// Precomputed bur profile for the kernels.
template <class S>
struct SweptProfile {
  CutterSpec spec;
  S L = 0, r_max = 0, r_cyl = 0, cyl_start = 0;
  bool flat = false;

  explicit SweptProfile(const CutterSpec& c) : spec(c) {
    validate_cutter_profile(c);
    L = S(c.flute_length_mm);
    r_max = cutter_max_radius<S>(c);
    cyl_start = cutter_cylinder_start<S>(c);
    r_cyl = cutter_radius_at_height<S>(c, std::min(cyl_start, L));
    flat = c.kind == CutterKind::flat || (c.kind == CutterKind::taper_flat && c.half_angle_rad == 0);
  }
  S radius(S h) const { return h >= cyl_start && h <= L ? r_cyl : cutter_radius_at_height<S>(spec, h); }
  S tip_height(S rho) const { return flat ? (rho <= r_max ? S(0) : std::numeric_limits<S>::infinity())
                                          : cutter_tip_height_at_radius<S>(spec, rho); }
};

/// One straight move of the tip point, p0 → p1 (tooth frame, mm); `exact_slope` marks a sloped move
/// of a flat bur, computed in closed form; all other moves are horizontal (p0.z == p1.z).
template <class S>
struct Move {
  Vec3<S> p0, p1;
  bool sloped = false;
};

/// Splits p0 → p1 into moves the kernels compute exactly: one move for a flat bur or a horizontal
/// motion; otherwise n = ceil(|Δz| / (2ε)) horizontal steps, step m covering the parameter range
/// [m/n, (m+1)/n] at the height of its midpoint (tool positions displaced by at most ε).
template <class S>
void split_move(const SweptProfile<S>& prof, const Vec3<S>& p0, const Vec3<S>& p1, S eps, std::vector<Move<S>>& out) {
  const S dz = p1.z() - p0.z();
  if (dz == 0) {
    out.push_back({p0, p1, false});
    return;
  }
  if (prof.flat) {
    out.push_back({p0, p1, true});
    return;
  }
  const S adz = std::abs(dz);
  const int n = std::max(1, static_cast<int>(std::ceil(adz / (S(2) * eps))));
  for (int m = 0; m < n; ++m) {
    const S t0 = S(m) / S(n), t1 = S(m + 1) / S(n), tm = (t0 + t1) / 2;
    Vec3<S> a = p0 + t0 * (p1 - p0), b = p0 + t1 * (p1 - p0);
    const S z = p0.z() + tm * dz;
    a.z() = z;
    b.z() = z;
    out.push_back({a, b, false});
  }
}

/// The sweep of a move along the vertical line through (qx, qy): interval of z.
template <class S>
Interval<S> swept_z(const SweptProfile<S>& prof, const Move<S>& m, S qx, S qy) {
  Interval<S> out;
  if (!m.sloped) {
    const S rho = segment_distance_2d(m.p0.x(), m.p0.y(), m.p1.x(), m.p1.y(), qx, qy);
    if (rho > prof.r_max) return out;
    const S z = m.p0.z();
    out.lo = z + prof.tip_height(rho);
    out.hi = z + prof.L;
    return out;
  }
  // Flat bur, sloped: parameters t with |w − t u| ≤ R.
  const S ux = m.p1.x() - m.p0.x(), uy = m.p1.y() - m.p0.y();
  const S wx = qx - m.p0.x(), wy = qy - m.p0.y();
  const S a = ux * ux + uy * uy, R = prof.r_max;
  S t0 = 0, t1 = 1;
  if (a > 0) {
    const S b = wx * ux + wy * uy, c = wx * wx + wy * wy - R * R;
    const S disc = b * b - a * c;
    if (disc < 0) return out;
    const S sq = std::sqrt(disc);
    t0 = std::max(S(0), (b - sq) / a);
    t1 = std::min(S(1), (b + sq) / a);
    if (t0 > t1) return out;
  } else if (wx * wx + wy * wy > R * R) {
    return out;
  }
  const S dz = m.p1.z() - m.p0.z();
  const S z0 = m.p0.z() + t0 * dz, z1 = m.p0.z() + t1 * dz;
  out.lo = std::min(z0, z1);
  out.hi = std::max(z0, z1) + prof.L;
  return out;
}

/// The sweep of a move along the horizontal line {v = c_v, z = c_z} running along axis u (u, v are
/// 0/1 for x/y in either order): interval of the u coordinate.
template <class S>
Interval<S> swept_horizontal(const SweptProfile<S>& prof, const Move<S>& m, int u, int v, S c_v, S c_z) {
  if (!m.sloped) {
    const S h = c_z - m.p0.z();
    if (h < 0 || h > prof.L) return {};
    return stadium_chord(m.p0[u], m.p0[v], m.p1[u], m.p1[v], prof.radius(h), c_v);
  }
  const S dz = m.p1.z() - m.p0.z();
  S t0 = (c_z - prof.L - m.p0.z()) / dz, t1 = (c_z - m.p0.z()) / dz;
  if (t0 > t1) std::swap(t0, t1);
  t0 = std::max(t0, S(0));
  t1 = std::min(t1, S(1));
  if (t0 > t1) return {};
  const Vec3<S> a = m.p0 + t0 * (m.p1 - m.p0), b = m.p0 + t1 * (m.p1 - m.p0);
  return stadium_chord(a[u], a[v], b[u], b[v], prof.r_max, c_v);
}

}  // namespace toothprep::simulation
