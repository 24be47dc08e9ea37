#pragma once
/// \file
/// The `Toolpath` type every later stage reads: planning writes it, yaw framing fills its yaw, the
/// simulation sweeps it, the executor follows it and the files (`toolpath_io.hpp`) store it.

#include <cstddef>
#include <string_view>
#include <vector>

#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/tooth_kind.hpp"

namespace toothprep {

/// Stages of a plan, in the order a preparation runs them; `link` joins stages.
enum class Segment { entry, prefinishing, axial, transition, occlusal, exit, link };

inline std::string_view to_string(Segment s) {
  switch (s) {
    case Segment::entry: return "entry";
    case Segment::prefinishing: return "prefinishing";
    case Segment::axial: return "axial";
    case Segment::transition: return "transition";
    case Segment::occlusal: return "occlusal";
    case Segment::exit: return "exit";
    case Segment::link: return "link";
  }
  return "unknown";
}

/// One cutter location. The bur axis is the tooth frame's +z throughout (the paper keeps the tool
/// axis constant), so it is not stored per point.
template <class S>
struct ToolpathPoint {
  Vec3<S> p_T = Vec3<S>::Zero();      ///< centre of the bur tip, tooth frame, mm
  Vec3<S> yaw_T = Vec3<S>::Zero();    ///< handpiece y axis in the tooth frame; zero until yaw framing
  Segment segment = Segment::link;
  S feed_mm_s = 0;                     ///< feed used to reach this point from the previous one
  S time_s = 0;                        ///< cumulative time at arrival
  int layer = -1;                      ///< layer or ring index within its segment, -1 where none
  /// True where the point is a cutter location found by contact with the design (push- or
  /// drop-cutter: the cutter touches the design there); false for interpolated, lifted and link points.
  bool contact = false;
};

/// Why a cutting point cuts into the design (see `ProtectionPoint`).
enum class ProtectionCause {
  /// The footprint rule: the cutter is kept inside the first layer (the finishing line offset by the
  /// cutter radius) or the layer beneath, where the design reaches further out (a shoulder narrower
  /// than the bur, a wall bulging past the layer beneath).
  footprint,
  /// An obstacle (a neighbouring tooth, the gingiva, the cheek) reaches over the footprint seen along
  /// the tool axis: the point was pulled inward along its ray until the bur keeps the clearance.
  neighbour,
};

inline std::string_view to_string(ProtectionCause c) {
  switch (c) {
    case ProtectionCause::footprint: return "footprint";
    case ProtectionCause::neighbour: return "neighbour";
  }
  return "unknown";
}

/// A cutter location where the cutter cuts into the design to protect what lies outside it: the
/// paper's trade of conformity for protection, with its depth and its cause.
template <class S>
struct ProtectionPoint {
  std::size_t index = 0;     ///< into Toolpath::points
  S penetration_mm = 0;      ///< how far the design reaches into the bur there (radial overlap depth)
  ProtectionCause cause = ProtectionCause::footprint;
};

template <class S>
struct Toolpath {
  ToothKind tooth = ToothKind::molar;
  CutterSpec cutter;
  Isometry3<S> X_ST = Isometry3<S>::Identity();   ///< tooth frame in the scan (input mesh) frame
  Vec3<S> safe_point_T = Vec3<S>::Zero();         ///< entry and exit point above the tooth
  std::vector<ToolpathPoint<S>> points;
  std::vector<ProtectionPoint<S>> protection_points;

  /// Bur axis in the scan frame (unit, from the tip toward the shank).
  Vec3<S> axis_S() const { return X_ST.linear().col(2); }
  /// Tip centre of point i in the scan frame.
  Vec3<S> p_S(std::size_t i) const { return X_ST * points[i].p_T; }
  /// Total planned time, s.
  S total_time_s() const { return points.empty() ? S(0) : points.back().time_s; }
};

}  // namespace toothprep
