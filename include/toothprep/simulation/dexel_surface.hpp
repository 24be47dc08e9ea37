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
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/simulation/detail/parallel.hpp"
#include "toothprep/simulation/dexel_stock.hpp"

namespace toothprep::simulation {

namespace detail {

// A crossing grid edge: the crossing point and, packed, the key of the cell at the edge's node
// (i, j, k), the edge's direction (0 = x, 1 = y, 2 = z) and whether its quad is reversed.
template <class S>
struct SurfaceEdge {
  Vec3<S> p;
  std::int64_t code;   // key · 8 + direction · 2 + flip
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

/// Options for `extract_surface`.
struct SurfaceOptions {
  int threads = 0;   ///< 0: hardware concurrency; the mesh does not depend on it (bit for bit)
};

/// Extracts the boundary of the material as an outward-oriented triangle mesh in the tooth frame.
/// Needs the z-dexels; x- and y-dexels make the walls exact. Empty volume → empty mesh.
///
/// Order (fixed, whatever the thread count): crossing edges are numbered z-edges, then x-edges, then
/// y-edges, each by (y row, x column, z); vertices follow their cells in (z, y, x) order, each the mean
/// of its crossings summed in edge order; crossing edge e gives faces 2e and 2e + 1.
template <class S>
TriMesh<S> extract_surface(const DexelVolume<S>& vol, const SurfaceOptions& opt = {}) {
  using Edge = detail::SurfaceEdge<S>;
  const auto& g = vol.grid;
  const auto& fz = vol.family[2];
  const auto& fx = vol.family[0];
  const auto& fy = vol.family[1];
  TriMesh<S> out;
  if (!fz.present()) return out;
  const int nx = g.count[0], ny = g.count[1], nz = g.count[2];
  const std::int64_t sx = nx, sxy = std::int64_t(nx) * std::int64_t(ny);
  const auto key = [&](int i, int j, int k) -> std::int64_t {
    if (i < 0 || j < 0 || k < 0 || i >= nx - 1 || j >= ny - 1 || k >= nz - 1) return -1;
    return std::int64_t(i) + std::int64_t(nx) * (std::int64_t(j) + std::int64_t(ny) * std::int64_t(k));
  };
  // The four cells around an edge at node (i, j, k), as offsets below the key of cell (i, j, k),
  // counter-clockwise about the outward normal when not flipped; by direction (x, y, z).
  const std::int64_t below[3][4] = {{sx + sxy, sxy, 0, sx}, {1 + sxy, 1, 0, sxy}, {1 + sx, sx, 0, 1}};
  const S d = g.spacing;

  // 1. Crossing edges, in tasks of kRows y rows per direction; task t of direction a is chunk
  //    a·tasks + t, and chunks concatenate in that order.
  constexpr int kRows = 4;
  const std::size_t tasks = static_cast<std::size_t>((ny + kRows - 1) / kRows);
  std::vector<std::vector<Edge>> chunk(3 * tasks);
  // Lowest of the four cells below (i, j, k) by direction; the four are in range iff it and (i, j, k) are.
  constexpr int lowest[3][3] = {{0, 1, 1}, {1, 0, 1}, {1, 1, 0}};
  const auto push = [&](std::vector<Edge>& to, const Vec3<S>& p, int dir, int i, int j, int k, bool flip) {
    const std::int64_t c = key(i, j, k);
    if (c < 0 || key(i - lowest[dir][0], j - lowest[dir][1], k - lowest[dir][2]) < 0) return;
    to.push_back({p, c * 8 + dir * 2 + (flip ? 1 : 0)});
  };
  const auto z_rows = [&](int ja, int jb, std::vector<Edge>& to) {
    for (int j = ja; j < jb; ++j) {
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
            push(to, Vec3<S>(g.coord(0, i), g.coord(1, j), sum / S(m1 - m)), 2, i, j, k, !inside_low);
          }
          m = m1;
        }
      }
    }
  };
  // x- and y-edges: nodes where two neighbouring z-dexels disagree.
  const auto lateral = [&](int i, int j, int di, int dj, std::vector<S>& merged, std::vector<Edge>& to) {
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
          push(to, Vec3<S>(detail::crossing_on_row(row, x0, x1), g.coord(1, j), zk), 0, i, j, k, !inside_a);
        } else {
          const S y0 = g.coord(1, j), y1 = g.coord(1, j + 1);
          const std::vector<S>* row = fy.present() ? &fy.rows[fy.row(i, k)] : nullptr;
          push(to, Vec3<S>(g.coord(0, i), detail::crossing_on_row(row, y0, y1), zk), 1, i, j, k, !inside_a);
        }
      }
    }
  };
  detail::parallel_tasks(3 * tasks, opt.threads, [&](std::size_t c) {
    const int a = static_cast<int>(c / tasks);
    const int ja = static_cast<int>(c % tasks) * kRows, jb = std::min(ny, ja + kRows);
    std::vector<Edge>& to = chunk[c];
    std::vector<S> merged;
    if (a == 0) {
      z_rows(ja, jb, to);
    } else if (a == 1) {
      for (int j = ja; j < jb; ++j)
        for (int i = 0; i + 1 < nx; ++i) lateral(i, j, 1, 0, merged, to);
    } else {
      for (int j = ja; j < std::min(jb, ny - 1); ++j)
        for (int i = 0; i < nx; ++i) lateral(i, j, 0, 1, merged, to);
    }
  });
  std::vector<std::size_t> first(chunk.size() + 1, 0);   // global number of each chunk's first edge
  for (std::size_t c = 0; c < chunk.size(); ++c) first[c + 1] = first[c] + chunk[c].size();
  const std::size_t ne = first.back();
  if (ne == 0) return out;

  // 2. Occupied cells as a bitmap over cell keys; a vertex's number is its cell's rank.
  const std::size_t nbits = static_cast<std::size_t>(sxy) * static_cast<std::size_t>(nz);
  const std::size_t nwords = (nbits + 63) / 64;
  std::vector<std::uint64_t> bits(nwords, 0);
  const auto corners = [&](const Edge& e, std::int64_t* c) {
    const std::int64_t k = e.code >> 3;
    const int dir = static_cast<int>((e.code >> 1) & 3);
    for (int q = 0; q < 4; ++q) c[q] = k - below[dir][q];
    if (e.code & 1) std::swap(c[1], c[3]);
  };
  detail::parallel_tasks(chunk.size(), opt.threads, [&](std::size_t c) {
    std::int64_t cc[4];
    for (const Edge& e : chunk[c]) {
      corners(e, cc);
      for (const std::int64_t x : cc) {
        const std::uint64_t bit = std::uint64_t(1) << (x & 63);
        std::atomic_ref<std::uint64_t> w(bits[static_cast<std::size_t>(x >> 6)]);
        if (!(w.load(std::memory_order_relaxed) & bit)) w.fetch_or(bit, std::memory_order_relaxed);
      }
    }
  });
  std::vector<std::uint32_t> rank(nwords + 1, 0);
  for (std::size_t w = 0; w < nwords; ++w) rank[w + 1] = rank[w] + static_cast<std::uint32_t>(std::popcount(bits[w]));
  const std::size_t nv = rank[nwords];
  // Uninitialised on purpose: every entry is written below, by the task owning its chunk.
  const std::unique_ptr<std::array<int, 4>[]> vid(new std::array<int, 4>[ne]);
  detail::parallel_tasks(chunk.size(), opt.threads, [&](std::size_t c) {
    std::int64_t cc[4];
    for (std::size_t m = 0; m < chunk[c].size(); ++m) {
      corners(chunk[c][m], cc);
      auto& v = vid[first[c] + m];
      for (int q = 0; q < 4; ++q) {
        const std::size_t w = static_cast<std::size_t>(cc[q] >> 6);
        const std::uint64_t below_bit = (std::uint64_t(1) << (cc[q] & 63)) - 1;
        v[static_cast<std::size_t>(q)] = static_cast<int>(rank[w] + static_cast<std::uint32_t>(std::popcount(bits[w] & below_bit)));
      }
    }
  });
  std::vector<std::uint64_t>().swap(bits);
  std::vector<std::uint32_t>().swap(rank);

  // 3. Vertices: each task owns a range of vertex numbers and sums its vertices' crossings in edge
  //    order (the same order for any thread count, so the sums are identical).
  out.V.resize(static_cast<Eigen::Index>(nv), 3);
  std::vector<std::uint8_t> cnt(nv, 0);
  const std::size_t vtasks = static_cast<std::size_t>(detail::resolve_threads(opt.threads));
  detail::parallel_tasks(vtasks, opt.threads, [&](std::size_t t) {
    const int v0 = static_cast<int>(nv * t / vtasks), v1 = static_cast<int>(nv * (t + 1) / vtasks);
    out.V.middleRows(v0, v1 - v0).setZero();
    for (std::size_t c = 0; c < chunk.size(); ++c) {
      for (std::size_t m = 0; m < chunk[c].size(); ++m) {
        const auto& v = vid[first[c] + m];
        for (const int x : v) {
          if (x < v0 || x >= v1) continue;
          out.V.row(x) += chunk[c][m].p.transpose();
          ++cnt[static_cast<std::size_t>(x)];
        }
      }
    }
    for (int x = v0; x < v1; ++x) out.V.row(x) /= S(cnt[static_cast<std::size_t>(x)]);
  });
  std::vector<std::vector<Edge>>().swap(chunk);

  // 4. Faces: each crossing edge's quad, split along the shorter diagonal.
  out.F.resize(static_cast<Eigen::Index>(ne * 2), 3);
  const std::size_t ftasks = std::min<std::size_t>(64, (ne + 65535) / 65536);
  detail::parallel_tasks(ftasks, opt.threads, [&](std::size_t t) {
    for (std::size_t e = ne * t / ftasks; e < ne * (t + 1) / ftasks; ++e) {
      const int a = vid[e][0], b = vid[e][1], c = vid[e][2], dd = vid[e][3];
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
  });
  return out;
}

}  // namespace toothprep::simulation
