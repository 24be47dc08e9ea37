#pragma once
/// \file
/// Drop-cutter: the highest tip height at which a cutter lowered along −z at (x, y) touches the mesh.
///
/// Frame: the tool frame T of the `ContactMesh` (+z = tool axis). For a mesh point q at horizontal
/// distance ρ from the axis, part i of the cutter touches q when its tip is at z = q_z − H_i(ρ), where
/// H_i(ρ) is the lowest height of that part at radius ρ (ρ within the part's reach; farther points
/// are never touched by it). The cutter's contact is the highest over its parts; for one part z(q) is
/// concave on each triangle, so its maximum is one of
///   - facet: the support point of a cutter part on the facet plane (the toroid's support point, a rim
///     circle's lowest point towards the facet, or a generator of a cone lying in the plane);
///   - edge: the maximum of z along the edge (closed form for cylinders, cones and spheres; golden-section
///     search on the concave z(t) for the torus of a bull-nose corner, ~1e-15 relative in double);
///   - vertex: z at the vertex.
/// Each unique edge and vertex is tested once, by the face that owns it.
///
/// Conventions:
///   - vertical facets (|n_z| ≤ tol.angle_rad) give no facet contact; their edges and vertices do;
///   - a horizontal facet under a flat bottom touches along a disc: the facet contact is reported with
///     the CC below the axis when the axis lies over the facet; otherwise its edges and vertices give the
///     same height;
///   - edges parallel to the axis: their upper end decides;
///   - the parts reach radii up to their own R(h); a shank (a part above the flute) touches material
///     under its lower rim, so the highest contact of any part wins and where the shank decides, the
///     flute stays above the design;
///   - ties: exactly equal height → facet before edge before vertex, then lower face id;
///   - nothing under the cutter → std::nullopt.
///   - Contact::lambda is 0; Contact::cl = (x, y, tip height).

#include <algorithm>
#include <cmath>
#include <optional>
#include <span>
#include <vector>

#include "toothprep/contact/push_cutter.hpp"

