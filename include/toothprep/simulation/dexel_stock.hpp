#pragma once
/// \file
/// Tri-dexel material volumes: three families of parallel lines (dexels) along the tooth frame's x, y
/// and z axes through the nodes of one regular grid, each line holding the sorted intervals where it
/// lies in material. The z-dexels resolve the occlusal surface and carry the volume; the x- and
/// y-dexels resolve the axial walls exactly where a height field would quantise them to the grid.
/// Built from a closed mesh (ray casting every line at once by rasterising each triangle onto the
/// grid) or from a box.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/simulation/detail/intervals.hpp"
#include "toothprep/simulation/detail/parallel.hpp"

namespace toothprep::simulation {

/// A regular grid in the tooth frame T: node (i, j, k) sits at origin + spacing·(i, j, k), mm.
template <class S>
struct DexelGrid {
  Vec3<S> origin = Vec3<S>::Zero();
  S spacing = S(0.02);
  std::array<int, 3> count{0, 0, 0};   ///< nodes along x, y, z

  S coord(int axis, int idx) const { return origin[axis] + spacing * S(idx); }
  /// Smallest node index whose coordinate is ≥ c (may be out of range).
  int index_ceil(int axis, S c) const { return static_cast<int>(std::ceil((c - origin[axis]) / spacing)); }
  /// Largest node index whose coordinate is ≤ c (may be out of range).
  int index_floor(int axis, S c) const { return static_cast<int>(std::floor((c - origin[axis]) / spacing)); }
};

/// Axes of a dexel family: w along the dexels, o the outer row index (threads split on it), n the
/// inner row index (contiguous in memory). z-dexels: w = z, o = y, n = x; x-dexels: w = x, o = y,
/// n = z; y-dexels: w = y, o = x, n = z.
struct FamilyAxes {
  int w, o, n;
};
constexpr FamilyAxes family_axes(int w) {
  return w == 2 ? FamilyAxes{2, 1, 0} : (w == 0 ? FamilyAxes{0, 1, 2} : FamilyAxes{1, 0, 2});
}

/// One family of parallel dexels. Row r = io·count_n + in holds a flat sorted endpoint list of the
/// material intervals along w (absolute tooth-frame coordinate, mm); lo/hi cache the row's extent
/// (lo > hi when empty).
template <class S>
struct DexelFamily {
  FamilyAxes axes{2, 1, 0};
  int count_o = 0, count_n = 0;
  std::vector<std::vector<S>> rows;
  std::vector<S> lo, hi;

  bool present() const { return !rows.empty(); }
  std::size_t row(int io, int in) const {
    return static_cast<std::size_t>(io) * static_cast<std::size_t>(count_n) + static_cast<std::size_t>(in);
  }
  void refresh_extent(std::size_t r) {
    if (rows[r].empty()) {
      lo[r] = S(1);
      hi[r] = S(-1);
    } else {
      lo[r] = rows[r].front();
      hi[r] = rows[r].back();
    }
  }
};

/// A tri-dexel (or z-only) material volume on one grid.
template <class S>
struct DexelVolume {
  DexelGrid<S> grid;
  std::array<DexelFamily<S>, 3> family;   ///< indexed by dexel axis: 0 = x, 1 = y, 2 = z
  /// Dexel rows whose ray cast did not close (odd or unbalanced crossings: an open or self-
  /// intersecting stock mesh); they were paired by parity instead of winding.
  std::size_t inconsistent_rows = 0;

