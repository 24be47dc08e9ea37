#pragma once
/// \file
/// The obstacle mesh for explicit collision checks: what no part of the bur or handpiece may touch.
/// The collision model of a preparation (docs/safety.md): the target tooth's stock above the design may
/// be cut by the flute only; everything else in the scan (neighbours, gingiva, cheek, the target tooth
/// below its finishing line) may not be touched by anything. The design itself is checked separately
/// (safety/plan_safety.hpp). So the obstacles are the intraoral scan with the target tooth's crown
/// removed, plus any meshes appended with `append_obstacle` (e.g. the neighbouring crowns given on
/// their own). Three ways to say which scan faces are the target, combinable:
/// - `target_faces`: face ids of the scan (PhantomCase::scan_target_faces, or a segmentation);
/// - `target_mesh`: the unprepared tooth as its own mesh: scan faces whose three vertices all lie within
///   `target_mesh_tol_mm` of it are removed;
/// - the finishing-line footprint (`crop_footprint` with a finishing line): scan faces whose centroid,
///   seen along the tooth frame's z, lies inside the finishing line grown by `footprint_margin_mm`, and
///   no lower than `footprint_below_mm` under the finishing line's lowest point, are removed (the crown
///   above the margin). This rule cannot tell a neighbour's contact bulge that overhangs the footprint
///   from the target: such faces are removed too (append the neighbours to keep them).
/// Then, with a finishing line and `keep_below_finishing_line_mm` ≥ 0, removed target faces whose three
/// vertices all lie more than that below the finishing line (below the height of the finishing line's
/// point nearest to the vertex, seen along z) are kept: the tooth under the margin must stay.
/// All in the scan frame S, mm. This header needs no FCL.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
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
  MatX3<double> finishing_line_S;                ///< ordered closed polyline; empty = no footprint rules
  Isometry3<double> X_ST = Isometry3<double>::Identity();   ///< tooth frame (footprint seen along its z)
  bool crop_footprint = true;                    ///< with a finishing line: apply the footprint crop
  double footprint_margin_mm = 0.0;
  double footprint_below_mm = 0.5;
  /// With a finishing line: removed faces wholly this far below it are kept (the tooth under the
  /// margin); < 0 = off.
  double keep_below_finishing_line_mm = -1.0;
};

/// Where an obstacle face comes from, for messages ("the flute comes within … of the neighbours").
enum class ObstacleSource : std::uint8_t {
  scan = 0,              ///< the scan outside the target tooth: neighbours, gingiva, cheek
  target_below_margin,   ///< the target tooth below its finishing line (kept by keep_below_finishing_line_mm)
  neighbours,            ///< neighbouring crowns appended on their own
  other,                 ///< any other appended mesh
};

inline std::string_view to_string(ObstacleSource s) {
  switch (s) {
    case ObstacleSource::scan: return "the scan outside the target tooth";
    case ObstacleSource::target_below_margin: return "the target tooth below its finishing line";
    case ObstacleSource::neighbours: return "the neighbouring teeth";
    case ObstacleSource::other: return "an obstacle";
  }
  return "an obstacle";
}

struct ObstacleMesh {
  TriMesh<double> mesh;                 ///< the kept faces (vertices compacted)
  std::vector<int> scan_face;           ///< scan face id of each kept face; -1 for appended faces
  std::vector<ObstacleSource> source;   ///< per kept face
  std::size_t num_removed = 0;          ///< scan faces removed as the target tooth
  std::size_t num_kept_below_margin = 0;   ///< target faces kept because they lie below the finishing line

  /// Source of obstacle face f (an index into `mesh`), `other` if out of range.
  ObstacleSource source_of(int f) const {
    return f >= 0 && static_cast<std::size_t>(f) < source.size() ? source[static_cast<std::size_t>(f)] : ObstacleSource::other;
  }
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

/// Height (tooth frame z) of the point of the closed polyline P_T nearest to (x, y), seen along z.
inline double nearest_height_xy(const std::vector<Vec3<double>>& P_T, const Vec2<double>& q) {
  double best = std::numeric_limits<double>::infinity(), z = 0;
  const std::size_t n = P_T.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2<double> a = P_T[j].head<2>(), b = P_T[i].head<2>();
    const Vec2<double> ab = b - a;
    const double L2 = ab.squaredNorm();
    const double t = L2 > 0 ? std::clamp((q - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - q).squaredNorm();
    if (d < best) {
      best = d;
      z = (1 - t) * P_T[j].z() + t * P_T[i].z();
    }
  }
  return z;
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
  if (ex.finishing_line_S.rows() > 0 && ex.finishing_line_S.rows() < 3)
    throw InputError("obstacle_mesh: the finishing line needs at least 3 points");
  if (ex.finishing_line_S.rows() > 0 && ex.crop_footprint) {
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
  std::vector<char> below(nf, 0);
  if (ex.finishing_line_S.rows() > 0 && ex.keep_below_finishing_line_mm >= 0) {
    const Isometry3<double> X_TS = ex.X_ST.inverse(Eigen::Isometry);
    std::vector<Vec3<double>> fl_T;
    for (Eigen::Index i = 0; i < ex.finishing_line_S.rows(); ++i) fl_T.push_back(X_TS * Vec3<double>(ex.finishing_line_S.row(i).transpose()));
    std::vector<signed char> low(nv, -1);   // per vertex: -1 not computed, 0/1
    auto vertex_low = [&](std::size_t v) {
      if (low[v] < 0) {
        const Vec3<double> p = X_TS * Vec3<double>(vertex(scan, v).template cast<double>());
        low[v] = p.z() < detail::nearest_height_xy(fl_T, p.head<2>()) - ex.keep_below_finishing_line_mm ? 1 : 0;
      }
      return low[v] == 1;
    };
    for (std::size_t f = 0; f < nf; ++f) {
      if (!drop[f]) continue;
      const auto t = face(scan, f);
      if (vertex_low(static_cast<std::size_t>(t[0])) && vertex_low(static_cast<std::size_t>(t[1])) && vertex_low(static_cast<std::size_t>(t[2]))) {
        drop[f] = 0;
        below[f] = 1;
        ++out.num_kept_below_margin;
      }
    }
  }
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
    out.source.push_back(below[f] ? ObstacleSource::target_below_margin : ObstacleSource::scan);
  }
  out.mesh.V.resize(next, 3);
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] >= 0) out.mesh.V.row(remap[i]) = vertex(scan, i).template cast<double>().transpose();
  out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    out.mesh.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];
  return out;
}

