#pragma once
/// \file
/// A bounding-volume hierarchy of axis-aligned boxes over the triangles of any `TriangleMesh`.
///
/// Flat arrays: nodes in depth-first order (the left child of node i is i + 1), triangles copied into
/// leaf order so a leaf's triangles are contiguous. Built by binned SAH (16 bins on the centroids) with a
/// median split as fall-back, O(n log n), deterministic (no threads, no randomness, no pointer order).
///
/// Queries: `closest_point`, `ray` (first hit), `visit_box` (faces whose box overlaps a box), and two
/// visitor interfaces for custom kernels: `visit(box_pred, leaf_fn)` (depth-first, prune by predicate) and
/// `visit_ordered(lower_bound, leaf_fn)` (best-first branch and bound). Results equal those of a brute-force
/// loop over all faces with the same per-triangle arithmetic: pruning is conservative by a few ulps and
/// ties break towards the lower face id.
///
/// Coordinates are whatever the mesh uses (mm in this library). The tree copies what it needs; the
/// mesh need not outlive it.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <new>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

/// Build options. `leaf_size`: at most this many triangles per leaf (≥ 1).
struct AabbTreeOptions {
  int leaf_size = 4;
};

/// Closest point on the mesh to a query point. `face` = -1 and `sq_distance` = +inf for an empty mesh.
template <class S>
struct ClosestPoint {
  Vec3<S> point = Vec3<S>::Zero();
  int face = -1;
  S sq_distance = std::numeric_limits<S>::infinity();
};

/// First hit of a ray o + t·d, t ∈ [0, t_max]. (u, v): barycentric coordinates of the hit on the face's
/// vertices (v0, v1, v2): point = (1-u-v)·v0 + u·v1 + v·v2. `hit` = false leaves the rest default.
template <class S>
struct RayHit {
  bool hit = false;
  S t = std::numeric_limits<S>::infinity();
  int face = -1;
  S u = 0, v = 0;
};

namespace detail {

/// The largest float ≤ x and the smallest float ≥ x: boxes stored in float stay supersets of what
/// they bound (node boxes here, face boxes in ContactMesh).
template <class S>
inline float float_below(S x) {
  float f = static_cast<float>(x);
  if (static_cast<S>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
template <class S>
inline float float_above(S x) {
  float f = static_cast<float>(x);
  if (static_cast<S>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

/// Allocates 64-byte aligned storage, so 32-byte records at (2k, 2k + 1) share one cache line (the
/// tree's sibling nodes, ContactMesh's per-node slabs).
template <class T>
struct LineAllocator {
  using value_type = T;
  LineAllocator() = default;
  template <class U>
  LineAllocator(const LineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(64))); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(64)); }
  template <class U>
  bool operator==(const LineAllocator<U>&) const { return true; }
};

/// Ericson's closest point on triangle abc to p (Real-Time Collision Detection, §5.1.5).
/// Degenerate triangles (collinear or coincident vertices) are handled: the result is a closest point
/// of their edges.
template <class S>
inline Vec3<S> closest_on_triangle(const Vec3<S>& p, const Vec3<S>& a, const Vec3<S>& b, const Vec3<S>& c) {
  const Vec3<S> ab = b - a, ac = c - a, ap = p - a;
  const S d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= S(0) && d2 <= S(0)) return a;
  const Vec3<S> bp = p - b;
  const S d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= S(0) && d4 <= d3) return b;
  const S vc = d1 * d4 - d3 * d2;
  if (vc <= S(0) && d1 >= S(0) && d3 <= S(0)) {
    const S den = d1 - d3;
    return den > S(0) ? Vec3<S>(a + (d1 / den) * ab) : a;
  }
  const Vec3<S> cp = p - c;
  const S d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= S(0) && d5 <= d6) return c;
  const S vb = d5 * d2 - d1 * d6;
  if (vb <= S(0) && d2 >= S(0) && d6 <= S(0)) {
    const S den = d2 - d6;
    return den > S(0) ? Vec3<S>(a + (d2 / den) * ac) : a;
  }
  const S va = d3 * d6 - d5 * d4;
  if (va <= S(0) && (d4 - d3) >= S(0) && (d5 - d6) >= S(0)) {
    const S den = (d4 - d3) + (d5 - d6);
    return den > S(0) ? Vec3<S>(b + ((d4 - d3) / den) * (c - b)) : b;
  }
  const S sum = va + vb + vc;
  if (!(sum > S(0))) {  // degenerate triangle: best of the three edges
    auto seg = [&](const Vec3<S>& x, const Vec3<S>& y) -> Vec3<S> {
      const Vec3<S> e = y - x;
      const S ee = e.squaredNorm();
      const S t = ee > S(0) ? std::clamp((p - x).dot(e) / ee, S(0), S(1)) : S(0);
      return x + t * e;
    };
    Vec3<S> best = seg(a, b);
    for (const Vec3<S>& q : {seg(b, c), seg(c, a)})
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    return best;
  }
  const S denom = S(1) / sum;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Möller–Trumbore ray/triangle test, two-sided. Accepts t ∈ [0, t_max], u, v ≥ 0, u + v ≤ 1.
