#pragma once
/// \file
/// `ContactMesh<S>`: a mesh prepared once for the contact kernels, and the `Contact<S>` result type.
///
/// The mesh is transformed once into the tool frame T (+z = tool axis; for tooth preparation the tooth
/// frame). Each unique edge and vertex (from `build_topology`) is owned by exactly one face (the lowest
/// face id using it), so a kernel that visits faces tests every edge and vertex exactly once. The faces
/// are stored in the AABB tree's leaf order, so a traversal reads contiguous memory.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// Where the cutter touches the mesh. Ranked facet < edge < vertex for tie breaking.
enum class ContactType : unsigned char { facet = 0, edge = 1, vertex = 2 };

inline const char* to_string(ContactType t) {
  switch (t) {
    case ContactType::facet: return "facet";
    case ContactType::edge: return "edge";
    case ContactType::vertex: return "vertex";
  }
  return "unknown";
}

/// A contact, in the tool frame T (mm). `lambda` ∈ [0, 1]: path parameter of a push (0 for a drop);
/// `cl`: cutter location (tip centre on the axis); `cc`: the touched point on the mesh; `face`: the
/// original face id (for edge and vertex contacts, the face that owns the edge or vertex: the lowest id
/// among the faces using it).
template <class S>
struct Contact {
  S lambda = 0;
  Vec3<S> cl = Vec3<S>::Zero();
  Vec3<S> cc = Vec3<S>::Zero();
  ContactType type = ContactType::facet;
  int face = -1;
};

/// A mesh prepared for contact queries. Immutable; queries are safe from many threads.
template <class S>
class ContactMesh {
 public:
  /// One face as the kernels read it: vertices, unit normal (zero for degenerate faces), original id,
  /// and which of its edges (bits 0..2: v0v1, v1v2, v2v0) and vertices (bits 3..5: v0, v1, v2) it owns.
  struct Face {
    Vec3<S> a, b, c;
    Vec3<S> n;
    int id;
    std::uint8_t own;
  };

  ContactMesh() = default;

  /// Prepares `mesh` given in frame M, with X_TM the mesh frame in the tool frame (identity when the
  /// mesh is already in the tool frame). O(#F log #F).
  template <TriangleMesh M>
  explicit ContactMesh(const M& mesh, const Isometry3<S>& X_TM = Isometry3<S>::Identity()) {
    TriMesh<S> m_T = to_trimesh_cast(mesh);
    for (Eigen::Index i = 0; i < m_T.V.rows(); ++i) m_T.V.row(i) = (X_TM * Vec3<S>(m_T.V.row(i).transpose())).transpose();
    const Topology topo = build_topology(m_T);
    tree_ = AabbTree<S>(m_T);
    const auto nf = static_cast<std::size_t>(m_T.F.rows());
    std::vector<std::uint8_t> own(nf, 0);
    for (std::size_t e = 0; e < topo.edges.size(); ++e) {
      const int f = topo.edge_faces[e][0];
      if (f < 0) continue;
      for (int s = 0; s < 3; ++s)
        if (topo.face_edges[static_cast<std::size_t>(f)][static_cast<std::size_t>(s)] == static_cast<int>(e)) {
          own[static_cast<std::size_t>(f)] |= static_cast<std::uint8_t>(1u << s);
          break;
        }
    }
    const auto nv = static_cast<std::size_t>(m_T.V.rows());
    for (std::size_t v = 0; v < nv; ++v) {
      const int b = topo.vertex_face_offsets[v], e = topo.vertex_face_offsets[v + 1];
      if (b == e) continue;
      const int f = topo.vertex_faces[static_cast<std::size_t>(b)];
      for (int s = 0; s < 3; ++s)
        if (m_T.F(f, s) == static_cast<int>(v)) {
          own[static_cast<std::size_t>(f)] |= static_cast<std::uint8_t>(1u << (3 + s));
          break;
        }
    }
    faces_.resize(nf);
    for (std::size_t i = 0; i < nf; ++i) {
      const int f = tree_.face_id(i);
      const auto& t = tree_.triangle(i);
      Vec3<S> n = (t.b - t.a).cross(t.c - t.a);
      const S len = n.norm();
      n = len > S(0) && std::isfinite(len) ? Vec3<S>(n / len) : Vec3<S>::Zero();
      faces_[i] = Face{t.a, t.b, t.c, n, f, own[static_cast<std::size_t>(f)]};
    }
    // Each face's own box, in the tree's node format (float, rounded outwards): the walk applies the
    // query's node bound to it before touching the 104-byte face, and most visited faces end there.
    boxes_.resize(nf);
    for (std::size_t i = 0; i < nf; ++i) {
      const Face& f = faces_[i];
      auto& b = boxes_[i];
      for (int k = 0; k < 3; ++k) {
        b.lo[static_cast<std::size_t>(k)] = detail::float_below(std::min({f.a[k], f.b[k], f.c[k]}));
        b.hi[static_cast<std::size_t>(k)] = detail::float_above(std::max({f.a[k], f.b[k], f.c[k]}));
      }
      b.first = static_cast<std::int32_t>(i);
      b.count = 1;
    }
    by_id_.resize(nf);
    for (std::size_t i = 0; i < nf; ++i) by_id_[static_cast<std::size_t>(faces_[i].id)] = static_cast<int>(i);
    num_edges_ = topo.edges.size();
    num_vertices_ = nv;
  }

  const AabbTree<S>& tree() const { return tree_; }
  /// Faces in leaf order (`face(i)` matches `tree().triangle(i)`).
  const std::vector<Face>& faces() const { return faces_; }
  /// Each face's bounding box (leaf order), as a one-face tree node: float, rounded outwards.
  const std::vector<typename AabbTree<S>::Node>& face_boxes() const { return boxes_; }
  /// Leaf position of an original face id.
  int position_of(int face_id) const { return by_id_[static_cast<std::size_t>(face_id)]; }
  std::size_t num_faces() const { return faces_.size(); }
  std::size_t num_edges() const { return num_edges_; }
  std::size_t num_vertices() const { return num_vertices_; }

 private:
  AabbTree<S> tree_;
  std::vector<Face> faces_;
  std::vector<typename AabbTree<S>::Node> boxes_;


  std::vector<int> by_id_;
  std::size_t num_edges_ = 0, num_vertices_ = 0;

  template <TriangleMesh M>
  static TriMesh<S> to_trimesh_cast(const M& m) {
    TriMesh<S> out;
    const std::size_t nv = toothprep::num_vertices(m), nf = toothprep::num_faces(m);
    out.V.resize(static_cast<Eigen::Index>(nv), 3);
    out.F.resize(static_cast<Eigen::Index>(nf), 3);
    for (std::size_t i = 0; i < nv; ++i)
      out.V.row(static_cast<Eigen::Index>(i)) = toothprep::vertex(m, i).template cast<S>().transpose();
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = toothprep::face(m, f);
      out.F.row(static_cast<Eigen::Index>(f)) << t[0], t[1], t[2];
    }
    return out;
  }
};

}  // namespace toothprep
