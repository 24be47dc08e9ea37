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
  static constexpr int kBlock = 8;   // rows per block of the extent hierarchies below

  // z-dexels: removal in path order (volumes are accounted per move). Each row's extent is kept
  // packed beside the others, and rows are grouped in blocks of kBlock consecutive x with their
  // common extent, so a move skips a block at once where it is cut below the bur already.
  struct ZState {
    std::vector<Interval<S>> ext;     // per row
    std::vector<Interval<S>> block;   // per (y row, block)
    int blocks_per_row = 0;
    void init(const DexelFamily<S>& f) {
      ext.resize(f.rows.size());
      for (std::size_t r = 0; r < f.rows.size(); ++r) ext[r] = {f.lo[r], f.hi[r]};
      blocks_per_row = (f.count_n + kBlock - 1) / kBlock;
      block.assign(static_cast<std::size_t>(f.count_o) * static_cast<std::size_t>(blocks_per_row), Interval<S>{});
      for (int j = 0; j < f.count_o; ++j)
        for (int b = 0; b < blocks_per_row; ++b) refresh_block(f, j, b);
    }
    Interval<S>& block_of(int j, int b) {
      return block[static_cast<std::size_t>(j) * static_cast<std::size_t>(blocks_per_row) + static_cast<std::size_t>(b)];
    }
    void refresh_block(const DexelFamily<S>& f, int j, int b) {
      Interval<S> e;
      for (int i = b * kBlock; i < std::min(f.count_n, (b + 1) * kBlock); ++i) {
        const Interval<S>& x = ext[f.row(j, i)];
        if (x.empty()) continue;
        if (e.empty()) e = x;
        else { e.lo = std::min(e.lo, x.lo); e.hi = std::max(e.hi, x.hi); }
      }
      block_of(j, b) = e;
    }
  };
  void z_family(DexelFamily<S>& f, ZState& st, const DexelGrid<S>& g, const Move<S>& m, std::int64_t& acc) const {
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
      for (int b = i0 / kBlock; i0 <= i1 && b <= i1 / kBlock; ++b) {
        const Interval<S>& be = st.block_of(j, b);
        if (be.empty() || be.hi <= zlow || be.lo >= ztop) continue;
        const int ib0 = std::max(i0, b * kBlock), ib1 = std::min(i1, b * kBlock + kBlock - 1);
        for (int i = ib0; i <= ib1; ++i) {
          const std::size_t r = f.row(j, i);
          Interval<S>& x = st.ext[r];
          if (x.empty() || x.hi <= zlow || x.lo >= ztop) continue;
          const Interval<S> iv = swept_z(prof, m, g.coord(0, i), cy);
          if (iv.empty() || x.hi <= iv.lo || x.lo >= iv.hi) continue;
          const S rem = subtract_interval(f.rows[r], iv.lo, iv.hi);
          if (rem > 0) {
            const Interval<S> old = x;
            f.refresh_extent(r);
            x = {f.lo[r], f.hi[r]};
            if (old.lo == be.lo || old.hi == be.hi) st.refresh_block(f, j, b);
            acc += static_cast<std::int64_t>(std::llround(double(rem) * kFixedPoint));
          }
        }
      }
    }
  }

  // x-dexels (w = 0, outer y) or y-dexels (w = 1, outer x); inner index is z. These families only shape
  // the final surface (volumes come from the z-dexels), and the material left in a row is the row
  // minus the union of everything swept through it, whatever the order and grouping of the
  // subtractions (the endpoints kept are copies, never computed). Two levels of pending unions use
  // that:
  // - a move is uniform over a run of heights [ka, kb] (horizontal moves: where the bur is
  //   cylindrical; sloped flat moves: where the whole motion passes), meeting column a in one chord
  //   there; each column keeps a pending (run, chord) that grows while consecutive moves have
  //   overlapping chords and mostly the same run (consecutive moves of one layer; rows of either run
  //   outside the common part get their chord at once), and is applied row by row when a disjoint
  //   one arrives (or at the end);
  // - each row keeps two pending intervals that grow while the intervals applied to it overlap one of
  //   them; both are subtracted when a third, disjoint one arrives (or at the end).
  // Rows are also grouped in blocks of kBlock consecutive heights with their common extent (kept exact:
  // recomputed when the row that bounded it shrinks), so an interval skips a block at once when it
  // misses the block's material.
  struct Column {
    int ka = 0, kb = -1;   // run of heights
    Interval<S> iv;        // pending chord; empty: none
  };
  // Per row: its extent (a copy of the family's lo/hi, next to the pending intervals so one cache
  // line serves the checks) and two pending intervals (a row crossing the tooth is cut near both
  // ends by every layer, so two slots keep both unions without subtracting in between).
  struct Row {
    S lo = S(1), hi = S(-1);
    Interval<S> p[2];
  };
  struct HState {
    std::vector<Row> row;               // per row
    std::vector<Interval<S>> block;     // per (outer, block)
    std::vector<Column> column;         // per outer
    int blocks_per_column = 0;
    void init(const DexelFamily<S>& f) {
      row.assign(f.rows.size(), Row{});
      for (std::size_t r = 0; r < f.rows.size(); ++r) {
        row[r].lo = f.lo[r];
        row[r].hi = f.hi[r];
      }
      column.assign(static_cast<std::size_t>(f.count_o), Column{});
      blocks_per_column = (f.count_n + kBlock - 1) / kBlock;
      block.assign(static_cast<std::size_t>(f.count_o) * static_cast<std::size_t>(blocks_per_column), Interval<S>{});
      for (int a = 0; a < f.count_o; ++a)
        for (int b = 0; b < blocks_per_column; ++b) refresh_block(f, a, b);
    }
    Interval<S>& block_of(int a, int b) {
      return block[static_cast<std::size_t>(a) * static_cast<std::size_t>(blocks_per_column) + static_cast<std::size_t>(b)];
    }
    void refresh_block(const DexelFamily<S>& f, int a, int b) {
      Interval<S> e;
      for (int k = b * kBlock; k < std::min(f.count_n, (b + 1) * kBlock); ++k) {
        const Row& w = row[f.row(a, k)];
        if (!(w.lo <= w.hi)) continue;
        if (e.empty()) e = {w.lo, w.hi};
        else { e.lo = std::min(e.lo, w.lo); e.hi = std::max(e.hi, w.hi); }
      }
      block_of(a, b) = e;
    }
  };
  // Subtracts the pending intervals of row (a, k).
  static void flush(DexelFamily<S>& f, HState& st, int a, int k) {
    const std::size_t r = f.row(a, k);
    Row& w = st.row[r];
    S removed = 0;
    for (auto& p : w.p) {
      if (!p.empty()) removed += subtract_interval(f.rows[r], p.lo, p.hi);
      p = Interval<S>{};
    }
    if (removed > 0) {
      const S lo = w.lo, hi = w.hi;
      f.refresh_extent(r);
      w.lo = f.lo[r];
      w.hi = f.hi[r];
      // The block's extent can only change when this row bounded it.
      const Interval<S>& be = st.block_of(a, k / kBlock);
      if (lo == be.lo || hi == be.hi) st.refresh_block(f, a, k / kBlock);
    }
  }
  // Adds iv to the pending intervals of row (a, k): merged into one it overlaps, else into a free
  // slot, else both are subtracted first.
  static void apply_row(DexelFamily<S>& f, HState& st, int a, int k, const Interval<S>& iv) {
    const std::size_t r = f.row(a, k);
    Row& w = st.row[r];
    if (!(w.lo <= w.hi) || w.hi <= iv.lo || w.lo >= iv.hi) return;
    for (auto& p : w.p) {
      if (!p.empty() && iv.lo <= p.hi && iv.hi >= p.lo) {
        p.lo = std::min(p.lo, iv.lo);
        p.hi = std::max(p.hi, iv.hi);
        return;
      }
    }
    for (auto& p : w.p) {
      if (p.empty()) {
        p = iv;
        return;
      }
    }
    flush(f, st, a, k);
    w.p[0] = iv;
  }
  // Applies iv to rows [ka, kb] of column a.
  static void apply_rows(DexelFamily<S>& f, HState& st, int a, int ka, int kb, const Interval<S>& iv) {
    for (int b = ka / kBlock; b <= kb / kBlock; ++b) {
      const Interval<S>& be = st.block_of(a, b);
      if (be.empty() || be.hi <= iv.lo || be.lo >= iv.hi) continue;
      const int kb0 = std::max(ka, b * kBlock), kb1 = std::min(kb, b * kBlock + kBlock - 1);
      for (int k = kb0; k <= kb1; ++k) apply_row(f, st, a, k, iv);
    }
  }
  static void flush_column(DexelFamily<S>& f, HState& st, int a) {
    Column& c = st.column[static_cast<std::size_t>(a)];
    if (c.iv.empty()) return;
    const Interval<S> iv = c.iv;
    c.iv = Interval<S>{};
    apply_rows(f, st, a, c.ka, c.kb, iv);
  }
  void flush_all(DexelFamily<S>& f, HState& st) const {
    if (!f.present()) return;
    for (int a = 0; a < f.count_o; ++a) {
      if (!owns(a)) continue;
      flush_column(f, st, a);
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
    // The uniform run [ka, kb]: heights whose interval is the same chord for every column.
    const auto uniform = [&](int k) {
      const S cz = g.coord(2, k);
      if (m.sloped) return cz >= zmax_m && cz - prof.L <= zlow;
      const S h = cz - m.p0.z();
      return h >= prof.cyl_start && h <= prof.L;
    };
    int ka = k0, kb = k1;
    while (ka <= kb && !uniform(ka)) ++ka;
    while (kb >= ka && !uniform(kb)) --kb;
    const S r_uniform = m.sloped ? R : prof.r_cyl;
    for (int a = a0; a <= a1; ++a) {
      if (!owns(a)) continue;
      const S cv = g.coord(v, a);
      const Interval<S> foot = stadium_chord(m.p0[u], m.p0[v], m.p1[u], m.p1[v], R, cv);
      if (foot.empty()) continue;
      if (ka <= kb) {
        const Interval<S> iv = r_uniform == R ? foot : stadium_chord(m.p0[u], m.p0[v], m.p1[u], m.p1[v], r_uniform, cv);
        if (!iv.empty()) {
          Column& c = st.column[static_cast<std::size_t>(a)];
          // Runs drift by a row or two between consecutive sloped moves: keep their common part
          // pending (while it is at least half of the new run) and apply the rest at once.
          const int ia = std::max(c.ka, ka), ib = std::min(c.kb, kb);
          if (!c.iv.empty() && iv.lo <= c.iv.hi && iv.hi >= c.iv.lo && 2 * (ib - ia + 1) >= kb - ka + 1) {
            if (c.ka < ia) apply_rows(f, st, a, c.ka, ia - 1, c.iv);
            if (ib < c.kb) apply_rows(f, st, a, ib + 1, c.kb, c.iv);
            if (ka < ia) apply_rows(f, st, a, ka, ia - 1, iv);
            if (ib < kb) apply_rows(f, st, a, ib + 1, kb, iv);
            c.ka = ia;
            c.kb = ib;
            c.iv.lo = std::min(c.iv.lo, iv.lo);
            c.iv.hi = std::max(c.iv.hi, iv.hi);
          } else {
            flush_column(f, st, a);
            c.ka = ka;
            c.kb = kb;
            c.iv = iv;
          }
        }
      }
      // The other heights, one by one: [k0, k1] without the uniform run.
      const int runs[2][2] = {{k0, ka <= kb ? ka - 1 : k1}, {ka <= kb ? kb + 1 : k1 + 1, k1}};
      for (const auto& run : runs) {
        for (int b = run[0] / kBlock; run[0] <= run[1] && b <= run[1] / kBlock; ++b) {
          const Interval<S>& be = st.block_of(a, b);
          if (be.empty() || be.hi <= foot.lo || be.lo >= foot.hi) continue;
          const int kb0 = std::max(run[0], b * kBlock), kb1 = std::min(run[1], b * kBlock + kBlock - 1);
          for (int k = kb0; k <= kb1; ++k) {
            const Row& w = st.row[f.row(a, k)];
            if (!(w.lo <= w.hi) || w.hi <= foot.lo || w.lo >= foot.hi) continue;
            const Interval<S> iv = swept_horizontal(prof, m, u, v, cv, g.coord(2, k));
            if (!iv.empty()) apply_row(f, st, a, k, iv);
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
  typename detail::SweepWorker<S>::ZState hz, hn;
  if (stock.family[0].present()) hx.init(stock.family[0]);
  if (stock.family[1].present()) hy.init(stock.family[1]);
  if (stock.family[2].present()) hz.init(stock.family[2]);
  if (neighbours && neighbours->family[2].present()) hn.init(neighbours->family[2]);
  const auto work = [&](int t) {
    detail::SweepWorker<S> wk{prof, t, T};
    auto& a = acc[static_cast<std::size_t>(t)];
    auto& na = nacc[static_cast<std::size_t>(t)];
    a.assign(np, 0);
    na.assign(np, 0);
    for (std::size_t mi = 0; mi < moves.size(); ++mi) {
      const Move<S>& m = moves[mi];
      const std::size_t pi = owner[mi];
      wk.z_family(stock.family[2], hz, stock.grid, m, a[pi]);
      wk.h_family(stock.family[0], hx, stock.grid, m);
      wk.h_family(stock.family[1], hy, stock.grid, m);
      if (neighbours) wk.z_family(neighbours->family[2], hn, neighbours->grid, m, na[pi]);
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
