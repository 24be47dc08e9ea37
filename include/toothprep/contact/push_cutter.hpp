#pragma once
/// \file
/// Push-cutter: the earliest contact of a cutter moved horizontally from p1 to p2 with its tip at z0.
///
/// Frame: the tool frame T of the `ContactMesh` (+z = tool axis). The cutter occupies heights
/// [z0, z0 + H] (H = `length()`: the flute, and the shank when the cutter has one); only the part of
/// each triangle inside that span counts. The earliest contact of any part wins, so where the shank
/// reaches a wall first the push stops there and the flute stays off it.
///
/// Method (exact, per convex cutter part, see cutters.hpp). In the query frame (u along the push,
/// w across it, h = z − z0 above the tip) a mesh point q is first reached when the cutter has travelled
///   s(q) = u_q − sqrt(R(h_q)² − w_q²)      (|w_q| ≤ R(h_q), h_q in the part's span),
/// a convex function of q, so its minimum over a triangle clipped to the part's span is one of
///   - facet: the part's rim circles at its end heights tangent to the facet's cut line
///     (q(a,b) + R·n_xy = p(λ) of the paper), the toroid's support point on the facet plane, or a
///     cone/cylinder generator lying in the facet plane (vertical facets against a cylinder);
///   - edge: the minimum of s along the edge clipped to the span (closed form for cylinders, cones and
///     spheres: a quadratic; for the torus of a bull-nose corner by golden-section search on the convex
///     s(t) to ~1e-15 relative (double), documented numerical part);
///   - vertex: s at the vertex.
/// Each unique edge and vertex is tested once, by the face that owns it.
///
/// Conventions:
///   - touching counts: a contact with distance exactly 0 at λ = 0 or 1 is reported;
///   - the cutter is assumed clear of the mesh at p1; material it already overlaps there is ignored
///     (only points reached at s ≥ −tol.length_mm count), check with `cutter_overlap_depth` if unsure;
///     a wall the cutter touches at p1 while moving away is no contact;
///   - facets parallel to the push (|n·d| ≤ tol.angle_rad, e.g. horizontal facets, vertical facets
///     containing the push direction) give no facet contact; their edges and vertices do;
///   - edges parallel to the tool axis against a cylinder touch along a line: the lowest point is the CC;
///   - ties: equal λ (exactly) → facet before edge before vertex, then lower face id; within one
///     feature the lowest point wins;
///   - p1 = p2 (no motion) returns std::nullopt.

#include <algorithm>
#include <cmath>
#include <optional>
#include <cstddef>
#include <span>
#include <thread>
#include <type_traits>
#include <vector>

#include "toothprep/contact/detail/contact_math.hpp"

