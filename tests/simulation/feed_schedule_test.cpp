// Feed scheduling by removal rate on a box: a line that cuts deep then shallow.
#include <gtest/gtest.h>

#include "toothprep/simulation/feed_schedule.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

// A flat bur (R = 0.5) runs along x at 1 mm/s through a box whose top steps from z = 5 (x < 5) to
// z = 3.5 (x ≥ 5), tip at z = 3: engagement 2 mm² then 0.5 mm² (width 1 × depth). With a limit of
// 1 mm³/s the deep half runs at 0.5 mm/s, the shallow half at the 1.5 mm/s cap.
TEST(FeedSchedule, LimitsRateAndCapsFeed) {
  auto stock = make_box_stock(Eigen::AlignedBox<double, 3>(Vec3<double>(0, 0, 0), Vec3<double>(10, 6, 3.5)),
                              StockOptions<double>{.resolution_mm = 0.02});
  auto upper = make_box_stock(Eigen::AlignedBox<double, 3>(Vec3<double>(0, 0, 3.5), Vec3<double>(5, 6, 5)),
                              StockOptions<double>{.resolution_mm = 0.02});
  // Merge the two boxes' z-dexels into one stock (same grid lines: both grids sit on multiples of d).
  ASSERT_EQ(stock.grid.spacing, upper.grid.spacing);
  {
    auto& f = stock.family[2];
    const auto& g = upper.family[2];
    for (int j = 0; j < g.count_o; ++j)
      for (int i = 0; i < g.count_n; ++i) {
        const auto& r = g.rows[g.row(j, i)];
        if (r.empty()) continue;
        const int I = stock.grid.index_floor(0, upper.grid.coord(0, i) + 1e-9), J = stock.grid.index_floor(1, upper.grid.coord(1, j) + 1e-9);
        auto& dst = f.rows[f.row(J, I)];
        ASSERT_FALSE(dst.empty());
        dst.back() = r.back();
        f.refresh_extent(f.row(J, I));
      }
  }
  Toolpath<double> tp;
  tp.cutter = CutterSpec{CutterKind::flat, 0.5, 4.0, 0, 0};
  for (int i = 0; i <= 400; ++i) {
    ToolpathPoint<double> p;
    p.p_T = {1.0 + 0.02 * i + 0.0037, 3.0113, 3.0};
    p.segment = Segment::axial;
    p.feed_mm_s = 1.0;
    p.time_s = 0.02 * i;
    tp.points.push_back(p);
  }
  const auto rem = sweep_toolpath(stock, tp);
  const auto fs = schedule_feeds(tp, rem, FeedScheduleOptions<double>{.rate_limit_mm3_s = 1.0});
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
  // Default limit: the highest staged axial rate (≈ 2 mm³/s here), so nothing slows down.
  const auto fd = schedule_feeds(tp, rem);
  EXPECT_NEAR(fd.rate_limit_mm3_s, 2.0, 0.1);
  EXPECT_LT(fd.scheduled_time_s, fd.staged_time_s);
  EXPECT_LE(fd.scheduled_max_rate_mm3_s, fd.rate_limit_mm3_s + 1e-12);
}

TEST(FeedSchedule, RejectsForeignRemoval) {
  Toolpath<double> tp;
  tp.points.resize(3);
  RemovalResult<double> r;
  r.removed_mm3.resize(2);
  EXPECT_THROW(schedule_feeds(tp, r), InputError);
}
