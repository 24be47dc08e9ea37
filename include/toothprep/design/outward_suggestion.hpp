#pragma once
/// \file
/// `suggest_design_outward`: the out-of-the-mouth (buccal or labial) direction of a designed tooth
/// from the cues its arch and neighbours give, with its confidence, or no suggestion when the cues are
/// missing, too weak or disagree (the user then gives it, e.g. `toothprep design --outward`).
///
/// Cues (each made orthogonal to the insertion axis):
/// - the arch normal (`arch_outward`, design/dental_arch.hpp): the outward normal of the arch curve
///   fitted through every crown of the jaw, at the tooth — defined for every tooth of a labelled
///   arch, the last molars included;
/// - the arch's radial direction: from the inside of the arch (the mean of its crowns' centroids,
///   which lies inside the U) to the tooth — coarse (it leans posteriorly on the molars) but never
///   on the wrong side, so it checks the arch normal's side;
/// - the neighbours' chord (`buccal_from_neighbours`, design/arch_direction.hpp): away from the chord
///   through the two neighbours' centroids. It is local and fragile: on the bundled real arches it
///   points lingually on 4 of the 24 teeth with two neighbours (16, 26, 35, 43; offsets 0.4–2.8 mm),
///   where a neighbour stands buccally of the arch line; below `min_chord_offset_mm` its side is noise.
/// With the arch: the suggestion is the arch normal, unless the radial direction lies more than 90°
/// from it (the arch fit is not to be trusted there: no suggestion). A neighbours' chord pointing
/// elsewhere is reported (it lowers the confidence) but does not overrule the two arch-wide cues.
/// Without the arch: the chord alone, when its offset reaches `min_chord_offset_mm`; else nothing.
/// Confidence in [0, 1]: the fraction of the three cues (arch normal, radial direction, reliable
/// chord) within `max_cue_angle_deg` of the suggestion — 1: all three agree; 2/3: two do (the chord
/// is missing, too weak or points elsewhere); 1/3: the chord alone.
///
/// Frames: everything in the scan frame S; mm and degrees.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/design/arch_direction.hpp"
#include "toothprep/design/dental_arch.hpp"