namespace toothprep {

/// One push query: horizontal path p1 → p2 (x, y in the tool frame, mm) at tip height z0.
template <class S>
struct PushQuery {
  Vec2<S> p1 = Vec2<S>::Zero();
  Vec2<S> p2 = Vec2<S>::Zero();
  S z0 = 0;
};

namespace detail {

template <class S>
struct PushFrame {
  Vec2<S> p1, d, e;  // origin, unit push direction, unit across (d rotated +90°)
  S z0 = 0, len = 0;
  explicit PushFrame(const PushQuery<S>& q) : p1(q.p1), z0(q.z0) {
    const Vec2<S> D = q.p2 - q.p1;
    len = D.norm();
    d = len > S(0) ? Vec2<S>(D / len) : Vec2<S>(1, 0);
    e = Vec2<S>(-d.y(), d.x());
  }
  Vec3<S> local(const Vec3<S>& q) const {
    const Vec2<S> r(q.x() - p1.x(), q.y() - p1.y());
    return {r.dot(d), r.dot(e), q.z() - z0};
  }
  Vec3<S> world(const Vec3<S>& l) const {
    const Vec2<S> xy = p1 + l.x() * d + l.y() * e;
    return {xy.x(), xy.y(), l.z() + z0};
  }
};

/// Vertex: s for local point q (u, w, h), or +inf.
template <class S>
inline S push_vertex_part(const CutterPart<S>& part, const Vec3<S>& q) {
  if (!(q.z() >= part.h0 && q.z() <= part.h1)) return std::numeric_limits<S>::infinity();
  const S R = part.radius(q.z());
  const S g = R * R - q.y() * q.y();
  if (g < S(0)) return std::numeric_limits<S>::infinity();
  return q.x() - std::sqrt(g);
}

/// Edge a→b (local): minimum of s along the edge within the part; returns s and sets cc (local).
template <class S>
inline S push_edge_part(const CutterPart<S>& part, Vec3<S> a, Vec3<S> b, Vec3<S>& cc) {
  constexpr S inf = std::numeric_limits<S>::infinity();
  if (a.z() > b.z()) std::swap(a, b);  // evaluate from the lower end so ties pick the lowest point
  const Vec3<S> E = b - a;
  S ta = 0, tb = 1;
  if (E.z() == S(0)) {
    if (!(a.z() >= part.h0 && a.z() <= part.h1)) return inf;
  } else {
    ta = std::max(S(0), (part.h0 - a.z()) / E.z());
    tb = std::min(S(1), (part.h1 - a.z()) / E.z());
    if (!(ta <= tb)) return inf;
  }
  std::array<S, 8> cand;
  int nc = 0;
  auto g_at = [&](S t) {
    const Vec3<S> q = a + t * E;
    const S R = part.radius(q.z());
    return R * R - q.y() * q.y();
  };
  if (part.kind == CutterPartKind::frustum || part.core == S(0)) {
    S g0, g1, g2;
    if (part.kind == CutterPartKind::frustum) {
      const S k = part.h1 > part.h0 && part.r1 != part.r0 ? (part.r1 - part.r0) / (part.h1 - part.h0) : S(0);
      const S R0 = part.r0 + k * (a.z() - part.h0), R1 = k * E.z();
      // |w| <= R: two linear constraints R - w >= 0 and R + w >= 0.
      for (const S sg : {S(1), S(-1)}) {
        const S al = R0 - sg * a.y(), be = R1 - sg * E.y();
        if (be == S(0)) {
          if (al < S(0)) return inf;
        } else if (be > S(0)) {
          ta = std::max(ta, -al / be);
        } else {
          tb = std::min(tb, -al / be);
        }
      }
      if (!(ta <= tb)) return inf;
      g0 = R0 * R0 - a.y() * a.y();
      g1 = S(2) * (R0 * R1 - a.y() * E.y());
      g2 = R1 * R1 - E.y() * E.y();
    } else {  // sphere: g = tube² − w² − (h − hc)²
      const S dz = a.z() - part.hc;
      g0 = part.tube * part.tube - a.y() * a.y() - dz * dz;
      g1 = -S(2) * (a.y() * E.y() + dz * E.z());
      g2 = -(E.y() * E.y() + E.z() * E.z());
      if (g2 == S(0)) {
        if (!(g0 >= S(0))) return inf;  // degenerate (point) edge: require it inside
      } else {
        std::array<S, 2> r;
        const int n = solve_quadratic(g2, g1, g0, r);
        if (n == 0) return inf;
        if (n == 1) r[1] = r[0];
        ta = std::max(ta, std::min(r[0], r[1]));
        tb = std::min(tb, std::max(r[0], r[1]));
      }
      if (!(ta <= tb)) return inf;
    }
    cand[static_cast<std::size_t>(nc++)] = ta;
    cand[static_cast<std::size_t>(nc++)] = tb;
    const S u1 = E.x();
    std::array<S, 2> r;
    const int n = solve_quadratic(g2 * (g2 - u1 * u1), g1 * (g2 - u1 * u1), g1 * g1 / S(4) - u1 * u1 * g0, r);
    for (int i = 0; i < n; ++i)
      if (r[static_cast<std::size_t>(i)] > ta && r[static_cast<std::size_t>(i)] < tb) cand[static_cast<std::size_t>(nc++)] = r[static_cast<std::size_t>(i)];
  } else {
    // Torus (bull-nose corner): numerical. F(t) = R(h(t)) − |w(t)| is concave; its superlevel set
    // {F ≥ 0} is the valid interval; s(t) is convex on it.
    auto F = [&](S t) {
      const Vec3<S> q = a + t * E;
      return part.radius(q.z()) - std::abs(q.y());
    };
    const S tm = golden_min<S>([&](S t) { return -F(t); }, ta, tb);
    S tpk = tm;
    if (F(ta) > F(tpk)) tpk = ta;
    if (F(tb) > F(tpk)) tpk = tb;
    if (F(tpk) < S(0)) return inf;
    const S lo = F(ta) >= S(0) ? ta : bisect<S>(F, ta, tpk);
    const S hi = F(tb) >= S(0) ? tb : bisect<S>(F, tpk, tb);
    auto s_of = [&](S t) {
      const Vec3<S> q = a + t * E;
      return q.x() - std::sqrt(std::max(S(0), g_at(t)));
    };
    cand[static_cast<std::size_t>(nc++)] = lo;
    cand[static_cast<std::size_t>(nc++)] = hi;
    cand[static_cast<std::size_t>(nc++)] = golden_min<S>(s_of, lo, hi);
  }
  S best = inf;
  S best_t = 0;
  for (int i = 0; i < nc; ++i) {
    const S t = cand[static_cast<std::size_t>(i)];
    const Vec3<S> q = a + t * E;
    const S g = g_at(t);
    if (g < S(0) && g < -S(64) * std::numeric_limits<S>::epsilon() * (S(1) + part.r1 * part.r1 + part.tube * part.tube))
      continue;
    const S s = q.x() - std::sqrt(std::max(S(0), g));
    if (s < best) {
      best = s;
      best_t = t;
      cc = q;
    }
  }
  // A minimum at an original end point is that vertex's contact: the vertex test reports it.
  if (best_t == S(0) || best_t == S(1)) return inf;
  return best;
}

/// Facet (interior critical points) for triangle a, b, c (local) with unit normal n (local).
/// Candidates with s > cutoff (the best so far) are not offered and skip their inside test.
template <class S, class Offer>
inline void push_facet_part(const CutterPart<S>& part, const Vec3<S>& a, const Vec3<S>& b, const Vec3<S>& c,
                            const Vec3<S>& n, const Tolerances<S>& tol, Offer&& offer_fn,
                            S cutoff = std::numeric_limits<S>::infinity()) {
  if (!(std::abs(n.x()) > tol.angle_rad)) return;
  const S sg = n.x() > S(0) ? S(1) : S(-1);
  const S nxy = std::sqrt(n.x() * n.x() + n.y() * n.y());
  const S cpl = n.dot(a);
  std::array<S, 2> sk{};
  std::array<Vec3<S>, 2> ck;
  std::array<bool, 2> ok{false, false};
  const std::array<S, 2> hk{part.h0, part.h1};
  for (int k = 0; k < 2; ++k) {
    const S h = hk[static_cast<std::size_t>(k)];
    const S R = part.radius(h);
    const S s = (cpl - n.z() * h - sg * R * nxy) / n.x();
    const Vec3<S> q(s + sg * R * n.x() / nxy, sg * R * n.y() / nxy, h);
    sk[static_cast<std::size_t>(k)] = s;
    ck[static_cast<std::size_t>(k)] = q;
    ok[static_cast<std::size_t>(k)] = true;
    if (s <= cutoff && inside_triangle(q, a, b, c)) offer_fn(s, q);
  }
  if (part.kind == CutterPartKind::toroid) {
    const Vec3<S> lead = Vec3<S>(0, 0, part.hc) + sg * (part.core * Vec3<S>(n.x() / nxy, n.y() / nxy, 0) + part.tube * n);
    if (lead.z() >= part.h0 && lead.z() <= part.h1) {
      const S s = (cpl - n.dot(lead)) / n.x();
      const Vec3<S> q = lead + Vec3<S>(s, 0, 0);
      if (s <= cutoff && inside_triangle(q, a, b, c)) offer_fn(s, q);
    }
  } else if (ok[0] && ok[1] && std::abs(sk[0] - sk[1]) <= tol.length_mm) {
    // The facet contains a generator of the cone/cylinder: line contact; report its lowest point in the facet.
    const S tau = clip_segment_to_triangle(ck[0], ck[1], a, b, c);
    if (tau >= S(0)) offer_fn(std::max(sk[0], sk[1]), Vec3<S>(ck[0] + tau * (ck[1] - ck[0])));
  }
}

/// All contacts of one face (leaf position i) against all parts, offered to `best` (local CC).
template <Cutter C>
inline void push_face(const C& cutter, const typename ContactMesh<typename C::Scalar>::Face& f,
                      const PushFrame<typename C::Scalar>& fr, const Tolerances<typename C::Scalar>& tol,
                      Candidate<typename C::Scalar>& best) {
  using S = typename C::Scalar;
  const std::array<Vec3<S>, 3> v{fr.local(f.a), fr.local(f.b), fr.local(f.c)};
  const S rmax = cutter.max_radius();
  // Cheap culls: entirely to one side of the swept band, or behind the start.
  if ((v[0].y() > rmax && v[1].y() > rmax && v[2].y() > rmax) || (v[0].y() < -rmax && v[1].y() < -rmax && v[2].y() < -rmax))
    return;
  if (v[0].x() < -rmax && v[1].x() < -rmax && v[2].x() < -rmax) return;
  // Every point of the face is reached at s ≥ u_min − sqrt(R² − w_near²): skip faces that cannot beat
  // (or tie) the best; the same bound per edge skips most edge tests of the faces that remain.
  const S margin = S(16) * std::numeric_limits<S>::epsilon() * (std::abs(v[0].x()) + rmax + std::abs(best.key));
  auto beyond = [&](const Vec3<S>& p, const Vec3<S>& q) {
    if (!best.valid()) return false;
    const S wn = p.y() * q.y() <= S(0) ? S(0) : std::min(std::abs(p.y()), std::abs(q.y()));
    return std::min(p.x(), q.x()) - std::sqrt(std::max(S(0), rmax * rmax - wn * wn)) - margin > best.key;
  };
  if (best.valid()) {
    const S umin = std::min({v[0].x(), v[1].x(), v[2].x()});
    const S wlo = std::min({v[0].y(), v[1].y(), v[2].y()}), whi = std::max({v[0].y(), v[1].y(), v[2].y()});
    const S wn = std::max({S(0), wlo, -whi});
    if (umin - std::sqrt(std::max(S(0), rmax * rmax - wn * wn)) - margin > best.key) return;
  }
  const S zlo = std::min({v[0].z(), v[1].z(), v[2].z()}), zhi = std::max({v[0].z(), v[1].z(), v[2].z()});
  const Vec3<S> n(f.n.x() * fr.d.x() + f.n.y() * fr.d.y(), f.n.x() * fr.e.x() + f.n.y() * fr.e.y(), f.n.z());
  const S smin = -tol.length_mm, smax = fr.len + tol.length_mm;
  auto off = [&](S s, ContactType type, const Vec3<S>& q) {
    if (s >= smin && s <= smax) offer(best, s, type, f.id, q);
  };
  for (const CutterPart<S>& part : cutter.parts()) {
    if (zhi < part.h0 || zlo > part.h1) continue;
    if (f.n.squaredNorm() > S(0))
      push_facet_part(part, v[0], v[1], v[2], n, tol, [&](S s, const Vec3<S>& q) { off(s, ContactType::facet, q); },
                      best.valid() ? best.key : std::numeric_limits<S>::infinity());
    for (int k = 0; k < 3; ++k) {
      if ((f.own & (1u << k)) && !beyond(v[static_cast<std::size_t>(k)], v[static_cast<std::size_t>((k + 1) % 3)])) {
        Vec3<S> q;
        const S s = push_edge_part(part, v[static_cast<std::size_t>(k)], v[static_cast<std::size_t>((k + 1) % 3)], q);
        off(s, ContactType::edge, q);
      }
      if (f.own & (1u << (3 + k))) off(push_vertex_part(part, v[static_cast<std::size_t>(k)]), ContactType::vertex, v[static_cast<std::size_t>(k)]);
    }
  }
}

template <class S>
inline std::optional<Contact<S>> make_push_contact(const Candidate<S>& best, const PushFrame<S>& fr) {
  if (!best.valid()) return std::nullopt;
  Contact<S> c;
  c.lambda = std::clamp(best.key / fr.len, S(0), S(1));
  const Vec2<S> xy = fr.p1 + (c.lambda * fr.len) * fr.d;
  c.cl = Vec3<S>(xy.x(), xy.y(), fr.z0);
  c.cc = fr.world(best.cc);
  c.type = best.type;
  c.face = best.face;
  return c;
}

}  // namespace detail

namespace detail {
/// The one-feature kernels below share this: the push frame, each cutter part's candidates through
/// `per_part(part, fr, offer)` (offer(s, type, cc_local) keeps s within the path), the earliest kept.
template <Cutter C, class PerPart>
std::optional<Contact<typename C::Scalar>> push_one_feature(const C& cutter, const PushQuery<typename C::Scalar>& q,
                                                            const Tolerances<typename C::Scalar>& tol, PerPart&& per_part) {
  using S = typename C::Scalar;
  const PushFrame<S> fr(q);
  if (!(fr.len > S(0))) return std::nullopt;
  Candidate<S> best;
  const auto offer_in_path = [&](S s, ContactType type, const Vec3<S>& cc) {
    if (s >= -tol.length_mm && s <= fr.len + tol.length_mm) offer(best, s, type, 0, cc);
  };
  for (const auto& part : cutter.parts()) per_part(part, fr, offer_in_path);
  auto r = make_push_contact(best, fr);
  if (r) r->face = -1;
  return r;
}
}  // namespace detail

/// Facet contact of one triangle (vertices a, b, c and unit normal n in the tool frame) with the
/// cutter pushed along `q`, or std::nullopt. `face` of the result is -1.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> push_facet(const C& cutter, const Vec3<typename C::Scalar>& a,
                                                      const Vec3<typename C::Scalar>& b, const Vec3<typename C::Scalar>& c,
                                                      const Vec3<typename C::Scalar>& n, const PushQuery<typename C::Scalar>& q,
                                                      const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  return detail::push_one_feature(cutter, q, tol, [&](const CutterPart<S>& part, const detail::PushFrame<S>& fr, auto&& offer) {
    const Vec3<S> nl(n.x() * fr.d.x() + n.y() * fr.d.y(), n.x() * fr.e.x() + n.y() * fr.e.y(), n.z());
    detail::push_facet_part(part, fr.local(a), fr.local(b), fr.local(c), nl, tol,
                            [&](S s, const Vec3<S>& cc) { offer(s, ContactType::facet, cc); });
  });
}

