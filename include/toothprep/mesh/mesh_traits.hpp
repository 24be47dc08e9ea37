#pragma once
/// \file
/// The abstract triangle mesh: a C++20 concept over a specialisable `mesh_traits<M>`.
///
/// Other CAM software adapts its own mesh type without copying by specialising `mesh_traits`
/// (as nanoflann's dataset adaptor and CGAL's traits do):
/// \code
/// template <> struct toothprep::mesh_traits<MyMesh> {
///   using Scalar = double;
///   static std::size_t num_vertices(const MyMesh&);
///   static std::size_t num_faces(const MyMesh&);
///   static Eigen::Vector3d vertex(const MyMesh&, std::size_t i);    // position, mm
///   static std::array<int, 3> face(const MyMesh&, std::size_t f);   // vertex indices, counter-clockwise
/// };
/// \endcode
/// Nothing else is asked of a mesh: normals, edges, adjacency and boundary loops are derived once
/// into explicit structures (`face_geometry`, `build_topology`).

#include <array>
#include <concepts>
#include <cstddef>

#include "toothprep/core/eigen_types.hpp"

namespace toothprep {

/// Specialise for a foreign mesh type. The primary template is deliberately undefined.
template <class M>
struct mesh_traits;

template <class M>
concept TriangleMesh = requires(const M& m, std::size_t i) {
  typename mesh_traits<M>::Scalar;
  requires std::floating_point<typename mesh_traits<M>::Scalar>;
  { mesh_traits<M>::num_vertices(m) } -> std::convertible_to<std::size_t>;
  { mesh_traits<M>::num_faces(m) } -> std::convertible_to<std::size_t>;
  { mesh_traits<M>::vertex(m, i) } -> std::convertible_to<Vec3<typename mesh_traits<M>::Scalar>>;
  { mesh_traits<M>::face(m, i) } -> std::convertible_to<std::array<int, 3>>;
};

template <TriangleMesh M>
using mesh_scalar_t = typename mesh_traits<M>::Scalar;

template <TriangleMesh M>
std::size_t num_vertices(const M& m) { return mesh_traits<M>::num_vertices(m); }
template <TriangleMesh M>
std::size_t num_faces(const M& m) { return mesh_traits<M>::num_faces(m); }
template <TriangleMesh M>
Vec3<mesh_scalar_t<M>> vertex(const M& m, std::size_t i) { return mesh_traits<M>::vertex(m, i); }
template <TriangleMesh M>
std::array<int, 3> face(const M& m, std::size_t f) { return mesh_traits<M>::face(m, f); }

}  // namespace toothprep
