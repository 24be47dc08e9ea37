#pragma once
/// \file
/// Exact cutter (bur) geometry for the contact kernels: the `Cutter` concept, five concrete cutters and
/// `visit_cutter`, which maps a run-time `CutterSpec` onto them.
///
/// Every cutter is a solid of revolution about its axis (+z of the tool frame), tip at height 0, with a
/// profile R(h) ≥ 0 for heights h ∈ [0, L] (L = flute length). Only the fluted part is modelled: the shank
/// above L is not part of the cutter for contact purposes. All five profiles are concave, so each solid is
/// convex. A cutter is described exactly as a stack of at most two convex *parts*, each one of
///   - a frustum: radius r0 at h0 growing linearly to r1 at h1 (a cylinder when r0 = r1), or
///   - a toroid: every point within `tube` of the horizontal disc of radius `core` centred on the axis at
///     height `hc`, restricted to h ∈ [h0, h1] ⊂ [hc - tube, hc] (a sphere when core = 0);
/// so R(h) = core + sqrt(tube² − (h − hc)²) on a toroid part. The kernels work part by part, exactly.

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <span>
#include <string>

#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/core/error.hpp"

namespace toothprep {

enum class CutterPartKind : unsigned char { frustum, toroid };

/// One convex part of a cutter, in the tool frame (mm), heights measured from the tip.
template <class S>
struct CutterPart {
  CutterPartKind kind = CutterPartKind::frustum;
  S h0 = 0, h1 = 0;       ///< height span of the part
  S r0 = 0, r1 = 0;       ///< frustum: radius at h0 and at h1
  S core = 0, hc = 0, tube = 0;  ///< toroid: core-disc radius, its height, tube radius

  /// Profile radius at height h ∈ [h0, h1] (clamped inside the span).
  S radius(S h) const {
    h = std::clamp(h, h0, h1);
    if (kind == CutterPartKind::frustum) {
      if (r1 == r0) return r0;  // a cylinder: the common case, no division
      return h1 > h0 ? r0 + (h - h0) * (r1 - r0) / (h1 - h0) : std::max(r0, r1);
    }
    const S dz = h - hc;
    return core + std::sqrt(std::max(S(0), tube * tube - dz * dz));
  }
};

/// A cutter: scalar type, flute length, the radius at any height, the largest radius, and its parts.
template <class C>
concept Cutter = requires(const C& c, typename C::Scalar h) {
  typename C::Scalar;
  requires std::floating_point<typename C::Scalar>;
  { c.flute_length() } -> std::convertible_to<typename C::Scalar>;
  { c.max_radius() } -> std::convertible_to<typename C::Scalar>;
  { c.radius_at_height(h) } -> std::convertible_to<typename C::Scalar>;
  { c.parts() } -> std::convertible_to<std::span<const CutterPart<typename C::Scalar>>>;
};

namespace detail {
template <class S>
struct CutterBase {
  using Scalar = S;
  std::array<CutterPart<S>, 2> parts_{};
  int num_parts_ = 0;
  S flute_ = 0;