/// Edge contact of segment a–b (tool frame) with the pushed cutter, or std::nullopt.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> push_edge(const C& cutter, const Vec3<typename C::Scalar>& a,
                                                     const Vec3<typename C::Scalar>& b, const PushQuery<typename C::Scalar>& q,
                                                     const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  return detail::push_one_feature(cutter, q, tol, [&](const CutterPart<S>& part, const detail::PushFrame<S>& fr, auto&& offer) {
    Vec3<S> cc;
    const S s = detail::push_edge_part(part, fr.local(a), fr.local(b), cc);
    offer(s, ContactType::edge, cc);
  });
}

/// Vertex contact of point p (tool frame) with the pushed cutter, or std::nullopt.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> push_vertex(const C& cutter, const Vec3<typename C::Scalar>& p,
                                                       const PushQuery<typename C::Scalar>& q,
                                                       const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  return detail::push_one_feature(cutter, q, tol, [&](const CutterPart<S>& part, const detail::PushFrame<S>& fr, auto&& offer) {
    offer(detail::push_vertex_part(part, fr.local(p)), ContactType::vertex, fr.local(p));
  });
}

namespace detail {
/// Best-first walk of the contact mesh's tree shared by push- and drop-cutter: `node_bound(node)` is a
/// lower bound of any key below a tree node, `test(face, best)` offers a face's contacts; nodes whose
/// bound exceeds best + pad are pruned. Queued leaves' faces are prefetched, and with `uses_slabs`
/// (a bound that reads `cmesh.node_slabs()` at the node's index) the children's octagons with the
/// children. With a `face_bound` (a bound for a one-face box of `cmesh.face_boxes()`) it is applied to
/// each face's own box before the face is read: that pays for drops (a quarter of the visited faces end
/// there, 3.1 → 2.9 µs on a 23k-triangle tooth) but not for pushes, whose bound costs more than the
/// face culls it replaces.
template <bool uses_slabs, class S, class NodeBound, class Test, class FaceBound = std::nullptr_t>
Candidate<S> walk_faces(const ContactMesh<S>& cmesh, NodeBound&& node_bound, S pad, Test&& test, FaceBound&& face_bound = nullptr) {
  constexpr S inf = std::numeric_limits<S>::infinity();
  constexpr bool cull_face_boxes = !std::is_null_pointer_v<std::decay_t<FaceBound>>;
  Candidate<S> best;
  const auto& faces = cmesh.faces();
  const auto& boxes = cmesh.face_boxes();
  const NodeSlabs* slabs = cmesh.node_slabs().data();
  cmesh.tree().visit_ordered(node_bound, [&](int i) {
    if constexpr (cull_face_boxes) {
      const S bd = face_bound(boxes[static_cast<std::size_t>(i)]);
      if (bd == inf || (best.valid() && bd > best.key + pad)) return best.valid() ? best.key + pad : inf;
    }
    test(faces[static_cast<std::size_t>(i)], best);
    return best.valid() ? best.key + pad : inf;
  }, inf, [&](int first, int count) {
    if constexpr (cull_face_boxes) AabbTree<S>::prefetch(&boxes[static_cast<std::size_t>(first)]);
    for (int k = first; k < first + count; ++k) AabbTree<S>::prefetch(&faces[static_cast<std::size_t>(k)]);
  }, [&](int first_child) { if constexpr (uses_slabs) AabbTree<S>::prefetch(&slabs[first_child]); });
  return best;
}

}  // namespace detail

