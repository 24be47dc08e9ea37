#pragma once
/// \file
/// `cutter_overlap_depth`: how deep the mesh reaches into the cutter placed at a cutter location, for
/// verifying that a CL touches without gouging.
///
/// Measure (radial depth): for the cutter with tip at cl (axis +z of the tool frame), a mesh point q at
/// height h = q_z − cl_z above the tip and horizontal distance ρ from the axis lies inside a cutter
/// part spanning [h0, h1] iff h0 + tol < h ≤ h1 and ρ < R(h); its depth is R(h) − ρ. The cutter's
/// parts reach up to H = `length()` (the flute and any shank). The result is the maximum depth over
/// the mesh, 0 when nothing is inside (touching gives 0: material level with the flat tip, or with
/// the lower face of a shank wider than the flute, only touches). This is the Euclidean penetration
/// for a cylinder's flank, and within a factor cos α of it for cones; material lying under a flat tip
/// counts from h > tol.length_mm
/// on with its radial depth (so a flat tip lowered into a floor reports about its radius: the floor is
/// well inside, not grazed). Method: per triangle, the cross-section at height h is a segment; the depth
/// of its nearest point to the axis is concave in h within each cutter part and is maximised there by
/// golden-section search (~1e-15 relative in double); horizontal triangles use the exact
/// point–triangle distance.

#include <algorithm>
#include <cmath>

#include "toothprep/contact/clearance.hpp"
#include "toothprep/contact/drop_cutter.hpp"

namespace toothprep {

namespace detail {

template <class S>
inline S dist_point_segment_2d(const Vec2<S>& p, const Vec2<S>& a, const Vec2<S>& b) {
  const Vec2<S> e = b - a;
  const S ee = e.squaredNorm();
  const S t = ee > S(0) ? std::clamp((p - a).dot(e) / ee, S(0), S(1)) : S(0);
  return (a + t * e - p).norm();
}

template <class S>
inline S dist_point_triangle_2d(const Vec2<S>& p, const Vec2<S>& a, const Vec2<S>& b, const Vec2<S>& c) {
  auto cross = [](const Vec2<S>& u, const Vec2<S>& v) { return u.x() * v.y() - u.y() * v.x(); };
  const S d1 = cross(b - a, p - a), d2 = cross(c - b, p - b), d3 = cross(a - c, p - c);
  const bool neg = d1 < 0 || d2 < 0 || d3 < 0, pos = d1 > 0 || d2 > 0 || d3 > 0;
  if (!(neg && pos)) return S(0);
  return std::min({dist_point_segment_2d(p, a, b), dist_point_segment_2d(p, b, c), dist_point_segment_2d(p, c, a)});
}

/// Horizontal distance from the axis (origin of xy) to the section of triangle v (local, h heights) at h.
template <class S>
inline S section_distance(const std::array<Vec3<S>, 3>& v, S h) {
  std::array<Vec2<S>, 6> pts;
  int n = 0;
  for (int k = 0; k < 3; ++k) {
    const Vec3<S>& p = v[static_cast<std::size_t>(k)];
    const Vec3<S>& q = v[static_cast<std::size_t>((k + 1) % 3)];
    const S dp = p.z() - h, dq = q.z() - h;
    if (dp == S(0)) pts[static_cast<std::size_t>(n++)] = p.template head<2>();
    if ((dp < S(0) && dq > S(0)) || (dp > S(0) && dq < S(0))) {
      const S t = dp / (dp - dq);
      pts[static_cast<std::size_t>(n++)] = (p + t * (q - p)).template head<2>();
    }
  }
  if (n == 0) return std::numeric_limits<S>::infinity();
  S best = std::numeric_limits<S>::infinity();
  const Vec2<S> o = Vec2<S>::Zero();
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j)
      best = std::min(best, dist_point_segment_2d(o, pts[static_cast<std::size_t>(i)], pts[static_cast<std::size_t>(j)]));
  return best;
}

/// The depth of one triangle (local to cl) inside the cutter; parts that cannot beat `floor` (their
/// radius minus the piece's distance from the axis) are skipped.
template <Cutter C>
inline typename C::Scalar face_overlap_depth(const C& cutter, const std::array<Vec3<typename C::Scalar>, 3>& v,
                                             const Tolerances<typename C::Scalar>& tol, typename C::Scalar floor = 0) {
  using S = typename C::Scalar;
  const S zlo = std::min({v[0].z(), v[1].z(), v[2].z()}), zhi = std::max({v[0].z(), v[1].z(), v[2].z()});
  S best = floor;
  // Part by part: within one part R(h) is concave and the section's distance convex, so the depth is
  // concave there (a shank wider than the flute makes R jump at the flute's top).
  for (const CutterPart<S>& part : cutter.parts()) {
    // Material level with a part's lower face (the flat tip, the shank's face over a thinner flute)
    // touches it; it is inside from tol above on.
    const S lo = std::max(zlo, part.h0 + tol.length_mm), hi = std::min(zhi, part.h1);
    if (!(lo <= hi)) continue;
    // Exact bound: no point of the triangle's piece within the part's heights is deeper than the
    // part's largest radius minus the piece's distance from the axis; most faces of the query box
    // are out of reach, and once a deep face is found most of the rest cannot beat it.
    const S r_part = std::max(part.radius(part.h0), part.radius(part.h1));
    if (!(r_part - clipped_triangle_distance(v, lo, hi) > best)) continue;
    if (zlo == zhi) {  // horizontal triangle
      const S d = dist_point_triangle_2d<S>(Vec2<S>::Zero(), v[0].template head<2>(), v[1].template head<2>(), v[2].template head<2>());
      best = std::max(best, part.radius(zlo) - d);
      continue;
    }
    auto depth = [&](S h) { return part.radius(h) - section_distance(v, h); };
    best = std::max({best, depth(lo), depth(hi)});
    if (hi > lo) {
      const S h = golden_min<S>([&](S x) { return -depth(x); }, lo, hi);
      best = std::max(best, depth(h));
    }
  }
  return std::max(S(0), best);
}

}  // namespace detail

