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
#include "toothprep/design/insertion_axis.hpp"
#include "toothprep/design/long_axis.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

namespace design::detail {

/// Moves every profile point (but the finishing line's) that lies outside the unprepared tooth
/// straight toward an anchor inside it — the axis point at height `z_anchor` — until it is 0.01 mm
/// inside, then keeps each profile's radius non-increasing from the finishing line on (no
/// undercut). Returns the number of points moved (0 if the anchor is not inside the tooth).
inline int pull_profiles_inside(const CrownFrame& fr, CrownWalls& walls, double z_anchor) {
  const auto outside = [&](const Eigen::Vector3d& x, double margin) {
    const auto cp = fr.tree.closest_point(x);
    const double side = (x - cp.point).dot(fr.ug.N.row(cp.face).transpose());
    return side > 0 || std::sqrt(cp.sq_distance) < margin;
  };
  const Eigen::Vector3d anchor(0, 0, z_anchor);
  if (outside(anchor, 0.01)) return 0;
  int moved = 0;
  for (int j = 0; j < fr.num_angles(); ++j) {
    Profile& p = walls.prof[std::size_t(j)];
    bool changed = false;
    for (std::size_t i = 1; i < p.pts.size(); ++i) {
      P2& q = p.pts[i];
      if (!outside(fr.point(j, q.r, q.z), 0.0)) continue;
      // Bisection on the segment from the anchor (t = 0, inside) to the point (t = 1, outside).
      const P2 from{0.0, z_anchor};
      double lo = 0, hi = 1;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (outside(fr.point(j, from.r + mid * (q.r - from.r), from.z + mid * (q.z - from.z)), 0.01) ? hi : lo) = mid;
      }
      q = P2{from.r + lo * (q.r - from.r), from.z + lo * (q.z - from.z)};
      changed = true;
      ++moved;
    }
    if (changed)
      for (std::size_t i = 1; i < p.pts.size(); ++i) p.pts[i].r = std::min(p.pts[i].r, p.pts[i - 1].r);
  }
  return moved;
}

/// The stages on one insertion axis (unit `z_ax`): frame, margin, occlusal, walls, mesh, report.
/// Returns the design with ok = false and the stage's reason when a stage fails, or when a vertex of
/// the design lies outside the unprepared tooth.
template <TriangleMesh M, class S>
CrownDesign<S> design_on_axis(const M& crown_S, const Topology& topo, const Eigen::Vector3d& z_ax, const CrownDesignOptions<S>& opt) {
  CrownDesign<S> out;
  auto& rep = out.report;
  const auto fail = [&](std::string why) {
    out.ok = false;
    out.reason = std::move(why);
    return out;
  };
  const CrownFrame fr = make_crown_frame(crown_S, z_ax, topo, opt.angular_samples);
  out.X_SD = fr.X_SD.cast<S>();
  out.insertion_axis_S = z_ax.cast<S>();

  const CrownMargin mg = design_margin(fr, opt);
  if (!mg.failure.empty()) return fail(mg.failure);
  if (!opt.margin_S) {
    rep.min_margin_height_mm = S(mg.min_height_mm);
    rep.max_margin_height_mm = S(mg.max_height_mm);
    if (!opt.neighbours_S.empty()) rep.max_margin_lowering_mm = S(mg.max_lowering_mm);
  }
  if (!opt.neighbours_S.empty()) rep.min_neighbour_clearance_mm = S(mg.min_neighbour_clearance_mm);

  const CrownOcclusal oc = design_occlusal(fr, mg, opt);
  if (!oc.failure.empty()) return fail(oc.failure);
  rep.occlusal_clearance_mm = S(oc.clearance_mm);

  CrownWalls walls = design_walls(fr, mg, oc, opt);
  if (!walls.failure.empty()) return fail(walls.failure);

  TriMesh<double> P = profile_mesh(fr, walls, oc.apex_z);
  const CrownDesignReport<S> before = rep;
  measure_crown_design(fr, mg, oc, walls, P, opt, rep);
  if (rep.outside_vertices > 0 && rep.max_outside_mm <= opt.max_pull_in_mm) {
    // A few profile points just outside the tooth (where its surface dips between two half-planes'
    // rays, or a narrow cervical end): pulled inside, never outward, so no vertex leaves the tooth.
    const int pulled = pull_profiles_inside(fr, walls, 0.5 * (mg.zm_max + oc.apex_z));
    const S was = rep.max_outside_mm;
    P = profile_mesh(fr, walls, oc.apex_z);
    rep = before;
    measure_crown_design(fr, mg, oc, walls, P, opt, rep);
    rep.warnings.push_back(std::to_string(pulled) + " prepared vertices (up to " + std::to_string(double(was)) +
                            " mm outside the unprepared tooth) were pulled 0.01 mm inside it, toward the core of the crown");
  }
  crown_design_warnings(opt, rep);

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
  if (rep.outside_vertices > 0)
    return fail(std::to_string(rep.outside_vertices) + " prepared vertices would lie outside the unprepared tooth (up to " + std::to_string(double(rep.max_outside_mm)) +
                " mm): the tooth is too small or too thin along this axis for the reductions");
  out.ok = true;
  return out;
}

}  // namespace design::detail

