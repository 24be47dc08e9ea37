#pragma once
/// \file
/// `cutter_clear`: whether a cutter placed at a cutter location keeps at least a clearance g from a
/// mesh (the obstacles a bur must not come near: neighbouring teeth, gingiva, cheek).
///
/// Frame: the tool frame T of the `ContactMesh` (+z = tool axis). The cutter is replaced by its
/// `BoundingCylinders` grown by g (each part's bounding cylinder, radius + g, reaching g below and
/// above the part's height span), which contain every point within g of the cutter: "clear" is a
/// proof that the distance from the cutter to the mesh is at least g (up to g·(√2 − 1) more at the
/// cylinders' rims). Exact for that stack: per face and cylinder (radius R over heights [a, b]) the
/// triangle is clipped to the slab a ≤ z ≤ b (a convex polygon of at most five vertices) and meets
/// the cylinder iff its XY projection comes closer than R to the axis.
///
/// Conventions: touching (distance exactly g) is clear; vertical and horizontal faces need no special
/// case (a vertical face projects onto a segment, a horizontal one is kept whole inside the slab);
/// degenerate faces are tested as the segments or points they are. The walk stops at the first face
/// that meets the stack.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/core/tolerances.hpp"

namespace toothprep {

namespace detail {

/// Smallest XY distance from the axis to triangle v (x, y relative to the axis, absolute z) clipped
/// to zlo ≤ z ≤ zhi: 0 when the axis passes through the piece, +infinity when nothing is left.
template <class S>
S clipped_triangle_distance(const std::array<Vec3<S>, 3>& v, S zlo, S zhi) {
  std::array<Vec3<S>, 8> a, b;
  int na = 3;
  for (int k = 0; k < 3; ++k) a[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(k)];
  auto clip = [](const std::array<Vec3<S>, 8>& in, int n, std::array<Vec3<S>, 8>& out, S level, S sign) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3<S>& p = in[static_cast<std::size_t>(i)];
      const Vec3<S>& q = in[static_cast<std::size_t>((i + 1) % n)];
      const S dp = sign * (p.z() - level), dq = sign * (q.z() - level);
      if (dp >= S(0)) out[static_cast<std::size_t>(m++)] = p;
      if ((dp > S(0) && dq < S(0)) || (dp < S(0) && dq > S(0))) {
        const S t = dp / (dp - dq);
        out[static_cast<std::size_t>(m++)] = p + t * (q - p);
      }
    }
    return m;
  };
  const int nb = clip(a, na, b, zlo, S(1));
  if (nb == 0) return std::numeric_limits<S>::infinity();
  na = clip(b, nb, a, zhi, S(-1));
  if (na == 0) return std::numeric_limits<S>::infinity();
  S best2 = std::numeric_limits<S>::infinity();
  bool pos = false, neg = false;
  for (int i = 0; i < na; ++i) {
    const Vec3<S>& p = a[static_cast<std::size_t>(i)];
    const Vec3<S>& q = a[static_cast<std::size_t>((i + 1) % na)];
    best2 = std::min(best2, p.x() * p.x() + p.y() * p.y());
    const S ex = q.x() - p.x(), ey = q.y() - p.y();
    const S ee = ex * ex + ey * ey;
    if (ee > S(0)) {
      const S t = std::clamp(-(p.x() * ex + p.y() * ey) / ee, S(0), S(1));
      const S cx = p.x() + t * ex, cy = p.y() + t * ey;
      best2 = std::min(best2, cx * cx + cy * cy);
    }
    const S cr = p.x() * q.y() - p.y() * q.x();
    pos = pos || cr > S(0);
    neg = neg || cr < S(0);
  }
  if (na >= 3 && !(pos && neg) && (pos || neg)) return S(0);
  return std::sqrt(best2);
}

