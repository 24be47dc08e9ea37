#pragma once
/// \file
/// Cross-sections of a closed triangle mesh by planes across an axis: the area and the number of
/// separate loops of each section (a whole tooth's section is one loop through the crown and the root
/// trunk, two or three below the furcation).

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep::design::detail {

/// One section at height `h` along the axis.
struct CrossSection {
  double h = 0;
  double area_mm2 = 0;                ///< total enclosed area (outward normals: outer loops count +)
  std::vector<double> loop_areas_mm2; ///< per loop, largest first
  /// Loops of at least `min_area_mm2` (debris and slivers ignored).
  int loops(double min_area_mm2) const {
    return static_cast<int>(std::count_if(loop_areas_mm2.begin(), loop_areas_mm2.end(), [&](double a) { return a >= min_area_mm2; }));
  }
};

/// Sections of `mesh` (closed, outward normals) across the unit axis `z` through `origin` at the
/// heights `hs` (measured from `origin` along `z`). A vertex exactly on a plane counts as above it.
/// Each face crossing the plane contributes one oriented segment (its right-hand side outward);
/// loops are the connected sets of crossed edges. O(#F · #hs).
template <TriangleMesh M>
std::vector<CrossSection> cross_sections(const M& mesh, const Eigen::Vector3d& z, const Eigen::Vector3d& origin, const std::vector<double>& hs) {
  const std::size_t nv = num_vertices(mesh), nf = num_faces(mesh);
  const Eigen::Vector3d ref = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = (ref - ref.dot(z) * z).normalized(), y = z.cross(x);
  std::vector<Eigen::Vector3d> p(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const Eigen::Vector3d d = vertex(mesh, i).template cast<double>() - origin;
    p[i] = Eigen::Vector3d(d.dot(x), d.dot(y), d.dot(z));
  }
  std::vector<CrossSection> out;
  out.reserve(hs.size());
  std::map<std::pair<int, int>, int> edge_id;
  std::vector<int> parent;
  std::vector<double> seg_area;  // shoelace term of each face's segment, attached to its first edge
  std::vector<int> seg_edge;
  const auto find = [&](int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  };
  for (const double h : hs) {
    CrossSection cs;
    cs.h = h;
    edge_id.clear();
    parent.clear();
    seg_area.clear();
    seg_edge.clear();
    const auto id_of = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto [it, fresh] = edge_id.try_emplace({key.first, key.second}, int(parent.size()));
      if (fresh) parent.push_back(it->second);
      return it->second;
    };
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = face(mesh, f);
      const int v[3] = {t[0], t[1], t[2]};
      const bool up[3] = {p[std::size_t(v[0])].z() >= h, p[std::size_t(v[1])].z() >= h, p[std::size_t(v[2])].z() >= h};
      if (up[0] == up[1] && up[1] == up[2]) continue;
      Eigen::Vector2d q[2];
      int e[2], k = 0;
      for (int s = 0; s < 3 && k < 2; ++s) {
        const int a = v[s], b = v[(s + 1) % 3];
        if (up[s] == up[(s + 1) % 3]) continue;
        const Eigen::Vector3d &pa = p[std::size_t(a)], &pb = p[std::size_t(b)];
        const double u = (h - pa.z()) / (pb.z() - pa.z());
        q[k] = (pa + u * (pb - pa)).head<2>();
        e[k] = id_of(a, b);
        ++k;
      }
      if (k < 2) continue;
      // Orientation: the face normal's in-plane part points to the segment's right.
      const Eigen::Vector3d &a = p[std::size_t(v[0])], &b = p[std::size_t(v[1])], &c = p[std::size_t(v[2])];
      const Eigen::Vector3d n = (b - a).cross(c - a);
      Eigen::Vector2d s0 = q[0], s1 = q[1];
      const Eigen::Vector2d tdir = s1 - s0;
      if (tdir.y() * n.x() - tdir.x() * n.y() < 0) std::swap(s0, s1);
      seg_area.push_back(0.5 * (s0.x() * s1.y() - s1.x() * s0.y()));
      seg_edge.push_back(e[0]);
      const int ra = find(e[0]), rb = find(e[1]);
      if (ra != rb) parent[std::size_t(ra)] = rb;
    }
    std::map<int, double> loop;
    for (std::size_t i = 0; i < seg_area.size(); ++i) loop[find(seg_edge[i])] += seg_area[i];
    for (const auto& [root, a] : loop) {
      cs.loop_areas_mm2.push_back(a);
      cs.area_mm2 += a;
    }
    std::sort(cs.loop_areas_mm2.begin(), cs.loop_areas_mm2.end(), std::greater<>());
    out.push_back(std::move(cs));
  }
  return out;
}

}  // namespace toothprep::design::detail
