#pragma once
/// \file
/// Material removal: sweep a bur along a whole toolpath through a dexel stock, in path order, and
/// account the removed volume to each toolpath point (the motion arriving there) and stage.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

#include "toothprep/core/error.hpp"
#include "toothprep/planning/toolpath.hpp"
#include "toothprep/simulation/detail/intervals.hpp"
#include "toothprep/simulation/dexel_stock.hpp"
#include "toothprep/simulation/sweep.hpp"

namespace toothprep::simulation {

template <class S>
struct RemovalOptions {
  /// Bound on the tool-position error of the stepped sweep used for sloped moves of non-flat burs, mm;
  /// < 0 means a tenth of the grid spacing. Flat burs and horizontal moves are exact regardless.
  S sweep_tolerance_mm = S(-1);
  /// Worker threads over dexel rows; 0 = std::thread::hardware_concurrency(). The result is identical
  /// for any count (each row is owned by one thread; volumes are summed in fixed point).
  int threads = 0;
};

/// Per-point and per-stage removal. Point i's entries belong to the motion from point i − 1 to i
/// (point 0: the bur placed at point 0).
template <class S>
struct RemovalResult {
  std::vector<S> removed_mm3;      ///< material removed by the motion arriving at each point, mm³
  std::vector<S> time_s;           ///< arrival time used for rates (the path's own, or from its feeds), s
  std::vector<S> mrr_mm3_s;        ///< removed_mm3 / duration of the motion; 0 where the duration is 0
  std::vector<S> path_length_mm;   ///< length of the motion arriving at each point, mm
  std::array<S, 7> removed_by_segment_mm3{};   ///< indexed by static_cast<int>(Segment)
  S removed_total_mm3 = 0;
  /// Volume of the swept bur inside the neighbour stock, mm³ (a correct plan gives 0); and the points
  /// whose motion enters a neighbour. Meaningful when `neighbours_checked`.
  S neighbour_intersection_mm3 = 0;
  std::vector<std::size_t> neighbour_contact_points;
  bool neighbours_checked = false;
  S sweep_tolerance_mm = 0;        ///< the bound in force (see RemovalOptions)
  std::size_t moves = 0;           ///< exact moves swept after splitting
};

namespace detail {

constexpr double kFixedPoint = 1e9;   // removed lengths are summed in units of 1e-9 mm

template <class S>
struct SweepWorker {
  const SweptProfile<S>& prof;
  int thread, threads;
  bool owns(int io) const { return ((io >> 2) % threads) == thread; }

  void z_family(DexelFamily<S>& f, const DexelGrid<S>& g, const Move<S>& m, std::int64_t& acc) const {
    if (!f.present()) return;
    const S R = prof.r_max;
    const S y0 = std::min(m.p0.y(), m.p1.y()) - R, y1 = std::max(m.p0.y(), m.p1.y()) + R;
    const S zlow = std::min(m.p0.z(), m.p1.z()), ztop = std::max(m.p0.z(), m.p1.z()) + prof.L;
    const int j0 = std::max(0, g.index_ceil(1, y0)), j1 = std::min(f.count_o - 1, g.index_floor(1, y1));
    for (int j = j0; j <= j1; ++j) {
      if (!owns(j)) continue;
      const S cy = g.coord(1, j);
      const Interval<S> ch = stadium_chord(m.p0.x(), m.p0.y(), m.p1.x(), m.p1.y(), R, cy);
      if (ch.empty()) continue;
      const int i0 = std::max(0, g.index_ceil(0, ch.lo)), i1 = std::min(f.count_n - 1, g.index_floor(0, ch.hi));
      for (int i = i0; i <= i1; ++i) {
        const std::size_t r = f.row(j, i);
        if (!(f.lo[r] <= f.hi[r]) || f.hi[r] <= zlow || f.lo[r] >= ztop) continue;
        const Interval<S> iv = swept_z(prof, m, g.coord(0, i), cy);
        if (iv.empty() || f.hi[r] <= iv.lo || f.lo[r] >= iv.hi) continue;
        const S rem = subtract_interval(f.rows[r], iv.lo, iv.hi);
        if (rem > 0) {
          f.refresh_extent(r);
          acc += static_cast<std::int64_t>(std::llround(double(rem) * kFixedPoint));
        }
      }
    }
  }

