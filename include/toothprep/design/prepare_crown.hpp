#pragma once
/// \file
/// `design_crown_preparation`: derives a full-crown preparation target (the technician's "prepared
/// tooth") from an unprepared crown, so planning can run on real anatomy for which no prepared scan
/// exists. See docs/design.md for the construction and its guarantees.
///
/// Frames: the input and every output point are in the scan frame S. The construction runs in the
/// design frame D (`CrownDesign::X_SD`): z = insertion axis (occlusal up), origin on the axis at the
/// cervical end of the tooth, x, y an arbitrary right-handed completion. Millimetres and radians.
///
/// Construction (cylindrical coordinates (θ, z) about the insertion axis):
/// 1. cervical end z_c(θ): the lowest height at which a horizontal ray from the axis leaves the tooth;
///    margin z_m(θ) = z_c(θ) + `margin_height_mm` (follows the scallop, its slope along the margin
///    limited to `max_margin_slope_deg`), or the height of a given margin polyline at θ; with
///    `neighbours_S`, lowered locally until the finishing line's footprint along the axis clears the
///    neighbours' footprint by `neighbour_clearance_mm` (the planner keeps the bur inside that
///    footprint); the finishing-line point is the ray hit on the unprepared surface at z_m;
/// 2. axial wall: a straight line in each half-plane θ, leaning inward by half the convergence angle,
///    starting from the inner shoulder edge r_b(θ) = min(r_m − shoulder, min_z (r_outer(θ, z) − req(z)
///    + (z − z_m) tan α)); req(z) ramps from the shoulder width at the margin to the axial reduction
///    (45° ramp), so the wall never leaves less than the requested reduction horizontally, and the
///    closest-point distance is then enforced by a few refinement passes that move r_b inward;
/// 3. occlusal surface: the exact inward offset (lower envelope of spheres of radius the occlusal
///    reduction) of the unprepared top surface sampled as a height field;
/// 4. a circular fillet of `line_angle_radius_mm` between wall and occlusal surface in each half-plane;
/// 5. triangulation as a structured (θ × profile) grid closed by a fan at the axis: the only boundary is
///    the finishing line, which lies on the unprepared surface (ray hits, to rounding).
/// Every radius profile is non-increasing with height, so the design has no undercut along the axis.
///
/// Degenerate cases: a tooth the axis does not pass through (rays from the axis miss), an occlusal
/// surface lower than the margin, a stump thinner than the remaining-structure minimum or a footprint
/// that cannot clear a neighbour are reported (`ok = false` with a reason, or warnings). Bad input
/// throws `InputError`: bad parameters, and an unprepared mesh that is not one finite, manifold crown
/// closed or open at the cervical end only (< 4 faces, NaN/∞ vertices, bad indices, several
/// components, non-manifold edges, a flat bounding box, a hole in the upper half).

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "toothprep/analysis/undercut_report.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tolerances.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// Parameters of a full-crown preparation design. Defaults: the paper's clinical values.
template <class S>
struct CrownDesignOptions {
  ToothKind tooth = ToothKind::molar;
  /// Insertion axis in S (any length; its sign points occlusally). Unset: the tooth's long axis from
  /// its shape (`estimate_long_axis`).
  std::optional<Vec3<S>> insertion_axis_S = {};
  S axial_reduction_mm = S(1.2);     ///< minimum distance of the axial wall from the unprepared surface
  S occlusal_reduction_mm = S(1.8);  ///< minimum distance of the occlusal/incisal surface from it
  S shoulder_width_mm = S(1.0);      ///< radial width of the flat shoulder (> 0); wider where needed
  S convergence_deg = S(10);         ///< total convergence angle of opposite axial walls, [0, 40)
  S margin_height_mm = S(0.5);       ///< margin height above the cervical end (following its scallop)
  /// A given margin (closed polyline in S around the axis); overrides `margin_height_mm`. The
  /// finishing line is its projection, along horizontal rays, onto the unprepared surface.
  std::optional<MatX3<S>> margin_S = {};
  /// Lowest axial wall kept above the margin (where a high scallop meets a low marginal ridge, the
  /// occlusal surface is raised to keep it, at the cost of occlusal reduction, which is reported).
  S min_wall_height_mm = S(0.5);
  /// Steepest rise of the automatic margin along its own length (Δz per mm of shoulder arc, as an
  /// angle): a cervical scallop steeper than this is smoothed (lowered on its peaks, raised on its
  /// flanks, never below the cervical end), so the shoulder's slope along the margin stays below it.
  /// 90: follow the scallop as detected. Ignored for a given `margin_S`.
  S max_margin_slope_deg = S(30);
  /// Neighbouring crowns (closed meshes, scan frame). When given, the automatic margin is lowered
  /// locally (toward the cervical end) until the finishing line's footprint along the insertion axis
  /// keeps `neighbour_clearance_mm` from the neighbours' footprint: the planner keeps the bur inside
  /// that footprint, so the plan then cannot touch them. Reported either way.
  std::vector<TriMesh<S>> neighbours_S = {};
  S neighbour_clearance_mm = S(0.02);
  S line_angle_radius_mm = S(0.5);   ///< fillet radius of the occluso-axial line angle (0: sharp)
  S min_remaining_mm = S(0.5);       ///< warn where the stump is thinner than this about the axis
  int angular_samples = 180;         ///< number of half-planes θ (≥ 16)
  S profile_step_mm = S(0.15);       ///< spacing of the profile samples along each half-plane
  S grid_step_mm = S(0.15);          ///< spacing of the occlusal height field
  S safety_mm = S(0.02);             ///< extra depth added to the reductions against sampling error
  int refine_iterations = 8;         ///< closest-point refinement passes of the axial walls
  Tolerances<S> tol = Tolerances<S>::for_scalar();
};

