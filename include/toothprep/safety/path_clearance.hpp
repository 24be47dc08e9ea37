#pragma once
/// \file
/// Clearance of every handpiece solid along a path of poses X_SH: per pose and part the minimum distance
/// and a collision flag, the clearance profile (minimum over parts per pose), runs of poses closer than
/// the required clearance, and a summary.
///
/// Speed (a whole path of 50k poses in well under 2 s on two cores, docs/performance.md) comes from
/// skipping queries whose answer is already known, never from approximating a collision flag:
/// - motion bounds: between poses A and B no point of a solid moves further than
///   δ = |Δt| + θ·r (θ the rotation angle, r the solid's reach from the tip), so d_B ≥ d_A − δ;
/// - broad phase: where that bound is below the world's cull margin, a sphere cover of the solid is
///   measured against the scan's AABB tree (a few µs): a certified lower bound; at or above the margin
///   no FCL query is needed;
/// - within the margin, the flags are exact at every pose: FCL's primitive collide (a few µs) for
///   `collision`, and the solid grown by the clearance for `below_clearance`;
/// - exact FCL distances (≈ 0.1–0.3 ms each) are sampled only when the solid has moved more than
///   `abs_resolution_mm + rel_resolution · d` since the last sample; in between the distance reported is
///   the certified lower bound max(d_sample − δ, sphere bound, clearance if not below it),
///   `exact = false`. Set both resolutions to 0 for an exact distance at every pose within the margin.
/// Distances at or beyond the margin are reported as lower bounds (≥ margin); below it the samples are
/// the FCL distances of the tessellated solids (low by at most the tessellation error). Work is split
/// into contiguous chunks over `threads` std::threads; each chunk starts with fresh queries, so the
/// flags do not depend on the thread count (only which poses got distance samples).
///
/// Tunnelling between samples: if between consecutive poses a solid may have moved further than the
/// sum of its two clearances (δ > d_A + d_B), it could have passed through a thin obstacle unseen; such
/// steps are counted (`num_gaps`) and listed, so the caller can resample the path there.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>
#include <thread>
#include <vector>

#include "toothprep/safety/collision_world.hpp"

namespace toothprep::safety {

struct PathCheckOptions {
  double clearance_mm = 0.0;         ///< required clearance; closer = a violation (touching = collision)
  double abs_resolution_mm = 0.5;    ///< exact distance samples when a solid moved this much since the last …
  double rel_resolution = 0.25;      ///< … plus this fraction of that sample's distance (0, 0: every pose)
  int threads = 2;                   ///< std::threads (≥ 1)
  std::vector<char> check_part;      ///< per part index: 1 = check; empty = all parts
};

/// Consecutive poses where one part is closer than the required clearance (or collides).
struct ClearanceViolation {
  std::size_t part = 0;
  std::size_t first = 0, last = 0;   ///< pose indices, inclusive
  double min_distance_mm = 0;
  std::size_t at = 0;                ///< pose of the minimum
  bool collision = false;            ///< some pose in the run collides
};

struct PartSummary {
  double min_distance_mm = std::numeric_limits<double>::infinity();
  std::size_t at = 0;                ///< pose of the minimum
  std::size_t num_collisions = 0;
  std::size_t first_collision = std::numeric_limits<std::size_t>::max();
};

struct PathClearance {
  std::size_t num_poses = 0, num_parts = 0;
  std::vector<PartClearance> entries;         ///< pose-major: entries[pose * num_parts + part]
  std::vector<double> profile_mm;             ///< per pose: the minimum distance over checked parts
  std::vector<int> profile_part;              ///< per pose: the part achieving it
  std::vector<PartSummary> parts;             ///< per part
  std::vector<ClearanceViolation> violations; ///< ordered by part, then pose
  std::vector<std::pair<std::size_t, std::size_t>> gaps;   ///< (pose, part) where tunnelling is possible
  std::size_t num_exact_queries = 0, num_broad_phase_queries = 0, num_skipped = 0;