namespace toothprep {

namespace detail {

/// Lowest height of a part at radius rho, or +inf if the part does not reach that radius.
template <class S>
inline S part_lowest_height(const CutterPart<S>& part, S rho) {
  constexpr S inf = std::numeric_limits<S>::infinity();
  const S eps = S(16) * std::numeric_limits<S>::epsilon();
  if (part.kind == CutterPartKind::frustum) {
    if (rho <= part.r0) return part.h0;
    if (part.r1 > part.r0) {
      if (rho > part.r1 * (S(1) + eps) + eps) return inf;
      rho = std::min(rho, part.r1);
      return part.h0 + (rho - part.r0) * (part.h1 - part.h0) / (part.r1 - part.r0);
    }
    return rho <= part.r0 * (S(1) + eps) + eps ? part.h0 : inf;
  }
  const S rb = part.radius(part.h0), r1 = part.radius(part.h1);
  if (rho <= rb) return part.h0;
  if (rho > r1 * (S(1) + eps) + eps) return inf;
  rho = std::min(rho, r1);
  const S x = rho - part.core;
  return std::max(part.h0, part.hc - std::sqrt(std::max(S(0), part.tube * part.tube - x * x)));
}

template <class S>
inline S drop_vertex_part(const CutterPart<S>& part, const Vec3<S>& q) {
  return q.z() - part_lowest_height(part, std::sqrt(q.x() * q.x() + q.y() * q.y()));
}

/// Edge a→b (local: relative to the drop axis in x, y; absolute z): maximum tip height, cc set.
template <class S>
inline S drop_edge_part(const CutterPart<S>& part, Vec3<S> a, Vec3<S> b, Vec3<S>& cc) {
  constexpr S ninf = -std::numeric_limits<S>::infinity();
  if (a.z() < b.z()) std::swap(a, b);  // from the upper end: ties pick the highest point
  const Vec3<S> E = b - a;
  const S p0 = a.x() * a.x() + a.y() * a.y(), p1 = S(2) * (a.x() * E.x() + a.y() * E.y()), p2 = E.x() * E.x() + E.y() * E.y();
  std::array<S, 12> cand;
  int nc = 0;
  cand[static_cast<std::size_t>(nc++)] = 0;
  cand[static_cast<std::size_t>(nc++)] = 1;
  auto add_roots = [&](S a2, S a1, S a0) {
    std::array<S, 2> r;
    const int n = solve_quadratic(a2, a1, a0, r);
    for (int i = 0; i < n; ++i)
      if (r[static_cast<std::size_t>(i)] > S(0) && r[static_cast<std::size_t>(i)] < S(1)) cand[static_cast<std::size_t>(nc++)] = r[static_cast<std::size_t>(i)];
  };
  const S rb = part.kind == CutterPartKind::frustum ? part.r0 : part.radius(part.h0);
  const S r1 = part.kind == CutterPartKind::frustum ? part.r1 : part.radius(part.h1);
  auto z_at = [&](S t) {
    const Vec3<S> q = a + t * E;
    return q.z() - part_lowest_height(part, std::sqrt(std::max(S(0), p0 + t * (p1 + t * p2))));
  };
  if (p2 > S(0)) {
    if (rb > S(0)) add_roots(p2, p1, p0 - rb * rb);
    if (r1 > rb) add_roots(p2, p1, p0 - r1 * r1);
    const S u1 = E.z();
    if (part.kind == CutterPartKind::frustum) {
      if (part.r1 > part.r0) {
        const S cot = (part.h1 - part.h0) / (part.r1 - part.r0), c2 = cot * cot;
        add_roots(S(4) * u1 * u1 * p2 - S(4) * c2 * p2 * p2, S(4) * u1 * u1 * p1 - S(4) * c2 * p1 * p2,
                  S(4) * u1 * u1 * p0 - c2 * p1 * p1);
      }
    } else if (part.core == S(0)) {
      const S g0 = part.tube * part.tube - p0, g1 = -p1, g2 = -p2;
      add_roots(g2 * (g2 - u1 * u1), g1 * (g2 - u1 * u1), g1 * g1 / S(4) - u1 * u1 * g0);
    } else {
      // Torus: z(t) is concave where the cutter reaches; search the reachable interval numerically.
      S lo = 0, hi = 1;
      std::array<S, 2> r;
      const int n = solve_quadratic(p2, p1, p0 - r1 * r1, r);
      if (n == 2) {
        lo = std::max(lo, std::min(r[0], r[1]));
        hi = std::min(hi, std::max(r[0], r[1]));
      }
      if (lo < hi) cand[static_cast<std::size_t>(nc++)] = golden_min<S>([&](S t) {
          const S z = z_at(t);
          return std::isfinite(z) ? -z : std::numeric_limits<S>::max();
        }, lo, hi);
    }
  }
  S best = ninf, best_t = 0;
  for (int i = 0; i < nc; ++i) {
    const S t = cand[static_cast<std::size_t>(i)];
    const S z = z_at(t);
    if (z > best) {
      best = z;
      best_t = t;
      cc = a + t * E;
    }
  }
  // A maximum at an original end point is that vertex's contact: the vertex test reports it.
  if (best_t == S(0) || best_t == S(1)) return ninf;
  return best;
}

/// Candidates with tip height z < floor (the best so far) are not offered and skip their inside test.
template <class S, class Offer>
inline void drop_facet_part(const CutterPart<S>& part, const Vec3<S>& a, const Vec3<S>& b, const Vec3<S>& c,
                            const Vec3<S>& n, const Tolerances<S>& tol, Offer&& offer_fn,
                            S floor = -std::numeric_limits<S>::infinity()) {
  if (!(std::abs(n.z()) > tol.angle_rad)) return;
  const Vec3<S> m = n.z() > S(0) ? n : Vec3<S>(-n);
  const S mxy = std::sqrt(m.x() * m.x() + m.y() * m.y());
  const Vec3<S> dir = mxy > S(0) ? Vec3<S>(-m.x() / mxy, -m.y() / mxy, 0) : Vec3<S>::Zero();
  const S ma = m.dot(a);
  auto try_point = [&](const Vec3<S>& p) -> std::pair<S, Vec3<S>> {
    const S z = (ma - m.dot(p)) / m.z();
    return {z, p + Vec3<S>(0, 0, z)};
  };
  std::array<std::pair<S, Vec3<S>>, 2> rim;
  const std::array<S, 2> hk{part.h0, part.h1};
  // A cylinder's top rim is never the lowest point at its radius (the bottom rim is): one rim suffices.
  const int nrim = part.kind == CutterPartKind::frustum && part.r1 == part.r0 ? 1 : 2;
  for (int k = 0; k < nrim; ++k) {
    const S h = hk[static_cast<std::size_t>(k)];
    rim[static_cast<std::size_t>(k)] = try_point(Vec3<S>(0, 0, h) + part.radius(h) * dir);
    if (rim[static_cast<std::size_t>(k)].first >= floor && inside_triangle(rim[static_cast<std::size_t>(k)].second, a, b, c))
      offer_fn(rim[static_cast<std::size_t>(k)].first, rim[static_cast<std::size_t>(k)].second);
  }
  if (part.kind == CutterPartKind::toroid) {
    const Vec3<S> lead = Vec3<S>(0, 0, part.hc) + part.core * dir - part.tube * m;
    if (lead.z() >= part.h0 && lead.z() <= part.h1) {
      const auto [z, q] = try_point(lead);
      if (z >= floor && inside_triangle(q, a, b, c)) offer_fn(z, q);
    }
  } else if (nrim == 2 && mxy > S(0) && std::abs(rim[0].first - rim[1].first) <= tol.length_mm) {
    const S tau = clip_segment_to_triangle(rim[0].second, rim[1].second, a, b, c);
    if (tau >= S(0))
      offer_fn(std::min(rim[0].first, rim[1].first), Vec3<S>(rim[0].second + tau * (rim[1].second - rim[0].second)));
  }
}

template <Cutter C>
inline void drop_face(const C& cutter, const typename ContactMesh<typename C::Scalar>::Face& f, const Vec2<typename C::Scalar>& xy,
                      const Tolerances<typename C::Scalar>& tol, Candidate<typename C::Scalar>& best) {
  using S = typename C::Scalar;
  const std::array<Vec3<S>, 3> v{Vec3<S>(f.a.x() - xy.x(), f.a.y() - xy.y(), f.a.z()),
                                 Vec3<S>(f.b.x() - xy.x(), f.b.y() - xy.y(), f.b.z()),
                                 Vec3<S>(f.c.x() - xy.x(), f.c.y() - xy.y(), f.c.z())};
  const S rmax = cutter.max_radius();
  // Every contact with this face has tip height ≤ its top z (H ≥ 0): skip faces below the best (first:
  // the tree is walked highest-first, so this is the cull that fires most).
  const S zmax = std::max({v[0].z(), v[1].z(), v[2].z()});
  if (best.valid() && -zmax > best.key) return;
  auto beyond = [&](S r) {
    for (int k = 0; k < 2; ++k)
      if ((v[0][k] > r && v[1][k] > r && v[2][k] > r) || (v[0][k] < -r && v[1][k] < -r && v[2][k] < -r)) return true;
    return false;
  };
  if (beyond(rmax)) return;
  const auto parts = cutter.parts();
  S r_below = 0;   // largest radius of the parts below
  for (std::size_t pi = 0; pi < parts.size(); ++pi) {
    const CutterPart<S>& part = parts[pi];
    // A cylinder stacked on a lower part no narrower than it is never lower than that part at any
    // radius it reaches (a shank wider than the flute is not skipped).
    const S r_part = std::max(part.radius(part.h0), part.radius(part.h1));
    const bool covered = pi > 0 && part.kind == CutterPartKind::frustum && part.r1 == part.r0 && part.r0 <= r_below;
    r_below = std::max(r_below, r_part);
    if (covered) continue;
    // A part touches no higher than the face's top minus the part's lowest height (a shank 4 mm up
    // beats the best only on material 4 mm above it), and nothing out of its own reach.
    if (pi > 0 && ((best.valid() && -(zmax - part.h0) > best.key) || beyond(r_part))) continue;
    if (f.n.squaredNorm() > S(0))
      drop_facet_part(part, v[0], v[1], v[2], f.n, tol, [&](S z, const Vec3<S>& q) { offer(best, -z, ContactType::facet, f.id, q); },
                      best.valid() ? -best.key : -std::numeric_limits<S>::infinity());
    for (int k = 0; k < 3; ++k) {
      // The same top-z bound per edge: an edge lower than the best cannot beat it.
      if ((f.own & (1u << k)) &&
          !(best.valid() && -std::max(v[static_cast<std::size_t>(k)].z(), v[static_cast<std::size_t>((k + 1) % 3)].z()) > best.key)) {
        Vec3<S> q;
        const S z = drop_edge_part(part, v[static_cast<std::size_t>(k)], v[static_cast<std::size_t>((k + 1) % 3)], q);
        offer(best, -z, ContactType::edge, f.id, q);
      }
      if (f.own & (1u << (3 + k))) offer(best, -drop_vertex_part(part, v[static_cast<std::size_t>(k)]), ContactType::vertex, f.id, v[static_cast<std::size_t>(k)]);
    }
  }
}

template <class S>
inline std::optional<Contact<S>> make_drop_contact(const Candidate<S>& best, const Vec2<S>& xy) {
  if (!best.valid()) return std::nullopt;
  Contact<S> c;
  c.lambda = 0;
  c.cl = Vec3<S>(xy.x(), xy.y(), -best.key);
  c.cc = Vec3<S>(best.cc.x() + xy.x(), best.cc.y() + xy.y(), best.cc.z());
  c.type = best.type;
  c.face = best.face;
  return c;
}

}  // namespace detail

namespace detail {
/// The one-feature kernels below share this: each cutter part's candidate tip heights through
/// `per_part(part, o, offer)` (o = (x, y, 0) of the drop; offer(z, type, cc_local)), the highest kept.
template <Cutter C, class PerPart>
std::optional<Contact<typename C::Scalar>> drop_one_feature(const C& cutter, const Vec2<typename C::Scalar>& xy, PerPart&& per_part) {
  using S = typename C::Scalar;
  const Vec3<S> o(xy.x(), xy.y(), 0);
  Candidate<S> best;
  const auto offer_height = [&](S z, ContactType type, const Vec3<S>& cc) { offer(best, -z, type, 0, cc); };
  for (const auto& part : cutter.parts()) per_part(part, o, offer_height);
  auto r = make_drop_contact(best, xy);
  if (r) r->face = -1;
  return r;
}
}  // namespace detail

/// Facet contact of one triangle (tool frame, unit normal n) with the cutter dropped at xy.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> drop_facet(const C& cutter, const Vec3<typename C::Scalar>& a, const Vec3<typename C::Scalar>& b,
                                                      const Vec3<typename C::Scalar>& c, const Vec3<typename C::Scalar>& n,
                                                      const Vec2<typename C::Scalar>& xy,
                                                      const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  return detail::drop_one_feature(cutter, xy, [&](const CutterPart<S>& part, const Vec3<S>& o, auto&& offer) {
    detail::drop_facet_part(part, Vec3<S>(a - o), Vec3<S>(b - o), Vec3<S>(c - o), n, tol,
                            [&](S z, const Vec3<S>& q) { offer(z, ContactType::facet, q); });
  });
}

