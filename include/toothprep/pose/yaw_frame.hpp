#pragma once
/// \file
/// Yaw framing (paper §IV-E): extend the 5-DOF toolpath (tip position + bur axis) to 6-DOF poses of the
/// handpiece by fixing the one free rotation about the bur axis.
///
/// Frames: T the tooth frame (Toolpath::X_ST places it in the scan frame S), B the robot base,
/// H the handpiece (TCP) frame: origin at the centre of the bur tip, z = bur axis from the tip toward the
/// shank, y = perpendicular to z and as aligned as possible with the handpiece body toward the robot
/// flange (the paper's definition), x = y × z. (The issue calls this frame "T" for "tool"; here T is
/// already the tooth frame, so the tool/TCP frame is H.)
///
/// Yaw rule: y_H = the tooth frame's outward y projected orthogonal to z and normalised: the unit vector
/// in the plane ⟂ z closest to outward. A yaw angle ψ rotates H about its own z from that default:
/// R(ψ) = R(0) Rz(ψ), so y(ψ) = cos ψ y(0) − sin ψ x(0).

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tolerances.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep::pose {

/// Handpiece axes for one bur axis.
template <class S>
struct HandpieceAxes {
  Mat3<S> R = Mat3<S>::Identity();   ///< columns x, y, z of H in the frame the inputs were given in
  bool degenerate = false;           ///< outward (anti)parallel to z: y chosen by the fallback
};

/// The handpiece rotation for bur axis `z` (need not be unit) and outward direction `outward`
/// (need not be unit or orthogonal to z), both in the same frame: z_H = z/|z|,
/// y_H = normalise(outward − (outward·z_H) z_H), x_H = y_H × z_H (right-handed).
/// Degenerate: if the projection is shorter than `tol.angle_rad` times |outward| (outward parallel to the
/// bur axis), y_H is projected from `fallback` instead (default: the frame's x axis, then y) and
/// `degenerate` is set. |z| = 0 throws InputError (a bur axis must be given).
template <class S>
HandpieceAxes<S> handpiece_axes(const Vec3<S>& z, const Vec3<S>& outward,
                                const Tolerances<S>& tol = Tolerances<S>::for_scalar(),
                                const Vec3<S>& fallback = Vec3<S>::UnitX()) {
  const S nz = z.norm();
  if (!(nz > 0) || !z.allFinite()) throw InputError("handpiece_axes: the bur axis is zero or not finite");
  HandpieceAxes<S> out;
  const Vec3<S> zu = z / nz;
  auto project = [&](const Vec3<S>& v) { return Vec3<S>(v - v.dot(zu) * zu); };
  Vec3<S> y = project(outward);
  const S no = outward.norm();
  if (!(y.norm() > tol.angle_rad * no) || !(no > 0)) {
    out.degenerate = true;
    y = project(fallback);
    if (!(y.norm() > tol.angle_rad * fallback.norm())) y = project(Vec3<S>::UnitY());
  }
  y.normalize();
  // Re-orthogonalise once more against rounding so y·z is at the level of the scalar's epsilon.
  y = (y - y.dot(zu) * zu).normalized();
  out.R.col(2) = zu;
  out.R.col(1) = y;
  out.R.col(0) = y.cross(zu);
  return out;
}

/// R(ψ) = R(0) Rz(ψ): the handpiece turned by yaw ψ (rad) about its bur axis.
template <class S>
Mat3<S> with_yaw(const Mat3<S>& R0, S yaw_rad) {
  return R0 * Eigen::AngleAxis<S>(yaw_rad, Vec3<S>::UnitZ()).toRotationMatrix();
}

/// Signed yaw ψ of the handpiece y axis `y` about the bur axis z relative to the default y0 (both ⟂ z):
/// atan2((y0 × y)·z, y0·y), in (−π, π].
template <class S>
S yaw_angle(const Vec3<S>& y0, const Vec3<S>& y, const Vec3<S>& z) {
  return std::atan2(y0.cross(y).dot(z), y0.dot(y));
}

template <class S>
struct YawFrameOptions {
  Vec3<S> outward_T = Vec3<S>::UnitY();   ///< outward direction in the tooth frame (the tooth frame's y)
  Tolerances<S> tol = Tolerances<S>::for_scalar();
};

/// Fills every point's `yaw_T` with the outward rule (bur axis = tooth +z for the whole path).
template <class S>
void yaw_frame(Toolpath<S>& path, const YawFrameOptions<S>& opt = {}) {
  const Vec3<S> y = handpiece_axes<S>(Vec3<S>::UnitZ(), opt.outward_T, opt.tol).R.col(1);
  for (auto& pt : path.points) pt.yaw_T = y;
}

/// Sets point i's `yaw_T` to the outward default turned by `yaw_rad[i]` about the bur axis.
/// Throws InputError if the sizes differ.
template <class S>
void apply_yaw(Toolpath<S>& path, std::span<const S> yaw_rad, const YawFrameOptions<S>& opt = {}) {
  if (yaw_rad.size() != path.points.size())
    throw InputError("apply_yaw: " + std::to_string(yaw_rad.size()) + " yaw angles for " +
                     std::to_string(path.points.size()) + " toolpath points");
  const Mat3<S> R0 = handpiece_axes<S>(Vec3<S>::UnitZ(), opt.outward_T, opt.tol).R;
  for (std::size_t i = 0; i < yaw_rad.size(); ++i) path.points[i].yaw_T = with_yaw(R0, yaw_rad[i]).col(1);
}

/// The per-point yaw angles (rad) of a framed path relative to the outward default; points whose
/// `yaw_T` is still zero count as the default (0).
template <class S>
std::vector<S> yaw_angles(const Toolpath<S>& path, const YawFrameOptions<S>& opt = {}) {
  const Mat3<S> R0 = handpiece_axes<S>(Vec3<S>::UnitZ(), opt.outward_T, opt.tol).R;
  std::vector<S> out(path.points.size(), S(0));
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Vec3<S>& y = path.points[i].yaw_T;
    if (y.squaredNorm() > 0) out[i] = yaw_angle<S>(R0.col(1), y, R0.col(2));
  }
  return out;
}

