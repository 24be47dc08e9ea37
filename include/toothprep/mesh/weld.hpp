#pragma once
/// \file
/// Merges coincident vertices (an STL triangle soup into an indexed mesh) by spatial hashing.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "toothprep/core/error.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// Options of `weld`.
template <class S>
struct WeldOptions {
  /// Vertices closer than this (mm, Euclidean, inclusive) merge. Negative: automatic,
  /// 1e-6 × the diagonal of the bounding box of the finite vertices. Zero: only exactly equal
  /// coordinates merge (+0 and -0 are equal).
  S tolerance_mm = S(-1);
  /// Drop the faces that welding leaves with a repeated vertex index (collapsed slivers).
  bool drop_degenerate_faces = false;
};

/// Result of `weld_with_map`.
template <class S>
struct WeldResult {
  TriMesh<S> mesh;
  /// For each input vertex, its output vertex (#V_in entries).
  std::vector<int> vertex_map;
  /// The tolerance used (mm), after resolving the automatic default.
  S tolerance_mm = S(0);
  /// Faces removed because they became degenerate (only with drop_degenerate_faces).
  int num_dropped_faces = 0;
};

namespace weld_detail {

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};

inline std::uint64_t hash(const CellKey& k) {
  // splitmix-style mixing of the three coordinates.
  auto mix = [](std::uint64_t h) {
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebULL;
    h ^= h >> 31;
    return h;
  };
  return mix(static_cast<std::uint64_t>(k.x) * 0x9e3779b97f4a7c15ULL ^ mix(static_cast<std::uint64_t>(k.y) + 0x632be59bd9b4e019ULL) ^
             mix(static_cast<std::uint64_t>(k.z) * 0x85ebca6bULL + 0xc2b2ae3d27d4eb4fULL));
}

/// Open-addressing map from grid cells to the head of a linked list of representative vertices.
/// A slot holds only the head's id: the cell of a representative is recomputed from its position
/// (`key_of(r)`), so a probe touches the slot array and the representative it needs anyway.
template <class KeyOf>
class CellTable {
 public:
  CellTable(std::size_t expected, KeyOf key_of) : key_of_(key_of) {
    std::size_t n = 16;
    while (n < 2 * expected) n <<= 1;
    slots_.assign(n, -1);
    mask_ = n - 1;
  }
  /// Head representative of the cell, or -1.
  int head(const CellKey& k) const {
    for (std::size_t i = hash(k) & mask_;; i = (i + 1) & mask_) {
      const int h = slots_[i];
      if (h < 0 || key_of_(h) == k) return h;
    }
  }
  /// Pushes representative r (whose cell is k) onto the cell's list; `next[r]` receives the previous head.
  void push(const CellKey& k, int r, std::vector<int>& next) {
    std::size_t i = hash(k) & mask_;
    while (slots_[i] >= 0 && !(key_of_(slots_[i]) == k)) i = (i + 1) & mask_;
    next[static_cast<std::size_t>(r)] = slots_[i];
    if (slots_[i] < 0 && 2 * ++cells_ > slots_.size()) {
      slots_[i] = r;
      grow();
      return;
    }
    slots_[i] = r;
  }

 private:
  void grow() {
    std::vector<int> old(slots_.size() * 2, -1);
    slots_.swap(old);
    mask_ = slots_.size() - 1;
    for (int h : old) {
      if (h < 0) continue;
      std::size_t i = hash(key_of_(h)) & mask_;
      while (slots_[i] >= 0) i = (i + 1) & mask_;
      slots_[i] = h;
    }
  }
  KeyOf key_of_;
  std::vector<int> slots_;
  std::size_t mask_ = 0, cells_ = 0;
};

inline std::int64_t cell_of(double t) {
  constexpr double lim = 4.0e18;
  return static_cast<std::int64_t>(std::floor(std::clamp(t, -lim, lim)));
}
inline std::int64_t bits_of(double t) {
  if (t == 0.0) t = 0.0;  // -0 == +0
  std::int64_t b;
  std::memcpy(&b, &t, sizeof b);
  return b;
}

}  // namespace weld_detail

/// The automatic weld tolerance: 1e-6 × the bounding-box diagonal of the finite vertices (mm);
/// 0 for an empty mesh or a single point.
template <TriangleMesh M>
mesh_scalar_t<M> auto_weld_tolerance(const M& mesh) {
  using S = mesh_scalar_t<M>;
  Vec3<S> lo = Vec3<S>::Constant(std::numeric_limits<S>::infinity()), hi = -lo;
  bool any = false;
  for (std::size_t i = 0, n = num_vertices(mesh); i < n; ++i) {
    const Vec3<S> p = vertex(mesh, i);
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    any = true;
  }
  if (!any) return S(0);
  const S d = (hi - lo).norm();
  return std::isfinite(d) ? S(1e-6) * d : S(0);
}

