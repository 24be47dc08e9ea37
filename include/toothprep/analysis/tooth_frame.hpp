#pragma once
/// \file
/// The local tooth frame T in which every toolpath is planned (paper §IV-A, "Local frame
/// determination"):
/// - z = the tool axis;
/// - y = the outward direction (out of the mouth: buccal for posterior teeth, labial for anterior),
///   projected orthogonal to z; x = y × z (so x, y, z is right-handed);
/// - origin: molars and premolars — the centre of the finishing line projected along z to the
///   finishing line's lowest z (centre: the area centroid of the loop projected on the plane normal to
///   z, by default; see FinishingLineCentre); incisors and canines — the mesh's highest point along z projected
///   along z to the finishing line's lowest z.
/// The outward direction is the user's (picked in a GUI) or `suggest_outward`'s; the result says which.

#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <type_traits>

#include "toothprep/analysis/finishing_line.hpp"
#include "toothprep/analysis/suggest_outward.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

/// Where the outward direction of a tooth frame came from.
enum class OutwardSource { given, suggested };

/// What "the centre of the finishing line" means for the posterior origin rule.
enum class FinishingLineCentre {
  area_centroid,   ///< centroid of the area the loop encloses in the plane normal to z (shoelace);
                   ///< the default, and phantom::make_phantom's truth; independent of sampling density
  vertex_mean,     ///< mean of the loop's vertices (biased towards densely sampled stretches)
  curve_centroid,  ///< centroid of the loop as a curve (each segment weighted by its length)
};

template <class S>
struct ToothFrameOptions {
  FinishingLineCentre centre = FinishingLineCentre::area_centroid;
  S min_outward_angle_rad = S(5.0 * std::numbers::pi / 180.0);  ///< outward must be this far from ±z
};

template <class S>
struct ToothFrame {
  Isometry3<S> X_ST;             ///< the tooth frame in the scan (mesh) frame
  Vec3<S> outward_S;             ///< the outward direction used, unit, as given (before projection)
  OutwardSource outward_source = OutwardSource::given;
  S outward_confidence = S(1);   ///< 1 for a given direction; the suggestion's confidence otherwise
  Vec3<S> reference_S;           ///< the point projected to make the origin: finishing-line centre
                                 ///< (posterior) or the mesh's highest vertex (anterior), scan frame
  int highest_vertex = -1;       ///< anterior teeth: id of the highest vertex along z (ties: lowest id)
  S finishing_line_min_z = S(0); ///< lowest z·p over the finishing line's vertices (scan frame, mm)
};

namespace analysis::detail {

/// Centroid of the area enclosed by the loop in the plane normal to unit z (fan from the vertex mean).
template <class S>
Eigen::Vector3d area_centroid(const MatX3<S>& P, const Eigen::Vector3d& z) {
  const Eigen::Vector3d o = P.template cast<double>().colwise().mean().transpose();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double A = 0;
  const Eigen::Index n = P.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d a = P.row(i).transpose().template cast<double>();
    const Eigen::Vector3d b = P.row((i + 1) % n).transpose().template cast<double>();
    const double t = 0.5 * (a - o).cross(b - o).dot(z);
    A += t;
    c += t * (o + a + b) / 3.0;
  }
  return std::abs(A) > 0 ? Eigen::Vector3d(c / A) : o;
}

}  // namespace analysis::detail

