#pragma once
/// \file
/// Feed scheduling by material-removal rate (the paper's future work): from the simulated engagement
/// — the volume each motion removes per millimetre of path — set every point's feed so the removal
/// rate stays under a limit, clamped to its stage's maximum feed, and compare the preparation time
/// with the staged plan.
///
/// Engagement a_i = ΔV_i / ℓ_i (mm³ per mm of path, i.e. the cut cross-section, mm²), averaged over a
/// window of `smoothing_mm` of path on each side (single dexel columns make per-point volumes jump).
/// Feed f_i = min(cap_i, Q / a_i) (cap_i where a_i = 0), and at least `min_feed_mm_s`, where cap_i is
/// the stage's maximum feed, raised to `light_feed_mm_s` for a light cut: a point whose engagement,
/// and every engagement within `light_window_mm` of path before and after it, is at most
/// `light_engagement_mm2` (a finishing pass that removes no more than the paper's axial layers may run
/// at the axial feed; the window makes the bur slow down before it meets heavier stock, not in it).
/// The rate at the new feed is f_i · a_i ≤ Q wherever the floor does not apply.
///
/// Defaults: the paper's staged feeds as the stage maxima, Q = 1.2 mm³/s — the highest removal rate
/// the paper's feeds reach on the phantom molar (`staged_max_rate_mm3_s` of its plan: 1.17 mm³/s) —,
/// light cuts up to 0.25 mm² (a quarter-millimetre layer over 1 mm of flute; the paper's axial stage
/// removes up to 0.27 mm² at nine points in ten on the real lower molar 36) at the paper's axial feed,
/// 1.4 mm/s: at most 0.35 mm³/s, well under Q.

#include <algorithm>
#include <cmath>
#include <vector>

#include "toothprep/core/error.hpp"
#include "toothprep/planning/feeds.hpp"
#include "toothprep/planning/toolpath.hpp"
#include "toothprep/simulation/removal.hpp"

namespace toothprep::simulation {

template <class S>
struct FeedScheduleOptions {
  /// Removal-rate limit Q, mm³/s; ≤ 0: the highest rate the staged plan reaches in its axial stage.
  S rate_limit_mm3_s = S(1.2);
  /// Maximum feed per stage, mm/s: the paper's staged feeds.
  FeedOptions<S> max_feed{};
  S min_feed_mm_s = S(0.05);          ///< floor, so heavy engagement never stalls the bur
  S smoothing_mm = S(0.1);            ///< half window of the engagement average along the path
  S light_engagement_mm2 = S(0.25);   ///< a cut this light (and its neighbourhood) may run at light_feed; ≤ 0: never
  S light_feed_mm_s = S(1.4);         ///< the feed of light cuts (the paper's axial feed)
  S light_window_mm = S(0.5);         ///< path before and after a point that must be light too
};

template <class S>
struct FeedScheduleResult {
  Toolpath<S> path;                 ///< the input with the new feeds and arrival times
  std::vector<S> engagement_mm2;    ///< smoothed removal per mm of path
  std::vector<S> rate_mm3_s;        ///< predicted removal rate at the new feeds
  S rate_limit_mm3_s = 0;
  S staged_time_s = 0;              ///< the input plan's time (its feeds)
  S scheduled_time_s = 0;           ///< the new plan's time
  S staged_max_rate_mm3_s = 0;      ///< highest smoothed rate at the staged feeds
  S scheduled_max_rate_mm3_s = 0;
  std::size_t floored_points = 0;   ///< points where min_feed_mm_s exceeded the rate limit
  std::size_t light_points = 0;     ///< points whose cap was raised to light_feed_mm_s
};

namespace detail {
/// Per point: whether every engagement within `w` of path (cumulative lengths cl) is at most `limit`.
template <class S>
std::vector<char> light_cuts(const std::vector<double>& cl, const std::vector<S>& e, S limit, S w) {
  const std::size_t n = e.size();
  std::vector<char> light(n, 0);
  if (!(limit > 0)) return light;
  // Heavy points, then for each point whether one lies within w: two pointers over the heavy ones.
  std::vector<std::size_t> heavy;
  for (std::size_t i = 0; i < n; ++i)
    if (e[i] > limit) heavy.push_back(i);
  std::size_t h = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (h < heavy.size() && cl[heavy[h]] < cl[i] - double(w)) ++h;
    light[i] = !(h < heavy.size() && cl[heavy[h]] <= cl[i] + double(w));
  }
  return light;
}
}  // namespace detail

