#pragma once
/// \file
/// Combinatorial structure of a triangle mesh, derived once: unique edges, edge→faces, vertex→faces,
/// boundary edges, ordered boundary loops, connected components, non-manifold elements and
/// orientation consistency.

#include <algorithm>
#include <array>
#include <cstddef>
#include <numeric>
#include <vector>

#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

struct Topology {
  /// Unique undirected edges, each as {lo, hi} vertex ids with lo < hi, sorted.
  std::vector<std::array<int, 2>> edges;
  /// For each edge, its first two incident faces (-1 where absent). Edges with more are non-manifold.
  std::vector<std::array<int, 2>> edge_faces;
  /// Number of faces on each edge (1 = boundary, 2 = interior, >2 = non-manifold).
  std::vector<int> edge_face_count;
  /// For each face, the edge ids of its sides (v0v1, v1v2, v2v0).
  std::vector<std::array<int, 3>> face_edges;
  /// Vertex→faces in CSR form: faces of vertex v are vertex_faces[vertex_face_offsets[v] .. [v+1]).
  std::vector<int> vertex_face_offsets;
  std::vector<int> vertex_faces;
  /// Edge ids used by exactly one face.
  std::vector<int> boundary_edges;
  /// Closed boundary loops as vertex ids, each ordered along its faces' orientation (the face lies to
  /// the left when walking the loop seen from the face's outer side). A loop does not repeat its first vertex.
  std::vector<std::vector<int>> boundary_loops;
  /// Boundary edges that could not be closed into a loop (non-manifold boundary), as edge ids.
  std::vector<int> open_boundary_edges;
  /// Connected component id per face (faces connected through shared edges), and their count.
  std::vector<int> face_component;
  int num_components = 0;
  /// Edge ids with more than two faces; vertex ids whose incident faces form more than one fan.
  std::vector<int> non_manifold_edges;
  std::vector<int> non_manifold_vertices;
  /// Interior edges whose two faces traverse them in the same direction (inconsistent orientation).
  std::vector<int> inconsistent_edges;
  bool orientation_consistent = true;

  bool closed() const { return boundary_edges.empty(); }
};

