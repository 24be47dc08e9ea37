#pragma once
/// \file
/// Checks a mesh for the defects that break planning (non-finite coordinates, bad indices,
/// degenerate and duplicated faces, non-manifold and inconsistently oriented parts) and reports
/// them as a value; callers decide what is fatal.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

#include "toothprep/core/tolerances.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// What `validate` found. Element lists hold ids in increasing order.
struct ValidationReport {
  std::size_t num_vertices = 0;
  std::size_t num_faces = 0;
  /// Vertices with a NaN or infinite coordinate.
  std::vector<int> non_finite_vertices;
  /// Faces with a vertex index < 0 or ≥ #V. These faces are left out of every other check.
  std::vector<int> out_of_range_faces;
  /// Faces naming the same vertex twice. They are left out of the duplicate and topology checks
  /// (a sliver collapsed by welding then leaves its neighbours properly joined).
  std::vector<int> repeated_index_faces;
  /// Faces with three distinct vertices but (near) zero area: height over the longest side at most
  /// the length tolerance (this includes three coincident points). Faces on non-finite vertices are
  /// not tested.
  std::vector<int> zero_area_faces;
  /// Faces with the same three vertices as an earlier face, in either orientation (the later copies).
  std::vector<int> duplicated_faces;
  /// Edges (as vertex pairs, lo < hi) shared by more than two faces.
  std::vector<std::array<int, 2>> non_manifold_edges;
  /// Vertices whose faces form more than one fan (e.g. two parts touching at a point).
  std::vector<int> non_manifold_vertices;
  /// Interior edges whose two faces run through them in the same direction.
  std::size_t num_inconsistent_edges = 0;
  /// Connected components (over shared edges) that contain such an edge.
  std::vector<int> inconsistently_oriented_components;
  /// Edges with one face, the closed loops they form, and boundary edges that close no loop.
  std::size_t num_boundary_edges = 0;
  std::size_t num_boundary_loops = 0;
  std::size_t num_open_boundary_edges = 0;
  /// Connected components of faces (through shared edges).
  int num_components = 0;
  /// Vertices used by no face (harmless, reported for information).
  std::size_t num_unreferenced_vertices = 0;

  bool degenerate_free() const { return repeated_index_faces.empty() && zero_area_faces.empty(); }
  bool manifold() const { return non_manifold_edges.empty() && non_manifold_vertices.empty() && num_open_boundary_edges == 0; }
  bool orientation_consistent() const { return num_inconsistent_edges == 0; }
  /// No boundary edge (and at least one face).
  bool closed() const { return num_faces > 0 && num_boundary_edges == 0 && out_of_range_faces.empty(); }
  /// No defect: finite, in range, no degenerate or duplicated faces, manifold, consistently
  /// oriented. Boundaries are allowed (a prepared tooth is open at its finishing line).
  bool ok() const {
    return non_finite_vertices.empty() && out_of_range_faces.empty() && degenerate_free() && duplicated_faces.empty() &&
           manifold() && orientation_consistent();
  }
  /// `ok()` and `closed()`: a solid's surface.
  bool watertight() const { return ok() && closed(); }

  /// A human-readable paragraph: counts, then each defect with up to 8 example ids, e.g.
  /// "5588 faces, 2796 vertices, 1 component, closed, consistently oriented: OK".
  std::string summary() const {
    auto list = [](const auto& ids) {
      std::string s;
      const std::size_t n = std::min<std::size_t>(ids.size(), 8);
      for (std::size_t i = 0; i < n; ++i) {
        if (i) s += ", ";
        if constexpr (std::is_same_v<std::decay_t<decltype(ids[i])>, std::array<int, 2>>)
          s += std::to_string(ids[i][0]) + "-" + std::to_string(ids[i][1]);
        else
          s += std::to_string(ids[i]);
      }
      if (ids.size() > n) s += ", ...";
      return s;
    };
    std::string s = std::to_string(num_faces) + " faces, " + std::to_string(num_vertices) + " vertices, " +
                    std::to_string(num_components) + (num_components == 1 ? " component, " : " components, ");
    if (closed())
      s += "closed";
    else
      s += std::to_string(num_boundary_loops) + (num_boundary_loops == 1 ? " boundary loop" : " boundary loops") + " (" +
           std::to_string(num_boundary_edges) + " boundary edges)";
    s += orientation_consistent() ? ", consistently oriented" : ", inconsistently oriented";
    std::vector<std::string> problems;
    auto add = [&](std::size_t n, const std::string& what, const std::string& ids) {
      if (n) problems.push_back(std::to_string(n) + " " + what + (ids.empty() ? "" : " (" + ids + ")"));
    };
    add(non_finite_vertices.size(), "non-finite vertices", list(non_finite_vertices));
    add(out_of_range_faces.size(), "faces with out-of-range indices", list(out_of_range_faces));
    add(repeated_index_faces.size(), "faces with a repeated vertex", list(repeated_index_faces));
    add(zero_area_faces.size(), "zero-area faces", list(zero_area_faces));
    add(duplicated_faces.size(), "duplicated faces", list(duplicated_faces));
    add(non_manifold_edges.size(), "non-manifold edges", list(non_manifold_edges));
    add(non_manifold_vertices.size(), "non-manifold vertices", list(non_manifold_vertices));
    add(num_open_boundary_edges, "boundary edges closing no loop", "");
    add(num_inconsistent_edges, "inconsistently oriented edges in components", list(inconsistently_oriented_components));
    if (problems.empty()) return s + ": OK";
    s += ": ";
    for (std::size_t i = 0; i < problems.size(); ++i) s += (i ? "; " : "") + problems[i];
    return s;
  }
};