/// Earliest contact of `cutter` pushed along `q` against `cmesh`, visiting candidate faces through
/// the AABB tree best-first (by the path distance at which the swept footprint reaches a node's box).
template <Cutter C>
std::optional<Contact<typename C::Scalar>> push_cutter(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh,
                                                       const PushQuery<typename C::Scalar>& q,
                                                       const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  using Node = typename AabbTree<S>::Node;
  const detail::PushFrame<S> fr(q);
  if (!(fr.len > S(0)) || cmesh.num_faces() == 0) return std::nullopt;
  const S eps = std::numeric_limits<S>::epsilon();
  const S scale = std::abs(q.p1.x()) + std::abs(q.p1.y()) + std::abs(q.z0) + fr.len + cutter.max_radius() + S(1);
  const S pad = S(64) * eps * scale + tol.length_mm;
  const S reach = cutter.max_radius() + pad;
  // Heights the cutter's parts occupy: from the lowest part's bottom (above the tip for a shank
  // alone) to the top.
  S hmin = cutter.length();
  for (const CutterPart<S>& part : cutter.parts()) hmin = std::min(hmin, part.h0);
  const S zlo = q.z0 + hmin - pad, zhi = q.z0 + cutter.length() + pad;
  const S inf = std::numeric_limits<S>::infinity();
  // Node bound in the query frame (u along the push, w across it): every point q of a node is first
  // reached at s(q) = u_q − sqrt(R(h)² − w_q²) ≥ u_min − sqrt(R² − w_near²), R the largest radius. The
  // node's u and w ranges come from its footprint octagon (`NodeSlabs`), one sector of it per
  // direction: on a 23k-triangle molar that visits 41 instead of 63 nodes and 25 instead of 47 faces
  // per radial push, as the walls' boxes are loose whenever the push is not along x or y.
  const S rr = cutter.max_radius(), rr2 = rr * rr;
  const S smin = -tol.length_mm, smax = fr.len + tol.length_mm;
  const S u_p1 = q.p1.x() * fr.d.x() + q.p1.y() * fr.d.y(), w_p1 = q.p1.x() * fr.e.x() + q.p1.y() * fr.e.y();
  const detail::SlabDirection<S> along(fr.d.x(), fr.d.y()), back(-fr.d.x(), -fr.d.y()), left(fr.e.x(), fr.e.y()), right(-fr.e.x(), -fr.e.y());
  const Node* node0 = cmesh.tree().nodes().data();
  const NodeSlabs* slabs = cmesh.node_slabs().data();
  auto bound = [&](const Node& n) TOOTHPREP_FORCE_INLINE -> S {
    if (n.hi[2] < zlo || n.lo[2] > zhi) return inf;
    const NodeSlabs& sl = slabs[&n - node0];
    const S umin = along.lower(sl) - u_p1, umax = -back.lower(sl) - u_p1;
    const S wlo = left.lower(sl) - w_p1, whi = -right.lower(sl) - w_p1;
    const S wn = std::max({S(0), wlo, -whi});
    if (wn > reach) return inf;
    // s(q) ≤ u_q: a node wholly behind the start holds no contact the push reports.
    if (umax + pad < smin) return inf;
    // Nodes across the path's centre line (wn = 0, the ones the walk descends) skip the square root.
    const S half = wn > S(0) ? std::sqrt(std::max(S(0), rr2 - wn * wn)) : rr;
    const S lb = std::max(smin, umin - half) - pad;
    return lb > smax ? inf : lb;
  };
  const auto best = detail::walk_faces<true>(cmesh, bound, pad, [&](const auto& f, detail::Candidate<S>& b) { detail::push_face(cutter, f, fr, tol, b); });
  return detail::make_push_contact(best, fr);
}

