#pragma once
/// \file
/// The obstacle mesh for explicit collision checks: the intraoral scan with the target tooth removed
/// (the bur is meant to touch it). Three ways to say which faces are the target, combinable:
/// - `target_faces`: face ids of the scan (PhantomCase::scan_target_faces, or a segmentation);
/// - `target_mesh`: the unprepared tooth as its own mesh: scan faces whose three vertices all lie within
///   `target_mesh_tol_mm` of it are removed;
/// - the finishing-line footprint: scan faces whose centroid, seen along the tooth frame's z, lies inside
///   the finishing line grown by `footprint_margin_mm`, and no lower than `footprint_below_mm` under the
///   finishing line's lowest point, are removed (the crown above the margin).
/// All in the scan frame S, mm. This header needs no FCL.

#include <algorithm>
#include <array>
#include <string>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::safety {

struct TargetExclusion {
  std::vector<int> target_faces;                 ///< scan face ids to drop
  const TriMesh<double>* target_mesh = nullptr;  ///< unprepared tooth (scan frame); may be null
  double target_mesh_tol_mm = 0.05;
  MatX3<double> finishing_line_S;                ///< ordered closed polyline; empty = no footprint crop
  Isometry3<double> X_ST = Isometry3<double>::Identity();   ///< tooth frame (footprint seen along its z)
  double footprint_margin_mm = 0.0;
  double footprint_below_mm = 0.5;
};

struct ObstacleMesh {
  TriMesh<double> mesh;             ///< the kept faces (vertices compacted)
  std::vector<int> scan_face;       ///< scan face id of each kept face
  std::size_t num_removed = 0;
};

namespace detail {

/// Distance from 2-D point p to a closed polygon's boundary, and whether p is inside (crossing rule).
inline bool inside_polygon(const std::vector<Vec2<double>>& poly, const Vec2<double>& p, double& boundary_dist) {
  bool inside = false;
  boundary_dist = std::numeric_limits<double>::infinity();
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2<double>& a = poly[j];
    const Vec2<double>& b = poly[i];
    if ((b.y() > p.y()) != (a.y() > p.y()) && p.x() < (a.x() - b.x()) * (p.y() - b.y()) / (a.y() - b.y()) + b.x())
      inside = !inside;
    const Vec2<double> ab = b - a;
    const double L2 = ab.squaredNorm();
    const double t = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
    boundary_dist = std::min(boundary_dist, (a + t * ab - p).norm());
  }
  return inside;
}

}  // namespace detail

/// Removes the target tooth from the scan by the rules above. Throws InputError if a target face id is
/// out of range or the finishing line has fewer than 3 points.
template <TriangleMesh M>
ObstacleMesh obstacle_mesh(const M& scan, const TargetExclusion& ex = {}) {
  const std::size_t nf = num_faces(scan), nv = num_vertices(scan);
  std::vector<char> drop(nf, 0);
  for (int f : ex.target_faces) {
    if (f < 0 || static_cast<std::size_t>(f) >= nf)
      throw InputError("obstacle_mesh: target face " + std::to_string(f) + " out of range (scan has " +
                       std::to_string(nf) + " faces)");
    drop[static_cast<std::size_t>(f)] = 1;
  }
  if (ex.target_mesh && ex.target_mesh->F.rows() > 0) {
    const AabbTree<double> tree(*ex.target_mesh);
    std::vector<char> near(nv, 0);
    const double tol2 = ex.target_mesh_tol_mm * ex.target_mesh_tol_mm;
    for (std::size_t i = 0; i < nv; ++i)
      near[i] = tree.closest_point(Vec3<double>(vertex(scan, i).template cast<double>()), tol2).face >= 0;
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = face(scan, f);
      if (near[static_cast<std::size_t>(t[0])] && near[static_cast<std::size_t>(t[1])] && near[static_cast<std::size_t>(t[2])])
        drop[f] = 1;
    }
  }
  if (ex.finishing_line_S.rows() > 0) {
    if (ex.finishing_line_S.rows() < 3) throw InputError("obstacle_mesh: the finishing line needs at least 3 points");
    const Isometry3<double> X_TS = ex.X_ST.inverse(Eigen::Isometry);
    std::vector<Vec2<double>> poly;
    double zmin = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < ex.finishing_line_S.rows(); ++i) {
      const Vec3<double> p = X_TS * Vec3<double>(ex.finishing_line_S.row(i).transpose());
      poly.emplace_back(p.x(), p.y());
      zmin = std::min(zmin, p.z());
    }
    for (std::size_t f = 0; f < nf; ++f) {
      if (drop[f]) continue;
      const auto t = face(scan, f);
      Vec3<double> c = Vec3<double>::Zero();
      for (int k = 0; k < 3; ++k) c += vertex(scan, static_cast<std::size_t>(t[static_cast<std::size_t>(k)])).template cast<double>();
      const Vec3<double> cT = X_TS * (c / 3.0);
      if (cT.z() < zmin - ex.footprint_below_mm) continue;
      double bd = 0;
      const bool in = detail::inside_polygon(poly, Vec2<double>(cT.x(), cT.y()), bd);
      if (in || bd <= ex.footprint_margin_mm) drop[f] = 1;
    }
  }
  ObstacleMesh out;
  std::vector<int> remap(nv, -1);
  std::vector<std::array<int, 3>> faces;
  int next = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    if (drop[f]) { ++out.num_removed; continue; }
    auto t = face(scan, f);
    for (auto& v : t) {
      int& r = remap[static_cast<std::size_t>(v)];
      if (r < 0) r = next++;
      v = r;
    }
    faces.push_back(t);
    out.scan_face.push_back(static_cast<int>(f));
  }
  out.mesh.V.resize(next, 3);
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] >= 0) out.mesh.V.row(remap[i]) = vertex(scan, i).template cast<double>().transpose();
  out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    out.mesh.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];
  return out;
}

}  // namespace toothprep::safety
