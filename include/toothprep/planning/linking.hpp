#pragma once
/// \file
/// Assembling a toolpath without retracts inside the work: appending stage points with a bounded step
/// (straight moves longer than the step get evenly spaced interpolated points), links between
/// stages that stay inside the first layer's footprint or pass above the stock, and the entry from
/// and exit to the safe point above the tooth along +z. Tooth frame throughout.

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/planning/detail/polar.hpp"
#include "toothprep/planning/occlusal.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

/// Builds `Toolpath::points` with per-point penetration bookkeeping (protection points are made
/// from it by `finish`).
template <class S>
class PathBuilder {
 public:
  /// `max_step_mm`: no two consecutive points further apart than this (> 0).
  explicit PathBuilder(S max_step_mm) : step_(max_step_mm) {
    if (!(max_step_mm > 0)) throw InputError("PathBuilder: the step must be positive");
  }

  bool empty() const { return pts_.empty(); }
  const Vec3<S>& last() const { return pts_.back().p_T; }
  std::size_t size() const { return pts_.size(); }

  /// Appends q reached by a straight move in `seg`; interpolated points (not contacts, no
  /// penetration, same segment and layer as q) are inserted so every move is ≤ the step. With
  /// `drop` (the tip height at which the cutter lowered at an XY touches the design, or nullopt),
  /// the inserted points are first dropped onto the design (contacts where the drop finds it); the
  /// remaining gaps are then filled linearly.
  void add(const Vec3<S>& q, Segment seg, int layer = -1, bool contact = false, S penetration_mm = 0,
           const std::function<std::optional<S>(const Vec2<S>&)>* drop = nullptr) {
    if (drop && !pts_.empty()) {
      const Vec3<S> p = pts_.back().p_T;
      const S d = (q - p).norm();
      if (d > step_) {
        const int n = int(std::ceil(double(d / step_) - 1e-12));
        for (int k = 1; k < n; ++k) {
          const Vec3<S> x = p + (S(k) / S(n)) * (q - p);
          const auto z = (*drop)(Vec2<S>(x.x(), x.y()));
          add(z ? Vec3<S>(x.x(), x.y(), *z) : x, seg, layer, bool(z), S(0));
        }
      }
    }
    if (!pts_.empty()) {
      const Vec3<S> p = pts_.back().p_T;
      const S d = (q - p).norm();
      if (d <= S(0)) {
        // A repeated point adds nothing to the path; keep the stronger bookkeeping.
        auto& b = pts_.back();
        b.contact = b.contact || contact;
        pen_.back() = std::max(pen_.back(), penetration_mm);
        return;
      }
      if (d > step_) {
        const int n = int(std::ceil(double(d / step_) - 1e-12));
        for (int k = 1; k < n; ++k) push(p + (S(k) / S(n)) * (q - p), seg, layer, false, S(0));
      }
    }
    push(q, seg, layer, contact, penetration_mm);
  }
  void add(const PlannedPoint<S>& q, Segment seg, const std::function<std::optional<S>(const Vec2<S>&)>* drop = nullptr) {
    add(q.p, seg, q.layer, q.contact, q.penetration_mm, drop);
  }

  /// Moves the cutter to q in `seg`: straight when the move stays inside the closed polygon
  /// `footprint` or on its boundary (XY, checked at the step) or runs entirely at or above
  /// `z_clear`; otherwise up to
  /// `z_clear` along +z, across, and down along −z.
  void link(const Vec3<S>& q, Segment seg, const MatX3<S>& footprint, S z_clear) {
    if (pts_.empty()) {
      add(q, seg);
      return;
    }
    const Vec3<S> p = last();
    bool straight = std::min(p.z(), q.z()) >= z_clear;
    if (!straight) {
      straight = true;
      const S d = (q - p).norm();
      const int n = std::max(1, int(std::ceil(double(d / step_))));
      for (int k = 0; k <= n && straight; ++k) {
        const Vec3<S> x = p + (S(k) / S(n)) * (q - p);
        const Eigen::Vector2d xy(double(x.x()), double(x.y()));
        straight = planning::detail::inside_xy(footprint, xy) || planning::detail::distance_xy(footprint, xy) <= 1e-9;
      }
    }
    if (straight) {
      add(q, seg);
      return;
    }
    add(Vec3<S>(p.x(), p.y(), std::max(z_clear, p.z())), seg);
    add(Vec3<S>(q.x(), q.y(), std::max(z_clear, q.z())), seg);
    add(q, seg);
  }

  /// Moves the toolpath's points and protection points into `tp`.
  void finish(Toolpath<S>& tp) {
    tp.points = std::move(pts_);
    tp.protection_points.clear();
    for (std::size_t i = 0; i < pen_.size(); ++i)
      if (pen_[i] > 0) tp.protection_points.push_back({i, pen_[i]});
    pts_.clear();
    pen_.clear();
  }

 private:
  void push(const Vec3<S>& q, Segment seg, int layer, bool contact, S pen) {
    ToolpathPoint<S> t;
    t.p_T = q;
    t.segment = seg;
    t.layer = layer;
    t.contact = contact;
    pts_.push_back(t);
    pen_.push_back(pen);
  }
  S step_;
  std::vector<ToolpathPoint<S>> pts_;
  std::vector<S> pen_;
};

}  // namespace toothprep
