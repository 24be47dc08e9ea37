#pragma once
/// \file
/// The finishing line (margin) of a designed full-crown preparation: the boundary loop of the
/// prepared-tooth mesh (paper §IV-A, "Finishing line extraction").
///
/// Every boundary loop of the mesh is found from the topology (edges used by one face). The
/// finishing line is the loop enclosing the largest area in the plane normal to the tool axis;
/// every other loop is a hole in the design (a defect the technician should close) and is
/// reported with its position and size. The chosen loop is ordered counter-clockwise seen from
/// +axis (i.e. its vector area points along +axis), and optionally resampled by arc length.
///
/// Two entry points, because the tool axis is computed from the same mesh and may not be known yet:
/// - `finishing_line(mesh, topo, axis, opts)`: areas and orientation with respect to `axis`.
/// - `finishing_line(mesh, topo, opts)`: each loop is measured in its own best-fit plane (Newell's
///   normal, the area it encloses there); the largest is the finishing line, ordered
///   counter-clockwise about its plane normal, the normal's sign chosen so that the mesh lies on
///   its positive side (the prepared tooth stands above its margin). `FinishingLine::axis` then
///   holds that normal and `axis_given` is false. Call the first form again once the tool axis is
///   known; the loop and its vertex ids are the same, only the order and areas may change.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "toothprep/analysis/detail/polyline.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"