/// Welds vertices within `tolerance_mm` of each other and re-indexes the faces.
///
/// Greedy and deterministic: input vertices are visited in index order; each joins the nearest
/// already-created output vertex within the tolerance (ties: the lower output index), or else
/// becomes a new output vertex at its own position. Output vertices therefore keep the position of
/// their first input vertex and appear in order of first occurrence. Merging is not transitive: a
/// chain of points each within the tolerance of the next may weld into several vertices. Non-finite vertices are
/// never merged. Face orientation and order are kept; faces collapsed to a repeated index are kept
/// unless `drop_degenerate_faces`. Expected O(#V) time with a hash grid of cell 2×tolerance.
/// Throws InputError when a face has an index out of range.
template <TriangleMesh M>
WeldResult<mesh_scalar_t<M>> weld_with_map(const M& mesh, const WeldOptions<mesh_scalar_t<M>>& opt = {}) {
  using S = mesh_scalar_t<M>;
  using namespace weld_detail;
  const std::size_t nv = num_vertices(mesh), nf = num_faces(mesh);
  WeldResult<S> res;
  const S tol = opt.tolerance_mm < S(0) ? auto_weld_tolerance(mesh) : opt.tolerance_mm;
  res.tolerance_mm = tol;
  res.vertex_map.assign(nv, -1);

  std::vector<Vec3<S>> reps;  // output positions
  std::vector<int> next;      // linked list of representatives per cell
  reps.reserve(nv / 4 + 16);
  next.reserve(nv / 4 + 16);
  const bool exact = !(tol > S(0)) || !std::isfinite(tol);
  const double cell = exact ? 1.0 : 2.0 * static_cast<double>(tol);
  const S tol2 = exact ? S(0) : tol * tol;
  auto key_of_point = [exact, cell](const Vec3<S>& p) {
    if (exact) return CellKey{bits_of(double(p.x())), bits_of(double(p.y())), bits_of(double(p.z()))};
    return CellKey{cell_of(double(p.x()) / cell), cell_of(double(p.y()) / cell), cell_of(double(p.z()) / cell)};
  };
  auto key_of_rep = [&reps, &key_of_point](int r) { return key_of_point(reps[static_cast<std::size_t>(r)]); };
  CellTable<decltype(key_of_rep)> table(nv / 4 + 16, key_of_rep);
  auto add_rep = [&](const Vec3<S>& p) {
    reps.push_back(p);
    next.push_back(-1);
    return static_cast<int>(reps.size() - 1);
  };
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3<S> p = vertex(mesh, i);
    if (!p.allFinite()) {
      res.vertex_map[i] = add_rep(p);  // never in the table
      continue;
    }
    const CellKey k = key_of_point(p);
    if (exact) {
      int r = table.head(k);
      if (r < 0) {
        r = add_rep(p);
        table.push(k, r, next);
      }
      res.vertex_map[i] = r;
      continue;
    }
    // The tolerance ball (radius cell/2) reaches only the neighbour cell on the nearer side per axis.
    std::int64_t o[3];
    for (int a = 0; a < 3; ++a) {
      const double u = double(p(a)) / cell;
      o[a] = u - std::floor(u) < 0.5 ? -1 : 1;
    }
    int best = -1;
    S best_d2 = std::numeric_limits<S>::infinity();
    for (int corner = 0; corner < 8 && best_d2 > S(0); ++corner) {
      const CellKey q{k.x + ((corner & 1) ? o[0] : 0), k.y + ((corner & 2) ? o[1] : 0), k.z + ((corner & 4) ? o[2] : 0)};
      for (int r = table.head(q); r >= 0; r = next[static_cast<std::size_t>(r)]) {
        const S d2 = (reps[static_cast<std::size_t>(r)] - p).squaredNorm();
        if (d2 <= tol2 && (d2 < best_d2 || (d2 == best_d2 && r < best))) {
          best = r;
          best_d2 = d2;
        }
      }
    }
    if (best < 0) {
      best = add_rep(p);
      table.push(k, best, next);
    }
    res.vertex_map[i] = best;
  }

  res.mesh.V.resize(static_cast<Eigen::Index>(reps.size()), 3);
  for (std::size_t r = 0; r < reps.size(); ++r) res.mesh.V.row(static_cast<Eigen::Index>(r)) = reps[r].transpose();
  res.mesh.F.resize(static_cast<Eigen::Index>(nf), 3);
  Eigen::Index out = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = face(mesh, f);
    int m[3];
    for (int j = 0; j < 3; ++j) {
      const int v = t[static_cast<std::size_t>(j)];
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw InputError("weld: face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                         " out of range (the mesh has " + std::to_string(nv) + " vertices)");
      m[j] = res.vertex_map[static_cast<std::size_t>(v)];
    }
    if (opt.drop_degenerate_faces && (m[0] == m[1] || m[1] == m[2] || m[0] == m[2])) {
      ++res.num_dropped_faces;
      continue;
    }
    res.mesh.F.row(out++) << m[0], m[1], m[2];
  }
  res.mesh.F.conservativeResize(out, 3);
  return res;
}

/// `weld_with_map` without the map: the welded mesh.
template <TriangleMesh M>
TriMesh<mesh_scalar_t<M>> weld(const M& mesh, const WeldOptions<mesh_scalar_t<M>>& opt = {}) {
  return std::move(weld_with_map(mesh, opt).mesh);
}

/// Welds with an explicit tolerance (mm); negative means automatic. Faces are all kept.
template <TriangleMesh M, std::floating_point T>
TriMesh<mesh_scalar_t<M>> weld(const M& mesh, T tolerance_mm) {
  return weld(mesh, WeldOptions<mesh_scalar_t<M>>{.tolerance_mm = static_cast<mesh_scalar_t<M>>(tolerance_mm)});
}

}  // namespace toothprep