/// Maximum radial depth (mm, ≥ 0) of the mesh inside the cutter with its tip at `cl` (tool frame).
/// See the file comment for the measure. Visits only faces whose box meets the cutter's box.
template <Cutter C>
typename C::Scalar cutter_overlap_depth(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh, const Vec3<typename C::Scalar>& cl,
                                        const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  const S R = cutter.max_radius();
  S hmin = cutter.length();
  for (const CutterPart<S>& part : cutter.parts()) hmin = std::min(hmin, part.h0);
  const Eigen::AlignedBox<S, 3> box(Vec3<S>(cl.x() - R, cl.y() - R, cl.z() + hmin), Vec3<S>(cl.x() + R, cl.y() + R, cl.z() + cutter.length()));
  S best = 0;
  // No depth exceeds the largest radius (the axis inside the material): stop there.
  const std::array<S, 3> lo{box.min().x(), box.min().y(), box.min().z()}, hi{box.max().x(), box.max().y(), box.max().z()};
  auto meets = [&](const auto& n) {
    for (int k = 0; k < 3; ++k)
      if (S(n.hi[std::size_t(k)]) < lo[std::size_t(k)] || S(n.lo[std::size_t(k)]) > hi[std::size_t(k)]) return false;
    return true;
  };
  const auto& faces = cmesh.faces();
  const auto& boxes = cmesh.face_boxes();
  cmesh.tree().visit([&](const auto& n) { return best < R && meets(n); },
                     [&](int i) {
                       if (!(best < R) || !meets(boxes[static_cast<std::size_t>(i)])) return;
                       const auto& fc = faces[static_cast<std::size_t>(i)];
                       const std::array<Vec3<S>, 3> v{Vec3<S>(fc.a - cl), Vec3<S>(fc.b - cl), Vec3<S>(fc.c - cl)};
                       best = std::max(best, detail::face_overlap_depth(cutter, v, tol, best));
                     });
  return best;
}

}  // namespace toothprep
