#pragma once
/// \file
/// Exact minimum distance between two triangle meshes (used to place the neighbours at the requested
/// interproximal gap). A small median-split box hierarchy per mesh and a dual traversal pruned by
/// box–box distance; the triangle–triangle distance is exact (6 vertex–triangle, 9 edge–edge pairs and an
/// edge–triangle crossing test, so interpenetrating triangles give 0).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::phantom::detail {

using V3 = Vec3<double>;

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).
inline V3 closest_on_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const V3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const V3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double den = va + vb + vc;
  if (!(den > 0)) {  // degenerate triangle: nearest of its edges
    V3 best = a;
    double bd = (p - a).squaredNorm();
    for (const auto& [u, w] : {std::pair<V3, V3>{a, b}, {b, c}, {c, a}}) {
      const V3 e = w - u;
      const double l2 = e.squaredNorm();
      const double t = l2 > 0 ? std::clamp((p - u).dot(e) / l2, 0.0, 1.0) : 0.0;
      const V3 q = u + t * e;
      if ((p - q).squaredNorm() < bd) { bd = (p - q).squaredNorm(); best = q; }
    }
    return best;
  }
  const double v = vb / den, w = vc / den;
  return a + ab * v + ac * w;
}

/// Squared distance between segments p1q1 and p2q2 (Ericson §5.1.9), closest points in c1, c2.
inline double segment_segment_sq(const V3& p1, const V3& q1, const V3& p2, const V3& q2, V3& c1, V3& c2) {
  const V3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  constexpr double tiny = 1e-300;
  if (a <= tiny && e <= tiny) {
    c1 = p1; c2 = p2;
    return (c1 - c2).squaredNorm();
  }
  if (a <= tiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= tiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) { t = 0; s = std::clamp(-c / a, 0.0, 1.0); }
      else if (t > 1) { t = 1; s = std::clamp((b - c) / a, 0.0, 1.0); }
    }
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
  return (c1 - c2).squaredNorm();
}

/// Does segment pq cross triangle abc (closed)?
inline bool segment_crosses_triangle(const V3& p, const V3& q, const V3& a, const V3& b, const V3& c) {
  const V3 n = (b - a).cross(c - a);
  const double dp = n.dot(p - a), dq = n.dot(q - a);
  if ((dp > 0 && dq > 0) || (dp < 0 && dq < 0) || dp == dq) return false;
  const double t = dp / (dp - dq);
  const V3 x = p + t * (q - p);
  const double s0 = n.dot((b - a).cross(x - a)), s1 = n.dot((c - b).cross(x - b)), s2 = n.dot((a - c).cross(x - c));
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

struct TriTriResult {
  double sq = std::numeric_limits<double>::infinity();
  V3 pa = V3::Zero(), pb = V3::Zero();
};

inline TriTriResult triangle_triangle_distance(const std::array<V3, 3>& A, const std::array<V3, 3>& B) {
  TriTriResult r;
  auto consider = [&](const V3& x, const V3& y) {
    const double d = (x - y).squaredNorm();
    if (d < r.sq) { r.sq = d; r.pa = x; r.pb = y; }
  };
  for (int i = 0; i < 3; ++i) {
    consider(A[i], closest_on_triangle(A[i], B[0], B[1], B[2]));
    consider(closest_on_triangle(B[i], A[0], A[1], A[2]), B[i]);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      V3 c1, c2;
      segment_segment_sq(A[i], A[(i + 1) % 3], B[j], B[(j + 1) % 3], c1, c2);
      consider(c1, c2);
    }
  if (r.sq > 0) {
    for (int i = 0; i < 3; ++i) {
      if (segment_crosses_triangle(A[i], A[(i + 1) % 3], B[0], B[1], B[2]) ||
          segment_crosses_triangle(B[i], B[(i + 1) % 3], A[0], A[1], A[2])) {
        r.sq = 0;
        break;
      }
    }
  }
  return r;
}

/// Median-split box hierarchy over the triangles of a TriMesh<double>.
class BoxTree {
 public:
  struct Node {
    Eigen::AlignedBox<double, 3> box;
    int left = -1, right = -1;  // children (internal) or -1
    int begin = 0, end = 0;     // triangle range in order_ (leaves)
  };

  explicit BoxTree(const TriMesh<double>& m) : m_(&m) {
    const int nf = static_cast<int>(m.F.rows());
    order_.resize(static_cast<std::size_t>(nf));
    std::iota(order_.begin(), order_.end(), 0);
    cent_.resize(static_cast<std::size_t>(nf));
    boxes_.resize(static_cast<std::size_t>(nf));
    for (int f = 0; f < nf; ++f) {
      Eigen::AlignedBox<double, 3> b;
      for (int k = 0; k < 3; ++k) b.extend(vtx(f, k));
      boxes_[static_cast<std::size_t>(f)] = b;
      cent_[static_cast<std::size_t>(f)] = b.center();
    }
    if (nf > 0) build(0, nf);
  }

  V3 vtx(int f, int k) const { return m_->V.row(m_->F(f, k)).transpose(); }
  std::array<V3, 3> tri(int f) const { return {vtx(f, 0), vtx(f, 1), vtx(f, 2)}; }
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<int>& order() const { return order_; }
  bool empty() const { return nodes_.empty(); }

 private:
  int build(int b, int e) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({});
    Eigen::AlignedBox<double, 3> box;
    for (int i = b; i < e; ++i) box.extend(boxes_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])]);
    nodes_[static_cast<std::size_t>(id)].box = box;
    if (e - b <= 4) {
      nodes_[static_cast<std::size_t>(id)].begin = b;
      nodes_[static_cast<std::size_t>(id)].end = e;
      return id;
    }
    Eigen::Index axis = 0;
    box.sizes().maxCoeff(&axis);
    const int mid = (b + e) / 2;
    std::nth_element(order_.begin() + b, order_.begin() + mid, order_.begin() + e, [&](int x, int y) {
      const double cx = cent_[static_cast<std::size_t>(x)][axis], cy = cent_[static_cast<std::size_t>(y)][axis];
      return cx != cy ? cx < cy : x < y;
    });
    const int l = build(b, mid);
    const int r = build(mid, e);
    nodes_[static_cast<std::size_t>(id)].left = l;
    nodes_[static_cast<std::size_t>(id)].right = r;
    return id;
  }

  const TriMesh<double>* m_;
  std::vector<int> order_;
  std::vector<V3> cent_;
  std::vector<Eigen::AlignedBox<double, 3>> boxes_;
  std::vector<Node> nodes_;
};