/// What the design achieved, measured on the output (distances by closest point to the unprepared
/// surface). Checks that fail are warnings, not exceptions.
template <class S>
struct CrownDesignReport {
  S min_axial_reduction_mm = 0, mean_axial_reduction_mm = 0;      ///< over the axial wall samples above the ramp
  S min_occlusal_reduction_mm = 0, mean_occlusal_reduction_mm = 0;  ///< over the occlusal samples
  S convergence_deg = 0;                     ///< mean total convergence of opposite walls, measured on the mesh
  S min_convergence_deg = 0, max_convergence_deg = 0;
  /// Occlusal samples raised to keep `min_wall_height_mm` of axial wall (fraction), and the smallest
  /// occlusal reduction over the others.
  S raised_occlusal_fraction = 0, min_unraised_occlusal_reduction_mm = 0;
  S min_shoulder_width_mm = 0, mean_shoulder_width_mm = 0, max_shoulder_width_mm = 0;
  S max_shoulder_tilt_rad = 0;               ///< largest angle between a shoulder face normal and the axis
  S undercut_area_mm2 = 0;                   ///< faces facing away from the insertion direction
  S min_stump_radius_mm = 0;                 ///< smallest distance of the axial wall and line angle from the axis
  S occlusal_clearance_mm = 0;               ///< lowest occlusal height above the highest margin point
  /// Margin height above the cervical end (automatic margin; 0 for a given one): min/max over θ.
  S min_margin_height_mm = 0, max_margin_height_mm = 0;
  S max_margin_lowering_mm = 0;              ///< largest local lowering for neighbour clearance
  /// Smallest distance, across the insertion axis, between the finishing line's footprint and the
  /// footprint of the neighbours above the lowest margin point (negative: they overlap it; +inf when
  /// no neighbours were given).
  S min_neighbour_clearance_mm = std::numeric_limits<S>::infinity();
  int outside_vertices = 0;                  ///< prepared vertices (off the finishing line) outside the tooth
  std::vector<Vec3<S>> thin_points_S;        ///< prepared points thinner than `min_remaining_mm`
  std::vector<std::string> warnings;
};

/// The designed preparation.
template <class S>
struct CrownDesign {
  bool ok = false;
  std::string reason;                 ///< why no design could be made (ok = false)
  TriMesh<S> prepared_S;              ///< open, manifold, outward normals; boundary = finishing line
  MatX3<S> finishing_line_S;          ///< closed loop (first vertex not repeated), on the unprepared surface
  std::vector<int> finishing_line_vertices;  ///< their ids in `prepared_S`
  MatX3<S> line_angle_S;              ///< the occluso-axial line angle (middle of the fillet), closed loop
  Isometry3<S> X_SD = Isometry3<S>::Identity();  ///< design frame in S (z = insertion axis)
  Vec3<S> insertion_axis_S = Vec3<S>::UnitZ();
  CrownDesignReport<S> report;
};

/// The long axis of a crown from its shape: the principal direction of the surface's second moment
/// with the smallest spread for posterior teeth (crowns wider than tall) and the largest for anterior
/// teeth, oriented away from a flat cervical cap when there is one (the end whose faces lie flat across
/// the axis — within 18°, posterior, or 37°, anterior — over ≥ 1.5× the area of the other's), else
/// toward the wider (occlusal/incisal) end. With a
/// cap the axis is then refined to the cap's mean normal (a crown is cut across its long axis). Returns a unit vector in the mesh frame.
/// Degenerate (empty or flat) meshes throw InputError.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
Vec3<S> estimate_long_axis(const M& mesh, ToothKind kind) {
  const FaceGeometry<S> g = face_geometry(mesh);
  const auto nf = static_cast<Eigen::Index>(num_faces(mesh));
  double area = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto t = face(mesh, static_cast<std::size_t>(f));
    const double a = static_cast<double>(g.A(f));
    for (int v : t) {
      const Eigen::Vector3d p = vertex(mesh, static_cast<std::size_t>(v)).template cast<double>();
      c += a / 3 * p;
      C += a / 3 * p * p.transpose();
    }
    area += a;
  }
  if (!(area > 0)) throw InputError("estimate_long_axis: the mesh has no area");
  c /= area;
  C = C / area - c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d z = is_posterior(kind) ? es.eigenvectors().col(0) : es.eigenvectors().col(2);
  // Orient toward the wider end: area-weighted mean squared radius of the upper half vs the lower half.
  double hi = 0, lo = 0, ahi = 0, alo = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto t = face(mesh, static_cast<std::size_t>(f));
    Eigen::Vector3d fc = Eigen::Vector3d::Zero();
    for (int v : t) fc += vertex(mesh, static_cast<std::size_t>(v)).template cast<double>() / 3;
    const Eigen::Vector3d d = fc - c;
    const double h = d.dot(z), r2 = (d - h * z).squaredNorm(), a = static_cast<double>(g.A(f));
    if (h > 0) { hi += a * r2; ahi += a; } else { lo += a * r2; alo += a; }
  }
  // A flat end (the cervical cap of a crown cut from a scan) decides first: the end whose faces are
  // flat across the axis over a clearly larger area is cervical.
  // "Flat" is within 18° of the axis for posterior crowns (their occlusal table is flat-ish too),
  // within 37° for anterior ones, whose largest-spread direction leans more from the cap normal.
  const double flat_cos = is_posterior(kind) ? 0.95 : 0.8;
  double flat_up = 0, flat_down = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const double nz = static_cast<double>(g.N.row(f).template cast<double>().dot(z.transpose()));
    if (nz > flat_cos) flat_up += static_cast<double>(g.A(f));
    if (nz < -flat_cos) flat_down += static_cast<double>(g.A(f));
  }
  if (flat_up > 1.5 * flat_down) z = -z;
  else if (flat_down > 1.5 * flat_up) {
  } else if (ahi > 0 && alo > 0 && hi / ahi < lo / alo) z = -z;
  // With a cap, the axis is its normal (a crown is cut across its long axis): two passes of the
  // area-weighted mean of the faces within 25° of −z.
  if (std::max(flat_up, flat_down) > 1.5 * std::min(flat_up, flat_down)) {
    for (int pass = 0; pass < 2; ++pass) {
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (Eigen::Index f = 0; f < nf; ++f) {
        const Eigen::Vector3d n = g.N.row(f).template cast<double>().transpose();
        if (n.dot(z) < -0.9) m += static_cast<double>(g.A(f)) * n;
      }
      if (m.norm() > 0) z = -m.normalized();
    }
  }
  return z.normalized().cast<S>();
}

