// Material removal on box stocks: straight moves of flat- and ball-end burs against analytic volumes.
#include <gtest/gtest.h>

#include <cmath>

#include "toothprep/simulation/removal.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

namespace {
constexpr double kPi = 3.14159265358979323846;

Toolpath<double> line_path(CutterSpec c, Vec3<double> a, Vec3<double> b, int n = 2) {
  Toolpath<double> tp;
  tp.cutter = c;
  for (int i = 0; i < n; ++i) {
    ToolpathPoint<double> p;
    p.p_T = a + (b - a) * (double(i) / double(n - 1));
    p.segment = Segment::axial;
    p.feed_mm_s = 1.0;
    tp.points.push_back(p);
  }
  return tp;
}

// |volume(z-dexels) − volume| for a removed prism of height H over a convex footprint of perimeter P:
// only columns whose d×d cell is cut by the footprint boundary can be miscounted, and they lie in the
// band of half-width d/√2 around it: |ΔV| ≤ H (√2 d P + π d²/2).
double prism_bound(double P, double H, double d) { return H * (std::sqrt(2.0) * d * P + kPi * d * d / 2); }

Eigen::AlignedBox<double, 3> box() { return {Vec3<double>(0, 0, 0), Vec3<double>(10, 6, 5)}; }
}  // namespace

// A flat-end bur (R = 0.5, L = 4) moving horizontally at z = 3 from x = 2 to x = 8 through a
// 10×6×5 box removes the stadium prism of length 6, width 1, from z = 3 to the box top z = 5.
TEST(Removal, FlatEndLineThroughBoxMatchesStadiumPrism) {
  CutterSpec c{CutterKind::flat, 0.5, 4.0, 0, 0};
  for (double d : {0.05, 0.02}) {
    auto stock = make_box_stock(box(), StockOptions<double>{.resolution_mm = d});
    const double v0 = stock.volume_mm3();
    EXPECT_NEAR(v0, 300.0, 1e-9);
    const auto res = sweep_toolpath(stock, line_path(c, {2.0037, 3.0113, 3}, {8.0037, 3.0113, 3}), RemovalOptions<double>{.threads = 2});
    const double exact = (1.0 * 6 + kPi * 0.25) * 2.0;
    const double bound = prism_bound(2 * 6 + 2 * kPi * 0.5, 2.0, d);
    EXPECT_NEAR(res.removed_total_mm3, exact, bound) << "d = " << d;
    EXPECT_NEAR(res.removed_total_mm3, exact, 0.01 * exact) << "d = " << d;
    EXPECT_NEAR(v0 - stock.volume_mm3(), res.removed_total_mm3, 1e-6);
    EXPECT_NEAR(res.removed_by_segment_mm3[static_cast<int>(Segment::axial)], res.removed_total_mm3, 1e-12);
    // Every z-dexel inside the footprint keeps exactly [0, 3].
    const auto& f = stock.family[2];
    for (int j = 0; j < f.count_o; ++j)
      for (int i = 0; i < f.count_n; ++i) {
        const double x = stock.grid.coord(0, i), y = stock.grid.coord(1, j);
        if (segment_distance_2d(2.0037, 3.0113, 8.0037, 3.0113, x, y) < 0.5 - 1e-9 && x > 0 && x < 10 && y > 0 && y < 6) {
          const auto& r = f.rows[f.row(j, i)];
          ASSERT_EQ(r.size(), 2u);
          EXPECT_DOUBLE_EQ(r[0], 0.0);
          EXPECT_DOUBLE_EQ(r[1], 3.0);
        }
      }
  }
}

// The same line split into 200 points removes the same volume, and the rate is volume/time.
TEST(Removal, ManyPointsSameVolumeAndRate) {
  CutterSpec c{CutterKind::flat, 0.5, 4.0, 0, 0};
  auto s1 = make_box_stock(box(), StockOptions<double>{.resolution_mm = 0.05});
  auto s2 = s1;
  const auto r1 = sweep_toolpath(s1, line_path(c, {2.0037, 3.0113, 3}, {8.0037, 3.0113, 3}, 2));
  const auto r2 = sweep_toolpath(s2, line_path(c, {2.0037, 3.0113, 3}, {8.0037, 3.0113, 3}, 201), RemovalOptions<double>{.threads = 1});
  EXPECT_NEAR(r1.removed_total_mm3, r2.removed_total_mm3, 1e-9);
  // Steady state: each 0.03 mm step at 1 mm/s removes 0.03·1·2 mm³ → 2 mm³/s on average (single
  // steps clear whole dexel columns, so they alternate around it).
  double mean = 0;
  for (int i = 50; i < 150; ++i) mean += r2.mrr_mm3_s[i] / 100;
  EXPECT_NEAR(mean, 2.0, 0.05);
  EXPECT_NEAR(r2.time_s.back(), 6.0, 1e-9);
}

