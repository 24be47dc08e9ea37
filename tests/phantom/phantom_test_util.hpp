#pragma once
// Independent geometric oracles for the phantom tests (brute force, written separately from the generator).

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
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

/// Exact distance between two non-intersecting meshes restricted to faces within `slab` of the region
/// between them along x (brute force over the remaining pairs).
inline double mesh_gap(const TriMesh<double>& A, const TriMesh<double>& B, double slab = 1.5) {
  Eigen::AlignedBox3d ba, bb;
  for (Eigen::Index i = 0; i < A.V.rows(); ++i) ba.extend(V3(A.V.row(i).transpose()));
  for (Eigen::Index i = 0; i < B.V.rows(); ++i) bb.extend(V3(B.V.row(i).transpose()));
  Eigen::AlignedBox3d ea = bb, eb = ba;
  ea.min().array() -= slab; ea.max().array() += slab;
  eb.min().array() -= slab; eb.max().array() += slab;
  auto pick = [](const TriMesh<double>& m, const Eigen::AlignedBox3d& box) {
    std::vector<int> fs;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      Eigen::AlignedBox3d fb;
      for (int k = 0; k < 3; ++k) fb.extend(vtx(m, int(f), k));
      if (fb.intersects(box)) fs.push_back(int(f));
    }
    return fs;
  };
  const auto fa = pick(A, ea), fb = pick(B, eb);
  double best = std::numeric_limits<double>::infinity();
  for (int i : fa) {
    const V3 a0 = vtx(A, i, 0), a1 = vtx(A, i, 1), a2 = vtx(A, i, 2);
    Eigen::AlignedBox3d boxa;
    boxa.extend(a0); boxa.extend(a1); boxa.extend(a2);
    for (int j : fb) {
      const V3 b0 = vtx(B, j, 0), b1 = vtx(B, j, 1), b2 = vtx(B, j, 2);
      Eigen::AlignedBox3d boxb;
      boxb.extend(b0); boxb.extend(b1); boxb.extend(b2);
      if (boxa.exteriorDistance(boxb) >= best) continue;
      const V3 as[3] = {a0, a1, a2}, bs[3] = {b0, b1, b2};
      for (int k = 0; k < 3; ++k) {
        best = std::min(best, point_triangle(as[k], b0, b1, b2));
        best = std::min(best, point_triangle(bs[k], a0, a1, a2));
        for (int l = 0; l < 3; ++l) best = std::min(best, segment_segment(as[k], as[(k + 1) % 3], bs[l], bs[(l + 1) % 3]));
      }
    }
  }
  return best;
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