namespace design::detail {

/// A (r, z) point of a half-plane profile.
struct P2 {
  double r, z;
};

/// Bilinear height field over a regular grid; NaN marks cells with no sample.
struct HeightField {
  double x0 = 0, y0 = 0, h = 1;
  int nx = 0, ny = 0;
  std::vector<double> z;
  double at(int i, int j) const { return z[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i)]; }
  /// Interpolated value; NaN corners are ignored (weights renormalised); NaN if all four are.
  double operator()(double x, double y) const {
    const double u = (x - x0) / h, v = (y - y0) / h;
    const int i = std::clamp(static_cast<int>(std::floor(u)), 0, nx - 2), j = std::clamp(static_cast<int>(std::floor(v)), 0, ny - 2);
    const double fu = std::clamp(u - i, 0.0, 1.0), fv = std::clamp(v - j, 0.0, 1.0);
    const double w[4] = {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv};
    const double s[4] = {at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)};
    double acc = 0, ws = 0;
    for (int k = 0; k < 4; ++k)
      if (!std::isnan(s[k])) { acc += w[k] * s[k]; ws += w[k]; }
    return ws > 1e-9 ? acc / ws : std::numeric_limits<double>::quiet_NaN();
  }
};

/// Linear interpolation of a closed, θ-sorted table (θ_k = 2πk/n).
inline double periodic(const std::vector<double>& v, double theta) {
  const int n = static_cast<int>(v.size());
  double u = theta / (2 * std::numbers::pi) * n;
  u -= std::floor(u / n) * n;
  const int i = static_cast<int>(std::floor(u)) % n;
  const double f = u - std::floor(u);
  return (1 - f) * v[static_cast<std::size_t>(i)] + f * v[static_cast<std::size_t>((i + 1) % n)];
}

/// A 2D segment of a neighbour's footprint (design frame XY).
struct Seg2 {
  Eigen::Vector2d a, b;
};

inline double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double l2 = e.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(e) / l2, 0.0, 1.0) : 0.0;
  return (a + t * e - p).norm();
}

inline double segment_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return 0.0;  // proper crossing
  return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d), point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

/// Clearance of each edge (θ_j → θ_j+1) of the star-shaped footprint polygon (radius r_j at θ_j)
/// from the neighbour segments: the smallest distance to any of them, negative (minus the depth)
/// where a segment end lies inside the polygon. Edges further than 2 mm from everything report 2.
inline std::vector<double> footprint_edge_clearance(const std::vector<double>& r, const std::vector<double>& th, const std::vector<Seg2>& segs) {
  const std::size_t n = r.size();
  std::vector<Eigen::Vector2d> P(n);
  for (std::size_t j = 0; j < n; ++j) P[j] = r[j] * Eigen::Vector2d(std::cos(th[j]), std::sin(th[j]));
  std::vector<double> c(n, 2.0);
  const auto inside = [&](const Eigen::Vector2d& p) {
    bool in = false;
    for (std::size_t i = 0, k = n - 1; i < n; k = i++)
      if ((P[i].y() > p.y()) != (P[k].y() > p.y()) && p.x() < (P[k].x() - P[i].x()) * (p.y() - P[i].y()) / (P[k].y() - P[i].y()) + P[i].x()) in = !in;
    return in;
  };
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector2d &a = P[j], &b = P[(j + 1) % n];
    const Eigen::Vector2d lo = a.cwiseMin(b).array() - 2.0, hi = a.cwiseMax(b).array() + 2.0;
    for (const Seg2& g : segs) {
      if (std::max(g.a.x(), g.b.x()) < lo.x() || std::min(g.a.x(), g.b.x()) > hi.x() || std::max(g.a.y(), g.b.y()) < lo.y() || std::min(g.a.y(), g.b.y()) > hi.y()) continue;
      c[j] = std::min(c[j], segment_distance(a, b, g.a, g.b));
    }
  }
  for (const Seg2& g : segs)
    for (const Eigen::Vector2d* p : {&g.a, &g.b}) {
      if (!inside(*p)) continue;
      std::size_t best = 0;
      double bd = 1e300;
      for (std::size_t j = 0; j < n; ++j) {
        const double d = point_segment_distance(*p, P[j], P[(j + 1) % n]);
        if (d < bd) { bd = d; best = j; }
      }
      c[best] = std::min(c[best], -bd);
    }
  return c;
}

}  // namespace design::detail

