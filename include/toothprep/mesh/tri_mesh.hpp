#pragma once
/// \file
/// The two built-in mesh models: an owning `TriMesh<S>` and a non-owning row-major `MeshView<S>`.

#include <cstddef>

#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

/// An owning triangle mesh. V: #V×3 positions (mm), F: #F×3 vertex indices, counter-clockwise seen
/// from outside (the right-hand normal points out of the material).
template <class S>
struct TriMesh {
  MatX3<S> V;
  MatX3i F;
};

/// A non-owning view of row-major arrays (a numpy (n, 3) float64 array and (m, 3) int32 array map
/// onto it without copies). The arrays must outlive the view.
template <class S>
struct MeshView {
  Eigen::Map<const MatX3<S>> V;
  Eigen::Map<const MatX3i> F;

  MeshView(const S* vertices, std::size_t nv, const int* faces, std::size_t nf)
      : V(vertices, static_cast<Eigen::Index>(nv), 3), F(faces, static_cast<Eigen::Index>(nf), 3) {}
  explicit MeshView(const TriMesh<S>& m)
      : V(m.V.data(), m.V.rows(), 3), F(m.F.data(), m.F.rows(), 3) {}
};

template <class S>
struct mesh_traits<TriMesh<S>> {
  using Scalar = S;
  static std::size_t num_vertices(const TriMesh<S>& m) { return static_cast<std::size_t>(m.V.rows()); }
  static std::size_t num_faces(const TriMesh<S>& m) { return static_cast<std::size_t>(m.F.rows()); }
  static Vec3<S> vertex(const TriMesh<S>& m, std::size_t i) {
    return m.V.row(static_cast<Eigen::Index>(i)).transpose();
  }
  static std::array<int, 3> face(const TriMesh<S>& m, std::size_t f) {
    const auto r = static_cast<Eigen::Index>(f);
    return {m.F(r, 0), m.F(r, 1), m.F(r, 2)};
  }
};

template <class S>
struct mesh_traits<MeshView<S>> {
  using Scalar = S;
  static std::size_t num_vertices(const MeshView<S>& m) { return static_cast<std::size_t>(m.V.rows()); }
  static std::size_t num_faces(const MeshView<S>& m) { return static_cast<std::size_t>(m.F.rows()); }
  static Vec3<S> vertex(const MeshView<S>& m, std::size_t i) {
    return m.V.row(static_cast<Eigen::Index>(i)).transpose();
  }
  static std::array<int, 3> face(const MeshView<S>& m, std::size_t f) {
    const auto r = static_cast<Eigen::Index>(f);
    return {m.F(r, 0), m.F(r, 1), m.F(r, 2)};
  }
};

/// Copies any TriangleMesh into an owning TriMesh (with scalar conversion).
template <class S = double, TriangleMesh M>
TriMesh<S> to_trimesh(const M& m) {
  TriMesh<S> out;
  const std::size_t nv = num_vertices(m), nf = num_faces(m);
  out.V.resize(static_cast<Eigen::Index>(nv), 3);
  out.F.resize(static_cast<Eigen::Index>(nf), 3);
  for (std::size_t i = 0; i < nv; ++i) out.V.row(static_cast<Eigen::Index>(i)) = vertex(m, i).template cast<S>().transpose();
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = face(m, f);
    out.F.row(static_cast<Eigen::Index>(f)) << t[0], t[1], t[2];
  }
  return out;
}

/// Applies X_AB to every vertex of a mesh given in frame B, returning it in frame A.
template <class S>
TriMesh<S> transformed(const TriMesh<S>& m_B, const Isometry3<S>& X_AB) {
  TriMesh<S> out{m_B.V, m_B.F};
  for (Eigen::Index i = 0; i < out.V.rows(); ++i) out.V.row(i) = (X_AB * m_B.V.row(i).transpose()).transpose();
  return out;
}

/// Concatenates meshes (e.g. neighbours, gingiva and cheek into one scan).
template <class S>
TriMesh<S> concatenate(const TriMesh<S>& a, const TriMesh<S>& b) {
  TriMesh<S> out;
  out.V.resize(a.V.rows() + b.V.rows(), 3);
  out.F.resize(a.F.rows() + b.F.rows(), 3);
  out.V << a.V, b.V;
  out.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return out;
}

}  // namespace toothprep
