#pragma once
/// \file
/// `choose_insertion_axis`: the path of insertion (withdrawal) of a crown preparation, chosen so that
/// the finishing line's footprint along it clears the neighbours' contact bulges, near a reference
/// direction: the arch's occlusal-plane normal when the arch is known, else the tooth's long axis
/// (a whole tooth's averaged with its neighbours', `robust_long_axis`).
///
/// Why: the planner keeps the bur inside the finishing line's footprint along the insertion axis, so a
/// neighbour whose footprint along that axis enters it is cut. The footprint is measured as the
/// design does it (design/detail/crown_margin.hpp: the margin slope-limited and lowered locally toward
/// the cervical end where a neighbour comes close, then the exact 2D distance between the finishing
/// line's footprint and the neighbours' faces above the lowest cervical end). Tilting the axis moves a
/// neighbour's bulge (≈ 3–5 mm above the margin) across the footprint by its height × tan(tilt).
///
/// Search: candidates on rings about the reference (every `tilt_step_deg` up to `max_tilt_deg`, about
/// one per `tilt_step_deg` of arc), plus the preferred direction — the tooth's own long axis, for a
/// crown cut from a scan the normal of its cervical cut, along which the margin is flattest and the
/// design keeps the most occlusal room — brought into the cone. They are evaluated in order of their
/// angle to the preferred direction, and the first that clears `neighbour_clearance_mm` +
/// `clearance_margin_mm` wins: the axis nearest the tooth's own long axis, within the cone about the
/// reference, along which the finishing line clears the neighbours. The search goes on until
/// `max_designs` candidates clear, so a caller whose design fails on the first can try the next. If
/// none clears, the candidate with the largest clearance wins and `clears` is false. Candidates on
/// which no margin can be found (rays miss the tooth) or whose axis misses the occlusal surface are
/// skipped.
///
/// Frames: every direction is in the scan frame S, unit, pointing occlusally. Degrees for the angles.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/design/clinical_crown.hpp"
#include "toothprep/design/crown_design.hpp"
#include "toothprep/design/detail/crown_frame.hpp"
#include "toothprep/design/detail/crown_margin.hpp"
#include "toothprep/design/long_axis.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"

namespace toothprep {

namespace design::detail {

/// A unit vector at `tilt` rad from unit `ref`, at azimuth `az` about it.
inline Eigen::Vector3d tilted(const Eigen::Vector3d& ref, double tilt, double az) {
  const Eigen::Vector3d e1 = ref.unitOrthogonal(), e2 = ref.cross(e1);
  return (std::cos(tilt) * ref + std::sin(tilt) * (std::cos(az) * e1 + std::sin(az) * e2)).normalized();
}

inline double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / std::numbers::pi;
}

/// The footprint clearance of the finishing line along unit `axis` (as the design's margin stage
/// finds it), or nullopt if no margin can be made there or the axis misses the occlusal surface.
template <TriangleMesh M, class S>
std::optional<double> footprint_clearance_along(const M& crown_S, const Topology& topo, const Eigen::Vector3d& axis, const CrownDesignOptions<S>& opt, int samples) {
  const CrownFrame fr = make_crown_frame(crown_S, axis, topo, samples);
  const auto hit = fr.tree.ray(Eigen::Vector3d(0, 0, fr.zmax + 1), Eigen::Vector3d(0, 0, -1), fr.zmax + 2);
  if (!hit.hit || !(std::abs(fr.ug.N(hit.face, 2)) >= 0.5)) return std::nullopt;
  const CrownMargin mg = design_margin(fr, opt);
  if (!mg.failure.empty()) return std::nullopt;
  return mg.min_neighbour_clearance_mm;
}

}  // namespace design::detail

/// A tooth's long axis from its shape (unit, toward the crown): a whole tooth's (the largest spread,
/// `find_clinical_crown`), else a crown's (`estimate_long_axis`).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
Vec3<S> tooth_long_axis(const M& tooth_S, ToothKind kind) {
  const ClinicalCrown<S> cc = find_clinical_crown<S>(tooth_S);
  if (cc.whole_tooth) return cc.long_axis_S;
  return estimate_long_axis<M, S>(tooth_S, kind);
}

/// The long axis of a whole tooth (crown and roots) for a reference direction: its own
/// (`tooth_long_axis`) averaged with its neighbours' (each turned to agree with it), unit, occlusal.
/// Neighbours are taken to be of the tooth's kind. Used for whole teeth only: on crowns cut from a
/// scan the average follows the neighbours' cervical caps and leans further from the arch's
/// occlusal normal than the tooth's own estimate (lower arch of tests/data/real/sjtu-case0-arch,
/// premolars to incisors: 35.5° against 26.1° on average).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
Vec3<S> robust_long_axis(const M& tooth_S, const std::vector<TriMesh<S>>& neighbours_S, ToothKind kind) {
  const Eigen::Vector3d own = tooth_long_axis<M, S>(tooth_S, kind).template cast<double>();
  Eigen::Vector3d sum = own;
  for (const auto& n : neighbours_S) {
    Eigen::Vector3d a = tooth_long_axis(n, kind).template cast<double>();
    if (a.dot(own) < 0) a = -a;
    sum += a;
  }
  return sum.normalized().cast<S>();
}