namespace toothprep {

template <class S>
struct FinishingLineOptions {
  /// Arc-length resampling of the finishing line into `FinishingLine::resampled`, in mm between
  /// points (the spacing is adjusted so the loop closes evenly). 0 = no resampling.
  S spacing_mm = S(0);
};

/// A boundary loop other than the finishing line: a hole in the designed surface.
template <class S>
struct BoundaryHole {
  std::vector<int> vertex_ids;  ///< ordered mesh vertex ids (first not repeated)
  MatX3<S> points;              ///< #P×3 positions of those vertices, mm, mesh frame
  Vec3<S> centroid;             ///< centroid of the loop as a curve, mm, mesh frame
  S area_mm2 = S(0);            ///< area enclosed in the loop's own best-fit plane
  S projected_area_mm2 = S(0);  ///< |area| enclosed in the plane normal to the axis
  S perimeter_mm = S(0);
};

/// The finishing line and the design's other boundary loops, all in the mesh's frame (mm).
template <class S>
struct FinishingLine {
  MatX3<S> points;              ///< #P×3 loop vertices, counter-clockwise seen from +axis
  std::vector<int> vertex_ids;  ///< mesh vertex id of each row of `points`
  MatX3<S> resampled;           ///< arc-length resampled loop (same start and order); empty if spacing_mm = 0
  Vec3<S> axis;                 ///< unit; the direction the order and `area_mm2` refer to
  bool axis_given = true;       ///< false: `axis` is the loop's own plane normal (no axis was passed)
  S area_mm2 = S(0);            ///< area enclosed in the plane normal to `axis` (> 0)
  S perimeter_mm = S(0);
  Vec3<S> centroid;             ///< centroid of the loop as a curve (each segment weighted by length)
  Vec3<S> vertex_mean;          ///< plain mean of the loop's vertices
  std::vector<BoundaryHole<S>> holes;  ///< the other loops, largest projected area first
  int open_boundary_edges = 0;  ///< boundary edges that do not close into a loop (non-manifold rim)
};

namespace analysis::detail {

template <class S, TriangleMesh M>
MatX3<S> loop_points(const M& m, const std::vector<int>& ids) {
  MatX3<S> P(static_cast<Eigen::Index>(ids.size()), 3);
  for (std::size_t i = 0; i < ids.size(); ++i)
    P.row(static_cast<Eigen::Index>(i)) = vertex(m, static_cast<std::size_t>(ids[i])).template cast<S>().transpose();
  return P;
}

template <TriangleMesh M>
void check_has_finishing_line(const M& m, const Topology& topo) {
  if (num_faces(m) == 0) throw InputError("the prepared tooth mesh has no faces");
  if (topo.boundary_loops.empty()) {
    if (topo.closed())
      throw InputError(
          "the prepared tooth is a closed surface; a full-crown preparation must be open, with the "
          "finishing line as its boundary");
    throw InputError("the prepared tooth's boundary (" + std::to_string(topo.open_boundary_edges.size()) +
                     " edges) does not close into a loop: the mesh is non-manifold at its margin");
  }
}

/// Builds the result once the measuring axis `u` (unit) is fixed.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
FinishingLine<S> assemble(const M& m, const Topology& topo, const Eigen::Vector3d& u, bool given,
                          const FinishingLineOptions<S>& opt) {
  struct Loop { std::size_t index; double proj; };
  std::vector<Loop> loops;
  std::vector<MatX3<S>> pts;
  for (std::size_t i = 0; i < topo.boundary_loops.size(); ++i) {
    pts.push_back(loop_points<S>(m, topo.boundary_loops[i]));
    loops.push_back({i, vector_area(pts.back()).dot(u)});
  }
  // Largest |projected area| first; ties by loop index (the topology's deterministic order).
  std::stable_sort(loops.begin(), loops.end(),
                   [](const Loop& a, const Loop& b) { return std::abs(a.proj) > std::abs(b.proj); });
  FinishingLine<S> fl;
  fl.axis = u.cast<S>();
  fl.axis_given = given;
  fl.open_boundary_edges = static_cast<int>(topo.open_boundary_edges.size());
  const Loop& best = loops.front();
  fl.points = pts[best.index];
  fl.vertex_ids = topo.boundary_loops[best.index];
  if (best.proj < 0) reverse_closed(fl.points, &fl.vertex_ids);
  fl.area_mm2 = static_cast<S>(std::abs(best.proj));
  fl.perimeter_mm = static_cast<S>(perimeter(fl.points));
  fl.centroid = curve_centroid(fl.points).template cast<S>();
  fl.vertex_mean = fl.points.template cast<double>().colwise().mean().transpose().template cast<S>();
  if (opt.spacing_mm > S(0)) fl.resampled = resample_closed(fl.points, static_cast<double>(opt.spacing_mm));
  for (std::size_t k = 1; k < loops.size(); ++k) {
    BoundaryHole<S> h;
    h.vertex_ids = topo.boundary_loops[loops[k].index];
    h.points = pts[loops[k].index];
    if (loops[k].proj < 0) reverse_closed(h.points, &h.vertex_ids);
    h.centroid = curve_centroid(h.points).template cast<S>();
    h.area_mm2 = static_cast<S>(vector_area(h.points).norm());
    h.projected_area_mm2 = static_cast<S>(std::abs(loops[k].proj));
    h.perimeter_mm = static_cast<S>(perimeter(h.points));
    fl.holes.push_back(std::move(h));
  }
  return fl;
}

}  // namespace analysis::detail

/// The finishing line measured and ordered with respect to a known tool axis.
///
/// \param prepared  the designed prepared tooth, open (frame: any, mm)
/// \param topo      `build_topology(prepared)`
/// \param axis      tool axis in the mesh frame (need not be unit; must be finite and non-zero)
/// \throws InputError for a closed mesh (the message in the file comment), an empty mesh, a
///   boundary that does not close into loops, or a zero/non-finite axis.
/// Degenerate cases: a single triangle or a flat disc has one loop, which is the finishing line;
/// a loop seen edge-on from the axis has projected area 0 and loses to any other loop (ties keep
/// the topology's order). The loop's starting vertex is the topology's (the smallest boundary
/// half-edge), so results are deterministic.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
FinishingLine<S> finishing_line(const M& prepared, const Topology& topo, const Vec3<S>& axis,
                                const FinishingLineOptions<S>& opt = {}) {
  analysis::detail::check_has_finishing_line(prepared, topo);
  const Eigen::Vector3d u = axis.template cast<double>();
  const double n = u.norm();
  if (!(n > 0) || !std::isfinite(n)) throw InputError("finishing_line: the axis must be a finite, non-zero vector");
  return analysis::detail::assemble<M, S>(prepared, topo, u / n, true, opt);
}

/// The finishing line without a tool axis: the loop with the largest area in its own best-fit
/// plane, ordered counter-clockwise about that plane's normal, oriented so the mesh's vertex mean
/// lies on its positive side (see the file comment). Same errors as the axis form.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
FinishingLine<S> finishing_line(const M& prepared, const Topology& topo, const FinishingLineOptions<S>& opt = {}) {
  analysis::detail::check_has_finishing_line(prepared, topo);
  std::size_t best = 0;
  Eigen::Vector3d best_a = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < topo.boundary_loops.size(); ++i) {
    const Eigen::Vector3d a = analysis::detail::vector_area(analysis::detail::loop_points<S>(prepared, topo.boundary_loops[i]));
    if (a.norm() > best_a.norm()) { best = i; best_a = a; }
  }
  Eigen::Vector3d u = best_a.norm() > 0 ? Eigen::Vector3d(best_a.normalized()) : Eigen::Vector3d::UnitZ();
  // The prepared tooth lies above its margin: point u towards the mesh's vertex mean.
  const MatX3<S> P = analysis::detail::loop_points<S>(prepared, topo.boundary_loops[best]);
  const Eigen::Vector3d c = analysis::detail::curve_centroid(P);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const std::size_t nv = num_vertices(prepared);
  for (std::size_t v = 0; v < nv; ++v) mean += vertex(prepared, v).template cast<double>();
  if (nv > 0) mean /= static_cast<double>(nv);
  // A flat patch (disc, single triangle) has its mean in the plane: keep the faces' own side then.
  const double scale = 1e-9 * (1.0 + analysis::detail::perimeter(P));
  if ((mean - c).dot(u) < -scale) u = -u;
  return analysis::detail::assemble<M, S>(prepared, topo, u, false, opt);
}

}  // namespace toothprep