/// Designs a full-crown preparation on `unprepared_S` (closed, or open at the cervical end; scan frame).
/// Throws InputError for bad options or a bad mesh (see the file comment); geometric failures come back with ok = false.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
CrownDesign<S> design_crown_preparation(const M& unprepared_S, const CrownDesignOptions<S>& opt = {}) {
  using design::detail::P2;
  using std::numbers::pi;
  const auto fail_input = [](const std::string& w) { throw InputError("design_crown_preparation: " + w); };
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
  const Topology topo_in = build_topology(unprepared_S);
  if (topo_in.num_components != 1) fail_input("the unprepared mesh has " + std::to_string(topo_in.num_components) + " connected components; pass one crown");
  if (!topo_in.non_manifold_edges.empty()) fail_input("the unprepared mesh has " + std::to_string(topo_in.non_manifold_edges.size()) + " non-manifold edges");
  if (!topo_in.open_boundary_edges.empty()) fail_input("the unprepared mesh has a boundary that does not close into loops");

  CrownDesign<S> out;
  auto& rep = out.report;
  const auto fail = [&](std::string why) {
    out.ok = false;
    out.reason = std::move(why);
    return out;
  };

  // ---- Design frame D: z = insertion axis, origin on the axis through the area centroid.
  Eigen::Vector3d z_ax;
  if (opt.insertion_axis_S) {
    z_ax = opt.insertion_axis_S->template cast<double>();
    if (!(z_ax.norm() > 0) || !std::isfinite(z_ax.norm())) fail_input("the insertion axis must be finite and non-zero");
    z_ax.normalize();
  } else {
    z_ax = estimate_long_axis<M, S>(unprepared_S, opt.tooth).template cast<double>();
  }
  const std::size_t nv_in = num_vertices(unprepared_S);
  TriMesh<double> U;  // unprepared in D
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
  Eigen::Isometry3d X_SD = Eigen::Isometry3d::Identity();
  X_SD.linear() = R_SD;
  X_SD.translation() = centroid + zmin * z_ax;
  out.X_SD = X_SD.cast<S>();
  out.insertion_axis_S = z_ax.cast<S>();
  {
    Eigen::Vector3d lo = U.V.colwise().minCoeff().transpose(), hi = U.V.colwise().maxCoeff().transpose();
    const double diag = (hi - lo).norm();
    if (!(diag > 0) || (hi - lo).minCoeff() < 1e-6 * diag) fail_input("the unprepared mesh is flat or degenerate (bounding box " + std::to_string((hi - lo).x()) + " × " + std::to_string((hi - lo).y()) + " × " + std::to_string((hi - lo).z()) + " mm)");
  }
  // Open at the cervical end only: every boundary loop must lie in the cervical half of the crown.
  for (const auto& loop : topo_in.boundary_loops)
    for (int v : loop)
      if (U.V(v, 2) > 0.5 * zmax)
        fail_input("the unprepared mesh has a hole away from the cervical end (a boundary vertex " + std::to_string(U.V(v, 2)) + " mm above the cervical end of a " + std::to_string(zmax) + " mm crown); pass a closed crown or one open at the cervical end only");
  const AabbTree<double> tree(U);
  const FaceGeometry<double> ug = face_geometry(U);

  const int nt = opt.angular_samples;
  const double a_red = double(opt.axial_reduction_mm), o_red = double(opt.occlusal_reduction_mm);
  const double w_sh = double(opt.shoulder_width_mm), safety = double(opt.safety_mm);
  const double alpha = double(opt.convergence_deg) / 2 * pi / 180, tan_a = std::tan(alpha);
  const double dz = double(opt.profile_step_mm);
  const double R_far = 2 * rmax + 10;
  std::vector<double> th(static_cast<std::size_t>(nt));
  for (int j = 0; j < nt; ++j) th[static_cast<std::size_t>(j)] = 2 * pi * j / nt;
  auto dir = [&](int j) { return Eigen::Vector3d(std::cos(th[std::size_t(j)]), std::sin(th[std::size_t(j)]), 0); };
  // Outermost surface point at (θ_j, z): a ray from far outside toward the axis; `side` additionally
  // rejects hits on the cervical cap (faces turned more than 60° downward).
  auto outer_hit = [&](int j, double z) {
    const Eigen::Vector3d d = dir(j);
    return tree.ray(Eigen::Vector3d(0, 0, z) + R_far * d, -d, R_far);
  };
  auto outer = [&](int j, double z) -> std::optional<double> {
    const auto h = outer_hit(j, z);
    if (!h.hit) return std::nullopt;
    return R_far - h.t;
  };
  auto side = [&](int j, double z) -> std::optional<double> {
    const auto h = outer_hit(j, z);
    if (!h.hit || ug.N(h.face, 2) < -0.5) return std::nullopt;
    return R_far - h.t;
  };

  // ---- 1. Margin heights and the finishing line.
  std::vector<double> zm(static_cast<std::size_t>(nt)), rm(static_cast<std::size_t>(nt)), zc(static_cast<std::size_t>(nt), 0.0);
  if (opt.margin_S) {
    // Height of the given polyline as a function of θ (linear between its vertices, sorted by θ).
    std::vector<std::pair<double, double>> tz;
    for (Eigen::Index i = 0; i < opt.margin_S->rows(); ++i) {
      const Eigen::Vector3d p = X_SD.inverse() * Eigen::Vector3d(opt.margin_S->row(i).transpose().template cast<double>());
      tz.push_back({std::atan2(p.y(), p.x()), p.z()});
    }
    std::sort(tz.begin(), tz.end());
    for (int j = 0; j < nt; ++j) {
      double t = th[std::size_t(j)];
      if (t > pi) t -= 2 * pi;
      std::size_t k = 0;
      while (k < tz.size() && tz[k].first < t) ++k;
      const auto& b = tz[k % tz.size()];
      const auto& a = tz[(k + tz.size() - 1) % tz.size()];
      double ta = a.first, tb = b.first;
      if (k == 0) ta -= 2 * pi;
      if (k == tz.size()) tb += 2 * pi;
      const double f = tb - ta > 1e-12 ? (t - ta) / (tb - ta) : 0.0;
      zm[std::size_t(j)] = a.second + f * (b.second - a.second);
    }
  } else {
    for (int j = 0; j < nt; ++j) {
      double lo = 0, hi = -1;
      for (double z = 1e-3; z < zmax; z += 0.05)
        if (side(j, z)) { hi = z; break; } else lo = z;
      if (hi < 0) return fail("no side surface of the tooth at θ = " + std::to_string(th[std::size_t(j)]) + " rad");
      for (int it = 0; it < 30; ++it) {
        const double mid = (lo + hi) / 2;
        (side(j, mid) ? hi : lo) = mid;
      }
      zc[std::size_t(j)] = hi;
      zm[std::size_t(j)] = hi + double(opt.margin_height_mm);
    }
  }
  // Neighbour footprints: edges of the neighbour faces that reach above the lowest possible margin
  // and come near the tooth, projected along the insertion axis.
  std::vector<design::detail::Seg2> nb_segments;
  {
    double zlow = 1e300;
    for (int j = 0; j < nt; ++j) zlow = std::min(zlow, opt.margin_S ? zm[std::size_t(j)] : zc[std::size_t(j)]);
    const Eigen::Isometry3d X_DS = X_SD.inverse();
    for (const auto& n : opt.neighbours_S) {
      std::vector<Eigen::Vector3d> q(static_cast<std::size_t>(n.V.rows()));
      for (Eigen::Index i = 0; i < n.V.rows(); ++i) q[std::size_t(i)] = X_DS * Eigen::Vector3d(n.V.row(i).transpose().template cast<double>());
      for (Eigen::Index f = 0; f < n.F.rows(); ++f) {
        const Eigen::Vector3d &a = q[std::size_t(n.F(f, 0))], &b = q[std::size_t(n.F(f, 1))], &c = q[std::size_t(n.F(f, 2))];
        if (std::max({a.z(), b.z(), c.z()}) < zlow) continue;
        if (std::min({a.head<2>().norm(), b.head<2>().norm(), c.head<2>().norm()}) > rmax + 2) continue;
        nb_segments.push_back({a.head<2>(), b.head<2>()});
        nb_segments.push_back({b.head<2>(), c.head<2>()});
        nb_segments.push_back({c.head<2>(), a.head<2>()});
      }
    }
  }
  const auto set_radii = [&]() -> std::string {
    for (int j = 0; j < nt; ++j) {
      const auto r = outer(j, zm[std::size_t(j)]);
      if (!r) return "the margin at θ = " + std::to_string(th[std::size_t(j)]) + " rad is not on the tooth surface";
      rm[std::size_t(j)] = *r;
    }
    return {};
  };
  if (const std::string why = set_radii(); !why.empty()) return fail(why);
  if (!opt.margin_S) {
    // Slope limit along the margin (arc length at the inner shoulder radius r_ref): the largest
    // s-Lipschitz function below the requested margin, raised to the smallest s-Lipschitz function
    // above the cervical end (+ the floor). Both envelopes are s-Lipschitz, so is their maximum.
    const double s_max = opt.max_margin_slope_deg >= 90 ? 0.0 : std::tan(double(opt.max_margin_slope_deg) * pi / 180);
    const double r_ref = std::max(0.25 * *std::min_element(rm.begin(), rm.end()), *std::min_element(rm.begin(), rm.end()) - w_sh);
    const double floor_h = std::min(double(opt.margin_height_mm), 0.05);
    auto arc = [&](int a, int b) {
      const int d = std::abs(a - b);
      return 2 * pi * std::min(d, nt - d) / nt * r_ref;
    };
    std::vector<double> z0 = zm, floor_env(static_cast<std::size_t>(nt));
    if (s_max > 0) {
      for (int j = 0; j < nt; ++j) {
        double L = 1e300, Mf = -1e300;
        for (int k = 0; k < nt; ++k) {
          L = std::min(L, z0[std::size_t(k)] + s_max * arc(j, k));
          Mf = std::max(Mf, zc[std::size_t(k)] + floor_h - s_max * arc(j, k));
        }
        floor_env[std::size_t(j)] = Mf;
        zm[std::size_t(j)] = std::max(L, Mf);
      }
      z0 = zm;
    } else {
      for (int j = 0; j < nt; ++j) floor_env[std::size_t(j)] = zc[std::size_t(j)] + floor_h;
    }
    if (const std::string why = set_radii(); !why.empty()) return fail(why);
    // Neighbour clearance: lower the margin (spread with the same slope limit) where the finishing
    // line's footprint comes closer than the clearance to a neighbour's.
    if (!opt.neighbours_S.empty()) {
      std::vector<double> lowering(static_cast<std::size_t>(nt), 0.0);
      const double step = 0.05;
      for (int it = 0; it < 60; ++it) {
        const auto ec = design::detail::footprint_edge_clearance(rm, th, nb_segments);
        bool progress = false, violated = false;
        for (int j = 0; j < nt; ++j) {
          if (ec[std::size_t(j)] >= double(opt.neighbour_clearance_mm)) continue;
          violated = true;
          for (int k : {j, (j + 1) % nt})
            if (zm[std::size_t(k)] > floor_env[std::size_t(k)] + 1e-9) {
              lowering[std::size_t(k)] += step;
              progress = true;
            }
        }
        if (!violated || !progress) break;
        for (int j = 0; j < nt; ++j) {
          double spread = 0;
          for (int k = 0; k < nt; ++k) spread = std::max(spread, lowering[std::size_t(k)] - (s_max > 0 ? s_max * arc(j, k) : (j == k ? 0.0 : 1e300)));
          zm[std::size_t(j)] = z0[std::size_t(j)] - spread;
        }
        if (s_max > 0) {  // back to s-Lipschitz (only lowers further), then the floor (also s-Lipschitz)
          const std::vector<double> zl = zm;
          for (int j = 0; j < nt; ++j) {
            double L = 1e300;
            for (int k = 0; k < nt; ++k) L = std::min(L, zl[std::size_t(k)] + s_max * arc(j, k));
            zm[std::size_t(j)] = L;
          }
        }
        for (int j = 0; j < nt; ++j) zm[std::size_t(j)] = std::max(zm[std::size_t(j)], floor_env[std::size_t(j)]);
        if (const std::string why = set_radii(); !why.empty()) return fail(why);
      }
      for (int j = 0; j < nt; ++j) rep.max_margin_lowering_mm = std::max(rep.max_margin_lowering_mm, S(z0[std::size_t(j)] - zm[std::size_t(j)]));
    }
    double hmn = 1e300, hmx = -1e300;
    for (int j = 0; j < nt; ++j) {
      hmn = std::min(hmn, zm[std::size_t(j)] - zc[std::size_t(j)]);
      hmx = std::max(hmx, zm[std::size_t(j)] - zc[std::size_t(j)]);
    }
    rep.min_margin_height_mm = S(hmn);
    rep.max_margin_height_mm = S(hmx);
  }
  if (!opt.neighbours_S.empty()) {
    const auto ec = design::detail::footprint_edge_clearance(rm, th, nb_segments);
    rep.min_neighbour_clearance_mm = S(*std::min_element(ec.begin(), ec.end()));
  }
  const double zm_max = *std::max_element(zm.begin(), zm.end());

  // ---- 3. Occlusal height field: the inward offset of the top surface by the occlusal reduction.
  design::detail::HeightField top, occ;
  {
    const double h = double(opt.grid_step_mm);
    top.h = h;
    top.x0 = top.y0 = -rmax - h;
    top.nx = top.ny = static_cast<int>(std::ceil(2 * (rmax + h) / h)) + 1;
    top.z.assign(std::size_t(top.nx) * std::size_t(top.ny), std::numeric_limits<double>::quiet_NaN());
    for (int j = 0; j < top.ny; ++j)
      for (int i = 0; i < top.nx; ++i) {
        const auto hit = tree.ray(Eigen::Vector3d(top.x0 + i * h, top.y0 + j * h, zmax + 1), Eigen::Vector3d(0, 0, -1), zmax + 2);
        // Only the occlusal table counts (faces flatter than 60° to the axis); the steep sides are the
        // axial walls' business.
        if (hit.hit && std::abs(ug.N(hit.face, 2)) >= 0.5) top.z[std::size_t(j) * std::size_t(top.nx) + std::size_t(i)] = zmax + 1 - hit.t;
      }
    occ = top;
    const double od = o_red + safety;
    const int k = static_cast<int>(std::ceil(od / h));
    for (int j = 0; j < top.ny; ++j)
      for (int i = 0; i < top.nx; ++i) {
        double best = std::numeric_limits<double>::quiet_NaN();
        for (int b = std::max(0, j - k); b <= std::min(top.ny - 1, j + k); ++b)
          for (int a = std::max(0, i - k); a <= std::min(top.nx - 1, i + k); ++a) {
            const double q = top.at(a, b);
            if (std::isnan(q)) continue;
            const double d2 = h * h * double((a - i) * (a - i) + (b - j) * (b - j));
            if (d2 > od * od) continue;
            const double c = q - std::sqrt(od * od - d2);
            if (!(c >= best)) best = c;  // NaN-aware min
          }
        occ.z[std::size_t(j) * std::size_t(occ.nx) + std::size_t(i)] = best;
      }
  }
  // Low (interproximal) stretches of a scalloped margin keep at least `min_wall_height_mm` of axial
  // wall: the occlusal surface is raised there (less occlusal reduction, reported).
  const double min_wall = double(opt.min_wall_height_mm);
  auto z_occ = [&](int j, double r) {
    const double v = occ(r * std::cos(th[std::size_t(j)]), r * std::sin(th[std::size_t(j)]));
    return std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(v, zm[std::size_t(j)] + min_wall);
  };
  const double apex_z = std::max(occ(0, 0), zm_max + min_wall);
  if (std::isnan(apex_z)) return fail("the insertion axis does not pass through the occlusal surface");
  rep.occlusal_clearance_mm = S(apex_z - zm_max);

  // ---- 2. Inner shoulder edge from the horizontal reduction constraint.
  const auto req = [&](double zrel) { return w_sh >= a_red ? a_red : std::min(a_red, w_sh + std::max(0.0, zrel)); };
  std::vector<double> rb(static_cast<std::size_t>(nt));
  for (int j = 0; j < nt; ++j) {
    double r = rm[std::size_t(j)] - w_sh;
    for (double z = zm[std::size_t(j)]; z <= zmax; z += dz) {
      const auto ro = outer(j, z);
      if (!ro) continue;
      const double zr = z - zm[std::size_t(j)];
      if (z > z_occ(j, std::max(0.0, r - zr * tan_a))) break;  // the wall has met the occlusal surface
      r = std::min(r, *ro - req(zr) - safety + zr * tan_a);
    }
    rb[std::size_t(j)] = r;
  }

  // ---- 4./5. Profiles and mesh; refined until the closest-point reductions hold.
  const double rho_req = double(opt.line_angle_radius_mm);
  struct Profile {
    std::vector<P2> pts;  // margin → apex (apex excluded)
    int wall_begin = 0, wall_end = 0, occ_begin = 0, fillet_mid = 0;
  };
  std::vector<Profile> prof(static_cast<std::size_t>(nt));
  int n_sh = 0, n_w = 0, n_f = 0, n_o = 0;
  auto build_profiles = [&]() -> std::string {
    // Corners and fillet ends per θ, then common segment counts.
    struct Corner { P2 p1, a, b, c; double rho; P2 centre; };
    std::vector<Corner> cs(static_cast<std::size_t>(nt));
    double l_sh = 0, l_w = 0, l_f = 0, l_o = 0;
    for (int j = 0; j < nt; ++j) {
      const std::size_t J = std::size_t(j);
      const double r_b = rb[J], z_b = zm[J];
      if (!(r_b > 0)) return "the axial wall reaches the insertion axis (the tooth is too thin for the reductions)";
      auto z_wall = [&](double r) { return tan_a > 0 ? z_b + (r_b - r) / tan_a : (r < r_b ? std::numeric_limits<double>::infinity() : z_b); };
      // Outermost r (marching inward) where the wall reaches the occlusal surface.
      double r_out = r_b, r_in = -1;
      const double step = 0.02;
      for (double r = r_b; r >= 0; r -= step) {
        const double zw = tan_a > 0 ? z_wall(r) : z_b + 1e9 * (r_b - r);
        if (zw >= z_occ(j, r)) { r_in = r; break; }
        r_out = r;
      }
      if (r_in < 0) return "the axial wall at θ = " + std::to_string(th[J]) + " rad never meets the occlusal surface";
      double zc = 0, rc = 0;
      if (tan_a > 0) {
        double lo = r_in, hi = r_out;  // f(lo) ≥ 0 (wall above), f(hi) < 0
        for (int it = 0; it < 40; ++it) {
          const double mid = (lo + hi) / 2;
          (z_wall(mid) >= z_occ(j, mid) ? lo : hi) = mid;
        }
        rc = (lo + hi) / 2;
        zc = std::min(z_wall(rc), z_occ(j, rc));
      } else {
        rc = r_b;
        zc = z_occ(j, r_b);
      }
      if (!(zc > z_b + 1e-3) || !std::isfinite(zc)) return "the occlusal surface is not above the margin at θ = " + std::to_string(th[J]) + " rad";
      Corner& k = cs[J];
      k.p1 = {r_b, z_b};
      k.c = {rc, zc};
      const Eigen::Vector2d dw(-std::sin(alpha), std::cos(alpha));
      const double del = std::min(0.2, 0.5 * rc);
      Eigen::Vector2d dd(-del, z_occ(j, rc - del) - z_occ(j, rc));
      if (!std::isfinite(dd.y())) dd.y() = 0;
      const Eigen::Vector2d dov = dd.normalized();
      const double phi = std::acos(std::clamp(dw.dot(dov), -1.0, 1.0));
      double t = rho_req * std::tan(phi / 2);
      const double wall_len = std::hypot(rc - r_b, zc - z_b);
      t = std::min({t, 0.8 * wall_len, 0.8 * rc / std::max(1e-9, -dov.x())});
      k.rho = phi > 1e-3 && rho_req > 0 ? t / std::tan(phi / 2) : 0.0;
      if (k.rho <= 1e-6) t = 0;
      const Eigen::Vector2d C(rc, zc), A = C - t * dw, B = C + t * dov;
      k.a = {A.x(), A.y()};
      k.b = {B.x(), B.y()};
      const Eigen::Vector2d nrm(-std::cos(alpha), -std::sin(alpha));
      const Eigen::Vector2d cen = A + k.rho * nrm;
      k.centre = {cen.x(), cen.y()};
      l_sh = std::max(l_sh, rm[J] - r_b);
      l_w = std::max(l_w, (A - Eigen::Vector2d(r_b, z_b)).norm());
      l_f = std::max(l_f, k.rho * phi);
      l_o = std::max(l_o, B.x());
    }
    n_sh = std::max(1, static_cast<int>(std::ceil(l_sh / dz)));
    n_w = std::max(2, static_cast<int>(std::ceil(l_w / dz)));
    n_f = std::max(2, static_cast<int>(std::ceil(l_f / dz)));
    n_o = std::max(2, static_cast<int>(std::ceil(l_o / dz)));
    for (int j = 0; j < nt; ++j) {
      const std::size_t J = std::size_t(j);
      const Corner& k = cs[J];
      Profile& p = prof[J];
      p.pts.clear();
      for (int i = 0; i < n_sh; ++i) p.pts.push_back({rm[J] + (k.p1.r - rm[J]) * i / n_sh, zm[J]});
      p.wall_begin = int(p.pts.size());
      for (int i = 0; i < n_w; ++i) p.pts.push_back({k.p1.r + (k.a.r - k.p1.r) * i / n_w, k.p1.z + (k.a.z - k.p1.z) * i / n_w});
      p.wall_end = int(p.pts.size());
      const double a0 = std::atan2(k.a.z - k.centre.z, k.a.r - k.centre.r);
      double a1 = std::atan2(k.b.z - k.centre.z, k.b.r - k.centre.r);
      while (a1 < a0) a1 += 2 * pi;  // the arc turns counter-clockwise in (r, z)
      for (int i = 0; i < n_f; ++i) {
        if (k.rho <= 0) { p.pts.push_back({k.a.r + (k.b.r - k.a.r) * i / n_f, k.a.z + (k.b.z - k.a.z) * i / n_f}); continue; }
        const double a = a0 + (a1 - a0) * i / n_f;
        P2 q{k.centre.r + k.rho * std::cos(a), k.centre.z + k.rho * std::sin(a)};
        q.z = std::min(q.z, z_occ(j, q.r));
        p.pts.push_back(q);
      }
      p.fillet_mid = p.wall_end + n_f / 2;
      p.occ_begin = int(p.pts.size());
      for (int i = 0; i < n_o; ++i) {
        const double r = k.b.r * (1.0 - double(i) / n_o);
        p.pts.push_back({r, std::min(z_occ(j, r), i == 0 ? k.b.z : 1e300)});
      }
    }
    return {};
  };

  // A closest point "beside" (not above) a sample: the axial walls answer for it.
  auto lateral = [](const Eigen::Vector3d& x, const Eigen::Vector3d& c, double d) { return std::abs(c.z() - x.z()) <= 0.7 * d; };
  auto point_D = [&](int j, const P2& q) { return Eigen::Vector3d(q.r * std::cos(th[std::size_t(j)]), q.r * std::sin(th[std::size_t(j)]), q.z); };
  for (int pass = 0;; ++pass) {
    const std::string why = build_profiles();
    if (!why.empty()) return fail(why);
    if (pass >= opt.refine_iterations) break;
    bool changed = false;
    for (int j = 0; j < nt; ++j) {
      const Profile& p = prof[std::size_t(j)];
      double deficit = 0;
      for (int i = p.wall_begin; i < p.occ_begin; ++i) {
        const P2& q = p.pts[std::size_t(i)];
        const double zr = q.z - zm[std::size_t(j)];
        if (zr < std::max(0.0, a_red - w_sh)) continue;
        const Eigen::Vector3d x = point_D(j, q);
        const auto cp = tree.closest_point(x);
        const double d = std::sqrt(cp.sq_distance);
        if (!lateral(x, cp.point, d) || ug.N(cp.face, 2) < -0.5) continue;  // close to the occlusal surface: not the wall's business
        deficit = std::max(deficit, a_red + safety - d);
      }
      if (deficit > 1e-4) {
        rb[std::size_t(j)] -= 1.2 * deficit + 1e-3;
        changed = true;
      }
    }
    if (!changed) break;
  }

  // ---- Mesh: vertex (j, i) = j * L + i; apex last.
  const int L = int(prof[0].pts.size());
  TriMesh<double> P;
  P.V.resize(Eigen::Index(nt) * L + 1, 3);
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i < L; ++i) P.V.row(Eigen::Index(j) * L + i) = point_D(j, prof[std::size_t(j)].pts[std::size_t(i)]).transpose();
  const int apex = nt * L;
  P.V.row(apex) = Eigen::RowVector3d(0, 0, apex_z);
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j < nt; ++j) {
    const int jn = (j + 1) % nt;
    for (int i = 0; i + 1 < L; ++i) {
      const int a = j * L + i, b = jn * L + i, c = jn * L + i + 1, d = j * L + i + 1;
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
    tris.push_back({j * L + L - 1, jn * L + L - 1, apex});
  }
  P.F.resize(Eigen::Index(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f) P.F.row(Eigen::Index(f)) << tris[f][0], tris[f][1], tris[f][2];
  // Orientation: θ increases counter-clockwise about +z and i runs outside-in, so (a, b, c) above has
  // normal ∝ e_θ × (inward) which on the shoulder is +z: outward for the stump. Verify on face 0.
  {
    const Eigen::Vector3d n = (P.V.row(P.F(0, 1)) - P.V.row(P.F(0, 0))).transpose().cross((P.V.row(P.F(0, 2)) - P.V.row(P.F(0, 0))).transpose());
    if (n.z() < 0)
      for (Eigen::Index f = 0; f < P.F.rows(); ++f) std::swap(P.F(f, 1), P.F(f, 2));
  }

  // ---- Report (in D, distances are frame-independent).
  const FaceGeometry<double> pg = face_geometry(P);
  {
    double mn = 1e300, sum = 0;
    int cnt = 0;
    double omn = 1e300, osum = 0, umn = 1e300;
    int ocnt = 0, raised = 0;
    double smn = 1e300, ssum = 0, smx = 0, stump = 1e300;
    for (int j = 0; j < nt; ++j) {
      const Profile& p = prof[std::size_t(j)];
      const double sw = p.pts[0].r - p.pts[std::size_t(p.wall_begin)].r;
      smn = std::min(smn, sw);
      smx = std::max(smx, sw);
      ssum += sw;
      for (int i = 0; i < L; ++i) {
        const P2& q = p.pts[std::size_t(i)];
        const Eigen::Vector3d x = point_D(j, q);
        if (i > 0) {
          if (i >= p.wall_begin && i < p.occ_begin) stump = std::min(stump, q.r);
          const auto cp = tree.closest_point(x);
          const double d = std::sqrt(cp.sq_distance);
          if ((x - cp.point).dot(ug.N.row(cp.face).transpose()) > 1e-9 && d > 1e-6) ++rep.outside_vertices;
          // Closest points on the cervical cap (a cut, not enamel: faces turned > 60° downward) are
          // not reductions.
          const bool on_cap = ug.N(cp.face, 2) < -0.5;
          if (i >= p.wall_begin && !on_cap && q.z - zm[std::size_t(j)] >= std::max(0.0, a_red - w_sh)) {
            if (lateral(x, cp.point, d)) {
              mn = std::min(mn, d);
              sum += d;
              ++cnt;
            } else {
              omn = std::min(omn, d);
              osum += d;
              ++ocnt;
              const double raw = occ(x.x(), x.y());
              if (!std::isnan(raw) && raw < zm[std::size_t(j)] + min_wall - 1e-9) {
                ++raised;
              } else {
                umn = std::min(umn, d);
              }
            }
          }
          if (i >= p.wall_begin && i < p.occ_begin && q.r < double(opt.min_remaining_mm)) rep.thin_points_S.push_back((X_SD * x).cast<S>());
        }
      }
    }
    {
      const double d = std::sqrt(tree.closest_point(Eigen::Vector3d(0, 0, apex_z)).sq_distance);
      omn = std::min(omn, d);
      osum += d;
      ++ocnt;
    }
    rep.min_axial_reduction_mm = S(cnt ? mn : 0);
    rep.mean_axial_reduction_mm = S(cnt ? sum / cnt : 0);
    rep.min_occlusal_reduction_mm = S(omn);
    rep.min_unraised_occlusal_reduction_mm = S(umn < 1e300 ? umn : omn);
    rep.raised_occlusal_fraction = S(double(raised) / ocnt);
    rep.mean_occlusal_reduction_mm = S(osum / ocnt);
    rep.min_shoulder_width_mm = S(smn);
    rep.max_shoulder_width_mm = S(smx);
    rep.mean_shoulder_width_mm = S(ssum / nt);
    rep.min_stump_radius_mm = S(stump);
    // Convergence measured on the wall vertices of opposite half-planes.
    double cmin = 1e300, cmax = 0, csum = 0;
    int ccnt = 0;
    auto half = [&](int j) {
      const Profile& p = prof[std::size_t(j)];
      const P2 &a = p.pts[std::size_t(p.wall_begin)], &b = p.pts[std::size_t(p.wall_end - 1)];
      return std::atan2(a.r - b.r, b.z - a.z);
    };
    for (int j = 0; j < nt / 2; ++j) {
      const double c = (half(j) + half(j + nt / 2)) * 180 / pi;
      cmin = std::min(cmin, c);
      cmax = std::max(cmax, c);
      csum += c;
      ++ccnt;
    }
    rep.convergence_deg = S(csum / ccnt);
    rep.min_convergence_deg = S(cmin);
    rep.max_convergence_deg = S(cmax);
    double tilt = 0;
    for (int j = 0; j < nt; ++j)
      for (int i = 0; i < n_sh; ++i)
        for (int s = 0; s < 2; ++s) {
          const Eigen::Index f = Eigen::Index(j) * (2 * (L - 1) + 1) + 2 * i + s;
          tilt = std::max(tilt, std::acos(std::clamp(pg.N.row(f).dot(Eigen::RowVector3d(0, 0, 1)), -1.0, 1.0)));
        }
    rep.max_shoulder_tilt_rad = S(tilt);
    const auto uc = undercut_report(P, pg, Eigen::Vector3d(0, 0, 1), UndercutOptions<double>{.tolerance_rad = 1e-6});
    rep.undercut_area_mm2 = S(uc.area_mm2);
  }
  const auto num = [](double v) { return std::to_string(v); };
  if (rep.undercut_area_mm2 > 0) rep.warnings.push_back("undercut along the insertion axis: " + num(double(rep.undercut_area_mm2)) + " mm²");
  if (std::abs(double(rep.convergence_deg) - double(opt.convergence_deg)) > 1)
    rep.warnings.push_back("convergence " + num(double(rep.convergence_deg)) + "° differs from the requested " + num(double(opt.convergence_deg)) + "° by more than 1°");
  if (double(rep.min_axial_reduction_mm) < a_red - 1e-3)
    rep.warnings.push_back("axial reduction " + num(double(rep.min_axial_reduction_mm)) + " mm is below the requested " + num(a_red) + " mm");
  if (rep.raised_occlusal_fraction > 0)
    rep.warnings.push_back(num(100 * double(rep.raised_occlusal_fraction)) + "% of the occlusal samples are raised to keep a " + num(min_wall) + " mm axial wall above a high margin");
  if (double(rep.min_occlusal_reduction_mm) < o_red - 1e-3)
    rep.warnings.push_back("occlusal reduction " + num(double(rep.min_occlusal_reduction_mm)) + " mm is below the requested " + num(o_red) + " mm");
  if (rep.outside_vertices > 0) rep.warnings.push_back(std::to_string(rep.outside_vertices) + " prepared vertices lie outside the unprepared tooth");
  if (!rep.thin_points_S.empty())
    rep.warnings.push_back(std::to_string(rep.thin_points_S.size()) + " axial-wall points are closer than " + num(double(opt.min_remaining_mm)) + " mm to the long axis (thin remaining structure)");
  if (!opt.neighbours_S.empty() && rep.min_neighbour_clearance_mm < opt.neighbour_clearance_mm)
    rep.warnings.push_back("the finishing line's footprint comes within " + num(double(rep.min_neighbour_clearance_mm)) + " mm of a neighbour's (requested " + num(double(opt.neighbour_clearance_mm)) +
                           " mm; negative: overlap) even with the margin at the cervical end there: a bur kept inside it can touch the neighbour");
  if (rep.occlusal_clearance_mm < opt.min_remaining_mm)
    rep.warnings.push_back("the occlusal surface is only " + num(double(rep.occlusal_clearance_mm)) + " mm above the margin");

  // ---- Outputs in S.
  out.prepared_S.V.resize(P.V.rows(), 3);
  for (Eigen::Index i = 0; i < P.V.rows(); ++i) out.prepared_S.V.row(i) = (X_SD * Eigen::Vector3d(P.V.row(i).transpose())).transpose().template cast<S>();
  out.prepared_S.F = P.F;
  out.finishing_line_S.resize(nt, 3);
  out.line_angle_S.resize(nt, 3);
  for (int j = 0; j < nt; ++j) {
    out.finishing_line_vertices.push_back(j * L);
    out.finishing_line_S.row(j) = out.prepared_S.V.row(Eigen::Index(j) * L);
    out.line_angle_S.row(j) = out.prepared_S.V.row(Eigen::Index(j) * L + prof[std::size_t(j)].fillet_mid);
  }
  out.ok = true;
  return out;
}

}  // namespace toothprep