/// Convenience: path p1 → p2 at tip height z0.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> push_cutter(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh,
                                                       const Vec2<typename C::Scalar>& p1, const Vec2<typename C::Scalar>& p2,
                                                       typename C::Scalar z0,
                                                       const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  return push_cutter(cutter, cmesh, PushQuery<typename C::Scalar>{p1, p2, z0}, tol);
}

/// Reference: every face tested (no tree). Same answer as `push_cutter` by construction; for tests.
template <Cutter C>
std::optional<Contact<typename C::Scalar>> push_cutter_brute_force(const C& cutter, const ContactMesh<typename C::Scalar>& cmesh,
                                                                   const PushQuery<typename C::Scalar>& q,
                                                                   const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  using S = typename C::Scalar;
  const detail::PushFrame<S> fr(q);
  if (!(fr.len > S(0))) return std::nullopt;
  detail::Candidate<S> best;
  for (const auto& f : cmesh.faces()) detail::push_face(cutter, f, fr, tol, best);
  return detail::make_push_contact(best, fr);
}

namespace detail {
/// Runs fn(i) for i in [0, n) on `threads` std::threads (static contiguous chunks; 0 or 1 = caller's thread).
template <class Fn>
inline void parallel_for(std::size_t n, int threads, Fn&& fn) {
  const std::size_t t = std::clamp<std::size_t>(threads < 1 ? 1 : static_cast<std::size_t>(threads), 1, std::max<std::size_t>(n, 1));
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  const std::size_t chunk = (n + t - 1) / t;
  for (std::size_t k = 1; k < t; ++k)
    pool.emplace_back([&, k] {
      for (std::size_t i = k * chunk; i < std::min(n, (k + 1) * chunk); ++i) fn(i);
    });
  for (std::size_t i = 0; i < std::min(n, chunk); ++i) fn(i);
  for (auto& th : pool) th.join();
}
}  // namespace detail

/// Batch push: results[i] = push_cutter(cutter, cmesh, queries[i]); `threads` std::threads (≤ 1: the
/// calling thread). Each query is independent, so results are identical for any thread count.
template <Cutter C>
std::vector<std::optional<Contact<typename C::Scalar>>> push_cutter_batch(
    const C& cutter, const ContactMesh<typename C::Scalar>& cmesh, std::span<const PushQuery<typename C::Scalar>> queries,
    int threads = 1, const Tolerances<typename C::Scalar>& tol = Tolerances<typename C::Scalar>::for_scalar()) {
  std::vector<std::optional<Contact<typename C::Scalar>>> out(queries.size());
  detail::parallel_for(queries.size(), threads, [&](std::size_t i) { out[i] = push_cutter(cutter, cmesh, queries[i], tol); });
  return out;
}

}  // namespace toothprep
