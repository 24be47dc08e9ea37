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

#include <string>
#include <utility>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/design/crown_design.hpp"
#include "toothprep/design/detail/crown_frame.hpp"
#include "toothprep/design/detail/crown_margin.hpp"
#include "toothprep/design/detail/crown_mesh.hpp"
#include "toothprep/design/detail/crown_occlusal.hpp"
#include "toothprep/design/detail/crown_report.hpp"
#include "toothprep/design/detail/crown_walls.hpp"
#include "toothprep/design/long_axis.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

/// Designs a full-crown preparation on `unprepared_S` (closed, or open at the cervical end; scan frame).
/// Throws InputError for bad options or a bad mesh (see the file comment); geometric failures come back with ok = false.
///
/// The stages, each a function of design/detail/crown_*.hpp: validate (`validate_crown_input`),
/// frame (`make_crown_frame`), margin (`design_margin`), occlusal (`design_occlusal`), wall profile
/// (`design_walls`), mesh (`profile_mesh`), report (`measure_crown_design`, `crown_design_warnings`).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
CrownDesign<S> design_crown_preparation(const M& unprepared_S, const CrownDesignOptions<S>& opt = {}) {
  namespace dd = design::detail;
  const Topology topo = dd::validate_crown_input(unprepared_S, opt);
  CrownDesign<S> out;
  auto& rep = out.report;
  const auto fail = [&](std::string why) {
    out.ok = false;
    out.reason = std::move(why);
    return out;
  };
  const Eigen::Vector3d z_ax = opt.insertion_axis_S ? Eigen::Vector3d(opt.insertion_axis_S->template cast<double>().normalized())
                                                    : Eigen::Vector3d(estimate_long_axis<M, S>(unprepared_S, opt.tooth).template cast<double>());
  const dd::CrownFrame fr = dd::make_crown_frame(unprepared_S, z_ax, topo, opt.angular_samples);
  out.X_SD = fr.X_SD.cast<S>();
  out.insertion_axis_S = z_ax.cast<S>();

  const dd::CrownMargin mg = dd::design_margin(fr, opt);
  if (!mg.failure.empty()) return fail(mg.failure);
  if (!opt.margin_S) {
    rep.min_margin_height_mm = S(mg.min_height_mm);
    rep.max_margin_height_mm = S(mg.max_height_mm);
    if (!opt.neighbours_S.empty()) rep.max_margin_lowering_mm = S(mg.max_lowering_mm);
  }
  if (!opt.neighbours_S.empty()) rep.min_neighbour_clearance_mm = S(mg.min_neighbour_clearance_mm);

  const dd::CrownOcclusal oc = dd::design_occlusal(fr, mg, opt);
  if (!oc.failure.empty()) return fail(oc.failure);
  rep.occlusal_clearance_mm = S(oc.clearance_mm);

  const dd::CrownWalls walls = dd::design_walls(fr, mg, oc, opt);
  if (!walls.failure.empty()) return fail(walls.failure);

  const TriMesh<double> P = dd::profile_mesh(fr, walls, oc.apex_z);
  dd::measure_crown_design(fr, mg, oc, walls, P, opt, rep);
  dd::crown_design_warnings(opt, rep);

  // Outputs in S.
  const int nt = fr.num_angles();
  const int L = int(walls.prof[0].pts.size());
  out.prepared_S.V.resize(P.V.rows(), 3);
  for (Eigen::Index i = 0; i < P.V.rows(); ++i) out.prepared_S.V.row(i) = (fr.X_SD * Eigen::Vector3d(P.V.row(i).transpose())).transpose().template cast<S>();
  out.prepared_S.F = P.F;
  out.finishing_line_S.resize(nt, 3);
  out.line_angle_S.resize(nt, 3);
  for (int j = 0; j < nt; ++j) {
    out.finishing_line_vertices.push_back(j * L);
    out.finishing_line_S.row(j) = out.prepared_S.V.row(Eigen::Index(j) * L);
    out.line_angle_S.row(j) = out.prepared_S.V.row(Eigen::Index(j) * L + walls.prof[std::size_t(j)].fillet_mid);
  }
  out.ok = true;
  return out;
}

}  // namespace toothprep
