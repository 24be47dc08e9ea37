#pragma once
/// \file
/// `buccal_from_neighbours`: the out-of-the-mouth (buccal or labial) direction of a tooth from the two
/// neighbours that flank it in the arch, for scans that carry no other cue (no cheek, no gingiva).
///
/// The direction is orthogonal to the insertion axis and to the mesiodistal chord between the
/// neighbours' centroids, and points away from the chord's midpoint: a dental arch is concave towards
/// the tongue, so a tooth lies on the convex (buccal) side of the chord through its neighbours. On a
/// straight stretch of arch the offset from the chord is small and the sign is unreliable; callers
/// should check `offset_mm` (the tooth centroid's distance from the chord, across it).

#include <cmath>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"

namespace toothprep {

template <class S>
struct ArchDirection {
  Vec3<S> outward = Vec3<S>::Zero();  ///< unit, orthogonal to the insertion axis
  S offset_mm = 0;                    ///< the tooth centroid's buccal offset from the neighbours' chord
};

/// All points in one frame (mm); `axis` need not be unit. Throws InputError when the neighbours'
/// chord is (nearly) parallel to the axis.
template <class S>
ArchDirection<S> buccal_from_neighbours(const Vec3<S>& axis, const Vec3<S>& tooth_centroid, const Vec3<S>& mesial_centroid,
                                        const Vec3<S>& distal_centroid) {
  const Vec3<S> a = axis.normalized();
  Vec3<S> md = distal_centroid - mesial_centroid;
  md -= md.dot(a) * a;
  if (!(md.norm() > S(1e-6))) throw InputError("buccal_from_neighbours: the neighbours lie along the insertion axis");
  ArchDirection<S> r;
  r.outward = a.cross(md).normalized();
  const Vec3<S> away = tooth_centroid - (mesial_centroid + distal_centroid) / S(2);
  if (r.outward.dot(away) < S(0)) r.outward = -r.outward;
  r.offset_mm = r.outward.dot(away);
  return r;
}

}  // namespace toothprep