/// Rays parallel to the triangle's plane (|det| ≤ tiny) miss.
template <class S>
inline bool ray_triangle(const Vec3<S>& o, const Vec3<S>& d, S t_max, const Vec3<S>& a, const Vec3<S>& b,
                         const Vec3<S>& c, S& t, S& u, S& v) {
  const Vec3<S> e1 = b - a, e2 = c - a;
  const Vec3<S> pv = d.cross(e2);
  const S det = e1.dot(pv);
  if (det == S(0) || !std::isfinite(det)) return false;
  const S inv = S(1) / det;
  const Vec3<S> tv = o - a;
  u = tv.dot(pv) * inv;
  if (u < S(0) || u > S(1)) return false;
  const Vec3<S> qv = tv.cross(e1);
  v = d.dot(qv) * inv;
  if (v < S(0) || u + v > S(1)) return false;
  t = e2.dot(qv) * inv;
  return t >= S(0) && t <= t_max;
}

}  // namespace detail

/// Axis-aligned bounding-box tree over the triangles of a mesh. Immutable after construction; all
/// queries are const and safe to run concurrently from many threads.
template <class S>
class AabbTree {
 public:
  using Box = Eigen::AlignedBox<S, 3>;

  /// A node: box [lo, hi]. Leaf when count > 0: triangles [first, first + count) in leaf order.
  /// Internal when count == 0: children `first` and `first + 1`, stored side by side in one 64-byte
  /// cache line (a query reads both children's boxes at every step: one miss instead of two).
  ///
  /// The box is stored in float, rounded outwards, whatever S is: a node is then 32 bytes, two per
  /// cache line and never straddling one, and queries are bound by memory latency, not arithmetic
  /// (a drop-cutter query on a 23k-triangle tooth spends most of its time waiting for node and face
  /// loads). Outward rounding keeps every box a superset of its triangles, so traversals that prune
  /// on boxes stay exact; only the triangles (kept in S) decide results.
  struct alignas(32) Node {
    std::array<float, 3> lo, hi;
    std::int32_t first = 0;
    std::int32_t count = 0;
    bool leaf() const { return count > 0; }
    Box box() const { return Box(Vec3<S>(S(lo[0]), S(lo[1]), S(lo[2])), Vec3<S>(S(hi[0]), S(hi[1]), S(hi[2]))); }
  };
  /// A triangle in leaf order, with its original face id.
  struct Triangle {
    Vec3<S> a, b, c;
  };

  struct StackEntry {
    int first;
    S second;
  };