namespace validate_detail {
/// Indices only: what build_topology needs, over the faces whose indices are in range.
struct IndexMesh {
  std::size_t nv = 0;
  std::vector<std::array<int, 3>> faces;
};
}  // namespace validate_detail

template <>
struct mesh_traits<validate_detail::IndexMesh> {
  using Scalar = double;
  static std::size_t num_vertices(const validate_detail::IndexMesh& m) { return m.nv; }
  static std::size_t num_faces(const validate_detail::IndexMesh& m) { return m.faces.size(); }
  static Vec3<double> vertex(const validate_detail::IndexMesh&, std::size_t) { return Vec3<double>::Zero(); }
  static std::array<int, 3> face(const validate_detail::IndexMesh& m, std::size_t f) { return m.faces[f]; }
};

/// Validates any TriangleMesh; never throws on bad data (only on allocation failure).
/// Zero-area test: a face with distinct vertices is degenerate when twice its area is at most
/// `tol.length_mm` × its longest side (its height is below the length tolerance). O(#F log #F).
template <TriangleMesh M>
ValidationReport validate(const M& mesh, const Tolerances<mesh_scalar_t<M>>& tol = Tolerances<mesh_scalar_t<M>>::for_scalar()) {
  using S = mesh_scalar_t<M>;
  ValidationReport r;
  const std::size_t nv = num_vertices(mesh), nf = num_faces(mesh);
  r.num_vertices = nv;
  r.num_faces = nf;
  std::vector<char> finite(nv, 1);
  for (std::size_t i = 0; i < nv; ++i)
    if (!vertex(mesh, i).allFinite()) {
      finite[i] = 0;
      r.non_finite_vertices.push_back(static_cast<int>(i));
    }

  validate_detail::IndexMesh im;
  im.nv = nv;
  im.faces.reserve(nf);
  std::vector<int> original;  // im face -> input face
  original.reserve(nf);
  std::vector<char> used(nv, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::array<int, 3> t = face(mesh, f);
    const bool in_range = std::all_of(t.begin(), t.end(), [&](int v) { return v >= 0 && static_cast<std::size_t>(v) < nv; });
    if (!in_range) {
      r.out_of_range_faces.push_back(static_cast<int>(f));
      continue;
    }
    for (int v : t) used[static_cast<std::size_t>(v)] = 1;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      r.repeated_index_faces.push_back(static_cast<int>(f));
      continue;
    }
    im.faces.push_back(t);
    original.push_back(static_cast<int>(f));
    if (!finite[static_cast<std::size_t>(t[0])] || !finite[static_cast<std::size_t>(t[1])] || !finite[static_cast<std::size_t>(t[2])])
      continue;
    const Vec3<S> a = vertex(mesh, static_cast<std::size_t>(t[0]));
    const Vec3<S> b = vertex(mesh, static_cast<std::size_t>(t[1]));
    const Vec3<S> c = vertex(mesh, static_cast<std::size_t>(t[2]));
    const S twice_area = (b - a).cross(c - a).norm();
    const S longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (!(twice_area > tol.length_mm * longest) || longest == S(0)) r.zero_area_faces.push_back(static_cast<int>(f));
  }
  r.num_unreferenced_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));

  // Duplicated faces: equal sorted vertex triples.
  {
    std::vector<std::pair<std::array<int, 3>, int>> key(im.faces.size());
    for (std::size_t i = 0; i < im.faces.size(); ++i) {
      std::array<int, 3> t = im.faces[i];
      std::sort(t.begin(), t.end());
      key[i] = {t, original[i]};
    }
    std::sort(key.begin(), key.end());
    for (std::size_t i = 1; i < key.size(); ++i)
      if (key[i].first == key[i - 1].first) r.duplicated_faces.push_back(key[i].second);
    std::sort(r.duplicated_faces.begin(), r.duplicated_faces.end());
  }

  const Topology t = build_topology(im);
  for (int e : t.non_manifold_edges) r.non_manifold_edges.push_back(t.edges[static_cast<std::size_t>(e)]);
  r.non_manifold_vertices = t.non_manifold_vertices;
  r.num_inconsistent_edges = t.inconsistent_edges.size();
  for (int e : t.inconsistent_edges)
    r.inconsistently_oriented_components.push_back(t.face_component[static_cast<std::size_t>(t.edge_faces[static_cast<std::size_t>(e)][0])]);
  std::sort(r.inconsistently_oriented_components.begin(), r.inconsistently_oriented_components.end());
  r.inconsistently_oriented_components.erase(
      std::unique(r.inconsistently_oriented_components.begin(), r.inconsistently_oriented_components.end()),
      r.inconsistently_oriented_components.end());
  r.num_boundary_edges = t.boundary_edges.size();
  r.num_boundary_loops = t.boundary_loops.size();
  r.num_open_boundary_edges = t.open_boundary_edges.size();
  r.num_components = t.num_components;
  return r;
}

}  // namespace toothprep
