#pragma once
/// \file
/// The run-time solid of every `CutterKind`: an axisymmetric body about the bur axis, described by its
/// radius as a function of the height above the tip and, inversely, by the lowest height of its surface
/// at a given distance from the axis. The simulation sweeps this solid; the contact kernels keep their
/// own compile-time cutter types.
///
/// Tool frame: origin at the tip point (the lowest point of the bur on its axis, the cutter location of
/// the contact kernels and `ToolpathPoint::p_T`), +z along the axis toward the shank. The solid is the
/// fluted part only, heights h in [0, flute_length_mm]; the shank above it is not part of the solid.
/// Every profile here is convex, so `radius_at_height` is concave and non-decreasing in h and
/// `tip_height_at_radius` is convex and non-decreasing in the radius — the sweep relies on this.
///
/// Profiles (R = radius_mm, rc = corner_radius_mm, a = half_angle_rad, L = flute_length_mm):
/// - flat: r(h) = R.
/// - ball: a sphere of radius R centred at h = R below a cylinder: r(h) = sqrt(R² − (R − h)²) for h < R.
/// - bull: a flat of radius R − rc, a torus of minor radius rc, then the cylinder R.
/// - taper_flat: r(h) = R + h·tan a.
/// - taper_round: a sphere of radius rc centred at h = rc, tangent to the cone of half angle a at
///   h_t = rc(1 − sin a), r(h_t) = rc·cos a; above it r(h) = rc·cos a + (h − h_t)·tan a. R is unused.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/core/error.hpp"

