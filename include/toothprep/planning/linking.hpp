#pragma once
/// \file
/// Assembling a toolpath: appending stage points with a bounded step (straight moves longer than the
/// step get evenly spaced interpolated points), links between stages, and the entry from and exit to
/// the safe point above the tooth along +z. Tooth frame throughout.
///
/// With a `PathGuard` every point the builder adds is checked:
/// - a *non-cutting* move (entry, link, exit) is proven clear point by point at the step (the bur,
///   flute and shank, does not enter the design and keeps the clearance from the obstacles) or, for
///   a link, lifted: up along +z to a height clear of the stock and of the obstacles under the
///   crossing, across, and down. A move that is neither is a failure (`ok()` false, `failure()` says
///   where): the builder still completes the path, for study, but the plan must not run;
/// - an interpolated point of a *cutting* move that would cut into the design (the chord of a convex
///   wall between two contacts) is moved out along its ray until the bur only touches the design (or,
///   where that is more than the step away, lifted onto the material it passes over);
///   then it is handed to the guard, which may move it (inward along its ray, or re-dropped) so the
///   bur keeps the clearance from the obstacles (recorded with its depth in the design); the step is
///   then refined until consecutive points are again at most the step apart.
/// Without a guard the builder only bounds the step and links straight.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/planning/detail/polar.hpp"
#include "toothprep/planning/occlusal.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

/// The checks a `PathBuilder` applies (all tooth frame, tip positions of the bur).
template <class S>
struct PathGuard {
  /// True when the bur at p neither enters the design (beyond the touching tolerance) nor comes
  /// within the clearance of an obstacle: a point a non-cutting move may pass.
  std::function<bool(const Vec3<S>&)> move_clear;
  /// Where an interpolated cutting point p goes so the bur keeps the clearance from the obstacles (p
  /// itself when it does), with its depth in the design and the cause; `dropped`: p was dropped onto
  /// the design (move it, then drop it again). nullopt: no such point.
  std::function<std::optional<PlannedPoint<S>>(const Vec3<S>&, bool dropped)> cut;
  /// Where an interpolated point p of a straight cutting move (not dropped) goes when the bur there
  /// cuts into the design (a chord across a convex wall, or past a ridge): out along its ray to
  /// where the bur just touches the design; nullopt when p does not cut the design (it stays).
  std::function<std::optional<Vec3<S>>(const Vec3<S>&)> touch;
  /// The tip height at which the bur lowered at an XY rests on the design (a drop); nullopt where it
  /// meets nothing. Used for a chord point that moving out along its ray clears only far away (more than
  /// the step): the material under the chord is a bump the bur passes over, so the point is lifted.
  std::function<std::optional<S>(const Vec2<S>&)> lift;
  S max_lift = S(0.5);   ///< the highest such lift, mm (the planner sets the bur radius)
  /// How deep the design reaches into the bur at p (0 when it does not): measured at the points
  /// interpolated on a cutting move from or to a protection point, which cut the design too.
  std::function<S(const Vec3<S>&)> depth;
  /// A retract from p up to height z (z ≥ p's): the points after p, at most the step apart, every
  /// one clear (`move_clear`), going straight up where that is clear and stepping toward the tooth
  /// axis where an obstacle leans over the way up; nullopt when there is no such retract. Unset:
  /// straight up.
  std::function<std::optional<std::vector<Vec3<S>>>(const Vec3<S>&, S)> climb;
};

/// Builds `Toolpath::points` with per-point penetration bookkeeping (protection points are made
/// from it by `finish`).
template <class S>
class PathBuilder {
 public:
  /// `max_step_mm`: no two consecutive points further apart than this (> 0).
  explicit PathBuilder(S max_step_mm, const PathGuard<S>* guard = nullptr) : step_(max_step_mm), guard_(guard) {
    if (!(max_step_mm > 0)) throw InputError("PathBuilder: the step must be positive");
  }

  bool empty() const { return pts_.empty(); }
  const Vec3<S>& last() const { return pts_.back().p_T; }
  std::size_t size() const { return pts_.size(); }
  /// False once a move could not be made safe (see the file comment); `failure()` says which.
  bool ok() const { return failure_.empty(); }
  const std::string& failure() const { return failure_; }
  int lifted_links() const { return lifted_; }
  int straight_links() const { return straight_; }
  int guarded_points() const { return guarded_; }   ///< interpolated cutting points the guard moved
  int touched_points() const { return touched_; }   ///< interpolated cutting points moved out of the design onto it