  const PartClearance& at(std::size_t pose, std::size_t part) const { return entries[pose * num_parts + part]; }
  bool collision_free() const {
    for (const auto& p : parts)
      if (p.num_collisions) return false;
    return true;
  }
  std::size_t num_gaps() const { return gaps.size(); }
};

namespace detail {

struct ChunkCounters {
  std::size_t exact = 0, broad = 0, skipped = 0, collide = 0;
};

inline void check_chunk(const CollisionWorld& w, std::span<const Isometry3<double>> X_SH, std::size_t begin,
                        std::size_t end, const PathCheckOptions& opt, std::vector<PartClearance>& out,
                        ChunkCounters& cnt) {
  const std::size_t np = w.num_parts();
  const double margin = std::max(w.cull_margin_mm(), opt.clearance_mm);
  for (std::size_t p = 0; p < np; ++p) {
    if (!opt.check_part.empty() && !opt.check_part[p]) continue;
    const auto grown = opt.clearance_mm > 0 ? w.grown_shape(p, opt.clearance_mm) : nullptr;
    std::size_t ref = end;       // pose of the last bound (for the far skip)
    double ref_lb = 0;
    std::size_t ex = end;        // pose of the last exact distance
    double ex_d = 0;
    for (std::size_t i = begin; i < end; ++i) {
      PartClearance& c = out[i * np + p];
      c.exact = false;
      if (ref != end) {
        const double lb = ref_lb - w.motion_bound(p, X_SH[ref], X_SH[i]);
        if (lb >= margin) {   // still proven beyond the margin (and so beyond the clearance)
          c.distance_mm = lb;
          ++cnt.skipped;
          continue;
        }
      }
      ++cnt.broad;
      const double blb = w.lower_bound(p, X_SH[i], 4 * margin);
      if (blb >= margin) {
        c.distance_mm = blb;
        ref = i;
        ref_lb = blb;
        continue;
      }
      // Within the margin: exact flags by FCL's primitive tests, every pose.
      ++cnt.collide;
      if (w.part_collides(p, X_SH[i])) {
        c.distance_mm = 0;
        c.collision = true;
        c.below_clearance = true;
        c.exact = true;
        ref = i;
        ref_lb = 0;
        ex = i;
        ex_d = 0;
        continue;
      }
      if (grown) {
        ++cnt.collide;
        c.below_clearance = w.collides_shape(*grown, p, X_SH[i]);
      }
      // Distance: exact FCL sample when the part moved more than the spacing since the last sample (or
      // the last sample was a collision); in between the certified bound max(d_e − δ, sphere bound).
      const double delta = ex != end ? w.motion_bound(p, X_SH[ex], X_SH[i]) : 0.0;
      const double spacing = opt.abs_resolution_mm + opt.rel_resolution * ex_d;
      if (ex != end && ex_d > 0 && delta <= spacing) {
        c.distance_mm = std::max({ex_d - delta, blb, 0.0});
        if (!c.below_clearance && opt.clearance_mm > 0) c.distance_mm = std::max(c.distance_mm, opt.clearance_mm);
        ++cnt.skipped;
      } else {
        ++cnt.exact;
        const bool below = c.below_clearance;
        c = w.part_distance(p, X_SH[i]);
        c.below_clearance = below && c.distance_mm < opt.clearance_mm;
        c.exact = true;
        ex = i;
        ex_d = c.distance_mm;
      }
      ref = i;
      ref_lb = c.distance_mm;
    }
  }
}

}  // namespace detail

/// Checks every pose of a path. Poses X_SH: handpiece frame in the scan frame (yaw_frame.hpp).
inline PathClearance check_path(const CollisionWorld& world, std::span<const Isometry3<double>> X_SH,
                                const PathCheckOptions& opt = {}) {
  PathClearance r;
  r.num_poses = X_SH.size();
  r.num_parts = world.num_parts();
  r.entries.assign(r.num_poses * r.num_parts, PartClearance{});
  const std::size_t nt = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(opt.threads, 1)),
                                                                        std::max<std::size_t>(1, r.num_poses / 64)));
  std::vector<detail::ChunkCounters> cnt(nt);
  if (nt == 1) {
    detail::check_chunk(world, X_SH, 0, r.num_poses, opt, r.entries, cnt[0]);
  } else {
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < nt; ++t) {
      const std::size_t b = r.num_poses * t / nt, e = r.num_poses * (t + 1) / nt;
      pool.emplace_back([&, b, e, t] { detail::check_chunk(world, X_SH, b, e, opt, r.entries, cnt[t]); });
    }
    for (auto& th : pool) th.join();
  }
  for (const auto& c : cnt) {
    r.num_exact_queries += c.exact;
    r.num_broad_phase_queries += c.broad;
    r.num_skipped += c.skipped;
  }
  // Summaries, profile, violations, gaps.
  r.parts.assign(r.num_parts, PartSummary{});
  r.profile_mm.assign(r.num_poses, std::numeric_limits<double>::infinity());
  r.profile_part.assign(r.num_poses, -1);
  for (std::size_t p = 0; p < r.num_parts; ++p) {
    if (!opt.check_part.empty() && !opt.check_part[p]) continue;
    auto& s = r.parts[p];
    bool in_run = false;
    ClearanceViolation v;
    for (std::size_t i = 0; i < r.num_poses; ++i) {
      const auto& c = r.at(i, p);
      if (c.distance_mm < r.profile_mm[i]) {
        r.profile_mm[i] = c.distance_mm;
        r.profile_part[i] = static_cast<int>(p);
      }
      if (c.distance_mm < s.min_distance_mm) {
        s.min_distance_mm = c.distance_mm;
        s.at = i;
      }
      if (c.collision) {
        ++s.num_collisions;
        s.first_collision = std::min(s.first_collision, i);
      }
      const bool bad = c.collision || c.below_clearance;
      if (bad) {
        if (!in_run) {
          v = ClearanceViolation{p, i, i, c.distance_mm, i, c.collision};
          in_run = true;
        }
        v.last = i;
        v.collision = v.collision || c.collision;
        if (c.distance_mm < v.min_distance_mm) {
          v.min_distance_mm = c.distance_mm;
          v.at = i;
        }
      } else if (in_run) {
        r.violations.push_back(v);
        in_run = false;
      }
      if (i > 0) {
        const double delta = world.motion_bound(p, X_SH[i - 1], X_SH[i]);
        const double d0 = r.at(i - 1, p).distance_mm, d1 = c.distance_mm;
        if (!c.collision && !r.at(i - 1, p).collision && delta > d0 + d1) r.gaps.emplace_back(i, p);
      }
    }
    if (in_run) r.violations.push_back(v);
  }
  return r;
}

}  // namespace toothprep::safety
