#pragma once
/// \file
/// `estimate_long_axis`: the long axis of a crown from its shape (the default insertion axis when
/// nothing better is known).

#include <Eigen/Eigenvalues>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

/// The long axis of a crown from its shape: the principal direction of the surface's second moment
/// with the smallest spread for posterior teeth (crowns wider than tall) and the largest for anterior
/// teeth, oriented away from a flat cervical cap when there is one (the end whose faces lie flat across
/// the axis — within 18°, posterior, or 37°, anterior — over ≥ 1.5× the area of the other's), else
/// toward the wider (occlusal/incisal) end. With a
/// cap the axis is then refined to the cap's mean normal (a crown is cut across its long axis). Returns a unit vector in the mesh frame.
/// Degenerate (empty or flat) meshes throw InputError.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
Vec3<S> estimate_long_axis(const M& mesh, ToothKind kind) {
  const FaceGeometry<S> g = face_geometry(mesh);
  const auto nf = static_cast<Eigen::Index>(num_faces(mesh));
  double area = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto t = face(mesh, static_cast<std::size_t>(f));
    const double a = static_cast<double>(g.A(f));
    for (int v : t) {
      const Eigen::Vector3d p = vertex(mesh, static_cast<std::size_t>(v)).template cast<double>();
      c += a / 3 * p;
      C += a / 3 * p * p.transpose();
    }
    area += a;
  }
  if (!(area > 0)) throw InputError("estimate_long_axis: the mesh has no area");
  c /= area;
  C = C / area - c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d z = is_posterior(kind) ? es.eigenvectors().col(0) : es.eigenvectors().col(2);
  // Orient toward the wider end: area-weighted mean squared radius of the upper half vs the lower half.
  double hi = 0, lo = 0, ahi = 0, alo = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const auto t = face(mesh, static_cast<std::size_t>(f));
    Eigen::Vector3d fc = Eigen::Vector3d::Zero();
    for (int v : t) fc += vertex(mesh, static_cast<std::size_t>(v)).template cast<double>() / 3;
    const Eigen::Vector3d d = fc - c;
    const double h = d.dot(z), r2 = (d - h * z).squaredNorm(), a = static_cast<double>(g.A(f));
    if (h > 0) { hi += a * r2; ahi += a; } else { lo += a * r2; alo += a; }
  }
  // A flat end (the cervical cap of a crown cut from a scan) decides first: the end whose faces are
  // flat across the axis over a clearly larger area is cervical.
  // "Flat" is within 18° of the axis for posterior crowns (their occlusal table is flat-ish too),
  // within 37° for anterior ones, whose largest-spread direction leans more from the cap normal.
  const double flat_cos = is_posterior(kind) ? 0.95 : 0.8;
  double flat_up = 0, flat_down = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const double nz = static_cast<double>(g.N.row(f).template cast<double>().dot(z.transpose()));
    if (nz > flat_cos) flat_up += static_cast<double>(g.A(f));
    if (nz < -flat_cos) flat_down += static_cast<double>(g.A(f));
  }
  if (flat_up > 1.5 * flat_down) z = -z;
  else if (flat_down > 1.5 * flat_up) {
  } else if (ahi > 0 && alo > 0 && hi / ahi < lo / alo) z = -z;
  // With a cap, the axis is its normal (a crown is cut across its long axis): two passes of the
  // area-weighted mean of the faces within 25° of −z.
  if (std::max(flat_up, flat_down) > 1.5 * std::min(flat_up, flat_down)) {
    for (int pass = 0; pass < 2; ++pass) {
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (Eigen::Index f = 0; f < nf; ++f) {
        const Eigen::Vector3d n = g.N.row(f).template cast<double>().transpose();
        if (n.dot(z) < -0.9) m += static_cast<double>(g.A(f)) * n;
      }
      if (m.norm() > 0) z = -m.normalized();
    }
  }
  return z.normalized().cast<S>();
}

}  // namespace toothprep