// Thread count does not change anything: dexels bit for bit, volumes exactly.
TEST(Removal, DeterministicForAnyThreadCount) {
  CutterSpec c{CutterKind::ball, 0.6, 4.0, 0.6, 0};
  Toolpath<double> tp;
  tp.cutter = c;
  for (int i = 0; i < 400; ++i) {
    const double a = i * 0.05;
    ToolpathPoint<double> p;
    p.p_T = {5 + 3 * std::cos(a), 3 + 2 * std::sin(a), 4.5 - 0.004 * i};
    p.feed_mm_s = 1;
    tp.points.push_back(p);
  }
  std::vector<RemovalResult<double>> res;
  std::vector<DexelVolume<double>> vols;
  for (int t : {1, 2, 3, 7}) {
    auto s = make_box_stock(box(), StockOptions<double>{.resolution_mm = 0.05});
    res.push_back(sweep_toolpath(s, tp, RemovalOptions<double>{.threads = t}));
    vols.push_back(std::move(s));
  }
  for (std::size_t m = 1; m < res.size(); ++m) {
    EXPECT_EQ(res[m].removed_mm3, res[0].removed_mm3);
    for (int w = 0; w < 3; ++w) EXPECT_TRUE(vols[m].family[w].rows == vols[0].family[w].rows);
  }
}

// A ball-end bur (R = 0.5) moving horizontally with its tip at z = 3: the removed volume is the
// stadium prism to the top minus the ball's tip profile, 2A − ℓR²(2 − π/2) − πR³/3.
TEST(Removal, BallEndLineThroughBox) {
  const double R = 0.5, l = 6;
  CutterSpec c{CutterKind::ball, R, 4.0, R, 0};
  auto stock = make_box_stock(box(), StockOptions<double>{.resolution_mm = 0.02});
  const auto res = sweep_toolpath(stock, line_path(c, {2.0037, 3.0113, 3}, {8.0037, 3.0113, 3}));
  const double A = 2 * R * l + kPi * R * R;
  const double exact = 2 * A - l * R * R * (2 - kPi / 2) - kPi * R * R * R / 3;
  EXPECT_NEAR(res.removed_total_mm3, exact, prism_bound(2 * l + 2 * kPi * R, 2.0, 0.02));
  EXPECT_NEAR(res.removed_total_mm3, exact, 0.01 * exact);
}

// A sloped move of a flat bur is exact per dexel: a ramp from z = 4 down to z = 2 along x leaves
// columns on the axis line at the height of the lowest tip position within R.
TEST(Removal, FlatEndRampExactPerDexel) {
  CutterSpec c{CutterKind::flat, 0.5, 4.0, 0, 0};
  auto stock = make_box_stock(box(), StockOptions<double>{.resolution_mm = 0.05});
  sweep_toolpath(stock, line_path(c, {2, 3, 4}, {8, 3, 2}));
  const auto& f = stock.family[2];
  const int j = stock.grid.index_floor(1, 3.0 + 1e-9);
  for (int i = 0; i < f.count_n; ++i) {
    const double x = stock.grid.coord(0, i);
    if (x < 1.6 || x > 8.4) continue;
    const double t = std::clamp((x + 0.5 - 2) / 6, 0.0, 1.0);   // furthest parameter within R
    const double z = 4 - 2 * t;
    const auto& r = f.rows[f.row(j, i)];
    ASSERT_EQ(r.size(), 2u) << x;
    EXPECT_NEAR(r[1], z, 1e-12) << x;
  }
}

// Every profile sweeps the volume of the bur itself when it plunges into a box and stays (a single
// point): the removed volume is the part of the bur below the box top.
TEST(Removal, StaticPlungeRemovesBurVolume) {
  for (const char* text : {"flat:d=1.0,l=4", "ball:d=1.0,l=4", "bull:d=1.0,rc=0.2,l=4", "taper_flat:d=0.8,angle=4,l=4",
                           "taper_round:d=0.8,angle=4,l=4"}) {
    const CutterSpec c = parse_cutter_spec(text);
    auto stock = make_box_stock(Eigen::AlignedBox<double, 3>(Vec3<double>(0, 0, 0), Vec3<double>(6, 6, 6)),
                                StockOptions<double>{.resolution_mm = 0.01});
    Toolpath<double> tp;
    tp.cutter = c;
    tp.points.push_back({});
    tp.points[0].p_T = {3, 3, 1};
    const auto res = sweep_toolpath(stock, tp);
    const double exact = cutter_volume(c);
    const double P = 2 * kPi * cutter_max_radius<double>(c);
    EXPECT_NEAR(res.removed_total_mm3, exact, prism_bound(P, 4.0, 0.01)) << text;
    EXPECT_NEAR(res.removed_total_mm3, exact, 0.01 * exact) << text;
  }
}

