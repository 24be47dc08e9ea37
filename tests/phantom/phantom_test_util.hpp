#pragma once
// Independent geometric oracles for the phantom tests (brute force, written separately from the generator).

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <random>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace phantom_test {

using toothprep::Isometry3;
using toothprep::MatX3;
using toothprep::TriMesh;
using V3 = Eigen::Vector3d;

inline V3 vtx(const TriMesh<double>& m, int f, int k) { return m.V.row(m.F(f, k)).transpose(); }

/// Mesh in frame T from a mesh in S.
inline TriMesh<double> to_frame(const TriMesh<double>& m_S, const Isometry3<double>& X_ST) {
  return toothprep::transformed(m_S, Isometry3<double>(X_ST.inverse()));
}

/// Signed volume by the divergence theorem (positive for outward normals).
inline double signed_volume(const TriMesh<double>& m) {
  double v = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    v += vtx(m, int(f), 0).dot(vtx(m, int(f), 1).cross(vtx(m, int(f), 2))) / 6;
  return v;
}

/// Generalised winding number of p w.r.t. a closed mesh (Van Oosterom–Strackee solid angles).
inline double winding_number(const V3& p, const TriMesh<double>& m) {
  double w = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const V3 a = vtx(m, int(f), 0) - p, b = vtx(m, int(f), 1) - p, c = vtx(m, int(f), 2) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    w += 2 * std::atan2(num, den);
  }
  return w / (4 * M_PI);
}

/// Point–triangle distance by projection onto the plane and, if outside, the nearest edge.
inline double point_segment(const V3& p, const V3& a, const V3& b) {
  const V3 e = b - a;
  const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * e)).norm();
}
inline double point_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 n = (b - a).cross(c - a).normalized();
  const V3 q = p - n * n.dot(p - a);
  const bool in = n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 && n.dot((a - c).cross(q - c)) >= 0;
  if (in) return std::abs(n.dot(p - a));
  return std::min({point_segment(p, a, b), point_segment(p, b, c), point_segment(p, c, a)});
}
/// Segment–segment distance by a dense-then-refined search over the two parameters (slow but simple).
inline double segment_segment(const V3& p, const V3& q, const V3& r, const V3& s) {
  // Closed form for the interior critical point, plus the four endpoint-to-segment distances.
  double best = std::min({point_segment(p, r, s), point_segment(q, r, s), point_segment(r, p, q), point_segment(s, p, q)});
  const V3 d1 = q - p, d2 = s - r, w = p - r;
  const double a = d1.dot(d1), b = d1.dot(d2), c = d2.dot(d2), d = d1.dot(w), e = d2.dot(w);
  const double den = a * c - b * b;
  if (den > 1e-14 * a * c) {
    const double u = (b * e - c * d) / den, v = (a * e - b * d) / den;
    if (u > 0 && u < 1 && v > 0 && v < 1) best = std::min(best, (p + u * d1 - (r + v * d2)).norm());
  }
  return best;
}

/// Exact distance between two non-intersecting meshes. Vertex-to-surface distances both ways (with the
/// library's AabbTree) give an upper bound d_v; only faces having a vertex within d_v + (longest edge) of
/// the other mesh can hold the closest pair, and those pairs are compared by brute force
/// (vertex-triangle and edge-edge, written independently of the generator).
inline double mesh_gap(const TriMesh<double>& A, const TriMesh<double>& B) {
  const toothprep::AabbTree<double> ta(A), tb(B);
  std::vector<double> da(std::size_t(A.V.rows())), db(std::size_t(B.V.rows()));
  double dv = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < A.V.rows(); ++i) dv = std::min(dv, da[std::size_t(i)] = std::sqrt(tb.closest_point(V3(A.V.row(i).transpose())).sq_distance));
  for (Eigen::Index i = 0; i < B.V.rows(); ++i) dv = std::min(dv, db[std::size_t(i)] = std::sqrt(ta.closest_point(V3(B.V.row(i).transpose())).sq_distance));
  auto longest = [](const TriMesh<double>& m) {
    double l = 0;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) l = std::max(l, (vtx(m, int(f), k) - vtx(m, int(f), (k + 1) % 3)).norm());
    return l;
  };
  auto pick = [](const TriMesh<double>& m, const std::vector<double>& d, double lim) {
    std::vector<int> fs;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      if (std::min({d[std::size_t(m.F(f, 0))], d[std::size_t(m.F(f, 1))], d[std::size_t(m.F(f, 2))]}) <= lim) fs.push_back(int(f));
    return fs;
  };
  const auto fa = pick(A, da, dv + longest(A) + 1e-9), fb = pick(B, db, dv + longest(B) + 1e-9);
  double best = dv;
  auto box = [](const TriMesh<double>& m, int f) {
    Eigen::AlignedBox3d b;
    for (int k = 0; k < 3; ++k) b.extend(vtx(m, f, k));
    return b;
  };
  std::vector<Eigen::AlignedBox3d> boxb;
  for (int j : fb) boxb.push_back(box(B, j));
  for (int i : fa) {
    const V3 as[3] = {vtx(A, i, 0), vtx(A, i, 1), vtx(A, i, 2)};
    const Eigen::AlignedBox3d ba = box(A, i);
    for (std::size_t jj = 0; jj < fb.size(); ++jj) {
      if (ba.exteriorDistance(boxb[jj]) >= best) continue;
      const int j = fb[jj];
      const V3 bs[3] = {vtx(B, j, 0), vtx(B, j, 1), vtx(B, j, 2)};
      for (int k = 0; k < 3; ++k) {
        best = std::min(best, point_triangle(as[k], bs[0], bs[1], bs[2]));
        best = std::min(best, point_triangle(bs[k], as[0], as[1], as[2]));
        for (int l = 0; l < 3; ++l) best = std::min(best, segment_segment(as[k], as[(k + 1) % 3], bs[l], bs[(l + 1) % 3]));
      }
    }
  }
  return best;
}