  /// Default leaf hook of `visit_ordered`: nothing to prefetch.
  struct NoPrefetch {
    void operator()(int, int) const {}
  };
  /// Default node hook of `visit_ordered`: nothing to prefetch.
  struct NoNodePrefetch {
    void operator()(int) const {}
  };

  /// A hint to the cache (no effect on results).
  static void prefetch(const void* p) {
#if defined(__GNUC__) || defined(__clang__)
    __builtin_prefetch(p);
#else
    (void)p;
#endif
  }

  AabbTree() = default;

  /// Builds over all faces of `mesh` (converted to S). Faces with out-of-range vertex ids are a
  /// precondition violation. O(#F log #F).
  template <TriangleMesh M>
  explicit AabbTree(const M& mesh, const AabbTreeOptions& options = {}) {
    const std::size_t nf = toothprep::num_faces(mesh);
    tris_.resize(nf);
    faces_.resize(nf);
    std::vector<Triangle> input(nf);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = toothprep::face(mesh, f);
      input[f] = {toothprep::vertex(mesh, static_cast<std::size_t>(t[0])).template cast<S>(),
                  toothprep::vertex(mesh, static_cast<std::size_t>(t[1])).template cast<S>(),
                  toothprep::vertex(mesh, static_cast<std::size_t>(t[2])).template cast<S>()};
    }
    build(input, std::max(1, options.leaf_size));
  }

  std::size_t num_faces() const { return tris_.size(); }
  bool empty() const { return tris_.empty(); }
  /// Box of the whole mesh (empty box for an empty mesh).
  Box bounds() const { return bounds_; }

  /// Flat node array (root at 0), for custom traversals.
  std::span<const Node> nodes() const { return {nodes_.data(), nodes_.size()}; }
  /// Triangle at leaf position i and its original face id.
  const Triangle& triangle(std::size_t i) const { return tris_[i]; }
  int face_id(std::size_t i) const { return faces_[i]; }
  /// Original face ids in leaf order (a permutation of 0..#F-1).
  const std::vector<int>& leaf_order() const { return faces_; }

  /// Closest point on the mesh to p. Ties (equal squared distance) go to the lower face id.
  ClosestPoint<S> closest_point(const Vec3<S>& p) const {
    return closest_point(p, std::numeric_limits<S>::infinity());
  }

  /// As `closest_point(p)` but only faces within sqrt(max_sq_distance) are considered; returns
  /// face = -1 when none is.
  ClosestPoint<S> closest_point(const Vec3<S>& p, S max_sq_distance) const {
    ClosestPoint<S> best;
    best.sq_distance = max_sq_distance;
    if (nodes_.empty()) return ClosestPoint<S>{};
    constexpr S slack = S(1) + S(16) * std::numeric_limits<S>::epsilon();
    StackEntry stack[96];  // uninitialised on purpose: std::pair would zero 1.5 KB per query
    int sp = 0;
    stack[sp++] = {0, box_sq_distance(nodes_[0], p)};
    while (sp > 0) {
      const auto [ni, bd] = stack[--sp];
      if (bd > best.sq_distance * slack) continue;
      const Node& n = nodes_[static_cast<std::size_t>(ni)];
      if (n.leaf()) {
        for (int i = n.first; i < n.first + n.count; ++i) {
          const Triangle& t = tris_[static_cast<std::size_t>(i)];
          const Vec3<S> q = detail::closest_on_triangle(p, t.a, t.b, t.c);
          const S d = (q - p).squaredNorm();
          const int f = faces_[static_cast<std::size_t>(i)];
          if (d < best.sq_distance || (d == best.sq_distance && (best.face < 0 || f < best.face))) {
            if (d <= max_sq_distance) best = {q, f, d};
          }
        }
        continue;
      }
      const int l = n.first, r = n.first + 1;
      const S dl = box_sq_distance(nodes_[static_cast<std::size_t>(l)], p);
      const S dr = box_sq_distance(nodes_[static_cast<std::size_t>(r)], p);
      // Push the farther child first so the nearer one is popped first.
      if (dl <= dr) {
        push_if(stack, sp, r, dr, best.sq_distance * slack);
        push_if(stack, sp, l, dl, best.sq_distance * slack);
      } else {
        push_if(stack, sp, l, dl, best.sq_distance * slack);
        push_if(stack, sp, r, dr, best.sq_distance * slack);
      }
    }
    if (best.face < 0) return ClosestPoint<S>{};
    return best;
  }

  /// First intersection of the ray origin + t·dir, t ∈ [0, t_max] (dir need not be unit; t is in units
  /// of |dir|). Two-sided; rays in a triangle's plane miss it. Ties (equal t) go to the lower face id.
  RayHit<S> ray(const Vec3<S>& origin, const Vec3<S>& dir,
                S t_max = std::numeric_limits<S>::infinity()) const {
    RayHit<S> best;
    if (nodes_.empty()) return best;
    std::array<S, 3> inv;
    for (int k = 0; k < 3; ++k) inv[k] = S(1) / dir[k];
    constexpr S pad = S(1) + S(8) * std::numeric_limits<S>::epsilon();
    S limit = t_max;
    std::array<int, 96> stack;
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
      const Node& n = nodes_[static_cast<std::size_t>(stack[--sp])];
      if (!ray_box(n, origin, dir, inv, limit * pad)) continue;
      if (n.leaf()) {
        for (int i = n.first; i < n.first + n.count; ++i) {
          const Triangle& t = tris_[static_cast<std::size_t>(i)];
          S tt, u, v;
          if (!detail::ray_triangle(origin, dir, t_max, t.a, t.b, t.c, tt, u, v)) continue;
          const int f = faces_[static_cast<std::size_t>(i)];
          if (!best.hit || tt < best.t || (tt == best.t && f < best.face)) {
            best = {true, tt, f, u, v};
            limit = tt;
          }
        }
        continue;
      }
      const int l = n.first, r = n.first + 1;
      // Visit the child nearer the origin along the ray first.
      const int axis = split_axis_hint(n);
      if (dir[axis] >= S(0)) {
        stack[sp++] = r;
        stack[sp++] = l;
      } else {
        stack[sp++] = l;
        stack[sp++] = r;
      }
    }
    return best;
  }

  /// Calls f(face) for every face whose own bounding box overlaps `box` (closed boxes: touching
  /// counts). Order: leaf order (deterministic, not sorted by id).
  template <class F>
  void visit_box(const Box& box, F&& f) const {
    visit([&](const Node& n) { return overlaps(n.lo, n.hi, box); },
          [&](int i) {
            const Triangle& t = tris_[static_cast<std::size_t>(i)];
            std::array<S, 3> lo, hi;
            for (int k = 0; k < 3; ++k) {
              lo[k] = std::min({t.a[k], t.b[k], t.c[k]});
              hi[k] = std::max({t.a[k], t.b[k], t.c[k]});
            }
            if (overlaps(lo, hi, box)) f(faces_[static_cast<std::size_t>(i)]);
          });
  }

  /// General depth-first visitor: descends into every node for which box_pred(const Node&) is true and
  /// calls leaf_fn(int i) with the *leaf position* i of each triangle in accepted leaves (use
  /// `triangle(i)` and `face_id(i)`). The predicate receives the node (use `node.box()` or lo/hi).
  template <class BoxPred, class LeafFn>
  void visit(BoxPred&& box_pred, LeafFn&& leaf_fn) const {
    if (nodes_.empty()) return;
    std::array<int, 96> stack;
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
      const int ni = stack[--sp];
      const Node& n = nodes_[static_cast<std::size_t>(ni)];
      if (!box_pred(n)) continue;
      if (n.leaf()) {
        for (int i = n.first; i < n.first + n.count; ++i) leaf_fn(i);
        continue;
      }
      stack[sp++] = n.first + 1;
      stack[sp++] = n.first;
    }
  }

  /// Best-first branch and bound. lower_bound(const Node&) -> S is a lower bound of the key of any
  /// triangle below the node (+inf always prunes it, even while best is +inf); leaf_fn(int i) -> S examines leaf position i and returns
  /// the current best key (nodes whose bound exceeds it are skipped). Children are visited in order of
  /// increasing bound. Returns the final best key. Nodes with bound == best are still visited, so ties
  /// can be broken by the caller. leaf_prefetch(first, count), optional, is called when a leaf is
  /// queued, so the caller can prefetch its own data for leaf positions [first, first + count);
  /// node_prefetch(first_child), optional, when an internal node is queued, for the caller's own
  /// per-node data of its children (nodes first_child and first_child + 1).
  ///
  /// (A global priority queue instead of this ordered depth-first stack tests ~10 % fewer triangles
  /// but was measured slower on contact queries: its heap operations cost more than they save.)
  template <class LowerBound, class LeafFn, class LeafPrefetch = NoPrefetch, class NodePrefetch = NoNodePrefetch>
  S visit_ordered(LowerBound&& lower_bound, LeafFn&& leaf_fn, S best = std::numeric_limits<S>::infinity(),
                  LeafPrefetch&& leaf_prefetch = {}, NodePrefetch&& node_prefetch = {}) const {
    if (nodes_.empty()) return best;
    constexpr S inf = std::numeric_limits<S>::infinity();
    StackEntry stack[96];  // uninitialised on purpose: std::pair would zero 1.5 KB per query
    int sp = 0;
    // A queued node is popped a few steps later: start loading what it will read now (its children,
    // or the caller's per-triangle data of a leaf), so the walk does not stall on each cache miss.
    auto queue = [&](int ni, S bd) {
      const Node& n = nodes_[static_cast<std::size_t>(ni)];
      if (n.leaf()) {
        leaf_prefetch(n.first, n.count);
      } else {
        prefetch(&nodes_[static_cast<std::size_t>(n.first)]);  // both children: one line
        node_prefetch(n.first);
      }
      stack[sp++] = {ni, bd};
    };
    stack[sp++] = {0, lower_bound(nodes_[0])};
    while (sp > 0) {
      const auto [ni, bd] = stack[--sp];
      if (!(bd <= best) || bd == inf) continue;
      const Node& n = nodes_[static_cast<std::size_t>(ni)];
      if (n.leaf()) {
        for (int i = n.first; i < n.first + n.count; ++i) best = leaf_fn(i);
        continue;
      }
      const int l = n.first, r = n.first + 1;
      const S bl = lower_bound(nodes_[static_cast<std::size_t>(l)]);
      const S br = lower_bound(nodes_[static_cast<std::size_t>(r)]);
      if (bl <= br) {
        if (br <= best && br < inf) queue(r, br);
        if (bl <= best && bl < inf) queue(l, bl);
      } else {
        if (bl <= best && bl < inf) queue(l, bl);
        if (br <= best && br < inf) queue(r, br);
      }
    }
    return best;
  }


  /// Depth of the tree (1 for a single leaf), for diagnostics.
  int depth() const { return nodes_.empty() ? 0 : depth_of(0); }

 private:
  std::vector<Node, detail::LineAllocator<Node>> nodes_;
  std::vector<Triangle> tris_;
  std::vector<int> faces_;
  std::vector<std::int8_t> axis_;  // split axis per internal node (for ray ordering)
  Box bounds_;                     // exact (S) box of all triangles; node boxes are float, rounded out

  template <class T>
  static bool overlaps(const std::array<T, 3>& lo, const std::array<T, 3>& hi, const Box& b) {
    for (int k = 0; k < 3; ++k)
      if (lo[k] > b.max()[k] || hi[k] < b.min()[k]) return false;
    return true;
  }

  static S box_sq_distance(const Node& n, const Vec3<S>& p) {
    S d = 0;
    for (int k = 0; k < 3; ++k) {
      const S e = std::max({n.lo[k] - p[k], S(0), p[k] - n.hi[k]});
      d += e * e;
    }
    return d;
  }

  static void push_if(StackEntry* st, int& sp, int node, S d, S limit) {
    if (d <= limit) st[sp++] = {node, d};
  }

  int split_axis_hint(const Node& n) const { return axis_[static_cast<std::size_t>(&n - nodes_.data())]; }

  static bool ray_box(const Node& n, const Vec3<S>& o, const Vec3<S>& d, const std::array<S, 3>& inv, S t_max) {
    S t0 = 0, t1 = t_max;
    for (int k = 0; k < 3; ++k) {
      if (d[k] == S(0)) {
        if (o[k] < n.lo[k] || o[k] > n.hi[k]) return false;
        continue;
      }
      S a = (n.lo[k] - o[k]) * inv[k], b = (n.hi[k] - o[k]) * inv[k];
      if (a > b) std::swap(a, b);
      // Conservative by a few ulps so a triangle hit exactly on the box face is never pruned.
      constexpr S pad = S(1) + S(8) * std::numeric_limits<S>::epsilon();
      a = a > 0 ? a / pad : a * pad;
      b = b > 0 ? b * pad : b / pad;
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) return false;
    }
    return true;
  }

  int depth_of(int ni) const {
    const Node& n = nodes_[static_cast<std::size_t>(ni)];
    if (n.leaf()) return 1;
    return 1 + std::max(depth_of(n.first), depth_of(n.first + 1));
  }

  struct BuildItem {
    std::array<S, 3> lo, hi, c;
  };

  void build(const std::vector<Triangle>& input, int leaf_size) {
    const std::size_t nf = input.size();
    if (nf == 0) return;
    std::vector<BuildItem> items(nf);
    for (std::size_t f = 0; f < nf; ++f) {
      const Triangle& t = input[f];
      for (int k = 0; k < 3; ++k) {
        items[f].lo[k] = std::min({t.a[k], t.b[k], t.c[k]});
        items[f].hi[k] = std::max({t.a[k], t.b[k], t.c[k]});
        items[f].c[k] = (items[f].lo[k] + items[f].hi[k]) / S(2);
      }
    }
    std::vector<int> idx(nf);
    std::iota(idx.begin(), idx.end(), 0);
    nodes_.reserve(2 * nf / static_cast<std::size_t>(leaf_size) + 2);
    axis_.reserve(nodes_.capacity());
    build_node(items, idx, 0, static_cast<int>(nf), leaf_size, 0);
    pair_siblings();
    for (std::size_t i = 0; i < nf; ++i) {
      faces_[i] = idx[i];
      tris_[i] = input[static_cast<std::size_t>(idx[i])];
    }
  }

  /// build_node lays nodes out depth-first (left child at i + 1, right at `first`). Re-lay them so
  /// siblings sit side by side at (2k, 2k + 1), pairs in depth-first order (subtrees stay close):
  /// index 0 is the root, index 1 padding.
  void pair_siblings() {
    decltype(nodes_) out(nodes_.size() + 1);
    std::vector<std::int8_t> axis(out.size(), 0);
    int next = 2;
    // Explicit stack of (old index, new index): the tree is at most ~60 deep.
    std::vector<std::pair<int, int>> todo{{0, 0}};
    while (!todo.empty()) {
      const auto [o, w] = todo.back();
      todo.pop_back();
      Node n = nodes_[static_cast<std::size_t>(o)];
      axis[static_cast<std::size_t>(w)] = axis_[static_cast<std::size_t>(o)];
      if (!n.leaf()) {
        const int l = o + 1, r = n.first, p = next;
        next += 2;
        n.first = p;
        todo.push_back({r, p + 1});
        todo.push_back({l, p});
      }
      out[static_cast<std::size_t>(w)] = n;
    }
    out.resize(static_cast<std::size_t>(std::max(next, 1)));
    axis.resize(out.size());
    if (out.size() > 1) out[1] = Node{out[0].lo, out[0].hi, 0, 0};  // padding, never visited
    nodes_ = std::move(out);
    axis_ = std::move(axis);
  }

  int build_node(const std::vector<BuildItem>& items, std::vector<int>& idx, int begin, int end, int leaf_size,
                 int depth) {
    const int ni = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    axis_.push_back(0);
    Node n;
    std::array<S, 3> clo, chi, blo, bhi;
    for (int k = 0; k < 3; ++k) {
      blo[k] = clo[k] = std::numeric_limits<S>::infinity();
      bhi[k] = chi[k] = -std::numeric_limits<S>::infinity();
    }
    for (int i = begin; i < end; ++i) {
      const BuildItem& it = items[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])];
      for (int k = 0; k < 3; ++k) {
        blo[k] = std::min(blo[k], it.lo[k]);
        bhi[k] = std::max(bhi[k], it.hi[k]);
        clo[k] = std::min(clo[k], it.c[k]);
        chi[k] = std::max(chi[k], it.c[k]);
      }
    }
    for (int k = 0; k < 3; ++k) {
      n.lo[k] = detail::float_below(blo[k]);
      n.hi[k] = detail::float_above(bhi[k]);
    }
    if (ni == 0) bounds_ = Box(Vec3<S>(blo[0], blo[1], blo[2]), Vec3<S>(bhi[0], bhi[1], bhi[2]));
    const int count = end - begin;
    // Stack arrays in queries hold 96 entries; depth is capped well below by falling back to leaves.
    if (count <= leaf_size || depth >= 60) {
      n.first = begin;
      n.count = count;
      nodes_[static_cast<std::size_t>(ni)] = n;
      return ni;
    }
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (chi[k] - clo[k] > chi[axis] - clo[axis]) axis = k;
    int mid = -1;
    const S extent = chi[axis] - clo[axis];
    if (extent > S(0)) {
      // Binned SAH along the widest centroid axis.
      constexpr int nb = 16;
      struct Bin {
        std::array<S, 3> lo, hi;
        int n = 0;
      };
      std::array<Bin, nb> bins;
      for (auto& b : bins)
        for (int k = 0; k < 3; ++k) {
          b.lo[k] = std::numeric_limits<S>::infinity();
          b.hi[k] = -std::numeric_limits<S>::infinity();
        }
      const S scale = S(nb) / extent;
      auto bin_of = [&](const BuildItem& it) {
        const int b = static_cast<int>((it.c[axis] - clo[axis]) * scale);
        return std::clamp(b, 0, nb - 1);
      };
      for (int i = begin; i < end; ++i) {
        const BuildItem& it = items[static_cast<std::size_t>(idx[static_cast<std::size_t>(i)])];
        Bin& b = bins[static_cast<std::size_t>(bin_of(it))];
        ++b.n;
        for (int k = 0; k < 3; ++k) {
          b.lo[k] = std::min(b.lo[k], it.lo[k]);
          b.hi[k] = std::max(b.hi[k], it.hi[k]);
        }
      }
      auto area = [](const std::array<S, 3>& lo, const std::array<S, 3>& hi) {
        const S x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
        return x * y + y * z + z * x;
      };
      std::array<S, nb> left_cost{};
      std::array<S, 3> lo = bins[0].lo, hi = bins[0].hi;
      int cnt = 0;
      for (int b = 0; b < nb - 1; ++b) {
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], bins[static_cast<std::size_t>(b)].lo[k]);
          hi[k] = std::max(hi[k], bins[static_cast<std::size_t>(b)].hi[k]);
        }
        cnt += bins[static_cast<std::size_t>(b)].n;
        left_cost[static_cast<std::size_t>(b)] = cnt > 0 ? area(lo, hi) * S(cnt) : S(0);
      }
      lo = bins[nb - 1].lo;
      hi = bins[nb - 1].hi;
      cnt = 0;
      S best_cost = std::numeric_limits<S>::infinity();
      int best_b = -1;
      for (int b = nb - 1; b >= 1; --b) {
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], bins[static_cast<std::size_t>(b)].lo[k]);
          hi[k] = std::max(hi[k], bins[static_cast<std::size_t>(b)].hi[k]);
        }
        cnt += bins[static_cast<std::size_t>(b)].n;
        if (cnt == 0 || cnt == count) continue;
        const S cost = left_cost[static_cast<std::size_t>(b - 1)] + area(lo, hi) * S(cnt);
        if (cost < best_cost) {
          best_cost = cost;
          best_b = b;
        }
      }
      if (best_b > 0) {
        const auto it = std::stable_partition(idx.begin() + begin, idx.begin() + end, [&](int f) {
          return bin_of(items[static_cast<std::size_t>(f)]) < best_b;
        });
        mid = static_cast<int>(it - idx.begin());
        if (mid == begin || mid == end) mid = -1;
      }
    }
    if (mid < 0) {  // all centroids in one bin or coincident: median split by centroid then id
      mid = begin + count / 2;
      std::nth_element(idx.begin() + begin, idx.begin() + mid, idx.begin() + end, [&](int a, int b) {
        const S ca = items[static_cast<std::size_t>(a)].c[axis], cb = items[static_cast<std::size_t>(b)].c[axis];
        return ca != cb ? ca < cb : a < b;
      });
    }
    build_node(items, idx, begin, mid, leaf_size, depth + 1);
    const int right = build_node(items, idx, mid, end, leaf_size, depth + 1);
    n.first = right;
    n.count = 0;
    nodes_[static_cast<std::size_t>(ni)] = n;
    axis_[static_cast<std::size_t>(ni)] = static_cast<std::int8_t>(axis);
    return ni;
  }
};

