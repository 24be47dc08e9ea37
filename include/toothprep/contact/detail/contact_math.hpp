#pragma once
/// \file
/// Private helpers of the contact kernels: root finding, 1-D convex search, barycentric tests,
/// candidate ordering.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/contact/cutters.hpp"
#include "toothprep/core/tolerances.hpp"

/// Forces a node-bound lambda inline into the tree walk (`[&](...) TOOTHPREP_FORCE_INLINE -> S {}`):
/// GCC otherwise calls it out of line, ~5 % of a push query.
#if defined(__GNUC__) || defined(__clang__)
#define TOOTHPREP_FORCE_INLINE __attribute__((always_inline))
#else
#define TOOTHPREP_FORCE_INLINE
#endif

namespace toothprep::detail {

/// Real roots of a2 t² + a1 t + a0 = 0 (degenerate leading terms handled); returns their count.
template <class S>
inline int solve_quadratic(S a2, S a1, S a0, std::array<S, 2>& t) {
  const S scale = std::max({std::abs(a2), std::abs(a1), std::abs(a0)});
  if (!(scale > S(0)) || !std::isfinite(scale)) return 0;
  a2 /= scale;
  a1 /= scale;
  a0 /= scale;
  if (a2 == S(0)) {
    if (a1 == S(0)) return 0;
    t[0] = -a0 / a1;
    return 1;
  }
  S disc = a1 * a1 - S(4) * a2 * a0;
  if (disc < S(0)) {
    // A double root perturbed by rounding (e.g. a critical point where the derivative's square vanishes):
    // keep it.
    if (-disc > S(64) * std::numeric_limits<S>::epsilon() * (a1 * a1 + std::abs(S(4) * a2 * a0))) return 0;
    disc = 0;
  }
  const S sq = std::sqrt(disc);
  const S q = a1 >= S(0) ? S(-0.5) * (a1 + sq) : S(-0.5) * (a1 - sq);
  int n = 0;
  t[static_cast<std::size_t>(n++)] = q / a2;
  if (q != S(0)) t[static_cast<std::size_t>(n++)] = a0 / q;
  return n;
}

/// Golden-section search for the minimum of f, unimodal on [lo, hi]; returns the abscissa.
template <class S, class F>
inline S golden_min(F&& f, S lo, S hi) {
  constexpr int iters = std::numeric_limits<S>::digits > 30 ? 90 : 45;
  const S g = S(0.6180339887498949);
  S x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  S f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < iters && hi - lo > S(0); ++i) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return f1 <= f2 ? x1 : x2;
}

/// Bisection for the sign change of f between lo (f(lo) has sign of `lo_negative`) and hi.
template <class S, class F>
inline S bisect(F&& f, S lo, S hi) {
  const bool lo_neg = f(lo) < S(0);
  constexpr int iters = std::numeric_limits<S>::digits > 30 ? 64 : 32;
  for (int i = 0; i < iters; ++i) {
    const S m = (lo + hi) / 2;
    if ((f(m) < S(0)) == lo_neg) lo = m;
    else hi = m;
  }
  return lo_neg ? hi : lo;  // the end on the non-negative side
}

/// Barycentric coordinates (of a, b, c) of p, assumed in the plane of the triangle. Degenerate
/// triangles give NaN (every inside test fails).
template <class S>
inline Vec3<S> barycentric(const Vec3<S>& p, const Vec3<S>& a, const Vec3<S>& b, const Vec3<S>& c) {
  const Vec3<S> v0 = b - a, v1 = c - a, v2 = p - a;
  const S d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const S den = d00 * d11 - d01 * d01;
  if (!(den > S(0))) return Vec3<S>::Constant(std::numeric_limits<S>::quiet_NaN());
  const S v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {S(1) - v - w, v, w};
}

template <class S>
inline bool inside(const Vec3<S>& bary) {
  return bary[0] >= S(0) && bary[1] >= S(0) && bary[2] >= S(0);
}

/// Whether p (in the triangle's plane) lies in triangle abc, boundary included: the signs of the
/// barycentric numerators, without the two divisions of `barycentric` (this is the hot test of every
/// facet contact). Degenerate triangles contain nothing.
template <class S>
inline bool inside_triangle(const Vec3<S>& p, const Vec3<S>& a, const Vec3<S>& b, const Vec3<S>& c) {
  const Vec3<S> v0 = b - a, v1 = c - a, v2 = p - a;
  const S d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const S den = d00 * d11 - d01 * d01;
  if (!(den > S(0))) return false;
  const S v = d11 * d20 - d01 * d21, w = d00 * d21 - d01 * d20;
  return v >= S(0) && w >= S(0) && v + w <= den;
}

/// Clips the segment p0→p1 (in the triangle's plane) to the triangle; returns the smallest parameter
/// τ ∈ [0, 1] inside, or -1 when the segment misses it.
template <class S>
inline S clip_segment_to_triangle(const Vec3<S>& p0, const Vec3<S>& p1, const Vec3<S>& a, const Vec3<S>& b,
                                  const Vec3<S>& c) {
  const Vec3<S> b0 = barycentric(p0, a, b, c), b1 = barycentric(p1, a, b, c);
  S lo = 0, hi = 1;
  for (int k = 0; k < 3; ++k) {
    const S x0 = b0[k], dx = b1[k] - b0[k];
    if (!std::isfinite(x0) || !std::isfinite(dx)) return S(-1);
    if (dx == S(0)) {
      if (x0 < S(0)) return S(-1);
      continue;
    }
    const S tz = -x0 / dx;
    if (dx > S(0)) lo = std::max(lo, tz);
    else hi = std::min(hi, tz);
  }
  return lo <= hi ? lo : S(-1);
}

/// A candidate contact during a search: key (push: distance along the path; drop: −tip height),
/// type, original face id, CC in the query's local frame.
template <class S>
struct Candidate {
  S key = std::numeric_limits<S>::infinity();
  ContactType type = ContactType::facet;
  int face = -1;
  Vec3<S> cc = Vec3<S>::Zero();
  bool valid() const { return face >= 0; }
};

/// Total order used everywhere: key, then type (facet < edge < vertex), then face id. Exact
/// comparisons, so results do not depend on the order in which faces are visited.
template <class S>
inline bool better(S key, ContactType type, int face, const Candidate<S>& best) {
  if (!best.valid()) return true;
  if (key != best.key) return key < best.key;
  if (type != best.type) return type < best.type;
  return face < best.face;
}

template <class S>
inline void offer(Candidate<S>& best, S key, ContactType type, int face, const Vec3<S>& cc) {
  if (std::isfinite(key) && better(key, type, face, best)) best = {key, type, face, cc};
}

}  // namespace toothprep::detail
