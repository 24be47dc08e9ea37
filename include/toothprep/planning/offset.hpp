#pragma once
/// \file
/// Robust inward offset of a closed loop (the finishing line) in the tooth frame's XY plane, with the
/// heights re-attached: the first axial layer and the safety boundary of adjacent-teeth protection.
///
/// The XY projection is offset with Clipper (libpolyclipping, `ClipperOffset`) on integer
/// coordinates: `scale_per_mm` units per millimetre (default 1e6, i.e. 1 nm per unit, exact to
/// ±0.5e-6 mm per coordinate; a tooth of ±20 mm uses ±2e7 units, far inside Clipper's 64-bit range).
/// Concave corners of the input become circular arcs of the offset distance, drawn to within
/// `arc_tolerance_mm` (the arc chords lie at most that much closer to the input than the distance).
/// Clipper resolves the self-intersections that a naive offset makes at tight curves and narrow
/// necks, so no part of the result comes closer to the input than the offset distance; where the
/// offset splits the region the largest piece is kept (and the count reported).

#include <polyclipping/clipper.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/planning/detail/polar.hpp"

namespace toothprep {

template <class S>
struct OffsetOptions {
  double scale_per_mm = 1e6;        ///< Clipper integer units per mm
  double arc_tolerance_mm = 1e-5;   ///< maximum sagitta of the arc chords at concave corners
  /// Centre of the rays along which heights are re-attached (the tooth frame's axis), tooth frame XY.
  Vec2<S> centre = Vec2<S>::Zero();
};

template <class S>
struct OffsetResult {
  bool ok = false;            ///< false: the offset vanished (the region is narrower than 2·distance)
  MatX3<S> loop;              ///< #P×3, counter-clockwise seen from +z, first point not repeated
  double area_mm2 = 0;        ///< area enclosed by `loop`
  int pieces = 0;             ///< outer polygons Clipper produced; >1 means the region was split
  std::string reason;         ///< why `ok` is false
};

/// Offsets the closed loop P (#P×3 in the tooth frame, either orientation, self-overlapping XY
/// projections allowed: the footprint is their non-zero union) inward by `distance_mm` ≥ 0 in XY and
/// gives each vertex of the result the height of P where the ray from `centre` through that vertex
/// crosses P (outermost crossing; the XY-nearest point of P when the ray misses). Throws InputError
/// for fewer than 3 points, a non-finite coordinate or a negative distance.
template <class S>
OffsetResult<S> offset_loop_inward(const MatX3<S>& P, S distance_mm, const OffsetOptions<S>& opt = {}) {
  if (P.rows() < 3) throw InputError("offset_loop_inward: the loop has fewer than 3 points");
  if (!P.allFinite()) throw InputError("offset_loop_inward: the loop has a non-finite coordinate");
  if (!(distance_mm >= 0)) throw InputError("offset_loop_inward: negative or NaN offset distance");
  const double sc = opt.scale_per_mm;
  ClipperLib::Path path;
  path.reserve(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    path.emplace_back(static_cast<ClipperLib::cInt>(std::llround(double(P(i, 0)) * sc)),
                      static_cast<ClipperLib::cInt>(std::llround(double(P(i, 1)) * sc)));
  ClipperLib::Paths clean;
  ClipperLib::SimplifyPolygon(path, clean, ClipperLib::pftNonZero);
  OffsetResult<S> res;
  if (clean.empty()) {
    res.reason = "the finishing line encloses no area in the tooth frame's XY plane";
    return res;
  }
  ClipperLib::ClipperOffset co(2.0, opt.arc_tolerance_mm * sc);
  co.AddPaths(clean, ClipperLib::jtRound, ClipperLib::etClosedPolygon);
  ClipperLib::Paths out;
  co.Execute(out, -double(distance_mm) * sc);
  double best_area = 0;
  const ClipperLib::Path* best = nullptr;
  for (const auto& q : out) {
    const double a = ClipperLib::Area(q);
    if (a > 0) ++res.pieces;
    if (a > best_area) {
      best_area = a;
      best = &q;
    }
  }
  if (!best || best->size() < 3) {
    res.reason = "the offset by " + std::to_string(double(distance_mm)) + " mm vanishes: the footprint is narrower than twice that";
    return res;
  }
  res.ok = true;
  res.area_mm2 = best_area / (sc * sc);
  res.loop.resize(static_cast<Eigen::Index>(best->size()), 3);
  const Eigen::Vector2d c = opt.centre.template cast<double>();
  for (std::size_t k = 0; k < best->size(); ++k) {
    const Eigen::Vector2d q(double((*best)[k].X) / sc, double((*best)[k].Y) / sc);
    double z = 0;
    const Eigen::Vector2d v = q - c;
    std::optional<planning::detail::RayCrossing> hit;
    if (v.norm() > 1e-12) hit = planning::detail::outermost_crossing(P, c, v.normalized());
    if (hit) z = hit->z;
    else z = planning::detail::nearest_xy(P, q).first.z();
    const auto r = static_cast<Eigen::Index>(k);
    res.loop(r, 0) = S(q.x());
    res.loop(r, 1) = S(q.y());
    res.loop(r, 2) = S(z);
  }
  return res;
}

}  // namespace toothprep