/// Chooses the insertion axis of `crown_S` (closed, or open at the cervical end) between
/// `design.neighbours_S` (see the file comment), with the search options `design.axis_search` and
/// the design's margin parameters (margin height, slope limit, clearance; its axis and sampling are
/// ignored). The reference: `axis_search.reference_S`, else `design.occlusal_normal_S`, else
/// `reference_S_fallback` when given (e.g. a whole tooth's long axis), else `tooth_long_axis`. The
/// preferred direction: `preferred_S`, else `tooth_long_axis(crown_S)`. Without neighbours the
/// reference is returned (nothing to clear). InputError for bad options or a bad mesh.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
InsertionAxis<S> choose_insertion_axis(const M& crown_S, const CrownDesignOptions<S>& design, const std::optional<Vec3<S>>& reference_S_fallback = {},
                                       const std::optional<Vec3<S>>& preferred_S = {}) {
  using std::numbers::pi;
  namespace dd = design::detail;
  const InsertionAxisOptions<S>& opt = design.axis_search;
  if (!(opt.max_tilt_deg >= 0 && opt.max_tilt_deg < 80)) throw InputError("choose_insertion_axis: axis_search.max_tilt_deg must be in [0, 80)");
  if (!(opt.tilt_step_deg > 0)) throw InputError("choose_insertion_axis: axis_search.tilt_step_deg must be positive");
  if (opt.angular_samples < 16) throw InputError("choose_insertion_axis: axis_search.angular_samples must be >= 16");
  if (opt.max_designs < 1) throw InputError("choose_insertion_axis: axis_search.max_designs must be >= 1");
  for (const auto* r : {&opt.reference_S, &design.occlusal_normal_S, &reference_S_fallback, &preferred_S})
    if (*r && !((*r)->allFinite() && (*r)->norm() > 0)) throw InputError("choose_insertion_axis: a reference direction must be finite and non-zero");
  CrownDesignOptions<S> o = design;
  o.insertion_axis_S.reset();
  const Topology topo = dd::validate_crown_input(crown_S, o);
  InsertionAxis<S> out;
  out.source = "searched";
  Eigen::Vector3d ref;
  if (opt.reference_S) {
    ref = opt.reference_S->template cast<double>().normalized();
    out.reference = opt.reference.empty() ? "the given reference direction" : opt.reference;
  } else if (design.occlusal_normal_S) {
    ref = design.occlusal_normal_S->template cast<double>().normalized();
    out.reference = opt.reference.empty() ? "the occlusal-plane normal" : opt.reference;
  } else if (reference_S_fallback) {
    ref = reference_S_fallback->template cast<double>().normalized();
    out.reference = opt.reference.empty() ? "the tooth's long axis" : opt.reference;
  } else {
    ref = tooth_long_axis<M, S>(crown_S, design.tooth).template cast<double>();
    out.reference = opt.reference.empty() ? "the tooth's long axis" : opt.reference;
  }
  out.reference_S = ref.cast<S>();
  out.axis_S = ref.cast<S>();
  if (design.neighbours_S.empty()) {
    out.ranked.push_back({out.axis_S, S(0), std::numeric_limits<S>::infinity()});
    return out;
  }
  // The preferred direction, brought into the cone.
  Eigen::Vector3d pref = preferred_S ? Eigen::Vector3d(preferred_S->template cast<double>().normalized()) : Eigen::Vector3d(tooth_long_axis(crown_S, design.tooth).template cast<double>());
  if (pref.dot(ref) < 0) pref = -pref;
  const double max_tilt = double(opt.max_tilt_deg), step = double(opt.tilt_step_deg);
  out.preferred_S = pref.cast<S>();
  {
    const double a = dd::angle_deg(pref, ref);
    if (a > max_tilt) {
      const Eigen::Vector3d w = (pref - pref.dot(ref) * ref).normalized();
      pref = (std::cos(max_tilt * pi / 180) * ref + std::sin(max_tilt * pi / 180) * w).normalized();
    }
  }
  struct Cand {
    Eigen::Vector3d a;
    double tilt, to_pref;
  };
  std::vector<Cand> cands{{ref, 0.0, dd::angle_deg(ref, pref)}, {pref, dd::angle_deg(pref, ref), 0.0}};
  for (int ring = 1; ring * step <= max_tilt + 1e-9; ++ring) {
    const double tilt = ring * step;
    const int n = std::max(6, static_cast<int>(std::ceil(2 * pi * tilt / step)));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d a = dd::tilted(ref, tilt * pi / 180, 2 * pi * k / n);
      cands.push_back({a, tilt, dd::angle_deg(a, pref)});
    }
  }
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) { return x.to_pref != y.to_pref ? x.to_pref < y.to_pref : x.tilt < y.tilt; });
  const double target = double(design.neighbour_clearance_mm) + double(opt.clearance_margin_mm);
  std::vector<AxisCandidate<S>> clear, short_;
  for (const Cand& c : cands) {
    if (int(clear.size()) >= opt.max_designs) break;
    const auto v = dd::footprint_clearance_along(crown_S, topo, c.a, o, opt.angular_samples);
    if (!v) continue;
    (*v >= target ? clear : short_).push_back({c.a.template cast<S>(), S(c.tilt), S(*v)});
  }
  std::stable_sort(short_.begin(), short_.end(), [](const AxisCandidate<S>& a, const AxisCandidate<S>& b) { return a.clearance_mm > b.clearance_mm; });
  out.ranked = clear;
  out.ranked.insert(out.ranked.end(), short_.begin(), short_.end());
  if (out.ranked.empty()) {
    // No candidate gives a margin: the reference; the design reports why.
    out.clears = false;
    out.clearance_mm = -std::numeric_limits<S>::infinity();
    return out;
  }
  out.axis_S = out.ranked.front().axis_S;
  out.tilt_deg = out.ranked.front().tilt_deg;
  out.clearance_mm = out.ranked.front().clearance_mm;
  out.clears = !clear.empty();
  return out;
}

}  // namespace toothprep