/// O(#F log #F). Degenerate faces (repeated vertex ids) are kept but contribute no edge to themselves twice.
template <TriangleMesh M>
Topology build_topology(const M& m) {
  Topology t;
  const int nf = static_cast<int>(num_faces(m));
  const int nv = static_cast<int>(num_vertices(m));

  // Half-edges (lo, hi, face, side, forward) sorted by the undirected edge.
  struct Half { int lo, hi, f, side; bool fwd; };
  std::vector<Half> halves;
  halves.reserve(static_cast<std::size_t>(nf) * 3);
  std::vector<std::array<int, 3>> faces(static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    faces[static_cast<std::size_t>(f)] = face(m, static_cast<std::size_t>(f));
    const auto& tri = faces[static_cast<std::size_t>(f)];
    for (int s = 0; s < 3; ++s) {
      const int a = tri[static_cast<std::size_t>(s)], b = tri[static_cast<std::size_t>((s + 1) % 3)];
      halves.push_back({std::min(a, b), std::max(a, b), f, s, a < b});
    }
  }
  std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.f < y.f;
  });
  t.face_edges.assign(static_cast<std::size_t>(nf), {-1, -1, -1});
  for (std::size_t i = 0; i < halves.size();) {
    std::size_t j = i;
    while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi) ++j;
    const int e = static_cast<int>(t.edges.size());
    t.edges.push_back({halves[i].lo, halves[i].hi});
    std::array<int, 2> ef{-1, -1};
    for (std::size_t k = i; k < j; ++k) {
      if (k - i < 2) ef[k - i] = halves[k].f;
      t.face_edges[static_cast<std::size_t>(halves[k].f)][static_cast<std::size_t>(halves[k].side)] = e;
    }
    t.edge_faces.push_back(ef);
    const int count = static_cast<int>(j - i);
    t.edge_face_count.push_back(count);
    if (count == 1) t.boundary_edges.push_back(e);
    if (count > 2) t.non_manifold_edges.push_back(e);
    if (count == 2 && halves[i].fwd == halves[i + 1].fwd) t.inconsistent_edges.push_back(e);
    i = j;
  }
  t.orientation_consistent = t.inconsistent_edges.empty();

  // Vertex -> faces (CSR).
  t.vertex_face_offsets.assign(static_cast<std::size_t>(nv) + 1, 0);
  for (const auto& tri : faces)
    for (int v : tri)
      if (v >= 0 && v < nv) ++t.vertex_face_offsets[static_cast<std::size_t>(v) + 1];
  std::partial_sum(t.vertex_face_offsets.begin(), t.vertex_face_offsets.end(), t.vertex_face_offsets.begin());
  t.vertex_faces.assign(static_cast<std::size_t>(t.vertex_face_offsets.back()), -1);
  {
    std::vector<int> fill(t.vertex_face_offsets.begin(), t.vertex_face_offsets.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int v : faces[static_cast<std::size_t>(f)])
        if (v >= 0 && v < nv) t.vertex_faces[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] = f;
  }

  // Connected components over faces sharing a manifold or boundary edge (union-find).
  std::vector<int> parent(static_cast<std::size_t>(nf));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      x = parent[static_cast<std::size_t>(x)];
    }
    return x;
  };
  for (const auto& ef : t.edge_faces)
    if (ef[1] >= 0) parent[static_cast<std::size_t>(find(ef[0]))] = find(ef[1]);
  t.face_component.assign(static_cast<std::size_t>(nf), -1);
  std::vector<int> label(static_cast<std::size_t>(nf), -1);
  for (int f = 0; f < nf; ++f) {
    const int r = find(f);
    if (label[static_cast<std::size_t>(r)] < 0) label[static_cast<std::size_t>(r)] = t.num_components++;
    t.face_component[static_cast<std::size_t>(f)] = label[static_cast<std::size_t>(r)];
  }

  // Non-manifold vertices: the faces around a vertex, linked through shared edges at that vertex,
  // must form a single fan.
  for (int v = 0; v < nv; ++v) {
    const int b = t.vertex_face_offsets[static_cast<std::size_t>(v)], e = t.vertex_face_offsets[static_cast<std::size_t>(v) + 1];
    if (e - b <= 1) continue;
    std::vector<int> local(t.vertex_faces.begin() + b, t.vertex_faces.begin() + e);
    std::vector<int> lp(local.size());
    std::iota(lp.begin(), lp.end(), 0);
    auto lfind = [&](int x) {
      while (lp[static_cast<std::size_t>(x)] != x) x = lp[static_cast<std::size_t>(x)] = lp[static_cast<std::size_t>(lp[static_cast<std::size_t>(x)])];
      return x;
    };
    for (std::size_t i = 0; i < local.size(); ++i)
      for (int s = 0; s < 3; ++s) {
        const int ed = t.face_edges[static_cast<std::size_t>(local[i])][static_cast<std::size_t>(s)];
        if (ed < 0) continue;
        const auto& ev = t.edges[static_cast<std::size_t>(ed)];
        if (ev[0] != v && ev[1] != v) continue;
        const auto& ef = t.edge_faces[static_cast<std::size_t>(ed)];
        if (ef[1] < 0 || t.edge_face_count[static_cast<std::size_t>(ed)] > 2) continue;
        const int other = ef[0] == local[i] ? ef[1] : ef[0];
        const auto it = std::find(local.begin(), local.end(), other);
        if (it != local.end()) lp[static_cast<std::size_t>(lfind(static_cast<int>(i)))] = lfind(static_cast<int>(it - local.begin()));
      }
    int fans = 0;
    for (std::size_t i = 0; i < local.size(); ++i)
      if (lfind(static_cast<int>(i)) == static_cast<int>(i)) ++fans;
    if (fans > 1) t.non_manifold_vertices.push_back(v);
  }

  // Ordered boundary loops: follow each boundary half-edge a->b as its face traverses it.
  std::vector<std::array<int, 2>> directed;  // a, b per boundary edge
  directed.reserve(t.boundary_edges.size());
  for (int e : t.boundary_edges) {
    const int f = t.edge_faces[static_cast<std::size_t>(e)][0];
    const auto& tri = faces[static_cast<std::size_t>(f)];
    for (int s = 0; s < 3; ++s)
      if (t.face_edges[static_cast<std::size_t>(f)][static_cast<std::size_t>(s)] == e) {
        directed.push_back({tri[static_cast<std::size_t>(s)], tri[static_cast<std::size_t>((s + 1) % 3)]});
        break;
      }
  }
  // Outgoing boundary half-edges per start vertex, sorted for determinism.
  std::vector<std::size_t> order(directed.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return directed[x] < directed[y]; });
  std::vector<bool> used(directed.size(), false);
  auto next_from = [&](int a) -> std::ptrdiff_t {
    auto it = std::lower_bound(order.begin(), order.end(), a, [&](std::size_t k, int val) { return directed[k][0] < val; });
    for (; it != order.end() && directed[*it][0] == a; ++it)
      if (!used[*it]) return static_cast<std::ptrdiff_t>(*it);
    return -1;
  };
  for (std::size_t start : order) {
    if (used[start]) continue;
    std::vector<int> loop;
    std::vector<std::size_t> taken;
    std::ptrdiff_t k = static_cast<std::ptrdiff_t>(start);
    const int first = directed[start][0];
    bool closed = false;
    while (k >= 0) {
      used[static_cast<std::size_t>(k)] = true;
      taken.push_back(static_cast<std::size_t>(k));
      loop.push_back(directed[static_cast<std::size_t>(k)][0]);
      const int b = directed[static_cast<std::size_t>(k)][1];
      if (b == first) { closed = true; break; }
      k = next_from(b);
    }
    if (closed && loop.size() >= 3) {
      t.boundary_loops.push_back(std::move(loop));
    } else {
      for (std::size_t d : taken) {
        const int lo = std::min(directed[d][0], directed[d][1]), hi = std::max(directed[d][0], directed[d][1]);
        const auto it = std::lower_bound(t.edges.begin(), t.edges.end(), std::array<int, 2>{lo, hi});
        t.open_boundary_edges.push_back(static_cast<int>(it - t.edges.begin()));
      }
    }
  }
  return t;
}

}  // namespace toothprep