/// Brute-force reference for `AabbTree::closest_point`, same arithmetic and tie rule (tests, tiny meshes).
template <TriangleMesh M>
ClosestPoint<mesh_scalar_t<M>> closest_point_brute_force(const M& mesh, const Vec3<mesh_scalar_t<M>>& p) {
  using S = mesh_scalar_t<M>;
  ClosestPoint<S> best;
  for (std::size_t f = 0; f < num_faces(mesh); ++f) {
    const auto t = face(mesh, f);
    const Vec3<S> q = detail::closest_on_triangle<S>(p, vertex(mesh, static_cast<std::size_t>(t[0])),
                                                      vertex(mesh, static_cast<std::size_t>(t[1])),
                                                      vertex(mesh, static_cast<std::size_t>(t[2])));
    const S d = (q - p).squaredNorm();
    if (d < best.sq_distance) best = {q, static_cast<int>(f), d};
  }
  return best;
}

/// Brute-force reference for `AabbTree::ray`.
template <TriangleMesh M>
RayHit<mesh_scalar_t<M>> ray_brute_force(const M& mesh, const Vec3<mesh_scalar_t<M>>& o,
                                         const Vec3<mesh_scalar_t<M>>& d,
                                         mesh_scalar_t<M> t_max = std::numeric_limits<mesh_scalar_t<M>>::infinity()) {
  using S = mesh_scalar_t<M>;
  RayHit<S> best;
  for (std::size_t f = 0; f < num_faces(mesh); ++f) {
    const auto t = face(mesh, f);
    S tt, u, v;
    if (!detail::ray_triangle<S>(o, d, t_max, vertex(mesh, static_cast<std::size_t>(t[0])),
                                 vertex(mesh, static_cast<std::size_t>(t[1])),
                                 vertex(mesh, static_cast<std::size_t>(t[2])), tt, u, v))
      continue;
    if (!best.hit || tt < best.t) best = {true, tt, static_cast<int>(f), u, v};
  }
  return best;
}

}  // namespace toothprep
