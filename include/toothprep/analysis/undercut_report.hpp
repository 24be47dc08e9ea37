#pragma once
/// \file
/// Undercuts of a designed preparation along an insertion (tool) axis: the faces the bur, held
/// parallel to the axis, cannot reach without cutting into the design — faces whose outward normal
/// points away from the axis, z·n < 0 (paper §IV-A, eq. 1). Reported with their area, position and
/// connected patches, so a technician can correct the design.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <numeric>
#include <utility>
#include <vector>

#include "toothprep/analysis/detail/normals.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

template <class S>
struct UndercutOptions {
  /// A face is an undercut when the angle between the axis and its normal exceeds 90° by more than
  /// this (i.e. z·n < −sin(tolerance)). Faces within the tolerance count as parallel to the axis
  /// (vertical walls), not as undercuts. Radians, ≥ 0. The default only absorbs rounding on exactly
  /// vertical walls, so the report is eq. (1)'s z·n < 0; raise it (e.g. 0.5° = 0.0087 rad) to ignore
  /// near-vertical facets of a noisy scan-derived design.
  S tolerance_rad = S(1e-6);
};

/// One connected patch of undercut faces (connected through shared edges).
template <class S>
struct UndercutCluster {
  std::vector<int> faces;          ///< face ids, ascending
  S area_mm2 = S(0);
  Vec3<S> centroid;                ///< area-weighted centroid of the faces, mesh frame, mm
  Eigen::AlignedBox<S, 3> bounds;  ///< axis-aligned bounding box in the mesh frame
  S max_depth_rad = S(0);          ///< largest angle by which a face's normal passes 90° from the axis
};

/// All undercut faces along `axis`. Empty (`faces.empty()`, area 0) when the design has none.
template <class S>
struct UndercutReport {
  Vec3<S> axis;                    ///< unit, the axis the report refers to
  S tolerance_rad = S(0);
  std::vector<int> faces;          ///< face ids, ascending
  S area_mm2 = S(0);
  Vec3<S> centroid = Vec3<S>::Zero();  ///< area-weighted, mesh frame; zero when there are none
  Eigen::AlignedBox<S, 3> bounds;  ///< empty box when there are none
  S max_depth_rad = S(0);
  std::vector<UndercutCluster<S>> clusters;  ///< largest area first (ties: smallest first face id)
  std::vector<int> skipped_faces;  ///< faces with no usable normal (degenerate, NaN): not judged
  bool empty() const { return faces.empty(); }
};

namespace analysis::detail {

/// Area-weighted centroid and bounds of a set of faces.
template <TriangleMesh M, class S>
void face_set_stats(const M& m, const FaceGeometry<S>& g, const std::vector<int>& faces, S& area, Vec3<S>& centroid,
                    Eigen::AlignedBox<S, 3>& box) {
  double a_sum = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  box.setEmpty();
  for (int f : faces) {
    const auto t = face(m, static_cast<std::size_t>(f));
    Eigen::Vector3d fc = Eigen::Vector3d::Zero();
    for (int v : t) {
      const Vec3<S> p = vertex(m, static_cast<std::size_t>(v)).template cast<S>();
      box.extend(p);
      fc += p.template cast<double>();
    }
    const double a = static_cast<double>(g.A(f));
    a_sum += a;
    c += a * fc / 3.0;
  }
  area = static_cast<S>(a_sum);
  centroid = a_sum > 0 ? Vec3<S>((c / a_sum).cast<S>()) : Vec3<S>::Zero();
}

}  // namespace analysis::detail

/// Undercut faces of `mesh` along `axis`.
///
/// \param mesh  the prepared tooth (any frame, mm), outward-oriented faces
/// \param g     `face_geometry(mesh)` (or normals from elsewhere; non-unit normals are renormalised)
/// \param axis  insertion/tool axis in the mesh frame, pointing out of the tooth (occlusally)
/// \throws InputError when the axis is zero or not finite, or the tolerance is negative.
/// Degenerate faces (zero area, NaN coordinates or normals) are never undercuts; they are listed in
/// `skipped_faces`. Clusters connect faces sharing an edge (same two vertex ids).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
UndercutReport<S> undercut_report(const M& mesh, const FaceGeometry<S>& g, const Vec3<S>& axis,
                                  const UndercutOptions<S>& opt = {}) {
  const Eigen::Vector3d z0 = axis.template cast<double>();
  if (!(z0.norm() > 0) || !std::isfinite(z0.norm())) throw InputError("undercut_report: the axis must be a finite, non-zero vector");
  if (!(opt.tolerance_rad >= S(0))) throw InputError("undercut_report: tolerance_rad must be >= 0");
  const Eigen::Vector3d z = z0.normalized();
  const double limit = -std::sin(static_cast<double>(opt.tolerance_rad));
  UndercutReport<S> r;
  r.axis = z.cast<S>();
  r.tolerance_rad = opt.tolerance_rad;
  r.bounds.setEmpty();
  const auto nf = static_cast<Eigen::Index>(num_faces(mesh));
  std::vector<double> depth;
  for (Eigen::Index f = 0; f < nf; ++f) {
    Eigen::Vector3d n;
    if (!analysis::detail::usable_normal(g, f, n)) {
      r.skipped_faces.push_back(static_cast<int>(f));
      continue;
    }
    const double d = z.dot(n);
    if (d < limit) {
      r.faces.push_back(static_cast<int>(f));
      depth.push_back(std::asin(std::clamp(-d, -1.0, 1.0)));
    }
  }
  if (r.faces.empty()) return r;
  analysis::detail::face_set_stats(mesh, g, r.faces, r.area_mm2, r.centroid, r.bounds);
  r.max_depth_rad = static_cast<S>(*std::max_element(depth.begin(), depth.end()));

  // Clusters: union-find over undercut faces sharing an edge.
  const std::size_t nu = r.faces.size();
  std::vector<std::pair<std::array<int, 2>, int>> edges;  // (sorted vertex pair, local index)
  edges.reserve(3 * nu);
  for (std::size_t i = 0; i < nu; ++i) {
    const auto t = face(mesh, static_cast<std::size_t>(r.faces[i]));
    for (int s = 0; s < 3; ++s) {
      const int a = t[static_cast<std::size_t>(s)], b = t[static_cast<std::size_t>((s + 1) % 3)];
      edges.push_back({{std::min(a, b), std::max(a, b)}, static_cast<int>(i)});
    }
  }
  std::sort(edges.begin(), edges.end());
  std::vector<int> parent(nu);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (edges[i].first == edges[i - 1].first) {
      const int a = find(edges[i].second), b = find(edges[i - 1].second);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  std::vector<int> label(nu, -1);
  for (std::size_t i = 0; i < nu; ++i) {
    const int root = find(static_cast<int>(i));
    if (label[static_cast<std::size_t>(root)] < 0) {
      label[static_cast<std::size_t>(root)] = static_cast<int>(r.clusters.size());
      r.clusters.emplace_back();
    }
    auto& c = r.clusters[static_cast<std::size_t>(label[static_cast<std::size_t>(root)])];
    c.faces.push_back(r.faces[i]);
    c.max_depth_rad = std::max(c.max_depth_rad, static_cast<S>(depth[i]));
  }
  for (auto& c : r.clusters) analysis::detail::face_set_stats(mesh, g, c.faces, c.area_mm2, c.centroid, c.bounds);
  std::stable_sort(r.clusters.begin(), r.clusters.end(),
                   [](const UndercutCluster<S>& a, const UndercutCluster<S>& b) { return a.area_mm2 > b.area_mm2; });
  return r;
}

}  // namespace toothprep