  /// Appends q reached by a straight move in `seg` (a cutting stage); interpolated points (not
  /// contacts, same segment and layer as q) are inserted so every move is ≤ the step. With `drop`
  /// (the tip height at which the cutter lowered at an XY touches the design, or nullopt), the
  /// inserted points are first dropped onto the design (contacts where the drop finds it); the
  /// remaining gaps are then filled linearly. With a guard every inserted point is handed to it.
  void add(const Vec3<S>& q, Segment seg, int layer = -1, bool contact = false, S penetration_mm = 0,
           const std::function<std::optional<S>(const Vec2<S>&)>* drop = nullptr,
           ProtectionCause cause = ProtectionCause::footprint) {
    if (pts_.empty()) {
      push(q, seg, layer, contact, penetration_mm, cause);
      return;
    }
    const Vec3<S> p = pts_.back().p_T;
    const S d = (q - p).norm();
    if (d <= S(0)) {
      // A repeated point adds nothing to the path; keep the stronger bookkeeping.
      auto& b = pts_.back();
      b.contact = b.contact || contact;
      if (penetration_mm > pen_.back()) {
        pen_.back() = penetration_mm;
        cause_.back() = cause;
      }
      return;
    }
    // A move from or to a protection point cuts the design along the way: its inserted points are
    // measured (and recorded with that cause).
    const bool from_prot = pen_.back() > 0, to_prot = penetration_mm > 0;
    const ProtectionCause move_cause = (from_prot && cause_.back() == ProtectionCause::neighbour) || (to_prot && cause == ProtectionCause::neighbour)
                                           ? ProtectionCause::neighbour
                                           : ProtectionCause::footprint;
    if (d > step_) {
      const auto made = interpolate(p, q, layer, drop, from_prot || to_prot, move_cause, seg);
      if (made)
        for (const auto& r : *made) push(r.p, seg, layer, r.contact, r.penetration_mm, r.cause);
    }
    push(q, seg, layer, contact, penetration_mm, cause);
  }
  void add(const PlannedPoint<S>& q, Segment seg, const std::function<std::optional<S>(const Vec2<S>&)>* drop = nullptr) {
    add(q.p, seg, q.layer, q.contact, q.penetration_mm, drop, q.cause);
  }

  /// A non-cutting straight move to q in `seg` (entry, exit): every point (q included) is checked
  /// by the guard; a failure is recorded, the move made anyway.
  void move(const Vec3<S>& q, Segment seg) {
    if (pts_.empty()) {
      if (guard_ && guard_->move_clear && !guard_->move_clear(q)) fail("the " + std::string(to_string(seg)) + " point (" + fmt(q) + ") is not clear");
      push(q, seg, -1, false, S(0), ProtectionCause::footprint);
      return;
    }
    const Vec3<S> p = last();
    if (!clear_line(p, q, true)) fail("the " + std::string(to_string(seg)) + " move from (" + fmt(p) + ") to (" + fmt(q) + ") is not clear");
    plain(q, seg);
  }

