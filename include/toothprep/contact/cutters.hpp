#pragma once
/// \file
/// Exact cutter (bur) geometry for the contact kernels: the `Cutter` concept, five concrete cutters,
/// the bur's shank (`with_shank`), the grown bounding cylinders used for clearance
/// (`BoundingCylinders`) and `visit_cutter`, which maps a run-time `CutterSpec` onto them.
///
/// Every cutter is a solid of revolution about its axis (+z of the tool frame), tip at height 0, with a
/// profile R(h) ≥ 0 for heights h ∈ [0, H] (H = `length()`: the flute length L, or L plus the exposed
/// shank when one is added). The solid is a stack of at most three convex *parts*, each one of
///   - a frustum: radius r0 at h0 growing linearly to r1 at h1 (a cylinder when r0 = r1), or
///   - a toroid: every point within `tube` of the horizontal disc of radius `core` centred on the axis at
///     height `hc`, restricted to h ∈ [h0, h1] ⊂ [hc - tube, hc] (a sphere when core = 0);
/// so R(h) = core + sqrt(tube² − (h − hc)²) on a toroid part. The five flute profiles are concave, so
/// the flute is convex; a shank wider than the flute (the FG shank of 1.6 mm over a 1.0 mm flute)
/// makes the whole bur non-convex, which is why the kernels work part by part, exactly, and take the
/// earliest (push), highest (drop) or deepest (overlap) of the parts.

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <span>
#include <string>

#include "toothprep/contact/cutter_spec.hpp"
#include "toothprep/core/eigen_types.hpp"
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

/// At most this many parts per cutter (two for a rounded flute, one for the shank).
inline constexpr int kMaxCutterParts = 3;

/// A cutter: scalar type, flute length, total length, the radius at any height, the largest radius,
/// and its parts (in increasing height).
template <class C>
concept Cutter = requires(const C& c, typename C::Scalar h) {
  typename C::Scalar;
  requires std::floating_point<typename C::Scalar>;
  { c.flute_length() } -> std::convertible_to<typename C::Scalar>;
  { c.length() } -> std::convertible_to<typename C::Scalar>;
  { c.max_radius() } -> std::convertible_to<typename C::Scalar>;
  { c.radius_at_height(h) } -> std::convertible_to<typename C::Scalar>;
  { c.parts() } -> std::convertible_to<std::span<const CutterPart<typename C::Scalar>>>;
};

namespace detail {
template <class S>
struct CutterBase {
  using Scalar = S;
  std::array<CutterPart<S>, kMaxCutterParts> parts_{};
  int num_parts_ = 0;
  S flute_ = 0;    ///< flute length
  S top_ = 0;      ///< top of the highest part
  S rmax_ = 0;     ///< largest radius of any part