  /// Material volume from the z-dexels: each z-dexel stands for a spacing² column, mm³.
  S volume_mm3() const {
    const auto& f = family[2];
    S sum = 0;
    for (const auto& r : f.rows) sum += detail::total_length(r);
    return sum * grid.spacing * grid.spacing;
  }
  /// Whether node (i, j, k) is in material by its z-dexel (half-open intervals, [a, b)).
  bool inside(int i, int j, int k) const {
    const auto& f = family[2];
    if (i < 0 || j < 0 || k < 0 || i >= grid.count[0] || j >= grid.count[1] || k >= grid.count[2]) return false;
    return detail::contains_half_open(f.rows[f.row(j, i)], grid.coord(2, k));
  }
};

/// Options for building a stock. The grid covers the stock's bounds (or `region_T` where given,
/// clipped to the stock) plus `margin_mm` on every side.
template <class S>
struct StockOptions {
  S resolution_mm = S(0.02);    ///< grid spacing, mm (> 0)
  S margin_mm = S(-1);          ///< empty border; < 0 means two grid spacings
  bool tri_dexel = true;        ///< false: z-dexels only (enough for volumes, not for surfaces)
  std::optional<Eigen::AlignedBox<S, 3>> region_T = std::nullopt;  ///< restrict the grid to this box (tooth frame)
  int threads = 0;              ///< mesh stocks: 0 = hardware concurrency; the stock does not depend on it
};

namespace detail {

template <class S>
DexelGrid<S> make_grid(Eigen::AlignedBox<S, 3> box, const StockOptions<S>& opt) {
  if (!(opt.resolution_mm > 0) || !std::isfinite(opt.resolution_mm))
    throw InputError("dexel stock: resolution_mm must be positive");
  if (opt.region_T) box = box.intersection(*opt.region_T);
  DexelGrid<S> g;
  g.spacing = opt.resolution_mm;
  const S margin = opt.margin_mm < 0 ? S(2) * g.spacing : opt.margin_mm;
  if (box.isEmpty()) {
    g.count = {0, 0, 0};
    return g;
  }
  // Grid lines on multiples of the spacing, so grids of equal spacing share their lines.
  for (int a = 0; a < 3; ++a) {
    const S lo = std::floor((box.min()[a] - margin) / g.spacing) * g.spacing;
    const S hi = box.max()[a] + margin;
    g.origin[a] = lo;
    const double n = std::ceil(double((hi - lo) / g.spacing)) + 1;
    if (n > 20000) throw InputError("dexel stock: more than 20000 grid lines along one axis; raise resolution_mm");
    g.count[a] = static_cast<int>(n);
  }
  return g;
}

template <class S>
void init_family(DexelFamily<S>& f, const DexelGrid<S>& g, int w) {
  f.axes = family_axes(w);
  f.count_o = g.count[f.axes.o];
  f.count_n = g.count[f.axes.n];
  const std::size_t n = static_cast<std::size_t>(f.count_o) * static_cast<std::size_t>(f.count_n);
  f.rows.assign(n, {});
  f.lo.assign(n, S(1));
  f.hi.assign(n, S(-1));
}

// Orientation of q relative to the directed 2D line a→b (twice the signed area).
template <class S>
S orient2(S ax, S ay, S bx, S by, S qx, S qy) {
  return (bx - ax) * (qy - ay) - (by - ay) * (qx - ax);
}

/// Rasterises the triangles `faces` (increasing indices; every triangle reaching the range) onto the
/// lines of family w with outer index in [io_begin, io_end) and fills those rows by winding number
/// (rows of other ranges are untouched, so ranges run in parallel).
/// Rays through shared edges and vertices are counted once: each edge is evaluated in a canonical
/// direction (lower vertex id first, so both faces compute the same number) and a line exactly on an
/// edge is perturbed symbolically by (ε, ε²) in the (o, n) plane.
template <class S, TriangleMesh M>
std::size_t rasterise_family(DexelFamily<S>& f, const DexelGrid<S>& g, const M& mesh_T,
                             const std::vector<std::uint32_t>& faces, int io_begin, int io_end) {
  using MS = mesh_scalar_t<M>;
  const auto [w, o, n] = f.axes;
  if (io_begin >= io_end) return 0;
  const std::size_t row0 = f.row(io_begin, 0);
  std::vector<std::vector<std::pair<S, int>>> hits(f.row(io_end, 0) - row0);
  for (const std::uint32_t fi : faces) {
    const auto t = face(mesh_T, fi);
    Vec3<S> P[3];
    for (int c = 0; c < 3; ++c) P[c] = vertex(mesh_T, static_cast<std::size_t>(t[c])).template cast<S>();
    const Vec3<S> nrm = (P[1] - P[0]).cross(P[2] - P[0]);
    if (!(nrm[w] != 0)) continue;   // edge-on (or degenerate): no line crosses its interior
    const int sgn = nrm[w] < 0 ? +1 : -1;   // +1: the line enters material going +w
    S mo = std::min({P[0][o], P[1][o], P[2][o]}), Mo = std::max({P[0][o], P[1][o], P[2][o]});
    S mn = std::min({P[0][n], P[1][n], P[2][n]}), Mn = std::max({P[0][n], P[1][n], P[2][n]});
    const int io0 = std::max(io_begin, g.index_ceil(o, mo)), io1 = std::min(io_end - 1, g.index_floor(o, Mo));
    const int in0 = std::max(0, g.index_ceil(n, mn)), in1 = std::min(f.count_n - 1, g.index_floor(n, Mn));
    if (io0 > io1 || in0 > in1) continue;
    // Canonical edges: (A, B) with A the lower vertex id; sigma: side of the third vertex.
    struct Edge { S ax, ay, bx, by; int sigma; };
    Edge E[3];
    for (int e = 0; e < 3; ++e) {
      int a = e, b = (e + 1) % 3, c = (e + 2) % 3;
      if (t[b] < t[a] || (t[b] == t[a] && b < a)) std::swap(a, b);
      E[e] = {P[a][o], P[a][n], P[b][o], P[b][n], 0};
      const S s = orient2(E[e].ax, E[e].ay, E[e].bx, E[e].by, P[c][o], P[c][n]);
      E[e].sigma = s > 0 ? 1 : (s < 0 ? -1 : 0);
    }
    if (E[0].sigma == 0 || E[1].sigma == 0 || E[2].sigma == 0) continue;
    for (int io = io0; io <= io1; ++io) {
      const S qo = g.coord(o, io);
      for (int in = in0; in <= in1; ++in) {
        const S qn = g.coord(n, in);
        S lam[3];
        bool in_tri = true;
        for (int e = 0; e < 3 && in_tri; ++e) {
          const S v = orient2(E[e].ax, E[e].ay, E[e].bx, E[e].by, qo, qn);
          // Simulation of simplicity: a point on the edge line is moved by (ε, ε²); shared edges and
          // vertices then belong to exactly one of the faces around them.
          int sv = v > 0 ? 1 : (v < 0 ? -1 : 0);
          if (sv == 0) {
            const S gx = -(E[e].by - E[e].ay), gy = E[e].bx - E[e].ax;
            sv = gx > 0 ? 1 : (gx < 0 ? -1 : (gy > 0 ? 1 : -1));
          }
          if (E[e].sigma * sv <= 0) in_tri = false;
          lam[e] = std::abs(v);   // opposite vertex (e + 2) % 3 weight ∝ this edge's distance
        }
        if (!in_tri) continue;
        const S sum = lam[0] + lam[1] + lam[2];
        S wc;
        if (sum > 0) wc = (lam[0] * P[2][w] + lam[1] * P[0][w] + lam[2] * P[1][w]) / sum;
        else wc = (P[0][w] + P[1][w] + P[2][w]) / S(3);
        hits[f.row(io, in) - row0].emplace_back(wc, sgn);
      }
    }
    (void)sizeof(MS);
  }
  std::size_t inconsistent = 0;
  for (std::size_t r = 0; r < hits.size(); ++r) {
    auto& h = hits[r];
    if (h.empty()) continue;
    std::sort(h.begin(), h.end());
    auto& out = f.rows[row0 + r];
    int wind = 0;
    for (const auto& [c, s] : h) {
      const int before = wind;
      wind += s;
      if (before <= 0 && wind > 0) out.push_back(c);
      else if (before > 0 && wind <= 0) out.push_back(c);
    }
    if (wind != 0 || (out.size() & 1)) {
      ++inconsistent;
      out.clear();
      for (std::size_t m = 0; m + 1 < h.size(); m += 2) {
        out.push_back(h[m].first);
        out.push_back(h[m + 1].first);
      }
    }
    // Drop empty intervals and merge touching ones.
    std::vector<S> clean;
    clean.reserve(out.size());
    for (std::size_t m = 0; m + 1 < out.size(); m += 2) {
      const S a = out[m], b = out[m + 1];
      if (!(b > a)) continue;
      if (!clean.empty() && a <= clean.back()) clean.back() = std::max(clean.back(), b);
      else { clean.push_back(a); clean.push_back(b); }
    }
    out.swap(clean);
    f.refresh_extent(row0 + r);
    std::vector<std::pair<S, int>>().swap(h);
  }
  return inconsistent;
}

}  // namespace detail

/// A box stock (tooth frame): every dexel through the box holds one interval. Lines on the box's
/// faces count on its lower side only (min ≤ c < max), so a box with grid-aligned faces has the exact
/// volume.
template <class S>
DexelVolume<S> make_box_stock(const Eigen::AlignedBox<S, 3>& box_T, const StockOptions<S>& opt = {}) {
  if (box_T.isEmpty()) throw InputError("dexel stock: empty box");
  DexelVolume<S> v;
  v.grid = detail::make_grid(box_T, opt);
  const Eigen::AlignedBox<S, 3> b = opt.region_T ? box_T.intersection(*opt.region_T) : box_T;
  for (int w = 0; w < 3; ++w) {
    if (!opt.tri_dexel && w != 2) continue;
    auto& f = v.family[w];
    detail::init_family(f, v.grid, w);
    if (b.isEmpty()) continue;
    for (int io = 0; io < f.count_o; ++io) {
      const S co = v.grid.coord(f.axes.o, io);
      if (co < b.min()[f.axes.o] || co >= b.max()[f.axes.o]) continue;
      for (int in = 0; in < f.count_n; ++in) {
        const S cn = v.grid.coord(f.axes.n, in);
        if (cn < b.min()[f.axes.n] || cn >= b.max()[f.axes.n]) continue;
        const std::size_t r = f.row(io, in);
        f.rows[r] = {b.min()[w], b.max()[w]};
        f.refresh_extent(r);
      }
    }
  }
  return v;
}

/// A stock from a closed, outward-oriented mesh given in the tooth frame (transform it first). Every
/// grid line is cast through the mesh at once; intervals follow the winding number (robust to nested
/// shells and to rays through edges and vertices shared by consistently oriented faces). Rows that do
/// not close are paired by parity and counted in `inconsistent_rows`. O(#F + #hits + rows).
template <class S, TriangleMesh M>
DexelVolume<S> make_mesh_stock(const M& mesh_T, const StockOptions<S>& opt = {}) {
  const std::size_t nv = num_vertices(mesh_T);
  if (nv == 0 || num_faces(mesh_T) == 0) throw InputError("dexel stock: empty mesh");
  Eigen::AlignedBox<S, 3> box;
  for (std::size_t i = 0; i < nv; ++i) box.extend(vertex(mesh_T, i).template cast<S>());
  DexelVolume<S> v;
  v.grid = detail::make_grid(box, opt);
  // Tasks: kRows outer rows of one family each, casting the triangles that reach them (bucketed
  // first, in face order) onto their own rows.
  constexpr int kRows = 32;
  struct Task {
    int w, io0, io1;
    std::vector<std::uint32_t> faces;
  };
  std::vector<Task> tasks;
  const std::size_t nf = num_faces(mesh_T);
  for (int w = 0; w < 3; ++w) {
    if (!opt.tri_dexel && w != 2) continue;
    auto& f = v.family[w];
    detail::init_family(f, v.grid, w);
    if (f.rows.empty()) continue;
    const std::size_t first = tasks.size();
    for (int io = 0; io < f.count_o; io += kRows) tasks.push_back({w, io, std::min(f.count_o, io + kRows), {}});
    const int o = f.axes.o;
    for (std::size_t fi = 0; fi < nf; ++fi) {
      const auto t = face(mesh_T, fi);
      S mo = std::numeric_limits<S>::infinity(), Mo = -mo;
      for (int c = 0; c < 3; ++c) {
        const S x = vertex(mesh_T, static_cast<std::size_t>(t[c])).template cast<S>()[o];
        mo = std::min(mo, x);
        Mo = std::max(Mo, x);
      }
      const int io0 = std::max(0, v.grid.index_ceil(o, mo)), io1 = std::min(f.count_o - 1, v.grid.index_floor(o, Mo));
      for (int b = io0 / kRows; io0 <= io1 && b <= io1 / kRows; ++b)
        tasks[first + static_cast<std::size_t>(b)].faces.push_back(static_cast<std::uint32_t>(fi));
    }
  }
  std::vector<std::size_t> inconsistent(tasks.size(), 0);
  detail::parallel_tasks(tasks.size(), opt.threads, [&](std::size_t t) {
    const Task& k = tasks[t];
    inconsistent[t] = detail::rasterise_family(v.family[static_cast<std::size_t>(k.w)], v.grid, mesh_T, k.faces, k.io0, k.io1);
  });
  for (const std::size_t c : inconsistent) v.inconsistent_rows += c;
  return v;
}

}  // namespace toothprep::simulation