inline double box_box_sq(const Eigen::AlignedBox<double, 3>& a, const Eigen::AlignedBox<double, 3>& b) {
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const double g = std::max({0.0, a.min()[k] - b.max()[k], b.min()[k] - a.max()[k]});
    s += g * g;
  }
  return s;
}

struct MeshDistance {
  double distance = std::numeric_limits<double>::infinity();
  V3 pa = V3::Zero(), pb = V3::Zero();  ///< closest points on A and B
};

/// Exact minimum distance between the surfaces of A and of B translated by `offset_b` (0 if they touch or
/// cross). Closest points are returned with B translated.
inline MeshDistance mesh_distance(const BoxTree& A, const BoxTree& B, const V3& offset_b = V3::Zero()) {
  auto bbox = [&](int i) {
    const auto& b = B.nodes()[static_cast<std::size_t>(i)].box;
    return Eigen::AlignedBox<double, 3>(b.min() + offset_b, b.max() + offset_b);
  };
  auto btri = [&](int f) {
    auto t = B.tri(f);
    for (auto& p : t) p += offset_b;
    return t;
  };
  MeshDistance out;
  if (A.empty() || B.empty()) return out;
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::pair<int, int>> stack{{0, 0}};
  while (!stack.empty()) {
    const auto [ia, ib] = stack.back();
    stack.pop_back();
    const auto& na = A.nodes()[static_cast<std::size_t>(ia)];
    const auto& nb = B.nodes()[static_cast<std::size_t>(ib)];
    const auto nbox = bbox(ib);
    if (box_box_sq(na.box, nbox) >= best) continue;
    const bool la = na.left < 0, lb = nb.left < 0;
    if (la && lb) {
      for (int i = na.begin; i < na.end; ++i)
        for (int j = nb.begin; j < nb.end; ++j) {
          const auto r = triangle_triangle_distance(A.tri(A.order()[static_cast<std::size_t>(i)]),
                                                    btri(B.order()[static_cast<std::size_t>(j)]));
          if (r.sq < best) { best = r.sq; out.pa = r.pa; out.pb = r.pb; }
        }
      continue;
    }
    // Descend the larger (or the non-leaf) node; push the farther child first.
    const bool split_a = lb || (!la && na.box.sizes().sum() >= nbox.sizes().sum());
    if (split_a) {
      const int c0 = na.left, c1 = na.right;
      const double d0 = box_box_sq(A.nodes()[static_cast<std::size_t>(c0)].box, nbox);
      const double d1 = box_box_sq(A.nodes()[static_cast<std::size_t>(c1)].box, nbox);
      if (d0 <= d1) { stack.push_back({c1, ib}); stack.push_back({c0, ib}); }
      else { stack.push_back({c0, ib}); stack.push_back({c1, ib}); }
    } else {
      const int c0 = nb.left, c1 = nb.right;
      const double d0 = box_box_sq(na.box, bbox(c0));
      const double d1 = box_box_sq(na.box, bbox(c1));
      if (d0 <= d1) { stack.push_back({ia, c1}); stack.push_back({ia, c0}); }
      else { stack.push_back({ia, c0}); stack.push_back({ia, c1}); }
    }
  }
  out.distance = std::sqrt(best);
  return out;
}

}  // namespace toothprep::phantom::detail
