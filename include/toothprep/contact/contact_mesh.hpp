#pragma once
/// \file
/// `ContactMesh<S>`: a mesh prepared once for the contact kernels, and the `Contact<S>` result type.
///
/// The mesh is transformed once into the tool frame T (+z = tool axis; for tooth preparation the tooth
/// frame). Each unique edge and vertex (from `build_topology`) is owned by exactly one face (the lowest
/// face id using it), so a kernel that visits faces tests every edge and vertex exactly once. The faces
/// are stored in the AABB tree's leaf order, so a traversal reads contiguous memory.
///
/// Each tree node also gets an octagon around its footprint in the xy-plane (`NodeSlabs`): a box is a
/// loose bound for a thin wall that runs diagonally to the axes, and a push across such a wall would
/// otherwise descend into every box the wall's diagonal band touches.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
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

/// Lower bounds of N_k·q over a tree node's triangles for the eight horizontal directions
/// N_k = (1,0), (1,1), (0,1), (−1,1), (−1,0), (−1,−1), (0,−1), (1,−1) (unnormalised, in angular order):
/// the node's footprint lies in the octagon {q : N_k·q ≥ min[k]}. Float, rounded down; 32 bytes, so
/// the slabs of two sibling nodes share one cache line as the nodes do.
struct alignas(32) NodeSlabs {
  std::array<float, 8> min;
};

namespace detail {
/// Unit direction v written as v = alpha·N_k + beta·N_{k+1} with alpha, beta ≥ 0 (consecutive N of
/// `NodeSlabs`, whose 2×2 determinants are all 1): then alpha·min[k] + beta·min[k+1] ≤ v·q for every
/// point q of the node, and it is the tightest such bound the octagon gives (at least as tight as the
/// node's box). Computed once per query, applied per node.
template <class S>
struct SlabDirection {
  int k = 0, k1 = 1;
  S alpha = 0, beta = 0;
  SlabDirection() = default;
  SlabDirection(S vx, S vy) {
    static constexpr int N[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    S best = -std::numeric_limits<S>::infinity();
    for (int i = 0; i < 8; ++i) {
      const int j = (i + 1) & 7;
      const S a = vx * S(N[j][1]) - vy * S(N[j][0]), b = S(N[i][0]) * vy - S(N[i][1]) * vx;
      // The sector holding v has both coefficients ≥ 0; on a boundary rounding may leave one at −0
      // or a few ulps below: take the sector whose smaller coefficient is largest.
      if (std::min(a, b) > best) {
        best = std::min(a, b);
        k = i;
        k1 = j;
        alpha = a;
        beta = b;
      }
    }
  }
  S lower(const NodeSlabs& s) const { return alpha * S(s.min[static_cast<std::size_t>(k)]) + beta * S(s.min[static_cast<std::size_t>(k1)]); }
};
}  // namespace detail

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
    build_slabs();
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
  /// Per tree node (same index as `tree().nodes()`): the octagon around its footprint in the xy-plane.
  std::span<const NodeSlabs> node_slabs() const { return {slabs_.data(), slabs_.size()}; }
  /// Leaf position of an original face id.
  int position_of(int face_id) const { return by_id_[static_cast<std::size_t>(face_id)]; }
  std::size_t num_faces() const { return faces_.size(); }
  std::size_t num_edges() const { return num_edges_; }
  std::size_t num_vertices() const { return num_vertices_; }

 private:
  AabbTree<S> tree_;
  std::vector<Face> faces_;
  std::vector<typename AabbTree<S>::Node> boxes_;
  std::vector<NodeSlabs, detail::LineAllocator<NodeSlabs>> slabs_;
  std::vector<int> by_id_;
  std::size_t num_edges_ = 0, num_vertices_ = 0;

  /// Children follow their parent in the node array, so one backward pass fills leaves from their
  /// triangles and internal nodes from their two children. Index 1 is the tree's padding node.
  void build_slabs() {
    const auto nodes = tree_.nodes();
    slabs_.assign(nodes.size(), NodeSlabs{});
    for (std::size_t i = nodes.size(); i-- > 0;) {
      if (i == 1) continue;
      const auto& n = nodes[i];
      std::array<float, 8>& m = slabs_[i].min;
      if (n.leaf()) {
        std::array<S, 8> lo;
        lo.fill(std::numeric_limits<S>::infinity());
        for (int t = n.first; t < n.first + n.count; ++t) {
          const Face& f = faces_[static_cast<std::size_t>(t)];
          for (const Vec3<S>* q : {&f.a, &f.b, &f.c}) {
            const S x = q->x(), y = q->y();
            const std::array<S, 8> v{x, x + y, y, y - x, -x, -x - y, -y, x - y};
            for (std::size_t k = 0; k < 8; ++k) lo[k] = std::min(lo[k], v[k]);
          }
        }
        // x + y and the like round once in S: step one more float down so the float stays ≤ the exact value.
        for (std::size_t k = 0; k < 8; ++k) {
          const float f = detail::float_below(lo[k]);
          m[k] = (k & 1) ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
        }
      } else {
        const auto& a = slabs_[static_cast<std::size_t>(n.first)].min;
        const auto& b = slabs_[static_cast<std::size_t>(n.first + 1)].min;
        for (std::size_t k = 0; k < 8; ++k) m[k] = std::min(a[k], b[k]);
      }
    }
    if (slabs_.size() > 1) slabs_[1] = slabs_[0];
  }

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
