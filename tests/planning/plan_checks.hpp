#pragma once
// Invariant checks of a full plan, shared by the planner tests. Each check states the geometry:
// - every contact CL touches the design (drop or a short push from it finds the design within
//   1e-6 mm) and the design reaches nowhere into the bur (flute and shank) there (overlap ≤ 1e-6 mm);
// - no point of the precise stages or the pre-finishing overlaps the design by more than the chordal
//   tolerance of interpolation unless it is a recorded protection point (whose depth matches);
// - the first layer is exactly r inside the finishing line (XY) where no obstacle pulled it in (at
//   least r inside everywhere), every layer inside the one beneath;
// - consecutive points are at most the step apart; total time = Σ length / feed;
// - below the top of the unprepared tooth, the cutter never leaves the finishing-line footprint.

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "toothprep/contact/drop_cutter.hpp"
#include "toothprep/contact/overlap_depth.hpp"
#include "toothprep/contact/push_cutter.hpp"
#include "toothprep/planning.hpp"

namespace toothprep::test {

struct PlanCheckOptions {
  double touch_tol_mm = 1e-6;
  double chord_tol_mm = 2e-3;    ///< overlap allowed at interpolated (non-contact) points
  double first_layer_tol_mm = 2e-5;   ///< Clipper arc tolerance 1e-5 + integer rounding
  std::size_t max_touch_checks = 2500;
};

inline double dist_xy_polygon(const MatX3<double>& P, const Eigen::Vector2d& q) {
  double best = 1e300;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Index j = (i + 1) % P.rows();
    const Eigen::Vector2d a = P.row(i).head<2>().transpose(), b = P.row(j).head<2>().transpose();
    const Eigen::Vector2d e = b - a;
    const double t = e.squaredNorm() > 0 ? std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * e - q).norm());
  }
  return best;
}
inline bool inside_xy_polygon(const MatX3<double>& P, const Eigen::Vector2d& q) {
  bool in = false;
  for (Eigen::Index i = 0, j = P.rows() - 1; i < P.rows(); j = i++) {
    const double xi = P(i, 0), yi = P(i, 1), xj = P(j, 0), yj = P(j, 1);
    if ((yi > q.y()) != (yj > q.y()) && q.x() < xj + (q.y() - yj) * (xi - xj) / (yi - yj)) in = !in;
  }
  return in;
}

