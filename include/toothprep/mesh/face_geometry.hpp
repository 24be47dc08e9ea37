#pragma once
/// \file
/// Face normals and areas, computed once into an explicit structure.

#include <cstddef>

#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

/// N: #F×3 unit normals by the right-hand rule (zero rows for degenerate faces);
/// A: #F areas in mm².
template <class S>
struct FaceGeometry {
  MatX3<S> N;
  Eigen::Matrix<S, Eigen::Dynamic, 1> A;
};

template <TriangleMesh M>
FaceGeometry<mesh_scalar_t<M>> face_geometry(const M& m) {
  using S = mesh_scalar_t<M>;
  const std::size_t nf = num_faces(m);
  FaceGeometry<S> g;
  g.N.setZero(static_cast<Eigen::Index>(nf), 3);
  g.A.setZero(static_cast<Eigen::Index>(nf));
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = face(m, f);
    const Vec3<S> a = vertex(m, static_cast<std::size_t>(t[0]));
    const Vec3<S> c = (vertex(m, static_cast<std::size_t>(t[1])) - a).cross(vertex(m, static_cast<std::size_t>(t[2])) - a);
    const S len = c.norm();
    const auto r = static_cast<Eigen::Index>(f);
    g.A(r) = len / S(2);
    if (len > S(0) && std::isfinite(len)) g.N.row(r) = (c / len).transpose();
  }
  return g;
}

}  // namespace toothprep