/// Do two triangles intersect (share a point)? Separating-axis test over the two normals, the nine edge
/// cross products and the six in-plane edge normals (which separate coplanar triangles); intervals that
/// merely touch (within `eps`) count as separated.
inline bool triangles_intersect(const V3 (&a)[3], const V3 (&b)[3], double eps = 1e-12) {
  const V3 ea[3] = {a[1] - a[0], a[2] - a[1], a[0] - a[2]}, eb[3] = {b[1] - b[0], b[2] - b[1], b[0] - b[2]};
  const V3 na = ea[0].cross(ea[1]), nb = eb[0].cross(eb[1]);
  std::vector<V3> axes = {na, nb};
  for (const V3& u : ea)
    for (const V3& v : eb) axes.push_back(u.cross(v));
  for (const V3& u : ea) axes.push_back(na.cross(u));
  for (const V3& v : eb) axes.push_back(nb.cross(v));
  for (const V3& ax : axes) {
    const double n = ax.norm();
    if (n < 1e-14) continue;
    const V3 u = ax / n;
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (int k = 0; k < 3; ++k) {
      amin = std::min(amin, u.dot(a[k])), amax = std::max(amax, u.dot(a[k]));
      bmin = std::min(bmin, u.dot(b[k])), bmax = std::max(bmax, u.dot(b[k]));
    }
    if (amax <= bmin + eps || bmax <= amin + eps) return false;
  }
  return true;
}

/// Pairs of faces of `m` that share no vertex and intersect (brute force over a uniform grid of face
/// boxes, cell `cell_mm`); at most `limit` pairs are returned.
inline std::vector<std::pair<int, int>> self_intersections(const TriMesh<double>& m, double cell_mm, std::size_t limit = 20) {
  std::map<std::array<long, 3>, std::vector<int>> grid;
  std::vector<Eigen::AlignedBox3d> box(std::size_t(m.F.rows()));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) box[std::size_t(f)].extend(vtx(m, int(f), k));
    const Eigen::Vector3d lo = box[std::size_t(f)].min() / cell_mm, hi = box[std::size_t(f)].max() / cell_mm;
    for (long x = long(std::floor(lo.x())); x <= long(std::floor(hi.x())); ++x)
      for (long y = long(std::floor(lo.y())); y <= long(std::floor(hi.y())); ++y)
        for (long z = long(std::floor(lo.z())); z <= long(std::floor(hi.z())); ++z) grid[{x, y, z}].push_back(int(f));
  }
  std::set<std::pair<int, int>> seen;
  std::vector<std::pair<int, int>> out;
  for (const auto& [cell, fs] : grid)
    for (std::size_t i = 0; i < fs.size(); ++i)
      for (std::size_t j = i + 1; j < fs.size(); ++j) {
        const int f = std::min(fs[i], fs[j]), g = std::max(fs[i], fs[j]);
        bool shared = false;
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) shared = shared || m.F(f, k) == m.F(g, l);
        if (shared || !box[std::size_t(f)].intersects(box[std::size_t(g)]) || !seen.insert({f, g}).second) continue;
        const V3 a[3] = {vtx(m, f, 0), vtx(m, f, 1), vtx(m, f, 2)}, b[3] = {vtx(m, g, 0), vtx(m, g, 1), vtx(m, g, 2)};
        if (triangles_intersect(a, b)) {
          out.emplace_back(f, g);
          if (out.size() >= limit) return out;
        }
      }
  return out;
}

/// Distance from a point to a segment-swept capsule axis (for the cheek test).
inline double point_to_segment(const V3& p, const V3& a, const V3& b) { return point_segment(p, a, b); }

/// A random rigid transform: rotation from a random unit quaternion, translation in a ±50 mm box.
inline Isometry3<double> random_placement(std::mt19937_64& g) {
  auto u = [&] { return double(g() >> 11) * 0x1.0p-53; };
  Eigen::Quaterniond q(u() - 0.5, u() - 0.5, u() - 0.5, u() - 0.5);
  q.normalize();
  Isometry3<double> X = Isometry3<double>::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = V3(100 * u() - 50, 100 * u() - 50, 100 * u() - 50);
  return X;
}

}  // namespace phantom_test
