// Tests of planning/feeds.hpp: staged feeds, cumulative time, summaries and the feed profile.
#include <gtest/gtest.h>

#include "toothprep/planning/feeds.hpp"

namespace {

using namespace toothprep;


Toolpath<double> straight_path() {
  // Along x: 0→1 entry (1 mm), 1→3 axial (2 mm), 3→3.4 occlusal (0.4 mm), 3.4→4.9 exit (1.5 mm).
  Toolpath<double> tp;
  const std::vector<std::pair<double, Segment>> xs{{0, Segment::entry},     {1, Segment::entry},
                                                   {2, Segment::axial},     {3, Segment::axial},
                                                   {3.4, Segment::occlusal}, {4.9, Segment::exit}};
  for (const auto& [x, s] : xs) {
    ToolpathPoint<double> q;
    q.p_T = {x, 0, 0};
    q.segment = s;
    tp.points.push_back(q);
  }
  return tp;
}

TEST(Feeds, PaperDefaultsAndTimeIsLengthOverFeed) {
  const FeedOptions<double> f;
  EXPECT_EQ(f.feed(Segment::entry), 1.5);
  EXPECT_EQ(f.feed(Segment::exit), 1.5);
  EXPECT_EQ(f.feed(Segment::prefinishing), 0.6);
  EXPECT_EQ(f.feed(Segment::axial), 1.4);
  EXPECT_EQ(f.feed(Segment::occlusal), 0.4);
  auto tp = straight_path();
  assign_feeds(tp, f);
  const double expect = 1 / 1.5 + 2 / 1.4 + 0.4 / 0.4 + 1.5 / 1.5;
  EXPECT_NEAR(tp.total_time_s(), expect, 1e-12);
  EXPECT_EQ(tp.points[0].time_s, 0.0);
  for (std::size_t i = 1; i < tp.points.size(); ++i) EXPECT_GT(tp.points[i].time_s, tp.points[i - 1].time_s);
  const auto s = summarize(tp);
  EXPECT_NEAR(s[Segment::axial].length_mm, 2.0, 1e-12);
  EXPECT_NEAR(s[Segment::axial].time_s, 2 / 1.4, 1e-12);
  EXPECT_NEAR(s[Segment::axial].feed_mm_s, 1.4, 1e-12);
  EXPECT_EQ(s[Segment::entry].points, 2u);
  EXPECT_NEAR(s.length_mm, 4.9, 1e-12);
  EXPECT_NEAR(s.time_s, expect, 1e-12);
  EXPECT_EQ(s[Segment::transition].length_mm, 0.0);
  EXPECT_THROW(assign_feeds(tp, FeedOptions<double>{.axial_mm_s = 0}), InputError);
}

TEST(Feeds, ProfileRunsAreContiguousStepsOverTime) {
  auto tp = straight_path();
  assign_feeds(tp, FeedOptions<double>{});
  const auto runs = feed_profile(tp);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].segment, Segment::entry);
  EXPECT_EQ(runs[1].segment, Segment::axial);
  EXPECT_EQ(runs[1].feed_mm_s, 1.4);
  EXPECT_NEAR(runs[1].length_mm, 2.0, 1e-12);
  EXPECT_EQ(runs[0].t_start_s, 0.0);
  for (std::size_t i = 1; i < runs.size(); ++i) EXPECT_EQ(runs[i].t_start_s, runs[i - 1].t_end_s);
  EXPECT_EQ(runs.back().t_end_s, tp.total_time_s());
  EXPECT_TRUE(feed_profile(Toolpath<double>{}).empty());
}

TEST(Feeds, Float) {
  Toolpath<float> tp;
  for (int i = 0; i < 11; ++i) {
    ToolpathPoint<float> q;
    q.p_T = {0.1f * float(i), 0, 0};
    q.segment = Segment::occlusal;
    tp.points.push_back(q);
  }
  assign_feeds(tp, FeedOptions<float>{});
  EXPECT_NEAR(tp.total_time_s(), 1.0f / 0.4f, 1e-5f);
}

}  // namespace