/// Schedules feeds for `staged` from its simulated removal (`sweep_toolpath` on the same path).
/// Throws InputError when the removal does not match the path or a feed option is not positive.
template <class S>
FeedScheduleResult<S> schedule_feeds(const Toolpath<S>& staged, const RemovalResult<S>& removal,
                                     const FeedScheduleOptions<S>& opt = {}) {
  const std::size_t n = staged.points.size();
  if (removal.removed_mm3.size() != n) throw InputError("schedule_feeds: removal result does not belong to this path");
  for (Segment s : kAllSegments)
    if (!(opt.max_feed.feed(s) > 0)) throw InputError("schedule_feeds: max feed must be positive");
  if (!(opt.light_feed_mm_s > 0) || !(opt.light_window_mm >= 0) || !(opt.min_feed_mm_s > 0))
    throw InputError("schedule_feeds: the light-cut feed and the floor must be positive, the window >= 0");
  FeedScheduleResult<S> out;
  out.path = staged;
  out.engagement_mm2.assign(n, S(0));
  out.rate_mm3_s.assign(n, S(0));
  // Cumulative length and volume for windowed averages.
  std::vector<double> cl(n, 0.0), cv(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double l = i > 0 ? double((staged.points[i].p_T - staged.points[i - 1].p_T).norm()) : 0.0;
    cl[i] = (i > 0 ? cl[i - 1] : 0.0) + l;
    cv[i] = (i > 0 ? cv[i - 1] : 0.0) + double(removal.removed_mm3[i]);
  }
  const double w = std::max(0.0, double(opt.smoothing_mm));
  std::size_t a = 0, b = 0;
  for (std::size_t i = 1; i < n; ++i) {
    while (a + 1 < i && cl[a + 1] < cl[i] - w) ++a;           // window start (motion a+1 .. )
    if (b < i) b = i;
    while (b + 1 < n && cl[b + 1] <= cl[i] + w) ++b;
    const double len = cl[b] - cl[a], vol = cv[b] - cv[a];
    out.engagement_mm2[i] = len > 0 ? S(vol / len) : S(0);
  }
  // Staged rates and the default limit.
  S qmax_axial = 0;
  for (std::size_t i = 1; i < n; ++i) {
    const S r = staged.points[i].feed_mm_s * out.engagement_mm2[i];
    out.staged_max_rate_mm3_s = std::max(out.staged_max_rate_mm3_s, r);
    if (staged.points[i].segment == Segment::axial) qmax_axial = std::max(qmax_axial, r);
  }
  const S Q = opt.rate_limit_mm3_s > 0 ? opt.rate_limit_mm3_s : qmax_axial;
  out.rate_limit_mm3_s = Q;
  const auto light = detail::light_cuts(cl, out.engagement_mm2, opt.light_engagement_mm2, opt.light_window_mm);
  S t_staged = 0, t_new = 0;
  for (std::size_t i = 0; i < n; ++i) {
    auto& p = out.path.points[i];
    const S l = i > 0 ? S(cl[i] - cl[i - 1]) : S(0);
    S fmax = opt.max_feed.feed(p.segment);
    if (light[i] && opt.light_feed_mm_s > fmax) fmax = opt.light_feed_mm_s, ++out.light_points;
    const S e = out.engagement_mm2[i];
    S f = fmax;
    if (e > 0 && Q > 0) f = std::min(fmax, Q / e);
    else if (e > 0) f = std::min(fmax, staged.points[i].feed_mm_s > 0 ? staged.points[i].feed_mm_s : fmax);
    if (f < opt.min_feed_mm_s) {
      f = opt.min_feed_mm_s;
      ++out.floored_points;
    }
    if (i > 0) {
      const S fs = staged.points[i].feed_mm_s;
      t_staged += fs > 0 ? l / fs : S(0);
      t_new += l / f;
    }
    p.feed_mm_s = f;
    p.time_s = t_new;
    out.rate_mm3_s[i] = f * e;
    out.scheduled_max_rate_mm3_s = std::max(out.scheduled_max_rate_mm3_s, out.rate_mm3_s[i]);
  }
  out.staged_time_s = t_staged;
  out.scheduled_time_s = t_new;
  return out;
}

}  // namespace toothprep::simulation