  S flute_length() const { return flute_; }
  std::span<const CutterPart<S>> parts() const { return {parts_.data(), static_cast<std::size_t>(num_parts_)}; }
  /// Profile radius at height h above the tip; 0 outside [0, L].
  S radius_at_height(S h) const {
    if (!(h >= S(0) && h <= flute_)) return S(0);
    for (int i = 0; i < num_parts_; ++i)
      if (h <= parts_[static_cast<std::size_t>(i)].h1 || i + 1 == num_parts_) return parts_[static_cast<std::size_t>(i)].radius(h);
    return S(0);
  }
  S max_radius() const { return radius_at_height(flute_); }
  void add_frustum(S h0, S h1, S r0, S r1) {
    if (!(h1 > h0)) return;
    parts_[static_cast<std::size_t>(num_parts_++)] = CutterPart<S>{CutterPartKind::frustum, h0, h1, r0, r1, 0, 0, 0};
  }
  void add_toroid(S h0, S h1, S core, S hc, S tube) {
    if (!(h1 > h0)) return;
    parts_[static_cast<std::size_t>(num_parts_++)] = CutterPart<S>{CutterPartKind::toroid, h0, h1, 0, 0, core, hc, tube};
  }
  static void require(bool ok, const char* what) {
    if (!ok) throw InputError(std::string("cutter: ") + what);
  }
};
}  // namespace detail

/// Flat-end cylinder of radius r and flute length L (the paper's SF-10: r = 0.5 mm).
template <class S>
struct FlatEndCutter : detail::CutterBase<S> {
  S r;
  FlatEndCutter(S radius_mm, S flute_length_mm) : r(radius_mm) {
    this->require(radius_mm > 0 && flute_length_mm > 0, "flat-end needs radius > 0 and flute length > 0");
    this->flute_ = flute_length_mm;
    this->add_frustum(0, flute_length_mm, radius_mm, radius_mm);
  }
};

/// Ball-end: a hemisphere of radius r (centre at height r) under a cylinder of radius r, flute length L.
template <class S>
struct BallEndCutter : detail::CutterBase<S> {
  S r;
  BallEndCutter(S radius_mm, S flute_length_mm) : r(radius_mm) {
    this->require(radius_mm > 0 && flute_length_mm > 0, "ball-end needs radius > 0 and flute length > 0");
    this->flute_ = flute_length_mm;
    this->add_toroid(0, std::min(radius_mm, flute_length_mm), 0, radius_mm, radius_mm);
    this->add_frustum(radius_mm, flute_length_mm, radius_mm, radius_mm);
  }
};

/// Corner-radius (bull-nose): cylinder of radius r whose bottom edge is rounded with radius rc
/// (0 < rc ≤ r; rc = r is a ball end). The flat bottom has radius r − rc.
template <class S>
struct BullNoseCutter : detail::CutterBase<S> {
  S r, rc;
  BullNoseCutter(S radius_mm, S corner_radius_mm, S flute_length_mm) : r(radius_mm), rc(corner_radius_mm) {
    this->require(radius_mm > 0 && flute_length_mm > 0 && corner_radius_mm > 0 && corner_radius_mm <= radius_mm,
                  "bull-nose needs radius > 0, 0 < corner radius <= radius, flute length > 0");
    this->flute_ = flute_length_mm;
    this->add_toroid(0, std::min(corner_radius_mm, flute_length_mm), radius_mm - corner_radius_mm, corner_radius_mm,
                     corner_radius_mm);
    this->add_frustum(corner_radius_mm, flute_length_mm, radius_mm, radius_mm);
  }
};

/// Tapered (conical) with a flat tip: tip radius r, flank half angle α (0 ≤ α < π/4), so
/// R(h) = r + h·tan α.
template <class S>
struct TaperedCutter : detail::CutterBase<S> {
  S r, alpha;
  TaperedCutter(S tip_radius_mm, S half_angle_rad, S flute_length_mm) : r(tip_radius_mm), alpha(half_angle_rad) {
    this->require(tip_radius_mm > 0 && flute_length_mm > 0 && half_angle_rad >= 0 && half_angle_rad < S(0.785398163397448),
                  "tapered needs tip radius > 0, 0 <= half angle < 45 deg, flute length > 0");
    this->flute_ = flute_length_mm;
    this->add_frustum(0, flute_length_mm, tip_radius_mm, tip_radius_mm + flute_length_mm * std::tan(half_angle_rad));
  }
};

/// Tapered with a rounded tip (round-end taper diamond): a sphere of radius rb (centre at height rb)
/// joined tangentially to a conical flank of half angle α at height rb(1 − sin α), radius rb·cos α.
template <class S>
struct TaperedBallCutter : detail::CutterBase<S> {
  S rb, alpha;
  TaperedBallCutter(S tip_ball_radius_mm, S half_angle_rad, S flute_length_mm) : rb(tip_ball_radius_mm), alpha(half_angle_rad) {
    this->require(tip_ball_radius_mm > 0 && flute_length_mm > 0 && half_angle_rad >= 0 && half_angle_rad < S(0.785398163397448),
                  "round-end taper needs tip radius > 0, 0 <= half angle < 45 deg, flute length > 0");
    this->flute_ = flute_length_mm;
    const S ht = tip_ball_radius_mm * (S(1) - std::sin(half_angle_rad));
    const S rt = tip_ball_radius_mm * std::cos(half_angle_rad);
    this->add_toroid(0, std::min(ht, flute_length_mm), 0, tip_ball_radius_mm, tip_ball_radius_mm);
    if (flute_length_mm > ht) this->add_frustum(ht, flute_length_mm, rt, rt + (flute_length_mm - ht) * std::tan(half_angle_rad));
  }
};

/// Builds the concrete cutter for a run-time spec and calls f(cutter); returns what f returns.
/// Throws InputError for dimensions out of range (as `parse_cutter_spec` would).
template <class S = double, class F>
decltype(auto) visit_cutter(const CutterSpec& spec, F&& f) {
  const S r = static_cast<S>(spec.radius_mm), L = static_cast<S>(spec.flute_length_mm);
  const S rc = static_cast<S>(spec.corner_radius_mm), a = static_cast<S>(spec.half_angle_rad);
  switch (spec.kind) {
    case CutterKind::flat: return f(FlatEndCutter<S>(r, L));
    case CutterKind::ball: return f(BallEndCutter<S>(r, L));
    case CutterKind::bull: return f(BullNoseCutter<S>(r, rc, L));
    case CutterKind::taper_flat: return f(TaperedCutter<S>(r, a, L));
    case CutterKind::taper_round: return f(TaperedBallCutter<S>(rc > 0 ? rc : r, a, L));
  }
  throw InputError("cutter: unknown kind");
}

}  // namespace toothprep