/// X_TH of point i: the handpiece frame in the tooth frame (origin = tip centre p_T, z = tooth +z,
/// y = the stored yaw_T, or the outward default where yaw_T is zero).
template <class S>
Isometry3<S> tool_pose_T(const Toolpath<S>& path, std::size_t i, const YawFrameOptions<S>& opt = {}) {
  const auto& pt = path.points[i];
  const Vec3<S> y = pt.yaw_T.squaredNorm() > 0 ? pt.yaw_T : opt.outward_T;
  Isometry3<S> X = Isometry3<S>::Identity();
  X.linear() = handpiece_axes<S>(Vec3<S>::UnitZ(), y, opt.tol).R;
  X.translation() = pt.p_T;
  return X;
}

/// X_SH for every point: handpiece poses in the scan frame, X_ST · X_TH.
template <class S>
std::vector<Isometry3<S>> tool_poses_S(const Toolpath<S>& path, const YawFrameOptions<S>& opt = {}) {
  std::vector<Isometry3<S>> out(path.points.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = path.X_ST * tool_pose_T(path, i, opt);
  return out;
}

/// X_BH for every point: handpiece poses in the robot base, given the registration X_BS
/// (robot base ← scan, `read_registration`): X_BS · X_ST · X_TH.
template <class S>
std::vector<Isometry3<S>> tool_poses_B(const Toolpath<S>& path, const Isometry3<S>& X_BS,
                                       const YawFrameOptions<S>& opt = {}) {
  std::vector<Isometry3<S>> out = tool_poses_S(path, opt);
  for (auto& X : out) X = X_BS * X;
  return out;
}

}  // namespace toothprep::pose