namespace toothprep {

/// Throws InputError when the spec does not describe a solid: non-positive radius or flute length,
/// a corner radius outside [0, R] (bull) or non-positive (taper_round), a half angle outside [0, 45°),
/// or a flute shorter than the rounded tip of a ball, bull or taper_round bur.
inline void validate_cutter_profile(const CutterSpec& c) {
  const auto bad = [&](const std::string& why) {
    throw InputError("cutter " + std::string(to_string(c.kind)) + ": " + why);
  };
  if (!(c.flute_length_mm > 0) || !std::isfinite(c.flute_length_mm)) bad("flute length must be positive");
  if (!(c.half_angle_rad >= 0) || !(c.half_angle_rad < 0.7853981633974483)) bad("half angle must be in [0, 45 deg)");
  switch (c.kind) {
    case CutterKind::flat:
    case CutterKind::taper_flat:
      if (!(c.radius_mm > 0)) bad("radius must be positive");
      break;
    case CutterKind::ball:
      if (!(c.radius_mm > 0)) bad("radius must be positive");
      if (c.flute_length_mm < c.radius_mm) bad("flute shorter than the ball radius");
      break;
    case CutterKind::bull:
      if (!(c.radius_mm > 0)) bad("radius must be positive");
      if (c.corner_radius_mm < 0 || c.corner_radius_mm > c.radius_mm) bad("corner radius must be in [0, radius]");
      if (c.flute_length_mm < c.corner_radius_mm) bad("flute shorter than the corner radius");
      break;
    case CutterKind::taper_round:
      if (!(c.corner_radius_mm > 0)) bad("tip radius (corner_radius_mm) must be positive");
      if (c.flute_length_mm < c.corner_radius_mm * (1 - std::sin(c.half_angle_rad))) bad("flute shorter than the round tip");
      break;
  }
}

namespace detail {
/// The ball-like tip sphere radius of the kinds that have one (ball, bull corner, taper_round tip).
inline double profile_corner(const CutterSpec& c) {
  switch (c.kind) {
    case CutterKind::ball: return c.radius_mm;
    case CutterKind::bull: return c.corner_radius_mm;
    case CutterKind::taper_round: return c.corner_radius_mm;
    default: return 0.0;
  }
}
}  // namespace detail

/// Radius of the cutter's cross-section at height h above the tip, mm. Zero outside [0, L] (the solid
/// is empty there; at h = 0 a ball or round taper has radius 0 — its tip point).
template <class S>
S cutter_radius_at_height(const CutterSpec& c, S h) {
  const S L = S(c.flute_length_mm);
  if (!(h >= 0) || h > L) return S(0);
  const S R = S(c.radius_mm);
  switch (c.kind) {
    case CutterKind::flat: return R;
    case CutterKind::ball: {
      if (h >= R) return R;
      const S d = R - h;
      return std::sqrt(std::max(S(0), R * R - d * d));
    }
    case CutterKind::bull: {
      const S rc = S(c.corner_radius_mm);
      if (h >= rc) return R;
      const S d = rc - h;
      return (R - rc) + std::sqrt(std::max(S(0), rc * rc - d * d));
    }
    case CutterKind::taper_flat: return R + h * std::tan(S(c.half_angle_rad));
    case CutterKind::taper_round: {
      const S rc = S(c.corner_radius_mm), a = S(c.half_angle_rad);
      const S ht = rc * (1 - std::sin(a));
      if (h < ht) {
        const S d = rc - h;
        return std::sqrt(std::max(S(0), rc * rc - d * d));
      }
      return rc * std::cos(a) + (h - ht) * std::tan(a);
    }
  }
  return S(0);
}

/// Largest radius of the solid (at the top of the flute), mm.
template <class S>
S cutter_max_radius(const CutterSpec& c) {
  return cutter_radius_at_height<S>(c, S(c.flute_length_mm));
}

/// Height above which the cross-section no longer changes (the solid is a cylinder from there to L):
/// 0 for flat, R for ball, rc for bull, L for tapers with a > 0 (their radius grows to the top).
template <class S>
S cutter_cylinder_start(const CutterSpec& c) {
  switch (c.kind) {
    case CutterKind::flat: return S(0);
    case CutterKind::ball: return S(c.radius_mm);
    case CutterKind::bull: return S(c.corner_radius_mm);
    case CutterKind::taper_flat:
      return c.half_angle_rad > 0 ? S(c.flute_length_mm) : S(0);
    case CutterKind::taper_round:
      return c.half_angle_rad > 0 ? S(c.flute_length_mm) : S(c.corner_radius_mm);
  }
  return S(c.flute_length_mm);
}

/// Lowest height of the solid at horizontal distance rho from the axis (the tip profile), mm:
/// the solid's vertical extent at that distance is [tip_height, L]. +infinity for rho beyond
/// `cutter_max_radius` (no material there); rho < 0 is treated as |rho|.
template <class S>
S cutter_tip_height_at_radius(const CutterSpec& c, S rho) {
  rho = std::abs(rho);
  const S inf = std::numeric_limits<S>::infinity();
  const S L = S(c.flute_length_mm);
  const S R = S(c.radius_mm);
  switch (c.kind) {
    case CutterKind::flat: return rho <= R ? S(0) : inf;
    case CutterKind::ball:
      return rho <= R ? R - std::sqrt(std::max(S(0), R * R - rho * rho)) : inf;
    case CutterKind::bull: {
      const S rc = S(c.corner_radius_mm), r0 = R - rc;
      if (rho <= r0) return S(0);
      if (rho > R) return inf;
      const S d = rho - r0;
      return rc - std::sqrt(std::max(S(0), rc * rc - d * d));
    }
    case CutterKind::taper_flat: {
      if (rho <= R) return S(0);
      const S ta = std::tan(S(c.half_angle_rad));
      if (!(ta > 0)) return inf;
      const S h = (rho - R) / ta;
      return h <= L ? h : inf;
    }
    case CutterKind::taper_round: {
      const S rc = S(c.corner_radius_mm), a = S(c.half_angle_rad);
      const S rt = rc * std::cos(a), ht = rc * (1 - std::sin(a));
      if (rho <= rt) return rc - std::sqrt(std::max(S(0), rc * rc - rho * rho));
      const S ta = std::tan(a);
      if (!(ta > 0)) return rho <= rc ? rc - std::sqrt(std::max(S(0), rc * rc - rho * rho)) : inf;
      const S h = ht + (rho - rt) / ta;
      return h <= L ? h : inf;
    }
  }
  return inf;
}

namespace detail {
/// Distance in the (ρ, h) half-plane from q to the closed convex polygon `poly` (counter-clockwise); 0 inside.
template <class S, std::size_t N>
S distance_to_convex_polygon(S qr, S qh, const std::array<std::array<S, 2>, N>& poly) {
  bool inside = true;
  S best = std::numeric_limits<S>::infinity();
  for (std::size_t i = 0; i < N; ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % N];
    const S er = b[0] - a[0], eh = b[1] - a[1], pr = qr - a[0], ph = qh - a[1];
    if (er * ph - eh * pr < 0) inside = false;
    const S ee = er * er + eh * eh;
    const S t = ee > 0 ? std::clamp((pr * er + ph * eh) / ee, S(0), S(1)) : S(0);
    best = std::min(best, std::hypot(pr - t * er, ph - t * eh));
  }
  return inside ? S(0) : best;
}

/// Distance from (qr, qh) to the rectangle [0, w] × [h0, h1].
template <class S>
S distance_to_rectangle(S qr, S qh, S w, S h0, S h1) {
  const S dr = std::max({S(0) - qr, qr - w, S(0)});
  const S dh = std::max({h0 - qh, qh - h1, S(0)});
  return std::hypot(dr, dh);
}
}  // namespace detail