/// Appends every face of `mesh` (scan frame) to the obstacles, tagged with `source` (e.g. the
/// neighbouring crowns given on their own, so a footprint crop cannot lose their overhanging bulges).
template <TriangleMesh M>
void append_obstacle(ObstacleMesh& ob, const M& mesh, ObstacleSource source = ObstacleSource::other) {
  const auto nv = static_cast<Eigen::Index>(num_vertices(mesh)), nf = static_cast<Eigen::Index>(num_faces(mesh));
  if (nf == 0) return;
  const Eigen::Index v0 = ob.mesh.V.rows(), f0 = ob.mesh.F.rows();
  ob.mesh.V.conservativeResize(v0 + nv, 3);
  ob.mesh.F.conservativeResize(f0 + nf, 3);
  for (Eigen::Index i = 0; i < nv; ++i) ob.mesh.V.row(v0 + i) = vertex(mesh, static_cast<std::size_t>(i)).template cast<double>().transpose();
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto t = face(mesh, static_cast<std::size_t>(f));
    for (int k = 0; k < 3; ++k) {
      const auto v = t[static_cast<std::size_t>(k)];
      if (v < 0 || v >= nv) throw InputError("append_obstacle: face " + std::to_string(f) + " has a vertex index out of range");
      ob.mesh.F(f0 + f, k) = static_cast<int>(v0 + v);
    }
    ob.scan_face.push_back(-1);
    ob.source.push_back(source);
  }
}

/// What a preparation's collision model is made of, scan frame (the CLI's --scan, --original,
/// --neighbours; the Python module's keywords).
struct ObstacleScene {
  const TriMesh<double>* scan = nullptr;         ///< intraoral scan (may contain the target tooth)
  const TriMesh<double>* target = nullptr;       ///< the unprepared target tooth as its own mesh
  const TriMesh<double>* neighbours = nullptr;   ///< the neighbouring crowns as their own mesh
  std::vector<int> target_faces;                 ///< scan faces known to be the target tooth
  MatX3<double> finishing_line_S;                ///< the design's finishing line (closed, ordered)
  Isometry3<double> X_ST = Isometry3<double>::Identity();   ///< tooth frame (z = tool axis)
  double margin_band_mm = 0.1;                   ///< the target tooth more than this below the finishing line is kept
  double footprint_margin_mm = 0.2;              ///< footprint crop, used only when nothing else identifies the target
};

struct SceneObstacles {
  bool any = false;           ///< false: neither a scan nor neighbours were given (nothing to check against)
  ObstacleMesh obstacles;
  std::string target_rule;    ///< how the target tooth was told apart in the scan, in words
};

/// The obstacles of a preparation: the scan without the target tooth's crown — identified by the given
/// faces, else by the faces lying on `target`, else (or when no scan face lies on `target`) by the
/// finishing-line footprint — keeping the target tooth below its finishing line, plus the neighbouring
/// crowns appended whole (so a footprint crop cannot lose their overhanging bulges).
inline SceneObstacles scene_obstacles(const ObstacleScene& sc) {
  SceneObstacles out;
  if (sc.scan) {
    TargetExclusion ex;
    ex.target_faces = sc.target_faces;
    ex.target_mesh = sc.target;
    ex.finishing_line_S = sc.finishing_line_S;
    ex.X_ST = sc.X_ST;
    ex.footprint_margin_mm = sc.footprint_margin_mm;
    ex.keep_below_finishing_line_mm = sc.finishing_line_S.rows() > 0 ? sc.margin_band_mm : -1.0;
    ex.crop_footprint = sc.target_faces.empty() && !sc.target;
    out.target_rule = !sc.target_faces.empty() ? "the given target faces"
                      : sc.target               ? "the scan faces lying on the unprepared tooth"
                                                : "the finishing-line footprint";
    if (ex.crop_footprint && sc.finishing_line_S.rows() == 0) out.target_rule = "nothing (no finishing line): the whole scan is an obstacle";
    out.obstacles = obstacle_mesh(*sc.scan, ex);
    if (out.obstacles.num_removed == 0 && !ex.crop_footprint && sc.finishing_line_S.rows() > 0) {
      ex.crop_footprint = true;   // no scan face lies on the given tooth: its copy in the scan differs
      out.obstacles = obstacle_mesh(*sc.scan, ex);
      out.target_rule = "the finishing-line footprint (no scan face lies on the unprepared tooth)";
    }
    out.any = true;
  }
  if (sc.neighbours && sc.neighbours->F.rows() > 0) {
    append_obstacle(out.obstacles, *sc.neighbours, ObstacleSource::neighbours);
    out.any = true;
  }
  if (!sc.scan) out.target_rule = "none (no scan)";
  return out;
}

}  // namespace toothprep::safety
