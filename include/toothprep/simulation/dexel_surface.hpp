#pragma once
/// \file
/// The surface of a tri-dexel volume as a closed triangle mesh (surface nets over the dexel grid).
///
/// Inside/outside at the grid nodes comes from the z-dexels (half-open intervals). Every grid edge
/// whose end nodes differ lies on a dexel of its own direction, and that dexel's interval endpoint
/// gives the exact crossing: z-edges from the z-dexels, x-edges from the x-dexels, y-edges from the
/// y-dexels (midpoint where a family is absent or disagrees by more than half a cell). Each grid cell
/// with crossings gets one vertex at the mean of its crossings — on a plane the mean of points on the
/// plane lies on it, so flat walls and floors are reproduced to rounding; sharp edges are rounded
/// within one cell. Each crossing edge becomes a quad of its four cells, split along the shorter
/// diagonal, oriented outward. The mesh is closed (every edge has an even number of faces) because the
/// grid border is empty; rare cells with two sheets give non-manifold vertices.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/simulation/dexel_stock.hpp"

namespace toothprep::simulation {

namespace detail {

template <class S>
struct EdgeCrossing {
  Vec3<S> p;
  std::array<std::int64_t, 4> cells;   // counter-clockwise about the outward normal
};

// Crossing along a dexel row of endpoints e on the edge (c0, c1]; fallback midpoint.
template <class S>
S crossing_on_row(const std::vector<S>* row, S c0, S c1) {
  const S mid = (c0 + c1) / 2;
  if (!row || row->empty()) return mid;
  const S half = (c1 - c0) / 2;
  const auto it0 = std::lower_bound(row->begin(), row->end(), c0 - half);
  S best = mid, bd = std::numeric_limits<S>::infinity();
  for (auto it = it0; it != row->end() && *it <= c1 + half; ++it) {
    const S d = std::abs(*it - mid);
    if (d < bd) { bd = d; best = *it; }
  }
  return std::clamp(best, c0, c1);
}

}  // namespace detail

/// Extracts the boundary of the material as an outward-oriented triangle mesh in the tooth frame.
/// Needs the z-dexels; x- and y-dexels make the walls exact. Empty volume → empty mesh.
template <class S>
TriMesh<S> extract_surface(const DexelVolume<S>& vol) {
  using detail::EdgeCrossing;
  const auto& g = vol.grid;
  const auto& fz = vol.family[2];
  const auto& fx = vol.family[0];
  const auto& fy = vol.family[1];
  TriMesh<S> out;
  if (!fz.present()) return out;
  const int nx = g.count[0], ny = g.count[1], nz = g.count[2];
  const auto key = [&](int i, int j, int k) -> std::int64_t {
    if (i < 0 || j < 0 || k < 0 || i >= nx - 1 || j >= ny - 1 || k >= nz - 1) return -1;
    return std::int64_t(i) + std::int64_t(nx) * (std::int64_t(j) + std::int64_t(ny) * std::int64_t(k));
  };
  std::vector<EdgeCrossing<S>> edges;
  const S d = g.spacing;
  const auto push = [&](const Vec3<S>& p, std::array<std::int64_t, 4> c, bool flip) {
    for (auto x : c) if (x < 0) return;
    if (flip) std::swap(c[1], c[3]);
    edges.push_back({p, c});
  };
  // z-edges.
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const auto& e = fz.rows[fz.row(j, i)];
      std::size_t m = 0;
      while (m < e.size()) {
        const int k = static_cast<int>(std::ceil((e[m] - g.origin.z()) / d)) - 1;  // z_k < e ≤ z_{k+1}
        std::size_t m1 = m;
        S sum = 0;
        while (m1 < e.size() && static_cast<int>(std::ceil((e[m1] - g.origin.z()) / d)) - 1 == k) sum += e[m1++];
        if ((m1 - m) & 1) {
          const bool inside_low = (m & 1) != 0;   // an odd number of endpoints at or below z_k
          const Vec3<S> p(g.coord(0, i), g.coord(1, j), sum / S(m1 - m));
          push(p, {key(i - 1, j - 1, k), key(i, j - 1, k), key(i, j, k), key(i - 1, j, k)}, !inside_low);
        }
        m = m1;
      }
    }
  }
  // x- and y-edges: nodes where two neighbouring z-dexels disagree.
  std::vector<S> merged;
  const auto lateral = [&](int i, int j, int di, int dj) {
    const auto& A = fz.rows[fz.row(j, i)];
    const auto& B = fz.rows[fz.row(j + dj, i + di)];
    if (A == B) return;
    merged.clear();
    std::merge(A.begin(), A.end(), B.begin(), B.end(), std::back_inserter(merged));
    for (std::size_t m = 0; m + 1 < merged.size(); m += 2) {
      // Parity of the combined count is odd on [merged[m], merged[m+1]): the symmetric difference.
      const S c0 = merged[m], c1 = merged[m + 1];
      const int k0 = std::max(0, g.index_ceil(2, c0));
      int k1 = std::min(nz - 1, g.index_ceil(2, c1) - 1);
      for (int k = k0; k <= k1; ++k) {
        const S zk = g.coord(2, k);
        if (zk < c0 || zk >= c1) continue;
        const bool inside_a = detail::contains_half_open(A, zk);
        if (di == 1) {
          const S x0 = g.coord(0, i), x1 = g.coord(0, i + 1);
          const std::vector<S>* row = fx.present() ? &fx.rows[fx.row(j, k)] : nullptr;
          const Vec3<S> p(detail::crossing_on_row(row, x0, x1), g.coord(1, j), zk);
          push(p, {key(i, j - 1, k - 1), key(i, j, k - 1), key(i, j, k), key(i, j - 1, k)}, !inside_a);
        } else {
          const S y0 = g.coord(1, j), y1 = g.coord(1, j + 1);
          const std::vector<S>* row = fy.present() ? &fy.rows[fy.row(i, k)] : nullptr;
          const Vec3<S> p(g.coord(0, i), detail::crossing_on_row(row, y0, y1), zk);
          push(p, {key(i - 1, j, k - 1), key(i - 1, j, k), key(i, j, k), key(i, j, k - 1)}, !inside_a);
        }
      }
    }
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) lateral(i, j, 1, 0);
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i < nx; ++i) lateral(i, j, 0, 1);
  if (edges.empty()) return out;

  // One vertex per cell, at the mean of its crossings.
  std::vector<std::pair<std::int64_t, std::uint32_t>> refs;
  refs.reserve(edges.size() * 4);
  for (std::size_t e = 0; e < edges.size(); ++e)
    for (std::uint32_t c = 0; c < 4; ++c) refs.emplace_back(edges[e].cells[c], static_cast<std::uint32_t>(e * 4 + c));
  std::sort(refs.begin(), refs.end());
  std::vector<int> vid(edges.size() * 4);
  std::vector<Vec3<S>> pos;
  std::vector<int> cnt;
  for (std::size_t m = 0; m < refs.size(); ++m) {
    if (m == 0 || refs[m].first != refs[m - 1].first) {
      pos.push_back(Vec3<S>::Zero());
      cnt.push_back(0);
    }
    const int v = static_cast<int>(pos.size()) - 1;
    vid[refs[m].second] = v;
    pos.back() += edges[refs[m].second / 4].p;
    ++cnt.back();
  }
  out.V.resize(static_cast<Eigen::Index>(pos.size()), 3);
  for (std::size_t v = 0; v < pos.size(); ++v) out.V.row(static_cast<Eigen::Index>(v)) = (pos[v] / S(cnt[v])).transpose();
  out.F.resize(static_cast<Eigen::Index>(edges.size() * 2), 3);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const int a = vid[e * 4], b = vid[e * 4 + 1], c = vid[e * 4 + 2], dd = vid[e * 4 + 3];
    const S d02 = (out.V.row(a) - out.V.row(c)).squaredNorm(), d13 = (out.V.row(b) - out.V.row(dd)).squaredNorm();
    const auto r = static_cast<Eigen::Index>(2 * e);
    if (d02 <= d13) {
      out.F.row(r) << a, b, c;
      out.F.row(r + 1) << a, c, dd;
    } else {
      out.F.row(r) << a, b, dd;
      out.F.row(r + 1) << b, c, dd;
    }
  }
  return out;
}

}  // namespace toothprep::simulation