/// Whether triangle v (x, y relative to the axis, absolute z) clipped to zlo ≤ z ≤ zhi has a point
/// closer than R to the axis in XY.
template <class S>
bool clipped_triangle_within(const std::array<Vec3<S>, 3>& v, S zlo, S zhi, S R) {
  std::array<Vec3<S>, 8> a, b;
  int na = 3;
  for (int k = 0; k < 3; ++k) a[static_cast<std::size_t>(k)] = v[static_cast<std::size_t>(k)];
  // Sutherland–Hodgman against z ≥ zlo, then z ≤ zhi.
  auto clip = [](const std::array<Vec3<S>, 8>& in, int n, std::array<Vec3<S>, 8>& out, S level, S sign) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3<S>& p = in[static_cast<std::size_t>(i)];
      const Vec3<S>& q = in[static_cast<std::size_t>((i + 1) % n)];
      const S dp = sign * (p.z() - level), dq = sign * (q.z() - level);
      if (dp >= S(0)) out[static_cast<std::size_t>(m++)] = p;
      if ((dp > S(0) && dq < S(0)) || (dp < S(0) && dq > S(0))) {
        const S t = dp / (dp - dq);
        out[static_cast<std::size_t>(m++)] = p + t * (q - p);
      }
    }
    return m;
  };
  const int nb = clip(a, na, b, zlo, S(1));
  if (nb == 0) return false;
  na = clip(b, nb, a, zhi, S(-1));
  if (na == 0) return false;
  const S R2 = R * R;
  // Inside the projected polygon (either orientation, boundary included) or closer than R to an edge.
  bool pos = false, neg = false;
  for (int i = 0; i < na; ++i) {
    const Vec3<S>& p = a[static_cast<std::size_t>(i)];
    const Vec3<S>& q = a[static_cast<std::size_t>((i + 1) % na)];
    if (p.x() * p.x() + p.y() * p.y() < R2) return true;
    const S ex = q.x() - p.x(), ey = q.y() - p.y();
    const S ee = ex * ex + ey * ey;
    if (ee > S(0)) {
      const S t = std::clamp(-(p.x() * ex + p.y() * ey) / ee, S(0), S(1));
      const S cx = p.x() + t * ex, cy = p.y() + t * ey;
      if (cx * cx + cy * cy < R2) return true;
    }
    const S cr = p.x() * q.y() - p.y() * q.x();   // sign of the origin against edge p→q
    pos = pos || cr > S(0);
    neg = neg || cr < S(0);
  }
  return na >= 3 && !(pos && neg) && (pos || neg);
}

/// Whether face f (tool frame) meets the stack `cyl` with its tip at `tip`.
template <class S>
bool face_meets_cylinders(const BoundingCylinders<S>& cyl, const typename ContactMesh<S>::Face& f, const Vec3<S>& tip) {
  const std::array<Vec3<S>, 3> v{Vec3<S>(f.a.x() - tip.x(), f.a.y() - tip.y(), f.a.z()),
                                 Vec3<S>(f.b.x() - tip.x(), f.b.y() - tip.y(), f.b.z()),
                                 Vec3<S>(f.c.x() - tip.x(), f.c.y() - tip.y(), f.c.z())};
  for (const CutterPart<S>& p : cyl.parts())
    if (clipped_triangle_within(v, tip.z() + p.h0, tip.z() + p.h1, p.r0)) return true;
  return false;
}

}  // namespace detail

/// True when `cutter` with its tip at `cl` (tool frame) keeps at least `clearance_mm` (≥ 0) from every
/// face of `cmesh` (see the file comment: conservative by the grown bounding cylinders). Visits only
/// faces whose box meets the stack's box and stops at the first that meets the stack.
template <Cutter C>
bool cutter_clear(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh, const Vec3<typename C::Scalar>& cl,
                  typename C::Scalar clearance_mm) {
  using S = typename C::Scalar;
  if (cmesh.num_faces() == 0) return true;
  const BoundingCylinders<S> cyl(cutter, clearance_mm);
  const Vec3<S> tip = cyl.tip_for(cl);
  const S R = cyl.max_radius();
  const std::array<S, 3> lo{cl.x() - R, cl.y() - R, tip.z()}, hi{cl.x() + R, cl.y() + R, tip.z() + cyl.length()};
  bool hit = false;
  const auto& faces = cmesh.faces();
  const auto& boxes = cmesh.face_boxes();
  auto meets = [&](const auto& n) {
    for (int k = 0; k < 3; ++k)
      if (S(n.hi[std::size_t(k)]) < lo[std::size_t(k)] || S(n.lo[std::size_t(k)]) > hi[std::size_t(k)]) return false;
    return true;
  };
  cmesh.tree().visit([&](const auto& n) { return !hit && meets(n); },
                     [&](int i) {
                       if (hit || !meets(boxes[static_cast<std::size_t>(i)])) return;
                       hit = detail::face_meets_cylinders(cyl, faces[static_cast<std::size_t>(i)], tip);
                     });
  return !hit;
}

/// Reference: every face tested (no tree). Same answer as `cutter_clear`; for tests.
template <Cutter C>
bool cutter_clear_brute_force(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh, const Vec3<typename C::Scalar>& cl,
                              typename C::Scalar clearance_mm) {
  using S = typename C::Scalar;
  const BoundingCylinders<S> cyl(cutter, clearance_mm);
  const Vec3<S> tip = cyl.tip_for(cl);
  for (const auto& f : cmesh.faces())
    if (detail::face_meets_cylinders(cyl, f, tip)) return false;
  return true;
}

}  // namespace toothprep
