#pragma once
/// \file
/// Staged feeds, cumulative times, per-stage summaries and the feed profile over time (the paper's
/// Fig. 7): time = Σ segment length / feed of the point reached.

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "toothprep/core/error.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

/// Feeds per segment in mm/s. Entry, exit, pre-finishing, axial and occlusal are the paper's molar
/// values (§V-A). The paper gives none for the transition and link moves; we use the occlusal-side
/// pre-finishing feed 0.6 mm/s for the transition (it cuts the occluso-axial line angle, where the
/// axial and occlusal stock meet) and the entry feed 1.5 mm/s for links (they run along the
/// already-cut shoulder or through air).
template <class S>
struct FeedOptions {
  S entry_mm_s = S(1.5);
  S prefinishing_mm_s = S(0.6);
  S axial_mm_s = S(1.4);
  S transition_mm_s = S(0.6);
  S occlusal_mm_s = S(0.4);
  S exit_mm_s = S(1.5);
  S link_mm_s = S(1.5);

  S feed(Segment s) const {
    switch (s) {
      case Segment::entry: return entry_mm_s;
      case Segment::prefinishing: return prefinishing_mm_s;
      case Segment::axial: return axial_mm_s;
      case Segment::transition: return transition_mm_s;
      case Segment::occlusal: return occlusal_mm_s;
      case Segment::exit: return exit_mm_s;
      case Segment::link: return link_mm_s;
    }
    return link_mm_s;
  }
};

inline constexpr std::array<Segment, 7> kAllSegments{Segment::entry, Segment::prefinishing, Segment::axial,
                                                     Segment::transition, Segment::occlusal, Segment::exit,
                                                     Segment::link};

/// Sets every point's feed from its segment and its cumulative time: t_0 = 0, t_i = t_{i−1} +
/// |p_i − p_{i−1}| / feed_i (the feed of the point reached). Throws InputError for a non-positive feed.
template <class S>
void assign_feeds(Toolpath<S>& tp, const FeedOptions<S>& feeds = {}) {
  for (Segment s : kAllSegments)
    if (!(feeds.feed(s) > 0)) throw InputError("feed for segment '" + std::string(to_string(s)) + "' must be positive");
  S t = 0;
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    auto& q = tp.points[i];
    q.feed_mm_s = feeds.feed(q.segment);
    if (i > 0) t += (q.p_T - tp.points[i - 1].p_T).norm() / q.feed_mm_s;
    q.time_s = t;
  }
}

/// Length and time of one segment kind over the whole path (a segment's moves are those arriving at
/// its points).
template <class S>
struct StageSummary {
  Segment segment = Segment::link;
  std::size_t points = 0;
  S length_mm = 0;
  S time_s = 0;
  S feed_mm_s = 0;       ///< the stage's feed (length / time when it has length, else 0)
};

/// One summary per segment kind, in the order of `Segment` (entry … link), plus the totals.
template <class S>
struct PathSummary {
  std::array<StageSummary<S>, 7> stages{};
  S length_mm = 0;
  S time_s = 0;
  std::size_t points = 0;
  const StageSummary<S>& operator[](Segment s) const { return stages[std::size_t(s)]; }
};

template <class S>
PathSummary<S> summarize(const Toolpath<S>& tp) {
  PathSummary<S> out;
  for (Segment s : kAllSegments) out.stages[std::size_t(s)].segment = s;
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    const auto& q = tp.points[i];
    auto& st = out.stages[std::size_t(q.segment)];
    ++st.points;
    if (i > 0) {
      const S l = (q.p_T - tp.points[i - 1].p_T).norm();
      st.length_mm += l;
      st.time_s += q.time_s - tp.points[i - 1].time_s;
    }
  }
  for (auto& st : out.stages) {
    st.feed_mm_s = st.time_s > 0 ? st.length_mm / st.time_s : S(0);
    out.length_mm += st.length_mm;
    out.time_s += st.time_s;
    out.points += st.points;
  }
  return out;
}

/// A run of consecutive moves at one feed and segment: the steps of the feed-over-time plot.
template <class S>
struct FeedRun {
  Segment segment = Segment::link;
  S feed_mm_s = 0;
  S t_start_s = 0;
  S t_end_s = 0;
  S length_mm = 0;
  std::size_t first = 0;   ///< first point index reached in this run
  std::size_t last = 0;    ///< last point index (inclusive)
};

/// The feed profile over time: maximal runs of consecutive points sharing segment and feed.
template <class S>
std::vector<FeedRun<S>> feed_profile(const Toolpath<S>& tp) {
  std::vector<FeedRun<S>> runs;
  for (std::size_t i = 1; i < tp.points.size(); ++i) {
    const auto& q = tp.points[i];
    const auto& p = tp.points[i - 1];
    if (runs.empty() || runs.back().segment != q.segment || runs.back().feed_mm_s != q.feed_mm_s)
      runs.push_back({q.segment, q.feed_mm_s, p.time_s, p.time_s, S(0), i, i});
    auto& r = runs.back();
    r.t_end_s = q.time_s;
    r.length_mm += (q.p_T - p.p_T).norm();
    r.last = i;
  }
  return runs;
}

}  // namespace toothprep
