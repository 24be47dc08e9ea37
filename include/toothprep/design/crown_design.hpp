#pragma once
/// \file
/// The options, report and result of `design_crown_preparation` (design/prepare_crown.hpp), shared by
/// its stages (design/detail/crown_*.hpp). Frames: S = the scan frame of the input; D = the design
/// frame (z = insertion axis, origin on the axis at the cervical end). Millimetres and radians.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/tolerances.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/design/clinical_crown.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// Options of the insertion-axis search (`choose_insertion_axis`, design/insertion_axis.hpp).
template <class S>
struct InsertionAxisOptions {
  /// The direction to stay near (any length; occlusal). Unset: the design's `occlusal_normal_S`,
  /// else the tooth's long axis (a whole tooth's averaged with its neighbours', `robust_long_axis`).
  std::optional<Vec3<S>> reference_S = {};
  std::string reference = {};       ///< words for the reference in reports (default: what it is)
  S max_tilt_deg = S(20);           ///< the search cone's half-angle about the reference, [0, 80)
  S tilt_step_deg = S(2.5);         ///< ring spacing (and about the azimuth spacing along a ring)
  /// Sought above the design's `neighbour_clearance_mm`: the search samples fewer half-planes than
  /// the design, so its clearance is a little optimistic.
  S clearance_margin_mm = S(0.03);
  int angular_samples = 72;         ///< half-planes of each evaluation (≥ 16)
  int max_designs = 4;              ///< designs tried on the best-ranked axes until one succeeds (≥ 1)
};

/// One evaluated candidate axis of the search.
template <class S>
struct AxisCandidate {
  Vec3<S> axis_S = Vec3<S>::UnitZ();  ///< unit, occlusal, scan frame
  S tilt_deg = 0;                     ///< from the reference
  S clearance_mm = 0;                 ///< footprint clearance from the neighbours (2 when ≥ 2 mm)
};

/// The insertion axis used and how it was found.
template <class S>
struct InsertionAxis {
  Vec3<S> axis_S = Vec3<S>::UnitZ();       ///< unit, occlusal, scan frame
  /// "given" (the caller's), "searched" (clears the neighbours near the reference) or "long axis"
  /// (no neighbours and no occlusal normal: the tooth's long axis from its shape).
  std::string source = "long axis";
  Vec3<S> reference_S = Vec3<S>::UnitZ();  ///< the direction searched about (unit, occlusal)
  std::string reference;                   ///< what it is, in words
  S tilt_deg = 0;                          ///< angle between the axis and the reference
  /// The direction the search prefers within the cone: the tooth's own long axis (unit, occlusal).
  Vec3<S> preferred_S = Vec3<S>::UnitZ();
  /// Footprint clearance along the axis at the search's sampling (+inf: no neighbours).
  S clearance_mm = std::numeric_limits<S>::infinity();
  bool clears = true;                      ///< the search found an axis clearing the neighbours
  int designs_tried = 1;                   ///< designs made until one succeeded
  std::vector<AxisCandidate<S>> ranked;    ///< every evaluated candidate, best first
};

/// Parameters of a full-crown preparation design. Defaults: the paper's clinical values.
template <class S>
struct CrownDesignOptions {
  ToothKind tooth = ToothKind::molar;
  /// Insertion axis in S (any length; its sign points occlusally). Unset: with neighbours (or an
  /// occlusal normal), the axis that clears the neighbours nearest the reference (`axis_search`);
  /// else the tooth's long axis from its shape (`estimate_long_axis`, or a whole tooth's long axis).
  std::optional<Vec3<S>> insertion_axis_S = {};
  /// The occlusal-plane normal of the arch (occlusal side), when known (`DentalArch::occlusal_S`):
  /// the reference the insertion axis is searched about, and reported against.
  std::optional<Vec3<S>> occlusal_normal_S = {};
  InsertionAxisOptions<S> axis_search = {};
  /// A whole tooth (crown and roots) is cut at its cervical line and designed on its crown
  /// (`find_clinical_crown`); `mode = crown` designs on the input as it is.
  ClinicalCrownOptions<S> clinical_crown = {};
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
  /// The footprint clearance sought: the plan gate's bur clearance (0.05 mm, `toothprep plan
  /// --bur-clearance`) plus 0.03 mm for the planner's sampling of the footprint.
  S neighbour_clearance_mm = S(0.08);
  S line_angle_radius_mm = S(0.5);   ///< fillet radius of the occluso-axial line angle (0: sharp)
  S min_remaining_mm = S(0.5);       ///< warn where the stump is thinner than this about the axis
  /// Prepared vertices at most this far outside the unprepared tooth are pulled 0.01 mm inside it
  /// (toward the axis, warned); a design with any further outside is refused (ok = false).
  S max_pull_in_mm = S(0.2);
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
  /// Prepared vertices (off the finishing line) outside the unprepared tooth: a design with any is
  /// refused (ok = false), so this is 0 on every returned design.
  int outside_vertices = 0;
  S max_outside_mm = 0;                      ///< how far the worst of them lies outside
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
  InsertionAxis<S> axis;                      ///< how the insertion axis was chosen
  /// Angle between the insertion axis and `occlusal_normal_S` (when given), degrees.
  std::optional<S> axis_to_occlusal_normal_deg;
  /// The clinical-crown search on the input: `found` when a whole tooth was cut at its cervical line
  /// and the design made on `clinical_crown.crown_S`.
  ClinicalCrown<S> clinical_crown;
  CrownDesignReport<S> report;
};

}  // namespace toothprep