/// The tooth frame from the tool axis, a given outward direction and the tooth kind.
///
/// \param prepared   the prepared tooth (scan frame, mm); only its vertices are used (anterior rule)
/// \param fl         its finishing line (`finishing_line(prepared, topo, axis)`), scan frame
/// \param axis       tool axis in the scan frame (normalised here)
/// \param outward_S  out of the mouth, scan frame; need not be orthogonal to the axis
/// \throws InputError if the axis is zero/non-finite, the outward direction is zero, non-finite or
///   within `min_outward_angle_rad` (5°) of ±axis, the finishing line is empty, or (anterior) the
///   mesh has no finite vertex.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
ToothFrame<S> tooth_frame(const M& prepared, const FinishingLine<S>& fl, const Vec3<S>& axis, ToothKind kind,
                          const Vec3<S>& outward_S, const ToothFrameOptions<S>& opt = {}) {
  const Eigen::Vector3d z0 = axis.template cast<double>(), o0 = outward_S.template cast<double>();
  if (!(z0.norm() > 0) || !z0.allFinite()) throw InputError("tooth_frame: the tool axis must be a finite, non-zero vector");
  if (!(o0.norm() > 0) || !o0.allFinite()) throw InputError("tooth_frame: the outward direction must be a finite, non-zero vector");
  if (fl.points.rows() == 0) throw InputError("tooth_frame: the finishing line is empty");
  const Eigen::Vector3d z = z0.normalized(), o = o0.normalized();
  const double ang = std::atan2(z.cross(o).norm(), z.dot(o));
  const double lim = static_cast<double>(opt.min_outward_angle_rad);
  if (ang < lim || ang > std::numbers::pi - lim)
    throw InputError("tooth_frame: the outward direction is within " + std::to_string(lim * 180.0 / std::numbers::pi) +
                     " degrees of the tool axis (" + std::to_string(ang * 180.0 / std::numbers::pi) +
                     " degrees); pick a direction out of the mouth, across the axis");
  const Eigen::Vector3d y = (o - o.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);

  ToothFrame<S> tf;
  tf.outward_S = o.cast<S>();
  double zmin = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < fl.points.rows(); ++i) zmin = std::min(zmin, z.dot(fl.points.row(i).transpose().template cast<double>()));
  tf.finishing_line_min_z = static_cast<S>(zmin);
  Eigen::Vector3d ref;
  if (is_posterior(kind)) {
    switch (opt.centre) {
      case FinishingLineCentre::vertex_mean: ref = fl.points.template cast<double>().colwise().mean().transpose(); break;
      case FinishingLineCentre::curve_centroid: ref = analysis::detail::curve_centroid(fl.points); break;
      case FinishingLineCentre::area_centroid: ref = analysis::detail::area_centroid(fl.points, z); break;
    }
  } else {
    double best = -std::numeric_limits<double>::infinity();
    const std::size_t nv = num_vertices(prepared);
    for (std::size_t v = 0; v < nv; ++v) {
      const Eigen::Vector3d p = vertex(prepared, v).template cast<double>();
      if (!p.allFinite()) continue;
      if (z.dot(p) > best) { best = z.dot(p); ref = p; tf.highest_vertex = static_cast<int>(v); }
    }
    if (tf.highest_vertex < 0) throw InputError("tooth_frame: the prepared tooth has no finite vertex");
  }
  tf.reference_S = ref.cast<S>();
  const Eigen::Vector3d origin = ref - (z.dot(ref) - zmin) * z;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = origin;
  tf.X_ST = X.cast<S>();
  return tf;
}

/// The tooth frame with the outward direction from `suggest_outward`, unless `override_S` is given
/// (then that is used and the result says `given`). Same errors as the other form.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
ToothFrame<S> tooth_frame(const M& prepared, const FinishingLine<S>& fl, const Vec3<S>& axis, ToothKind kind,
                          const OutwardSuggestion<S>& suggestion,
                          const std::type_identity_t<std::optional<Vec3<S>>>& override_S = std::nullopt,
                          const ToothFrameOptions<S>& opt = {}) {
  if (override_S) return tooth_frame(prepared, fl, axis, kind, *override_S, opt);
  if (!suggestion.found) throw InputError("tooth_frame: no outward direction could be suggested from the scan (" +
                                          suggestion.reason + "); give one");
  ToothFrame<S> tf = tooth_frame(prepared, fl, axis, kind, suggestion.outward_S, opt);
  tf.outward_source = OutwardSource::suggested;
  tf.outward_confidence = suggestion.confidence;
  return tf;
}

}  // namespace toothprep