namespace toothprep {

template <class S>
struct DesignOutwardOptions {
  S max_cue_angle_deg = S(60);    ///< a cue further than this from the suggestion does not agree with it
  S min_chord_offset_mm = S(0.3); ///< a chord offset below this gives no reliable side
};

template <class S>
struct DesignOutward {
  bool found = false;
  Vec3<S> outward_S = Vec3<S>::Zero();  ///< unit, orthogonal to the axis (found)
  std::string source;                   ///< "arch" or "neighbours' chord"
  S confidence = 0;                     ///< [0, 1], see the file comment
  std::optional<Vec3<S>> arch_S;        ///< the arch normal cue
  std::optional<Vec3<S>> radial_S;      ///< the arch's radial cue
  std::optional<Vec3<S>> chord_S;       ///< the neighbours' chord cue
  std::optional<S> chord_offset_mm;     ///< the tooth's offset from the chord, along the chord cue (≥ 0)
  std::optional<S> cue_angle_deg;       ///< between the arch normal and the chord (both present)
  std::optional<S> radial_angle_deg;    ///< between the arch normal and the radial direction
  std::string reason;                   ///< why there is no suggestion, or a caveat
};

/// The outward direction for a tooth with insertion axis `axis_S`, area centroid `tooth_centroid_S`,
/// and its neighbours' centroids (mesial, distal: 0–2 of them), and optionally its labelled arch and
/// FDI number (the tooth must be in the arch). InputError for a zero axis, more than two neighbours or
/// an FDI number the arch does not hold.
template <class S>
DesignOutward<S> suggest_design_outward(const Vec3<S>& axis_S, const Vec3<S>& tooth_centroid_S, const std::vector<Vec3<S>>& neighbour_centroids_S,
                                        const DentalArch<S>* arch = nullptr, int fdi = 0, const DesignOutwardOptions<S>& opt = {}) {
  if (!(axis_S.allFinite() && axis_S.norm() > 0)) throw InputError("suggest_design_outward: the axis must be finite and non-zero");
  if (neighbour_centroids_S.size() > 2) throw InputError("suggest_design_outward: give at most two neighbours (mesial, distal)");
  const auto deg = [](const Vec3<S>& a, const Vec3<S>& b) { return S(std::acos(std::clamp(double(a.dot(b)), -1.0, 1.0)) * 180 / std::numbers::pi); };
  const auto num = [](double v) { return std::to_string(v); };
  const Vec3<S> z = axis_S.normalized();
  DesignOutward<S> r;
  if (arch) {
    r.arch_S = arch_outward(*arch, fdi, axis_S);
    Vec3<S> inside = Vec3<S>::Zero();
    for (const auto& t : arch->teeth) inside += t.centroid_S;
    inside /= S(arch->teeth.size());
    Vec3<S> w = arch->at(fdi).centroid_S - inside;
    w -= w.dot(z) * z;
    if (w.norm() > S(1e-6)) {
      r.radial_S = w.normalized();
      r.radial_angle_deg = deg(*r.arch_S, *r.radial_S);
    }
  }
  if (neighbour_centroids_S.size() == 2) {
    const auto c = buccal_from_neighbours(axis_S, tooth_centroid_S, neighbour_centroids_S[0], neighbour_centroids_S[1]);
    r.chord_S = c.outward;
    r.chord_offset_mm = c.offset_mm;
  }
  const bool chord_reliable = r.chord_offset_mm && *r.chord_offset_mm >= opt.min_chord_offset_mm;
  if (r.arch_S && r.chord_S) r.cue_angle_deg = deg(*r.arch_S, *r.chord_S);
  if (r.arch_S) {
    if (r.radial_angle_deg && *r.radial_angle_deg > S(90)) {
      r.reason = "the arch's outward normal at the tooth lies " + num(double(*r.radial_angle_deg)) +
                 "° from the direction from the arch's inside to the tooth (is the arch whole and its teeth numbered right?): give the outward direction";
      return r;
    }
    r.found = true;
    r.source = "arch";
    r.outward_S = *r.arch_S;
    int agree = 1;
    if (r.radial_angle_deg && *r.radial_angle_deg <= opt.max_cue_angle_deg) ++agree;
    if (chord_reliable && *r.cue_angle_deg <= opt.max_cue_angle_deg) ++agree;
    r.confidence = S(agree) / S(3);
    if (!r.chord_S)
      r.reason = "one neighbour: no chord to check the arch against";
    else if (!chord_reliable)
      r.reason = "the neighbours' chord is no check here (the tooth stands only " + num(double(*r.chord_offset_mm)) + " mm off it)";
    else if (*r.cue_angle_deg > opt.max_cue_angle_deg)
      r.reason = "the neighbours' chord points " + num(double(*r.cue_angle_deg)) + "° away from the arch's normal (a neighbour stands out of the arch line, " +
                 num(double(*r.chord_offset_mm)) + " mm): the arch decides";
    return r;
  }
  if (!r.chord_S) {
    r.reason = neighbour_centroids_S.size() == 1 ? "one neighbour and no arch: no outward cue (give the arch or the outward direction)"
                                                 : "no neighbours and no arch: no outward cue (give the arch or the outward direction)";
    return r;
  }
  if (!chord_reliable) {
    r.reason = "the tooth stands only " + num(double(*r.chord_offset_mm)) + " mm off its neighbours' chord (< " + num(double(opt.min_chord_offset_mm)) +
               " mm): which side is outward is uncertain (give the arch or the outward direction)";
    return r;
  }
  r.found = true;
  r.outward_S = *r.chord_S;
  r.source = "neighbours' chord";
  r.confidence = S(1) / S(3);
  r.reason = "from the neighbours' chord alone (the tooth stands " + num(double(*r.chord_offset_mm)) +
             " mm off it), a local cue that a neighbour out of the arch line flips: check it, or give the arch or the outward direction";
  return r;
}

}  // namespace toothprep
