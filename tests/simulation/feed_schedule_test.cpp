// Feed scheduling by removal rate on a box: a line that cuts deep then shallow.
#include <gtest/gtest.h>

#include <cmath>

#include "toothprep/simulation/feed_schedule.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

namespace {
/// The stepped box: top at z = 5 for x < 5, z = 3.5 for x >= 5 (x in [0, 10], y in [0, 6]).
DexelVolume<double> stepped_box_stock() {
  auto stock = make_box_stock(Eigen::AlignedBox<double, 3>(Vec3<double>(0, 0, 0), Vec3<double>(10, 6, 3.5)),
                              StockOptions<double>{.resolution_mm = 0.02});
  auto upper = make_box_stock(Eigen::AlignedBox<double, 3>(Vec3<double>(0, 0, 3.5), Vec3<double>(5, 6, 5)),
                              StockOptions<double>{.resolution_mm = 0.02});
  // Merge the two boxes' z-dexels into one stock (same grid lines: both grids sit on multiples of d).
  EXPECT_EQ(stock.grid.spacing, upper.grid.spacing);
  {
    auto& f = stock.family[2];
    const auto& g = upper.family[2];
    for (int j = 0; j < g.count_o; ++j)
      for (int i = 0; i < g.count_n; ++i) {
        const auto& r = g.rows[g.row(j, i)];
        if (r.empty()) continue;
        const int I = stock.grid.index_floor(0, upper.grid.coord(0, i) + 1e-9), J = stock.grid.index_floor(1, upper.grid.coord(1, j) + 1e-9);
        auto& dst = f.rows[f.row(J, I)];
        EXPECT_FALSE(dst.empty());
        dst.back() = r.back();
        f.refresh_extent(f.row(J, I));
      }
  }
  return stock;
}

/// 401 points along x from 1 to 9 at tip height z, all of one stage at 1 mm/s.
Toolpath<double> line_path(double z, Segment seg) {
  Toolpath<double> tp;
  tp.cutter = CutterSpec{CutterKind::flat, 0.5, 4.0, 0, 0};
  for (int i = 0; i <= 400; ++i) {
    ToolpathPoint<double> p;
    p.p_T = {1.0 + 0.02 * i + 0.0037, 3.0113, z};
    p.segment = seg;
    p.feed_mm_s = 1.0;
    p.time_s = 0.02 * i;
    tp.points.push_back(p);
  }
  return tp;
}
}  // namespace

// A flat bur (R = 0.5) runs along x at 1 mm/s through a box whose top steps from z = 5 (x < 5) to
// z = 3.5 (x ≥ 5), tip at z = 3: engagement 2 mm² then 0.5 mm² (width 1 × depth). With a limit of
// 1 mm³/s the deep half runs at 0.5 mm/s, the shallow half at the 1.5 mm/s cap.
TEST(FeedSchedule, LimitsRateAndCapsFeed) {
  auto stock = stepped_box_stock();
  const Toolpath<double> tp = line_path(3.0, Segment::axial);
  const auto rem = sweep_toolpath(stock, tp);
  FeedScheduleOptions<double> o1;
  o1.rate_limit_mm3_s = 1.0;
  o1.max_feed = {1.5, 1.5, 1.5, 1.5, 1.5, 1.5, 1.5};
  const auto fs = schedule_feeds(tp, rem, o1);
  EXPECT_DOUBLE_EQ(fs.rate_limit_mm3_s, 1.0);
  EXPECT_NEAR(fs.staged_time_s, 8.0, 1e-9);
  // Deep part (x in [2, 4]): engagement 2, feed 0.5; shallow part (x in [6, 8.5]): engagement 0.5, feed 1.5.
  for (std::size_t i = 50; i <= 150; ++i) {
    EXPECT_NEAR(fs.engagement_mm2[i], 2.0, 0.05) << i;
    EXPECT_NEAR(fs.path.points[i].feed_mm_s, 0.5, 0.02) << i;
  }
  for (std::size_t i = 260; i <= 370; ++i) {
    EXPECT_NEAR(fs.engagement_mm2[i], 0.5, 0.05) << i;
    EXPECT_DOUBLE_EQ(fs.path.points[i].feed_mm_s, 1.5) << i;
  }
  EXPECT_LE(fs.scheduled_max_rate_mm3_s, 1.0 + 1e-12);
  EXPECT_GT(fs.staged_max_rate_mm3_s, 1.9);
  // Time: the new path's own last arrival time is the reported one.
  EXPECT_DOUBLE_EQ(fs.path.points.back().time_s, fs.scheduled_time_s);
  // Defaults: Q = 1.2 mm³/s and the paper's axial feed as the cap: the deep part at 1.2 / 2 = 0.6 mm/s,
  // the shallow part (0.5 mm², not light) at 1.4 mm/s.
  const auto fd = schedule_feeds(tp, rem);
  EXPECT_DOUBLE_EQ(fd.rate_limit_mm3_s, 1.2);
  for (std::size_t i = 50; i <= 150; ++i) EXPECT_NEAR(fd.path.points[i].feed_mm_s, 0.6, 0.03) << i;
  for (std::size_t i = 260; i <= 370; ++i) EXPECT_DOUBLE_EQ(fd.path.points[i].feed_mm_s, 1.4) << i;
  EXPECT_LE(fd.scheduled_max_rate_mm3_s, fd.rate_limit_mm3_s + 1e-12);
  EXPECT_EQ(fd.light_points, 0u);
  // Q <= 0: the staged plan's own highest axial rate (≈ 2 mm³/s here).
  FeedScheduleOptions<double> own;
  own.rate_limit_mm3_s = 0;
  EXPECT_NEAR(schedule_feeds(tp, rem, own).rate_limit_mm3_s, 2.0, 0.1);
}