  // x-dexels (w = 0, outer y) or y-dexels (w = 1, outer x); inner index is z. These families only shape
  // the final surface (volumes come from the z-dexels), and subtracting two overlapping intervals one
  // after the other equals subtracting their union, so each row keeps a pending interval that grows
  // while consecutive moves overlap it and is subtracted when a disjoint one arrives (or at the end).
  // Rows are also grouped in blocks of kBlock consecutive heights with a conservative common extent,
  // so a move skips a block at once when its footprint misses the block's material.
  static constexpr int kBlock = 8;
  struct HState {
    std::vector<Interval<S>> pending;   // per row
    std::vector<Interval<S>> block;     // per (outer, block)
    int blocks_per_column = 0;
    void init(const DexelFamily<S>& f) {
      pending.assign(f.rows.size(), Interval<S>{});
      blocks_per_column = (f.count_n + kBlock - 1) / kBlock;
      block.assign(static_cast<std::size_t>(f.count_o) * static_cast<std::size_t>(blocks_per_column), Interval<S>{});
      for (int a = 0; a < f.count_o; ++a)
        for (int b = 0; b < blocks_per_column; ++b) refresh_block(f, a, b);
    }
    void refresh_block(const DexelFamily<S>& f, int a, int b) {
      Interval<S> e;
      for (int k = b * kBlock; k < std::min(f.count_n, (b + 1) * kBlock); ++k) {
        const std::size_t r = f.row(a, k);
        if (!(f.lo[r] <= f.hi[r])) continue;
        if (e.empty()) e = {f.lo[r], f.hi[r]};
        else { e.lo = std::min(e.lo, f.lo[r]); e.hi = std::max(e.hi, f.hi[r]); }
      }
      block[static_cast<std::size_t>(a) * static_cast<std::size_t>(blocks_per_column) + static_cast<std::size_t>(b)] = e;
    }
  };
  static void flush(DexelFamily<S>& f, HState& st, int a, int k) {
    const std::size_t r = f.row(a, k);
    Interval<S>& p = st.pending[r];
    if (p.empty()) return;
    if (subtract_interval(f.rows[r], p.lo, p.hi) > 0) {
      f.refresh_extent(r);
      st.refresh_block(f, a, k / kBlock);
    }
    p = Interval<S>{};
  }
  void flush_all(DexelFamily<S>& f, HState& st) const {
    if (!f.present()) return;
    for (int a = 0; a < f.count_o; ++a) {
      if (!owns(a)) continue;
      for (int k = 0; k < f.count_n; ++k) flush(f, st, a, k);
    }
  }
  void h_family(DexelFamily<S>& f, HState& st, const DexelGrid<S>& g, const Move<S>& m) const {
    if (!f.present()) return;
    const int u = f.axes.w, v = f.axes.o;
    const S R = prof.r_max;
    const S v0 = std::min(m.p0[v], m.p1[v]) - R, v1 = std::max(m.p0[v], m.p1[v]) + R;
    const S zlow = std::min(m.p0.z(), m.p1.z()), zmax_m = std::max(m.p0.z(), m.p1.z()), ztop = zmax_m + prof.L;
    const int a0 = std::max(0, g.index_ceil(v, v0)), a1 = std::min(f.count_o - 1, g.index_floor(v, v1));
    const int k0 = std::max(0, g.index_ceil(2, zlow)), k1 = std::min(f.count_n - 1, g.index_floor(2, ztop));
    if (k0 > k1) return;
    const std::size_t bpc = static_cast<std::size_t>(st.blocks_per_column);
    for (int a = a0; a <= a1; ++a) {
      if (!owns(a)) continue;
      const S cv = g.coord(v, a);
      const Interval<S> foot = stadium_chord(m.p0[u], m.p0[v], m.p1[u], m.p1[v], R, cv);
      if (foot.empty()) continue;
      bool have_cyl = false;
      Interval<S> cyl;
      for (int b = k0 / kBlock; b <= k1 / kBlock; ++b) {
        const Interval<S>& be = st.block[static_cast<std::size_t>(a) * bpc + static_cast<std::size_t>(b)];
        if (be.empty() || be.hi <= foot.lo || be.lo >= foot.hi) continue;
        const int kb0 = std::max(k0, b * kBlock), kb1 = std::min(k1, b * kBlock + kBlock - 1);
        for (int k = kb0; k <= kb1; ++k) {
          const std::size_t r = f.row(a, k);
          if (!(f.lo[r] <= f.hi[r]) || f.hi[r] <= foot.lo || f.lo[r] >= foot.hi) continue;
          const S cz = g.coord(2, k);
          Interval<S> iv;
          const S h = cz - m.p0.z();
          if (m.sloped && cz >= zmax_m && cz - prof.L <= zlow) {
            iv = foot;   // the whole move passes this height: the stadium of the full segment
          } else if (!m.sloped && h >= prof.cyl_start && h <= prof.L) {
            if (!have_cyl) {
              cyl = stadium_chord(m.p0[u], m.p0[v], m.p1[u], m.p1[v], prof.r_cyl, cv);
              have_cyl = true;
            }
            iv = cyl;
          } else {
            iv = swept_horizontal(prof, m, u, v, cv, cz);
          }
          if (iv.empty() || f.hi[r] <= iv.lo || f.lo[r] >= iv.hi) continue;
          Interval<S>& p = st.pending[r];
          if (!p.empty() && iv.lo <= p.hi && iv.hi >= p.lo) {
            p.lo = std::min(p.lo, iv.lo);
            p.hi = std::max(p.hi, iv.hi);
          } else {
            flush(f, st, a, k);
            p = iv;
          }
        }
      }
    }
  }
};

}  // namespace detail

/// Sweeps the toolpath's bur (`path.cutter`, axis +z of the tooth frame) along every motion of
/// `path.points` (tip points p_T, tooth frame) through `stock`, removing material in path order, and
/// through `neighbours` (z-dexels suffice) to measure any intersection with the neighbouring teeth.
/// Flat burs and horizontal moves are swept exactly per dexel; sloped moves of other burs are stepped
/// with a tool-position error ≤ sweep_tolerance_mm. Only the flute (heights [0, L] above the tip) is
/// swept; the shank is not. Throws InputError for an invalid cutter or non-finite points.
template <class S>
RemovalResult<S> sweep_toolpath(DexelVolume<S>& stock, const Toolpath<S>& path, const RemovalOptions<S>& opt = {},
                                DexelVolume<S>* neighbours = nullptr) {
  const SweptProfile<S> prof(path.cutter);
  RemovalResult<S> res;
  const std::size_t np = path.points.size();
  res.removed_mm3.assign(np, S(0));
  res.mrr_mm3_s.assign(np, S(0));
  res.time_s.assign(np, S(0));
  res.path_length_mm.assign(np, S(0));
  res.neighbours_checked = neighbours != nullptr;
  const S eps = opt.sweep_tolerance_mm < 0 ? stock.grid.spacing / S(10) : opt.sweep_tolerance_mm;
  if (!(eps > 0)) throw InputError("sweep_toolpath: sweep_tolerance_mm must be positive");
  res.sweep_tolerance_mm = eps;
  if (np == 0) return res;
  for (std::size_t i = 0; i < np; ++i)
    if (!path.points[i].p_T.allFinite()) throw InputError("sweep_toolpath: toolpath point " + std::to_string(i) + " is not finite");

  std::vector<Move<S>> moves;
  std::vector<std::size_t> owner;
  moves.reserve(np);
  for (std::size_t i = 0; i < np; ++i) {
    const std::size_t before = moves.size();
    if (i == 0) moves.push_back({path.points[0].p_T, path.points[0].p_T, false});
    else split_move(prof, path.points[i - 1].p_T, path.points[i].p_T, eps, moves);
    owner.resize(moves.size(), i);
    (void)before;
  }
  res.moves = moves.size();

  int T = opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency());
  T = std::max(1, std::min(T, 64));
  std::vector<std::vector<std::int64_t>> acc(static_cast<std::size_t>(T)), nacc(static_cast<std::size_t>(T));
  typename detail::SweepWorker<S>::HState hx, hy;
  if (stock.family[0].present()) hx.init(stock.family[0]);
  if (stock.family[1].present()) hy.init(stock.family[1]);
  const auto work = [&](int t) {
    detail::SweepWorker<S> wk{prof, t, T};
    auto& a = acc[static_cast<std::size_t>(t)];
    auto& na = nacc[static_cast<std::size_t>(t)];
    a.assign(np, 0);
    na.assign(np, 0);
    for (std::size_t mi = 0; mi < moves.size(); ++mi) {
      const Move<S>& m = moves[mi];
      const std::size_t pi = owner[mi];
      wk.z_family(stock.family[2], stock.grid, m, a[pi]);
      wk.h_family(stock.family[0], hx, stock.grid, m);
      wk.h_family(stock.family[1], hy, stock.grid, m);
      if (neighbours) wk.z_family(neighbours->family[2], neighbours->grid, m, na[pi]);
    }
    wk.flush_all(stock.family[0], hx);
    wk.flush_all(stock.family[1], hy);
  };
  if (T == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < T; ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }

