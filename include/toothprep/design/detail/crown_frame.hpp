#pragma once
/// \file
/// Stages 1–2 of `design_crown_preparation`: the input checks and the design frame D (z = insertion
/// axis, origin on the axis at the tooth's lowest point, the unprepared tooth moved into D with its
/// AABB tree, face geometry and the half-planes θ_j sampled around the axis).

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/design/crown_design.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::design::detail {

[[noreturn]] inline void design_input_error(const std::string& w) { throw InputError("design_crown_preparation: " + w); }

/// Validate: the options (positive reductions, ranges, finite axis and margin) and the unprepared
/// mesh (≥ 4 faces, finite vertices, valid indices, one manifold component whose boundary closes into
/// loops). Throws InputError naming the problem; returns the mesh's topology.
template <TriangleMesh M, class S>
Topology validate_crown_input(const M& unprepared_S, const CrownDesignOptions<S>& opt) {
  const auto fail_input = design_input_error;
  if (num_faces(unprepared_S) == 0) fail_input("the unprepared mesh has no faces");
  if (!(opt.axial_reduction_mm > 0)) fail_input("axial_reduction_mm must be positive");
  if (!(opt.occlusal_reduction_mm > 0)) fail_input("occlusal_reduction_mm must be positive");
  if (!(opt.shoulder_width_mm > 0)) fail_input("shoulder_width_mm must be positive");
  if (!(opt.convergence_deg >= 0 && opt.convergence_deg < 40)) fail_input("convergence_deg must be in [0, 40)");
  if (!(opt.margin_height_mm >= 0)) fail_input("margin_height_mm must be >= 0");
  if (!(opt.line_angle_radius_mm >= 0)) fail_input("line_angle_radius_mm must be >= 0");
  if (!(opt.min_wall_height_mm >= 0)) fail_input("min_wall_height_mm must be >= 0");
  if (opt.angular_samples < 16) fail_input("angular_samples must be >= 16");
  if (!(opt.profile_step_mm > 0) || !(opt.grid_step_mm > 0)) fail_input("profile_step_mm and grid_step_mm must be positive");
  if (!(opt.safety_mm >= 0) || !(opt.min_remaining_mm >= 0)) fail_input("safety_mm and min_remaining_mm must be >= 0");
  if (!(opt.max_pull_in_mm >= 0 && opt.max_pull_in_mm <= 1)) fail_input("max_pull_in_mm must be in [0, 1]");
  if (opt.margin_S && opt.margin_S->rows() < 3) fail_input("the margin polyline needs at least 3 points");
  if (opt.margin_S && !opt.margin_S->allFinite()) fail_input("the margin polyline has a non-finite point");
  if (!(opt.max_margin_slope_deg > 0 && opt.max_margin_slope_deg <= 90)) fail_input("max_margin_slope_deg must be in (0, 90]");
  if (!(opt.neighbour_clearance_mm >= 0)) fail_input("neighbour_clearance_mm must be >= 0");
  // The mesh itself: finite vertices, valid indices, one manifold crown with area.
  if (num_faces(unprepared_S) < 4) fail_input("the unprepared mesh has " + std::to_string(num_faces(unprepared_S)) + " faces; a crown needs a closed or cervically open surface (at least 4 faces)");
  for (std::size_t i = 0; i < num_vertices(unprepared_S); ++i)
    if (!vertex(unprepared_S, i).allFinite()) fail_input("vertex " + std::to_string(i) + " of the unprepared mesh is not finite (NaN or infinite)");
  for (std::size_t f = 0; f < num_faces(unprepared_S); ++f)
    for (int v : face(unprepared_S, f))
      if (v < 0 || static_cast<std::size_t>(v) >= num_vertices(unprepared_S)) fail_input("face " + std::to_string(f) + " of the unprepared mesh has an invalid vertex index");
  for (const auto& n : opt.neighbours_S)
    if (!n.V.allFinite() || n.F.rows() == 0) fail_input("a neighbour mesh is empty or not finite");
  Topology topo_in = build_topology(unprepared_S);
  if (topo_in.num_components != 1) fail_input("the unprepared mesh has " + std::to_string(topo_in.num_components) + " connected components; pass one crown");
  if (!topo_in.non_manifold_edges.empty()) fail_input("the unprepared mesh has " + std::to_string(topo_in.non_manifold_edges.size()) + " non-manifold edges");
  if (!topo_in.open_boundary_edges.empty()) fail_input("the unprepared mesh has a boundary that does not close into loops");
  if (opt.insertion_axis_S) {
    const Eigen::Vector3d z = opt.insertion_axis_S->template cast<double>();
    if (!(z.norm() > 0) || !std::isfinite(z.norm())) fail_input("the insertion axis must be finite and non-zero");
  }
  return topo_in;
}

/// The unprepared tooth in the design frame D and the half-planes sampled around its axis.
struct CrownFrame {
  Eigen::Isometry3d X_SD = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis_S = Eigen::Vector3d::UnitZ();  ///< unit
  TriMesh<double> U;                                  ///< the unprepared tooth in D (its lowest point at z = 0)
  double zmax = 0;                                    ///< its height along the axis
  double rmax = 0;                                    ///< its largest distance from the axis
  AabbTree<double> tree;                              ///< over U
  FaceGeometry<double> ug;                            ///< of U
  std::vector<double> th;                             ///< θ_j = 2πj/n, j < n
  double R_far = 0;                                   ///< ray start radius (outside the tooth)

  int num_angles() const { return static_cast<int>(th.size()); }
  Eigen::Vector3d dir(int j) const { return Eigen::Vector3d(std::cos(th[std::size_t(j)]), std::sin(th[std::size_t(j)]), 0); }
  /// A point of half-plane j at radius r and height z, in D.
  Eigen::Vector3d point(int j, double r, double z) const { return Eigen::Vector3d(r * std::cos(th[std::size_t(j)]), r * std::sin(th[std::size_t(j)]), z); }
  /// The outermost surface point at (θ_j, z): a ray from far outside toward the axis.
  RayHit<double> outer_hit(int j, double z) const {
    const Eigen::Vector3d d = dir(j);
    return tree.ray(Eigen::Vector3d(0, 0, z) + R_far * d, -d, R_far);
  }
  /// Its distance from the axis (nullopt: the ray misses the tooth).
  std::optional<double> outer(int j, double z) const {
    const auto h = outer_hit(j, z);
    if (!h.hit) return std::nullopt;
    return R_far - h.t;
  }
  /// As `outer`, but a hit on the cervical cap (a face turned more than 60° downward) is no hit.
  std::optional<double> side(int j, double z) const {
    const auto h = outer_hit(j, z);
    if (!h.hit || ug.N(h.face, 2) < -0.5) return std::nullopt;
    return R_far - h.t;
  }
};

/// Frame: moves `unprepared_S` into D for the unit insertion axis `z_ax` (x, y a right-handed
/// completion from the scan's x or y axis; origin on the axis through the vertex centroid, at the
/// lowest vertex). Throws InputError for a flat/degenerate mesh or a boundary loop (hole) above the
/// cervical half of the crown (`topo` is the mesh's topology).
template <TriangleMesh M>
CrownFrame make_crown_frame(const M& unprepared_S, const Eigen::Vector3d& z_ax, const Topology& topo, int angular_samples) {
  using std::numbers::pi;
  CrownFrame fr;
  fr.axis_S = z_ax;
  const std::size_t nv_in = num_vertices(unprepared_S);
  TriMesh<double>& U = fr.U;
  U.V.resize(static_cast<Eigen::Index>(nv_in), 3);
  U.F.resize(static_cast<Eigen::Index>(num_faces(unprepared_S)), 3);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < nv_in; ++i) centroid += vertex(unprepared_S, i).template cast<double>();
  centroid /= static_cast<double>(nv_in);
  const Eigen::Vector3d ref = std::abs(z_ax.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x_ax = (ref - ref.dot(z_ax) * z_ax).normalized(), y_ax = z_ax.cross(x_ax);
  Eigen::Matrix3d R_SD;
  R_SD << x_ax, y_ax, z_ax;
  double zmin = 1e300, zmax = -1e300, rmax = 0;
  for (std::size_t i = 0; i < nv_in; ++i) {
    const Eigen::Vector3d p = R_SD.transpose() * (vertex(unprepared_S, i).template cast<double>() - centroid);
    U.V.row(static_cast<Eigen::Index>(i)) = p.transpose();
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
    rmax = std::max(rmax, p.head<2>().norm());
  }
  for (std::size_t f = 0; f < num_faces(unprepared_S); ++f) {
    const auto t = face(unprepared_S, f);
    U.F.row(static_cast<Eigen::Index>(f)) << t[0], t[1], t[2];
  }
  for (Eigen::Index i = 0; i < U.V.rows(); ++i) U.V(i, 2) -= zmin;
  zmax -= zmin;
  fr.X_SD.linear() = R_SD;
  fr.X_SD.translation() = centroid + zmin * z_ax;
  fr.zmax = zmax;
  fr.rmax = rmax;
  {
    Eigen::Vector3d lo = U.V.colwise().minCoeff().transpose(), hi = U.V.colwise().maxCoeff().transpose();
    const double diag = (hi - lo).norm();
    if (!(diag > 0) || (hi - lo).minCoeff() < 1e-6 * diag)
      design_input_error("the unprepared mesh is flat or degenerate (bounding box " + std::to_string((hi - lo).x()) + " × " + std::to_string((hi - lo).y()) + " × " + std::to_string((hi - lo).z()) + " mm)");
  }
  // Open at the cervical end only: every boundary loop must lie in the cervical half of the crown.
  for (const auto& loop : topo.boundary_loops)
    for (int v : loop)
      if (U.V(v, 2) > 0.5 * zmax)
        design_input_error("the unprepared mesh has a hole away from the cervical end (a boundary vertex " + std::to_string(U.V(v, 2)) + " mm above the cervical end of a " + std::to_string(zmax) +
                           " mm crown); pass a closed crown or one open at the cervical end only");
  fr.tree = AabbTree<double>(U);
  fr.ug = face_geometry(U);
  const int nt = angular_samples;
  fr.th.resize(static_cast<std::size_t>(nt));
  for (int j = 0; j < nt; ++j) fr.th[static_cast<std::size_t>(j)] = 2 * pi * j / nt;
  fr.R_far = 2 * rmax + 10;
  return fr;
}

}  // namespace toothprep::design::detail