// The x- and y-dexels are cut through pending unions (per column and per row); the result equals
// subtracting every move's exact interval from every row one by one, in path order (the oracle), for
// sloped flat moves and for the stepped moves of a ball end. Exact equality of the endpoint lists.
TEST(Removal, LateralFamiliesMatchOneByOneSubtraction) {
  for (const CutterSpec c : {CutterSpec{CutterKind::flat, 0.5, 4.0, 0, 0}, CutterSpec{CutterKind::ball, 0.6, 4.0, 0.6, 0}}) {
    Toolpath<double> tp;
    tp.cutter = c;
    for (int i = 0; i < 300; ++i) {
      const double a = i * 0.07;
      ToolpathPoint<double> p;
      // A rising, wobbling loop, with runs of equal height (horizontal moves) every 10 points.
      p.p_T = {5 + 3 * std::cos(a), 3 + 2 * std::sin(a), 4.2 - 0.006 * (i - i % 10 * (i / 10 % 2)) + 0.03 * std::sin(5 * a)};
      p.feed_mm_s = 1;
      tp.points.push_back(p);
    }
    auto stock = make_box_stock(box(), StockOptions<double>{.resolution_mm = 0.05});
    auto oracle = stock;
    sweep_toolpath(stock, tp, RemovalOptions<double>{.threads = 2});
    const SweptProfile<double> prof(c);
    std::vector<Move<double>> moves{{tp.points[0].p_T, tp.points[0].p_T, false}};
    for (std::size_t i = 1; i < tp.points.size(); ++i) split_move(prof, tp.points[i - 1].p_T, tp.points[i].p_T, 0.005, moves);
    const auto& g = oracle.grid;
    for (const auto& m : moves) {
      // Each row's interval as the sweep defines it: the stadium of the whole motion where all of it
      // passes a height (sloped flat moves) or where the bur is cylindrical (horizontal moves), else
      // swept_horizontal.
      const double zlow = std::min(m.p0.z(), m.p1.z()), zmax = std::max(m.p0.z(), m.p1.z());
      for (int w = 0; w < 2; ++w) {
        auto& f = oracle.family[w];
        const int u = f.axes.w, v = f.axes.o;
        for (int a = 0; a < f.count_o; ++a)
          for (int k = g.index_ceil(2, zlow); k <= g.index_floor(2, zmax + prof.L); ++k) {
            if (k < 0 || k >= f.count_n) continue;
            const double cv = g.coord(v, a), cz = g.coord(2, k), h = cz - m.p0.z();
            Interval<double> iv;
            if (m.sloped && cz >= zmax && cz - prof.L <= zlow) iv = stadium_chord(m.p0[u], m.p0[v], m.p1[u], m.p1[v], prof.r_max, cv);
            else if (!m.sloped && h >= prof.cyl_start && h <= prof.L) iv = stadium_chord(m.p0[u], m.p0[v], m.p1[u], m.p1[v], prof.r_cyl, cv);
            else iv = swept_horizontal(prof, m, u, v, cv, cz);
            if (!iv.empty()) simulation::detail::subtract_interval(f.rows[f.row(a, k)], iv.lo, iv.hi);
          }
      }
      auto& f = oracle.family[2];
      for (int j = 0; j < f.count_o; ++j) {
        const auto ch = stadium_chord(m.p0.x(), m.p0.y(), m.p1.x(), m.p1.y(), prof.r_max, g.coord(1, j));
        if (ch.empty()) continue;
        for (int i = std::max(0, g.index_ceil(0, ch.lo)); i <= std::min(f.count_n - 1, g.index_floor(0, ch.hi)); ++i) {
          const auto iv = swept_z(prof, m, g.coord(0, i), g.coord(1, j));
          if (!iv.empty()) simulation::detail::subtract_interval(f.rows[f.row(j, i)], iv.lo, iv.hi);
        }
      }
    }
    for (int w = 0; w < 3; ++w) {
      const auto& f = stock.family[w];
      std::size_t differ = 0, first = f.rows.size();
      for (std::size_t r = 0; r < f.rows.size(); ++r)
        if (f.rows[r] != oracle.family[w].rows[r]) {
          ++differ;
          first = std::min(first, r);
        }
      EXPECT_EQ(differ, 0u) << "cutter " << int(c.kind) << ", family " << w << ", first differing row " << first;
    }
  }
}