  /// Moves the cutter from the last point toward q (the first point of the next stage, which the
  /// caller then adds with its own segment): straight when every point of the straight move before q
  /// is clear (with a guard; without one, when the move stays inside the closed polygon `footprint`
  /// or on its boundary, XY, or runs entirely at or above `z_clear`); otherwise lifted: a retract up
  /// along +z to `z_clear` (or the lowest height above it, in 0.25 mm steps up to 25 mm more, where
  /// the crossing is clear: over a neighbour, under an overhang; each retract stepping toward the
  /// tooth axis where an obstacle leans over the way up, see `PathGuard::climb`), across, and the same
  /// way down to q. With a guard every point of the lifted move is checked too; when there is no
  /// clear one the failure is recorded (the move is made straight up, across and down anyway).
  void link(const Vec3<S>& q, Segment seg, const MatX3<S>& footprint, S z_clear) {
    if (pts_.empty()) {
      push(q, seg, -1, false, S(0), ProtectionCause::footprint);
      return;
    }
    const Vec3<S> p = last();
    bool straight = guard_ && guard_->move_clear ? clear_line(p, q, false) : unguarded_straight(p, q, footprint, z_clear);
    if (straight) {
      ++straight_;
      plain_until(q, seg);
      return;
    }
    ++lifted_;
    // Up from p and down to q (each a retract, stepping toward the axis where an obstacle leans
    // over), across at the lowest height from z_clear up, in steps of `lift_step_mm`, where the
    // crossing is clear too (over a neighbour, or under an overhang such as the cheek).
    S z_up = std::max({z_clear, p.z(), q.z()});
    const S z_cap = z_up + max_lift_mm;
    std::vector<Vec3<S>> up, down;
    bool ok = false;
    std::string why;
    for (; z_up <= z_cap + S(1e-9); z_up += lift_step_mm) {
      if (!retract_path(p, z_up, up)) {
        why = "no way from (" + fmt(p) + ") up to z = " + fmt1(z_up) + " stays clear of the design and the obstacles";
        break;
      }
      if (!retract_path(q, z_up, down)) {
        why = "no way from (" + fmt(q) + ") up to z = " + fmt1(z_up) + " stays clear of the design and the obstacles";
        break;
      }
      const Vec3<S> a = up.empty() ? p : up.back(), b = down.empty() ? q : down.back();
      if (!guard_ || !guard_->move_clear || clear_line(a, b, true)) {
        ok = true;
        break;
      }
      why = "no crossing between z = " + fmt1(std::max({z_clear, p.z(), q.z()})) + " and " + fmt1(z_cap) + " is clear of the obstacles";
    }
    if (!ok) {
      fail("no clear link from (" + fmt(p) + ") to (" + fmt(q) + "): " + why);
      z_up = std::max({z_clear, p.z(), q.z()});
      plain(Vec3<S>(p.x(), p.y(), z_up), seg);
      plain(Vec3<S>(q.x(), q.y(), z_up), seg);
      plain_until(q, seg);
      return;
    }
    for (const auto& x : up) push(x, seg, -1, false, S(0), ProtectionCause::footprint);
    plain(down.empty() ? q : down.back(), seg);
    for (std::size_t i = down.size(); i-- > 1;) push(down[i - 1], seg, -1, false, S(0), ProtectionCause::footprint);
    plain_until(q, seg);
  }

  /// A non-cutting retract from the last point straight up (or stepping toward the axis where an
  /// obstacle leans over) to height z; a failure is recorded when there is no clear one (the bur is
  /// then moved straight up anyway).
  void retract(S z, Segment seg) {
    std::vector<Vec3<S>> up;
    const Vec3<S> p = last();
    if (!retract_path(p, z, up)) {
      fail("no clear retract from (" + fmt(p) + ") up to z = " + fmt1(z));
      plain(Vec3<S>(p.x(), p.y(), std::max(z, p.z())), seg);
      return;
    }
    for (const auto& x : up) push(x, seg, -1, false, S(0), ProtectionCause::footprint);
  }

  /// Moves the toolpath's points and protection points into `tp`.
  void finish(Toolpath<S>& tp) {
    tp.points = std::move(pts_);
    tp.protection_points.clear();
    for (std::size_t i = 0; i < pen_.size(); ++i)
      if (pen_[i] > 0) tp.protection_points.push_back({i, pen_[i], cause_[i]});
    pts_.clear();
    pen_.clear();
    cause_.clear();
  }

 private:
  using Drop = std::function<std::optional<S>(const Vec2<S>&)>;