// An occlusal pass (paper feed 0.4 mm/s) at tip z = 3.6: through 1.4 mm of stock for x < 5, then in
// air above the lower step. Moving along +x the bur cuts new stock with its leading half only, so the
// engagement falls from 1.4 mm² at x = 4.5 to 0 at x = 5. In air it is a light cut and runs at the
// axial feed, 1.4 mm/s, but only where nothing heavier than a light cut lies within the 0.5 mm window, so
// the bur is slow before it meets stock, not only in it.
TEST(FeedSchedule, LightCutsRunAtTheAxialFeedOutsideTheWindowOfHeavyOnes) {
  auto stock = stepped_box_stock();
  const Toolpath<double> tp = line_path(3.6, Segment::occlusal);
  const auto rem = sweep_toolpath(stock, tp);
  const auto fs = schedule_feeds(tp, rem);
  const double light_e = FeedScheduleOptions<double>{}.light_engagement_mm2;  // 0.25 mm²
  std::size_t light = 0;
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    const double x = tp.points[i].p_T.x(), f = fs.path.points[i].feed_mm_s;
    if (x > 1.7 && x < 4.4) {
      EXPECT_NEAR(fs.engagement_mm2[i], 1.4, 0.05) << x;
    }
    if (fs.engagement_mm2[i] > light_e) {
      EXPECT_LE(f, 0.4 + 1e-12) << x;  // in stock: the occlusal feed
    }
    if (f > 0.4 + 1e-12) {  // sped up: nothing heavier than a light cut within 0.5 mm of path
      ++light;
      for (std::size_t j = 0; j < tp.points.size(); ++j)
        if (std::abs(tp.points[j].p_T.x() - x) <= 0.5) {
          ASSERT_LE(fs.engagement_mm2[j], light_e) << x << " " << tp.points[j].p_T.x();
        }
    }
    if (x > 6.0) {
      EXPECT_DOUBLE_EQ(f, 1.4) << x;  // in air, well past the stock
    }
  }
  EXPECT_GT(light, 100u);
  EXPECT_GE(fs.light_points, light);
  EXPECT_LT(fs.scheduled_time_s, 8.0 / 0.4);  // faster than the whole line at the occlusal feed
  EXPECT_LE(fs.scheduled_max_rate_mm3_s, fs.rate_limit_mm3_s + 1e-12);
}

TEST(FeedSchedule, RejectsForeignRemoval) {
  Toolpath<double> tp;
  tp.points.resize(3);
  RemovalResult<double> r;
  r.removed_mm3.resize(2);
  EXPECT_THROW(schedule_feeds(tp, r), InputError);
}