/// Edge contact of segment a–b (tool frame) with the cutter dropped at xy.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> drop_edge(const C& cutter, const Vec3<typename C::Scalar>& a, const Vec3<typename C::Scalar>& b,
                                                     const Vec2<typename C::Scalar>& xy) {
  using S = typename C::Scalar;
  return detail::drop_one_feature(cutter, xy, [&](const CutterPart<S>& part, const Vec3<S>& o, auto&& offer) {
    Vec3<S> q;
    const S z = detail::drop_edge_part(part, Vec3<S>(a - o), Vec3<S>(b - o), q);
    offer(z, ContactType::edge, q);
  });
}

/// Vertex contact of point p (tool frame) with the cutter dropped at xy.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> drop_vertex(const C& cutter, const Vec3<typename C::Scalar>& p, const Vec2<typename C::Scalar>& xy) {
  using S = typename C::Scalar;
  return detail::drop_one_feature(cutter, xy, [&](const CutterPart<S>& part, const Vec3<S>& o, auto&& offer) {
    const Vec3<S> q(p.x() - o.x(), p.y() - o.y(), p.z());
    offer(detail::drop_vertex_part(part, q), ContactType::vertex, q);
  });
}

/// Highest contact of `cutter` dropped along −z at (x, y) onto `cmesh`, best-first through the tree
/// (nodes by their top z, pruned when out of the cutter's reach in x, y).
template <Cutter C>
std::optional<Contact<typename C::Scalar>> drop_cutter(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh,
                                                       const Vec2<typename C::Scalar>& xy,
                                                       const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  using Node = typename AabbTree<S>::Node;
  if (cmesh.num_faces() == 0) return std::nullopt;
  const S eps = std::numeric_limits<S>::epsilon();
  const auto bb = cmesh.tree().bounds();
  const S scale = std::abs(xy.x()) + std::abs(xy.y()) + bb.max().cwiseAbs().maxCoeff() + bb.min().cwiseAbs().maxCoeff() +
                  cutter.length() + S(1);
  const S pad = S(64) * eps * scale + tol.length_mm;
  const S reach = cutter.max_radius() + pad, reach2 = reach * reach;
  const S inf = std::numeric_limits<S>::infinity();
  // Per part: its reach and its lowest height. A part wider than every part below it (a shank over a
  // thinner flute) can touch a node only within its own reach and only with its tip its lowest height
  // below the node's top.
  const auto parts = cutter.parts();
  std::array<S, kMaxCutterParts> part_reach2{}, part_h0{};
  int np = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const S r = std::max(parts[i].radius(parts[i].h0), parts[i].radius(parts[i].h1));
    if (np > 0 && r <= std::sqrt(part_reach2[std::size_t(np - 1)]) - pad) continue;   // reaches nothing the parts below do not
    part_reach2[std::size_t(np)] = (r + pad) * (r + pad);
    part_h0[std::size_t(np)] = np == 0 ? S(0) : parts[i].h0;
    ++np;
  }
  // A node (or a face's own box) is out of reach when the disc of radius `reach` around (x, y) misses
  // it; its key is −(top z − the lowest height of a part reaching it). (The footprint octagons the
  // pushes use prune only ~10 % of a drop's nodes, which their extra loads cost back: drops read boxes
  // only.)
  auto bound = [&](const Node& n) TOOTHPREP_FORCE_INLINE -> S {
    const S ex = std::max(S(0), std::max(n.lo[0] - xy.x(), xy.x() - n.hi[0]));
    const S ey = std::max(S(0), std::max(n.lo[1] - xy.y(), xy.y() - n.hi[1]));
    const S d2 = ex * ex + ey * ey;
    if (d2 > reach2) return inf;
    for (int i = 0; i < np; ++i)
      if (d2 <= part_reach2[std::size_t(i)]) return -(n.hi[2] - part_h0[std::size_t(i)]) - pad;
    return inf;
  };
  const auto best = detail::walk_faces<false>(cmesh, bound, pad, [&](const auto& f, detail::Candidate<S>& b) { detail::drop_face(cutter, f, xy, tol, b); }, bound);
  return detail::make_drop_contact(best, xy);
}

/// Reference: every face tested. Same answer as `drop_cutter` by construction; for tests.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> drop_cutter_brute_force(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh,
                                                                   const Vec2<typename C::Scalar>& xy,
                                                                   const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  detail::Candidate<typename C::Scalar> best;
  for (const auto& f : cmesh.faces()) detail::drop_face(cutter, f, xy, tol, best);
  return detail::make_drop_contact(best, xy);
}

/// Batch drop: results[i] = drop_cutter(cutter, cmesh, xy[i]) on `threads` std::threads; identical
/// results for any thread count.
template <Cutter C>
std::vector<std::optional<Contact<typename C::Scalar>>> drop_cutter_batch(
    const C& cutter, const ContactMesh<typename C::Scalar>& cmesh, std::span<const Vec2<typename C::Scalar>> xy, int threads = 1,
    const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  std::vector<std::optional<Contact<typename C::Scalar>>> out(xy.size());
  detail::parallel_for(xy.size(), threads, [&](std::size_t i) { out[i] = drop_cutter(cutter, cmesh, xy[i], tol); });
  return out;
}

}  // namespace toothprep