  /// Length of the fluted (cutting) part.
  S flute_length() const { return flute_; }
  /// Height of the top of the solid above the tip: the flute, or the flute and the shank.
  S length() const { return top_; }
  std::span<const CutterPart<S>> parts() const { return {parts_.data(), static_cast<std::size_t>(num_parts_)}; }
  /// Profile radius at height h above the tip (the largest of the parts holding h); 0 outside [0, length()].
  S radius_at_height(S h) const {
    S r = 0;
    bool in = false;
    for (int i = 0; i < num_parts_; ++i) {
      const auto& p = parts_[static_cast<std::size_t>(i)];
      if (h >= p.h0 && h <= p.h1) {
        r = in ? std::max(r, p.radius(h)) : p.radius(h);
        in = true;
      }
    }
    return in ? r : S(0);
  }
  /// The largest radius of the solid (the shank's when it is wider than the flute).
  S max_radius() const { return rmax_; }
  /// True when a part above the flute (a shank) is present.
  bool has_shank() const { return top_ > flute_; }
  void add_frustum(S h0, S h1, S r0, S r1) {
    if (!(h1 > h0)) return;
    push_part(CutterPart<S>{CutterPartKind::frustum, h0, h1, r0, r1, 0, 0, 0});
  }
  void add_toroid(S h0, S h1, S core, S hc, S tube) {
    if (!(h1 > h0)) return;
    push_part(CutterPart<S>{CutterPartKind::toroid, h0, h1, 0, 0, core, hc, tube});
  }
  void push_part(const CutterPart<S>& p) {
    require(num_parts_ < kMaxCutterParts, "too many parts");
    parts_[static_cast<std::size_t>(num_parts_++)] = p;
    top_ = std::max(top_, p.h1);
    rmax_ = std::max(rmax_, std::max(p.radius(p.h0), p.radius(p.h1)));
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

/// `cutter` with the bur's shank added above its flute: a cylinder of radius `shank.radius_mm` from
/// the top of the flute up `shank.length_mm` (the exposed shank, up to the handpiece head). A shank
/// of zero length or radius adds nothing. Throws InputError when the cutter already has a shank or
/// the dimensions are negative or not finite.
template <Cutter C>
C with_shank(C cutter, const BurShank& shank) {
  using S = typename C::Scalar;
  if (!(shank.radius_mm >= 0) || !(shank.length_mm >= 0) || !std::isfinite(shank.radius_mm) || !std::isfinite(shank.length_mm))
    throw InputError("cutter: the shank needs a radius and a length >= 0");
  if (cutter.has_shank()) throw InputError("cutter: the cutter already has a shank");
  if (shank.radius_mm > 0 && shank.length_mm > 0) {
    const S L = cutter.flute_length();
    cutter.add_frustum(L, L + S(shank.length_mm), S(shank.radius_mm), S(shank.radius_mm));
  }
  return cutter;
}

/// The parts of `bur` above its flute (its shank) as a cutter of their own, at their own heights above
/// the bur's tip: to test the shank alone (e.g. only where a cheaper proof fails). Empty when the bur
/// has no shank.
template <class S>
struct ShankOnly : detail::CutterBase<S> {
  template <Cutter C>
    requires std::same_as<typename C::Scalar, S>
  explicit ShankOnly(const C& bur) {
    for (const CutterPart<S>& p : bur.parts())
      if (p.h0 >= bur.flute_length()) this->push_part(p);
    this->flute_ = this->top_;
  }
};

/// A conservative stand-in for "the cutter grown by a distance g" (its Minkowski sum with a ball of
/// radius g): every part of the cutter becomes its bounding cylinder (the part's largest radius) grown
/// by g radially and by g below and above its height span (so the stack reaches g below the tip and
/// g above the top). Place it with its tip at
/// `tip_for(cl)` = cl − g·z: then a mesh clear of (or just touching) the stack keeps at least g from
/// the cutter at cl. Cylinders only, so the push, drop and overlap kernels treat it exactly; it is a
/// `Cutter` whose flute is the whole stack.
template <class S>
struct BoundingCylinders : detail::CutterBase<S> {
  S grow = 0;
  template <Cutter C>
    requires std::same_as<typename C::Scalar, S>
  BoundingCylinders(const C& cutter, S grow_mm) : grow(grow_mm) {
    this->require(grow_mm >= 0 && std::isfinite(grow_mm), "the clearance must be >= 0");
    const auto parts = cutter.parts();
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const CutterPart<S>& p = parts[i];
      // Part i grown by g spans [h0 − g, h1 + g] about the real tip, i.e. [h0, h1 + 2g] above the
      // stack's tip; neighbouring parts overlap (a shank wider than the flute grows down past its rim).
      const S r = std::max(p.radius(p.h0), p.radius(p.h1)) + grow_mm;
      this->add_frustum(p.h0, p.h1 + S(2) * grow_mm, r, r);
    }
    this->flute_ = this->top_;
  }
  /// Where to put the stack's tip for the cutter at `cl`.
  Vec3<S> tip_for(const Vec3<S>& cl) const { return Vec3<S>(cl.x(), cl.y(), cl.z() - grow); }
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

/// `visit_cutter` with the bur's shank added (`with_shank`): f receives the whole bur.
template <class S = double, class F>
decltype(auto) visit_cutter(const CutterSpec& spec, const BurShank& shank, F&& f) {
  return visit_cutter<S>(spec, [&](const auto& flute) { return f(with_shank(flute, shank)); });
}

}  // namespace toothprep