  /// One interpolated point of a cutting move at x: dropped onto the design (with `drop`), else moved
  /// out to touch the design where the bur there cuts into it, then handed to the guard for the
  /// obstacles, and measured when the move starts or ends at a protection point. nullopt (and a
  /// failure recorded) when no position near x keeps the bur clear of the obstacles.
  std::optional<PlannedPoint<S>> interpolated_point(Vec3<S> x, int layer, const Drop* drop, bool touch, bool measure,
                                                    ProtectionCause move_cause, Segment seg, int& moved, int& touched) {
    bool on_design = false;
    if (drop) {
      const auto z = (*drop)(Vec2<S>(x.x(), x.y()));
      if (z) x.z() = *z;
      on_design = bool(z);
    } else if (touch && guard_ && guard_->touch) {
      if (const auto t = guard_->touch(x)) {
        // Out along the ray to the touching position; where that is more than the step and lifting is
        // the smaller move (a low bump of the shoulder, not the wall above it), lifted onto the bump
        // instead, no higher than `max_lift`. A lifted point rests on the material from above: an
        // interpolated point, judged with the chordal tolerance, not a contact of the wall.
        const S out = (*t - x).norm();
        std::optional<S> z;
        if (out > step_ && guard_->lift) z = guard_->lift(Vec2<S>(x.x(), x.y()));
        if (z && *z >= x.z() && *z - x.z() <= std::min(out, guard_->max_lift)) {
          x.z() = *z;
        } else {
          x = *t;
          on_design = true;
        }
        ++touched;
      }
    }
    PlannedPoint<S> r{x, layer, on_design, S(0)};
    if (guard_ && guard_->cut) {
      const auto g = guard_->cut(x, bool(drop));
      if (!g) {
        fail("no position near (" + fmt(x) + ") on the " + std::string(to_string(seg)) + " move keeps the bur clear of the obstacles");
        return std::nullopt;
      }
      if (g->p != x) {
        r = *g;
        r.layer = layer;
        ++moved;
      }
    }
    if (measure && r.penetration_mm <= 0 && guard_ && guard_->depth) {
      const S pen = guard_->depth(r.p);
      if (pen > 0) {
        r.penetration_mm = pen;
        r.cause = move_cause;
      }
    }
    return r;
  }

  /// The points strictly between p and q of a straight cutting move: evenly spaced at most the step
  /// apart, each made by `interpolated_point`; where those moves (touching, the guard) leave a gap
  /// above the step, the gap alone is subdivided again, its new points made the same way, for a few
  /// rounds. The local refinement keeps every touched point (a chord never cuts the design) and costs
  /// only the points of the gaps, not of the whole move. A gap still open after them (the touching
  /// position jumps: under an overhang, or from a bump onto the wall) is filled with points on the
  /// straight line, not touched: where those cut the design the gate's cutting-depth check sees them,
  /// unless the move starts or ends at a protection point (its points are measured and recorded, as
  /// every point of such a move is).
  std::optional<std::vector<PlannedPoint<S>>> interpolate(const Vec3<S>& p, const Vec3<S>& q, int layer, const Drop* drop, bool measure,
                                                          ProtectionCause move_cause, Segment seg) {
    const S tol = step_ * (S(1) + S(1e-9));
    int moved = 0, touched = 0;
    const auto make = [&](const Vec3<S>& a, const Vec3<S>& b, bool touch, std::vector<PlannedPoint<S>>& out) {
      const int n = int(std::ceil(double((b - a).norm() / step_) - 1e-12));
      for (int k = 1; k < n; ++k) {
        const auto r = interpolated_point(a + (S(k) / S(n)) * (b - a), layer, drop, touch, measure, move_cause, seg, moved, touched);
        if (!r) return false;
        out.push_back(*r);
      }
      return true;
    };
    std::vector<PlannedPoint<S>> pts;
    if (!make(p, q, true, pts)) return std::nullopt;
    constexpr int touching_rounds = 6;
    for (int round = 0; round <= touching_rounds; ++round) {
      std::vector<PlannedPoint<S>> out;
      out.reserve(pts.size());
      bool refined = false;
      Vec3<S> prev = p;
      for (std::size_t i = 0; i <= pts.size(); ++i) {
        const Vec3<S>& next = i < pts.size() ? pts[i].p : q;
        if ((next - prev).norm() > tol) {
          if (!make(prev, next, round < touching_rounds, out)) return std::nullopt;
          refined = true;
        }
        if (i < pts.size()) out.push_back(pts[i]);
        prev = next;
      }
      pts = std::move(out);
      if (!refined) break;
    }
    guarded_ += moved;
    touched_ += touched;
    return pts;
  }