/// Designs a full-crown preparation on `unprepared_S` (a crown closed or open at the cervical end,
/// or a whole tooth with roots; scan frame). Throws InputError for bad options or a bad mesh (see
/// the file comment); geometric failures come back with ok = false and the reason.
///
/// 1. Validate (`validate_crown_input`).
/// 2. Clinical crown (`find_clinical_crown`): a whole tooth is cut at its cervical line and designed
///    on the crown above it; if no cervical line is found the design is refused.
/// 3. Insertion axis: `insertion_axis_S` if given; else, with neighbours or an occlusal normal, the
///    search of `choose_insertion_axis` (the axis nearest the reference along which the finishing
///    line's footprint clears the neighbours), designs being tried on its best-ranked axes (up to
///    `axis_search.max_designs`) until one succeeds; else the long axis (`estimate_long_axis`, or a
///    whole tooth's).
/// 4. The stages on that axis (design/detail/crown_*.hpp): frame (`make_crown_frame`), margin
///    (`design_margin`), occlusal (`design_occlusal`), wall profile (`design_walls`), mesh
///    (`profile_mesh`), report (`measure_crown_design`, `crown_design_warnings`).
/// A design with a vertex outside the unprepared tooth is never returned (ok = false).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
CrownDesign<S> design_crown_preparation(const M& unprepared_S, const CrownDesignOptions<S>& opt = {}) {
  namespace dd = design::detail;
  const Topology topo_in = dd::validate_crown_input(unprepared_S, opt);
  if (opt.occlusal_normal_S && !(opt.occlusal_normal_S->allFinite() && opt.occlusal_normal_S->norm() > 0))
    dd::design_input_error("the occlusal normal must be finite and non-zero");
  ClinicalCrown<S> cc = find_clinical_crown<S>(unprepared_S, opt.clinical_crown);
  const auto finish = [&](CrownDesign<S> d, InsertionAxis<S> axis) {
    axis.axis_S = d.insertion_axis_S;
    d.axis = std::move(axis);
    if (opt.occlusal_normal_S) d.axis_to_occlusal_normal_deg = S(dd::angle_deg(d.insertion_axis_S.template cast<double>(), opt.occlusal_normal_S->template cast<double>()));
    if (d.ok && d.axis.source == "searched" && !opt.neighbours_S.empty() && !d.axis.clears && d.report.min_neighbour_clearance_mm < opt.neighbour_clearance_mm)
      d.report.warnings.push_back("no insertion axis within " + std::to_string(double(opt.axis_search.max_tilt_deg)) + "° of " + d.axis.reference +
                                  " keeps the finishing line's footprint " + std::to_string(double(opt.neighbour_clearance_mm)) + " mm from the neighbours (best found: " +
                                  std::to_string(double(d.axis.clearance_mm)) + " mm at " + std::to_string(double(d.axis.tilt_deg)) + "°)");
    d.clinical_crown = std::move(cc);
    return d;
  };
  if (cc.whole_tooth && !cc.found) {
    CrownDesign<S> d;
    d.reason = "a whole tooth (crown and roots) whose crown could not be found: " + cc.reason;
    return finish(std::move(d), InsertionAxis<S>{});
  }
  const auto run = [&](const auto& crown_S, const Topology& topo) {
    InsertionAxis<S> axis;
    if (opt.insertion_axis_S) {
      axis.source = "given";
      axis.reference_S = opt.insertion_axis_S->normalized();
      axis.reference = "the given axis";
      return finish(dd::design_on_axis(crown_S, topo, opt.insertion_axis_S->template cast<double>().normalized(), opt), axis);
    }
    if (opt.neighbours_S.empty() && !opt.occlusal_normal_S) {
      axis.source = "long axis";
      axis.reference = "the tooth's long axis";
      const Eigen::Vector3d z = cc.found ? Eigen::Vector3d(cc.long_axis_S.template cast<double>()) : Eigen::Vector3d(estimate_long_axis<M, S>(unprepared_S, opt.tooth).template cast<double>());
      axis.reference_S = z.cast<S>();
      return finish(dd::design_on_axis(crown_S, topo, z, opt), axis);
    }
    std::optional<Vec3<S>> fallback;
    if (cc.found) fallback = robust_long_axis<M, S>(unprepared_S, opt.neighbours_S, opt.tooth);
    axis = choose_insertion_axis(crown_S, opt, fallback, cc.found ? std::optional<Vec3<S>>(cc.long_axis_S) : std::optional<Vec3<S>>());
    std::vector<AxisCandidate<S>> tries = axis.ranked;
    if (tries.empty()) tries.push_back({axis.reference_S, S(0), -std::numeric_limits<S>::infinity()});
    CrownDesign<S> first;
    int n = 0;
    for (const auto& c : tries) {
      if (n >= opt.axis_search.max_designs) break;
      ++n;
      CrownDesign<S> d = dd::design_on_axis(crown_S, topo, c.axis_S.template cast<double>().normalized(), opt);
      if (d.ok) {
        axis.tilt_deg = c.tilt_deg;
        axis.clearance_mm = c.clearance_mm;
        axis.designs_tried = n;
        if (n > 1) d.report.warnings.push_back("the design failed on the " + std::to_string(n - 1) + " better-ranked insertion axis/axes (" + first.reason + "); designed on the next");
        return finish(std::move(d), axis);
      }
      if (n == 1) first = std::move(d);
    }
    axis.designs_tried = n;
    if (n > 1) first.reason += " (and on the " + std::to_string(n - 1) + " next-ranked insertion axes)";
    return finish(std::move(first), axis);
  };
  if (cc.found) {
    const Topology topo = dd::validate_crown_input(cc.crown_S, [&] {
      CrownDesignOptions<S> o = opt;
      o.insertion_axis_S.reset();
      return o;
    }());
    return run(cc.crown_S, topo);
  }
  return run(unprepared_S, topo_in);
}

}  // namespace toothprep