/// Euclidean distance from a point to the solid, 0 inside it; the point given by its distance from
/// the axis rho (≥ 0) and its height h above the tip. Exact for every kind: the solid is a solid of
/// revolution, so the 3D distance is the distance to its profile region in the (ρ, h) half-plane.
/// flat, ball and bull: the cylinder above the corner height rc united with the half-disc swept by a
/// disc of radius rc along the flat (0..R − rc at height rc); tapers: their profile polygon, united with
/// the tip sphere for taper_round (the cone is tangent to it, so the union is the solid).
template <class S>
S cutter_distance(const CutterSpec& c, S rho, S h) {
  rho = std::abs(rho);
  const S L = S(c.flute_length_mm), R = S(c.radius_mm);
  switch (c.kind) {
    case CutterKind::flat:
    case CutterKind::ball:
    case CutterKind::bull: {
      const S rc = S(detail::profile_corner(c));
      const S d_cyl = detail::distance_to_rectangle(rho, h, R, rc, L);
      if (h >= rc || rc <= 0) return d_cyl;
      const S r_flat = R - rc;  // the corner circle's centre runs from (0, rc) to (r_flat, rc)
      const S d_corner = std::max(S(0), std::hypot(std::max(S(0), rho - r_flat), rc - h) - rc);
      return std::min(d_cyl, d_corner);
    }
    case CutterKind::taper_flat: {
      const S R1 = R + L * std::tan(S(c.half_angle_rad));
      const std::array<std::array<S, 2>, 4> poly{{{S(0), S(0)}, {R, S(0)}, {R1, L}, {S(0), L}}};
      return detail::distance_to_convex_polygon(rho, h, poly);
    }
    case CutterKind::taper_round: {
      const S rc = S(c.corner_radius_mm), a = S(c.half_angle_rad);
      const S rt = rc * std::cos(a), ht = rc * (1 - std::sin(a));
      const S R1 = rt + (L - ht) * std::tan(a);
      const std::array<std::array<S, 2>, 4> poly{{{S(0), ht}, {rt, ht}, {R1, L}, {S(0), L}}};
      const S d_cone = detail::distance_to_convex_polygon(rho, h, poly);
      if (h >= ht) return d_cone;  // the sphere's part above ht lies in the cone (or above the flute)
      return std::min(d_cone, std::max(S(0), std::hypot(rho, h - rc) - rc));
    }
  }
  return std::numeric_limits<S>::infinity();
}

/// Whether a point p (tool frame: tip at the origin, axis +z) lies in the closed solid.
template <class S>
bool cutter_contains(const CutterSpec& c, S x, S y, S z) {
  if (!(z >= 0) || z > S(c.flute_length_mm)) return false;
  const S rho = std::sqrt(x * x + y * y);
  return rho <= cutter_max_radius<S>(c) && z >= cutter_tip_height_at_radius<S>(c, rho);
}

/// Exact volume of the solid, mm³ (Pappus for the rounded parts, frusta for the cones).
inline double cutter_volume(const CutterSpec& c) {
  constexpr double pi = 3.14159265358979323846;
  const double L = c.flute_length_mm, R = c.radius_mm;
  switch (c.kind) {
    case CutterKind::flat: return pi * R * R * L;
    case CutterKind::ball: return 2.0 / 3.0 * pi * R * R * R + pi * R * R * (L - R);
    case CutterKind::bull: {
      const double rc = c.corner_radius_mm, r0 = R - rc;
      // Corner region h in [0, rc]: integral of pi (r0 + sqrt(rc^2 - (rc-h)^2))^2 dh.
      const double quarter_disc = pi * rc * rc / 4;                    // area under sqrt over [0, rc]
      const double corner = pi * (r0 * r0 * rc + 2 * r0 * quarter_disc + 2.0 / 3.0 * rc * rc * rc);
      return corner + pi * R * R * (L - rc);
    }
    case CutterKind::taper_flat: {
      const double R1 = R + L * std::tan(c.half_angle_rad);
      return pi * L / 3 * (R * R + R * R1 + R1 * R1);
    }
    case CutterKind::taper_round: {
      const double rc = c.corner_radius_mm, a = c.half_angle_rad;
      const double ht = rc * (1 - std::sin(a));
      // Spherical cap of height ht, then a frustum from r(ht) to r(L).
      const double cap = pi * ht * ht * (3 * rc - ht) / 3;
      const double r0 = rc * std::cos(a), r1 = r0 + (L - ht) * std::tan(a);
      return cap + pi * (L - ht) / 3 * (r0 * r0 + r0 * r1 + r1 * r1);
    }
  }
  return 0;
}

}  // namespace toothprep