  const double cell = double(stock.grid.spacing) * double(stock.grid.spacing) / detail::kFixedPoint;
  const double ncell = neighbours ? double(neighbours->grid.spacing) * double(neighbours->grid.spacing) / detail::kFixedPoint : 0.0;
  std::int64_t total = 0, ntotal = 0;
  for (std::size_t i = 0; i < np; ++i) {
    std::int64_t s = 0, ns = 0;
    for (int t = 0; t < T; ++t) {
      s += acc[static_cast<std::size_t>(t)][i];
      ns += nacc[static_cast<std::size_t>(t)][i];
    }
    total += s;
    ntotal += ns;
    res.removed_mm3[i] = S(double(s) * cell);
    res.removed_by_segment_mm3[static_cast<std::size_t>(path.points[i].segment)] += res.removed_mm3[i];
    if (ns > 0) res.neighbour_contact_points.push_back(i);
  }
  res.removed_total_mm3 = S(double(total) * cell);
  res.neighbour_intersection_mm3 = S(double(ntotal) * ncell);

  // Times: the path's own when they are non-decreasing and not all zero, otherwise length / feed.
  bool own_times = path.points.back().time_s > path.points.front().time_s;
  for (std::size_t i = 1; i < np && own_times; ++i)
    if (!(path.points[i].time_s >= path.points[i - 1].time_s)) own_times = false;
  for (std::size_t i = 0; i < np; ++i) {
    if (i > 0) res.path_length_mm[i] = (path.points[i].p_T - path.points[i - 1].p_T).norm();
    if (own_times) {
      res.time_s[i] = path.points[i].time_s;
    } else if (i > 0) {
      const S f = path.points[i].feed_mm_s;
      res.time_s[i] = res.time_s[i - 1] + (f > 0 ? res.path_length_mm[i] / f : S(0));
    }
    const S dt = i > 0 ? res.time_s[i] - res.time_s[i - 1] : S(0);
    res.mrr_mm3_s[i] = dt > 0 ? res.removed_mm3[i] / dt : S(0);
  }
  return res;
}

}  // namespace toothprep::simulation