/// Runs every check on `res` planned for `prepared_S` with finishing line `fl_S` (scan frame) and the
/// stock top `stock_top_T`. `what` names the case in failure messages.
template <class M>
void check_plan(const PlanResult<double>& res, const M& prepared_S, const MatX3<double>& fl_S, double stock_top_T,
                const PlanOptions<double>& opt, const std::string& what, const PlanCheckOptions& co = {}) {
  ASSERT_TRUE(res.ok) << what << ": " << res.reason;
  const auto& tp = res.toolpath;
  ASSERT_GT(tp.points.size(), 10u) << what;
  const Isometry3<double> X_TS = tp.X_ST.inverse();
  const ContactMesh<double> cm(prepared_S, X_TS);
  MatX3<double> fl_T(fl_S.rows(), 3);
  for (Eigen::Index i = 0; i < fl_S.rows(); ++i) fl_T.row(i) = (X_TS * Eigen::Vector3d(fl_S.row(i).transpose())).transpose();
  const double r = opt.cutter.radius_mm;
  std::map<std::size_t, double> prot;
  for (const auto& p : tp.protection_points) {
    ASSERT_LT(p.index, tp.points.size());
    EXPECT_GT(p.penetration_mm, 0.0);
    prot[p.index] = p.penetration_mm;
  }
  visit_cutter(opt.cutter, opt.shank, [&](const auto& cutter) {
    // Contact CLs touch, and nothing overlaps beyond the chordal tolerance except protection points.
    std::size_t contacts = 0;
    for (const auto& q : tp.points) contacts += q.contact;
    EXPECT_GT(contacts, tp.points.size() / 4) << what << ": too few contact CLs";
    const std::size_t stride = std::max<std::size_t>(1, contacts / co.max_touch_checks);
    std::size_t seen = 0, checked = 0, bad_touch = 0, bad_overlap = 0;
    for (std::size_t i = 0; i < tp.points.size(); ++i) {
      const auto& q = tp.points[i];
      const bool cutting = q.segment == Segment::axial || q.segment == Segment::transition ||
                           q.segment == Segment::occlusal || q.segment == Segment::prefinishing;
      if (!cutting && !q.contact) continue;
      if (!q.contact && (i % 7) != 0) continue;   // sample interpolated points
      if (q.contact && (seen++ % stride) != 0) continue;
      ++checked;
      const double ov = cutter_overlap_depth(cutter, cm, q.p_T);
      const auto it = prot.find(i);
      if (it != prot.end()) {
        EXPECT_NEAR(ov, it->second, 1e-9) << what << ": protection point " << i << " depth differs from the overlap";
        continue;
      }
      const double allowed = q.contact ? co.touch_tol_mm : co.chord_tol_mm;
      if (ov > allowed && bad_overlap++ < 5)
        ADD_FAILURE() << what << ": point " << i << " (" << to_string(q.segment) << ", layer " << q.layer << ", contact "
                      << q.contact << ") at " << q.p_T.transpose() << " overlaps the design by " << ov << " mm";
      if (!q.contact) continue;
      const auto d = drop_cutter(cutter, cm, Vec2<double>(q.p_T.head<2>()));
      bool touch = d && std::abs(d->cl.z() - q.p_T.z()) <= co.touch_tol_mm;
      if (!touch) {
        const Eigen::Vector2d xy = q.p_T.head<2>();
        const Eigen::Vector2d dir = xy.norm() > 1e-9 ? Eigen::Vector2d(-xy.normalized()) : Eigen::Vector2d(1, 0);
        // From just outside (a point "touching within the tolerance" sits up to 1e-6 mm inside).
        const double back = 1e-5, len = 0.01 + back;
        const auto c = push_cutter(cutter, cm, Eigen::Vector2d(xy - back * dir), Eigen::Vector2d(xy + 0.01 * dir), q.p_T.z());
        touch = c && c->lambda * len <= back + co.touch_tol_mm;
      }
      if (!touch && bad_touch++ < 5)
        ADD_FAILURE() << what << ": contact point " << i << " (" << to_string(q.segment) << ", layer " << q.layer << ") at "
                      << q.p_T.transpose() << " does not touch the design (drop z "
                      << (d ? d->cl.z() : std::nan("")) << ")";
    }
    EXPECT_GT(checked, 100u) << what;
    EXPECT_EQ(bad_touch, 0u) << what;
    EXPECT_EQ(bad_overlap, 0u) << what;
  });
  // First layer exactly r inside the finishing line; each layer inside the one beneath.
  const auto& ax = res.axial;
  const int N = ax.rays;
  ASSERT_EQ(ax.points.rows(), Eigen::Index(ax.turns + 2) * N);
  double worst_first = 0;
  for (int j = 0; j < N; ++j) {
    const Eigen::Vector2d q = ax.points.row(j).head<2>().transpose();
    const double d = dist_xy_polygon(fl_T, q) - r;
    worst_first = std::max(worst_first, ax.pulled[std::size_t(j)] ? std::max(0.0, -d) : std::abs(d));
    EXPECT_TRUE(inside_xy_polygon(fl_T, q)) << what << ": first-layer ray " << j << " outside the finishing line";
  }
  EXPECT_LE(worst_first, co.first_layer_tol_mm) << what << ": first layer not r inside the finishing line";
  const Eigen::Vector2d c = res.rays.centre;
  int outside = 0;
  for (int b = 1; b < ax.turns + 2; ++b)
    for (int j = 0; j < N; ++j) {
      const double rb = (ax.points.row(Eigen::Index(b) * N + j).head<2>().transpose() - c).norm();
      const double ra = (ax.points.row(Eigen::Index(b - 1) * N + j).head<2>().transpose() - c).norm();
      if (rb > ra + 1e-9 && outside++ < 5) ADD_FAILURE() << what << ": layer " << b << " ray " << j << " outside the layer beneath";
    }
  EXPECT_EQ(outside, 0) << what;
  // Step and time.
  double t = 0, worst_step = 0;
  std::size_t worst_at = 0;
  for (std::size_t i = 1; i < tp.points.size(); ++i) {
    const double l = (tp.points[i].p_T - tp.points[i - 1].p_T).norm();
    if (l > worst_step) worst_step = l, worst_at = i;
    t += l / opt.feeds.feed(tp.points[i].segment);
    EXPECT_EQ(tp.points[i].feed_mm_s, opt.feeds.feed(tp.points[i].segment));
  }
  EXPECT_LE(worst_step, opt.max_step_mm + 1e-9)
      << what << ": the step into point " << worst_at << " (" << to_string(tp.points[worst_at].segment) << ", layer "
      << tp.points[worst_at].layer << ") from " << tp.points[worst_at ? worst_at - 1 : 0].p_T.transpose() << " to "
      << tp.points[worst_at].p_T.transpose();
  EXPECT_NEAR(tp.total_time_s(), t, 1e-9 * t) << what;
  EXPECT_NEAR(res.summary.time_s, t, 1e-9 * t) << what;
  // Footprint below the top of the unprepared tooth.
  int leaks = 0;
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    const auto& q = tp.points[i];
    if (q.p_T.z() >= stock_top_T) continue;
    const Eigen::Vector2d xy = q.p_T.head<2>();
    const bool in = inside_xy_polygon(fl_T, xy);
    const double d = dist_xy_polygon(fl_T, xy);
    if ((!in || d < r - co.first_layer_tol_mm) && leaks++ < 5)
      ADD_FAILURE() << what << ": point " << i << " (" << to_string(q.segment) << ") at " << q.p_T.transpose()
                    << " puts the cutter outside the finishing line (inside " << in << ", distance " << d << ")";
  }
  EXPECT_EQ(leaks, 0) << what;
  // Entry and exit at the safe point, straight above the tooth.
  EXPECT_EQ(tp.points.front().p_T, tp.safe_point_T);
  EXPECT_EQ(tp.points.back().p_T, tp.safe_point_T);
  EXPECT_EQ(tp.points.front().segment, Segment::entry);
  EXPECT_EQ(tp.points.back().segment, Segment::exit);
  EXPECT_GT(tp.safe_point_T.z(), stock_top_T);
}

}  // namespace toothprep::test
