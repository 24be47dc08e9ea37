#pragma once
/// \file
/// `split_components`: the connected components of a mesh as separate owning meshes, e.g. the crowns
/// of a segmented dental arch or the teeth of a scan exported as one file.

#include <cstddef>
#include <vector>

#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// One component of a mesh: its faces and vertices renumbered from 0, and the original ids.
template <class S>
struct MeshComponent {
  TriMesh<S> mesh;
  std::vector<int> faces;      ///< face id in the input of each face of `mesh`
  std::vector<int> vertices;   ///< vertex id in the input of each vertex of `mesh`
};

/// Splits `m` into its connected components (faces joined through shared edges, as
/// `Topology::face_component`), in the order of each component's first face. Components with fewer
/// than `min_faces` faces (scan debris) are dropped. Vertices no face uses belong to no component.
/// O(#F log #F).
template <class S = double, TriangleMesh M>
std::vector<MeshComponent<S>> split_components(const M& m, std::size_t min_faces = 1) {
  const Topology topo = build_topology(m);
  const std::size_t nf = num_faces(m);
  std::vector<std::vector<int>> faces_of(static_cast<std::size_t>(topo.num_components));
  for (std::size_t f = 0; f < nf; ++f) faces_of[static_cast<std::size_t>(topo.face_component[f])].push_back(static_cast<int>(f));
  std::vector<MeshComponent<S>> out;
  std::vector<int> remap(num_vertices(m), -1);
  for (const auto& fs : faces_of) {
    if (fs.size() < min_faces) continue;
    MeshComponent<S> c;
    c.faces = fs;
    c.mesh.F.resize(static_cast<Eigen::Index>(fs.size()), 3);
    for (std::size_t k = 0; k < fs.size(); ++k) {
      const auto t = face(m, static_cast<std::size_t>(fs[k]));
      for (int s = 0; s < 3; ++s) {
        int& r = remap[static_cast<std::size_t>(t[static_cast<std::size_t>(s)])];
        if (r < 0) {
          r = static_cast<int>(c.vertices.size());
          c.vertices.push_back(t[static_cast<std::size_t>(s)]);
        }
        c.mesh.F(static_cast<Eigen::Index>(k), s) = r;
      }
    }
    c.mesh.V.resize(static_cast<Eigen::Index>(c.vertices.size()), 3);
    for (std::size_t i = 0; i < c.vertices.size(); ++i) {
      c.mesh.V.row(static_cast<Eigen::Index>(i)) = vertex(m, static_cast<std::size_t>(c.vertices[i])).template cast<S>().transpose();
      remap[static_cast<std::size_t>(c.vertices[i])] = -1;
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace toothprep