  static std::string fmt1(S v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", double(v));
    return buf;
  }
  static std::string fmt(const Vec3<S>& p) { return fmt1(p.x()) + ", " + fmt1(p.y()) + ", " + fmt1(p.z()); }
  void fail(std::string why) {
    if (failure_.empty()) failure_ = std::move(why);
  }
  /// The points after p of a clear retract up to height z (empty when p is already there): the
  /// guard's climb, or straight up checked point by point. False when there is none.
  bool retract_path(const Vec3<S>& p, S z, std::vector<Vec3<S>>& out) const {
    out.clear();
    if (!(z > p.z())) return true;
    if (guard_ && guard_->climb) {
      auto c = guard_->climb(p, z);
      if (!c) return false;
      out = std::move(*c);
      return true;
    }
    const Vec3<S> top(p.x(), p.y(), z);
    const int n = std::max(1, int(std::ceil(double((z - p.z()) / step_) - 1e-12)));
    for (int k = 1; k <= n; ++k) {
      const Vec3<S> x = p + (S(k) / S(n)) * (top - p);
      if (guard_ && guard_->move_clear && !guard_->move_clear(x)) return false;
      out.push_back(x);
    }
    return true;
  }
  /// Every point of the straight move p → q at the step (p excluded; q included when `with_end`) is clear.
  bool clear_line(const Vec3<S>& p, const Vec3<S>& q, bool with_end) const {
    const S d = (q - p).norm();
    const int n = std::max(1, int(std::ceil(double(d / step_) - 1e-12)));
    for (int k = 1; k <= n; ++k) {
      if (k == n && !with_end) break;
      if (!guard_->move_clear(p + (S(k) / S(n)) * (q - p))) return false;
    }
    return true;
  }
  bool unguarded_straight(const Vec3<S>& p, const Vec3<S>& q, const MatX3<S>& footprint, S z_clear) const {
    if (std::min(p.z(), q.z()) >= z_clear) return true;
    const S d = (q - p).norm();
    const int n = std::max(1, int(std::ceil(double(d / step_))));
    for (int k = 0; k <= n; ++k) {
      const Vec3<S> x = p + (S(k) / S(n)) * (q - p);
      const Eigen::Vector2d xy(double(x.x()), double(x.y()));
      if (!(planning::detail::inside_xy(footprint, xy) || planning::detail::distance_xy(footprint, xy) <= 1e-9)) return false;
    }
    return true;
  }
  /// A straight non-cutting move to q with points at the step (no guard call: checked by the caller).
  void plain(const Vec3<S>& q, Segment seg) {
    const Vec3<S> p = last();
    const S d = (q - p).norm();
    if (d <= S(0)) return;
    const int n = int(std::ceil(double(d / step_) - 1e-12));
    for (int k = 1; k < n; ++k) push(p + (S(k) / S(n)) * (q - p), seg, -1, false, S(0), ProtectionCause::footprint);
    push(q, seg, -1, false, S(0), ProtectionCause::footprint);
  }
  /// As `plain`, but stops one step short of q (q is the next stage's first point).
  void plain_until(const Vec3<S>& q, Segment seg) {
    const Vec3<S> p = last();
    const S d = (q - p).norm();
    if (d <= S(0)) return;
    const int n = int(std::ceil(double(d / step_) - 1e-12));
    for (int k = 1; k < n; ++k) push(p + (S(k) / S(n)) * (q - p), seg, -1, false, S(0), ProtectionCause::footprint);
  }
  void push(const Vec3<S>& q, Segment seg, int layer, bool contact, S pen, ProtectionCause cause) {
    ToolpathPoint<S> t;
    t.p_T = q;
    t.segment = seg;
    t.layer = layer;
    t.contact = contact;
    pts_.push_back(t);
    pen_.push_back(pen);
    cause_.push_back(cause);
  }
  S step_;
  S lift_step_mm = S(0.25), max_lift_mm = S(25);   // lifted crossings: search step and range above z_clear
  const PathGuard<S>* guard_ = nullptr;
  std::vector<ToolpathPoint<S>> pts_;
  std::vector<S> pen_;
  std::vector<ProtectionCause> cause_;
  std::string failure_;
  int lifted_ = 0, straight_ = 0, guarded_ = 0, touched_ = 0;
};

}  // namespace toothprep
