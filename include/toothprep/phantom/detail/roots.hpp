#pragma once
/// \file
/// Roots for the phantom generator: below the finishing-line ring of the unprepared tooth, either one
/// conical root or a root trunk that splits at a furcation into two or three roots, each tapering to a
/// rounded apex. See docs/phantom.md ("Roots") for the geometry and its guarantees.
///
/// Construction in brief (tooth construction frame, before the origin shift; z up):
/// - multi-rooted: trunk rings from the finishing line down to the furcation level z_f, insetting the
///   margin curve and flattening its scallop so the last ring (the furcation ring) is planar; a star of
///   straight chains from a centre C to K ring vertices (the split columns) divides the furcation ring
///   into K convex sectors (a dome lifts the chains' interior points towards C); each sector, closed
///   along its two chains, is the top loop of one root. Every chain edge is shared by the two roots on
///   either side, so the surface stays one closed 2-manifold;
/// - single-rooted: the top loop is the finishing-line ring itself;
/// - each root: rings below its loop, in polar form about a centre moving from the loop's centroid to
///   the apex (c(τ) = centroid + τ·apex_shift): ρ_i(τ) = σ(τ)·((1 − w)·r_loop,i + w·r_ellipse,i), w rising to 0.6 (0.5 for one root), so
///   every ring is star-shaped about its centre and, because each root stays inside the wedge of its
///   sector (the sector is convex and the apex shift points into its wedge), roots never meet below
///   the furcation; σ(τ) = (1 − 0.45τ)·√(1 − τ³) tapers to a rounded apex closed by a pole.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/phantom/detail/grid.hpp"
#include "toothprep/phantom/detail/random.hpp"

namespace toothprep::phantom::detail {

/// The roots of one tooth after the seeded draws. Sectors run counter-clockwise seen from +z from
/// `split_phi[k]` to `split_phi[k + 1]` (margin-normal directions φ, φ = 0 distal, π/2 buccal).
struct RootParams {
  int count = 0;                          ///< 0: none (the default root stump), 1, 2 or 3
  double trunk_mm = 0;                    ///< count ≥ 2: from the cervical line down to the furcation
  double trunk_inset_mm = 0;              ///< inward offset of the margin curve at the furcation (0.2 × trunk, ≤ 1.5)
  double dome_mm = 0.8;                   ///< count ≥ 2: lift of the furcation's centre above z_f
  std::vector<double> split_phi;          ///< count ≥ 2: one per chain, increasing from −π/2
  std::vector<double> length_mm;          ///< per root (sector order): cervical line to apex
  std::vector<Vec2<double>> apex_shift_mm;  ///< per root: apex offset from its top loop's centroid (XY)
  std::vector<std::string> names;         ///< per root, e.g. "mesial", "palatal"
};

/// Nominal length of the longest root by kind (mm, cervical line to apex).
inline double nominal_root_length(ToothKind k) {
  switch (k) {
    case ToothKind::molar: return 13.0;
    case ToothKind::premolar: return 14.0;
    case ToothKind::canine: return 15.0;
    case ToothKind::incisor: return 12.5;
  }
  return 13.0;
}

/// Draws the root parameters from their own stream (so the crown's draws, and every default phantom,
/// are unchanged). `length_mm` / `trunk_mm` = 0: by kind, seeded; else used exactly (the longest root
/// has exactly `length_mm`).
inline RootParams draw_root_params(ToothKind kind, int count, double length_mm, double trunk_mm, std::uint64_t seed) {
  constexpr double pi = 3.14159265358979323846;
  RootParams R;
  R.count = count;
  if (count <= 0) return R;
  Rng rng(mix_seed(seed ^ 0x526f6f7473ull ^ (0x9dull * (static_cast<std::uint64_t>(kind) + 1))));
  const double longest = length_mm > 0 ? length_mm : rng.around(nominal_root_length(kind), 0.05);
  const double jitter = rng.uniform(0.0, 1.0);  // one draw, used for the shorter roots' ratios
  auto shorter = [&](double ratio) { return longest * (ratio - 0.02 * jitter); };
  const double dist_tilt = rng.uniform(0.2, 0.5);
  if (count == 1) {
    R.length_mm = {longest};
    R.apex_shift_mm = {Vec2<double>(dist_tilt, -0.3)};
    R.names = {"single"};
    return R;
  }
  const double trunk_nominal = kind == ToothKind::molar ? (count == 3 ? 4.0 : 3.5) : 7.0;
  R.trunk_mm = trunk_mm > 0 ? trunk_mm : rng.around(trunk_nominal, 0.1);
  R.trunk_inset_mm = std::min(0.2 * R.trunk_mm, 1.5);
  if (kind == ToothKind::molar && count == 2) {
    // Lower molar: furcation buccal–lingual; the distal root (+x) shorter, both tilted distally.
    R.split_phi = {-pi / 2, pi / 2};
    R.length_mm = {shorter(0.93), longest};
    R.apex_shift_mm = {Vec2<double>(1.4 + dist_tilt, 0), Vec2<double>(-1.3 + dist_tilt, 0)};
    R.names = {"distal", "mesial"};
  } else if (kind == ToothKind::molar) {
    // Upper molar: distobuccal, mesiobuccal and palatal roots; the palatal one longest, most divergent.
    R.split_phi = {-pi / 6, pi / 2, 7 * pi / 6};
    R.length_mm = {shorter(0.88), shorter(0.94), longest};
    R.apex_shift_mm = {Vec2<double>(1.3 * std::cos(pi / 6), 1.3 * std::sin(pi / 6)),
                       Vec2<double>(1.3 * std::cos(5 * pi / 6), 1.3 * std::sin(5 * pi / 6)), Vec2<double>(0, -2.2)};
    R.names = {"distobuccal", "mesiobuccal", "palatal"};
  } else {
    // Two-rooted (upper first) premolar: buccal and lingual roots, furcation mesiodistal.
    R.split_phi = {0, pi};
    R.length_mm = {longest, shorter(0.94)};
    R.apex_shift_mm = {Vec2<double>(dist_tilt, 0.9), Vec2<double>(dist_tilt, -0.9)};
    R.names = {"buccal", "lingual"};
  }
  return R;
}

/// σ(τ): the roots' taper from the top loop (τ = 0) to the apex (τ = 1).
inline double root_taper(double tau) { return (1 - 0.45 * tau) * std::sqrt(std::max(0.0, 1 - tau * tau * tau)); }

/// What `build_roots` made, in the construction frame.
struct RootsBuilt {
  std::vector<Vec3<double>> apex;   ///< per root (sector order)
};

/// Builds the roots below the margin ring `margin_ids` (vertex ids in `g`, one per column, the
/// finishing-line ring of the unprepared tooth, counter-clockwise seen from +z, already shifted by
/// `origin`). `margin_point(j, d)` is column j's margin point inset by d (construction frame, XY);
/// `z_fl[j]` its height; `z_fl_min` the lowest. Throws InputError for roots shorter than the trunk + 3 mm.
template <class MarginPoint>
RootsBuilt build_roots(GridBuilder& g, const std::vector<int>& margin_ids, const std::vector<double>& phi,
                       MarginPoint&& margin_point, const std::vector<double>& z_fl, double z_fl_min,
                       const Vec3<double>& origin, double h, const RootParams& R) {
  const int N = static_cast<int>(margin_ids.size());
  RootsBuilt out;
  for (double L : R.length_mm)
    if (!(L >= R.trunk_mm + 3.0))
      throw InputError("make_phantom: a root of " + std::to_string(L) + " mm is not at least 3 mm longer than the root trunk (" +
                       std::to_string(R.trunk_mm) + " mm)");
  auto pos = [&](int id) { return g.vertices()[static_cast<std::size_t>(id)] + origin; };  // construction frame
  auto wrap = [](double a) { return std::atan2(std::sin(a), std::cos(a)); };

  // One top loop per root: ids and construction-frame positions.
  struct Loop {
    std::vector<int> ids;
    std::vector<Vec3<double>> p;
  };
  std::vector<Loop> loops;
  if (R.count == 1) {
    Loop l;
    l.ids = margin_ids;
    for (int id : margin_ids) l.p.push_back(pos(id));
    loops.push_back(std::move(l));
  } else {
    // Trunk: from the margin ring down to the planar furcation ring at z_f.
    const double z_f = z_fl_min - R.trunk_mm;
    double z_fl_max = z_fl_min;
    for (double z : z_fl) z_fl_max = std::max(z_fl_max, z);
    const int n_t = std::max(2, static_cast<int>(std::ceil((z_fl_max - z_f) / h)));
    auto trunk_ring = [&](double t) {
      std::vector<Vec3<double>> r(static_cast<std::size_t>(N));
      for (int j = 0; j < N; ++j) {
        const Vec2<double> q = margin_point(j, R.trunk_inset_mm * std::pow(t, 0.7));
        const double z = z_fl[static_cast<std::size_t>(j)] + t * (z_f - z_fl[static_cast<std::size_t>(j)]);
        r[static_cast<std::size_t>(j)] = Vec3<double>(q.x(), q.y(), z) - origin;
      }
      return r;
    };
    std::vector<int> furcation = g.add_ring(trunk_ring(1.0));
    std::vector<int> prev = furcation;
    for (int i = n_t - 1; i >= 1; --i) {
      const std::vector<int> cur = g.add_ring(trunk_ring(static_cast<double>(i) / n_t));
      g.strip(prev, cur, 0);
      prev = cur;
    }
    g.strip(prev, margin_ids, 0);

    // The star of chains.
    const int K = R.count;
    std::vector<int> split(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) {
      int best = 0;
      for (int j = 1; j < N; ++j)
        if (std::abs(wrap(phi[static_cast<std::size_t>(j)] - R.split_phi[static_cast<std::size_t>(k)])) <
            std::abs(wrap(phi[static_cast<std::size_t>(best)] - R.split_phi[static_cast<std::size_t>(k)])))
          best = j;
      split[static_cast<std::size_t>(k)] = best;
    }
    for (int k = 1; k < K; ++k)
      if (!(split[static_cast<std::size_t>(k)] > split[static_cast<std::size_t>(k - 1)] + 2))
        throw InputError("make_phantom: the resolution is too coarse for this many roots");
    std::vector<Vec3<double>> fp;
    for (int id : furcation) fp.push_back(pos(id));
    Vec2<double> C = Vec2<double>::Zero();
    if (K == 2) {
      C = (fp[static_cast<std::size_t>(split[0])].template head<2>() + fp[static_cast<std::size_t>(split[1])].template head<2>()) / 2;
    } else {
      double A2 = 0, cx = 0, cy = 0;
      for (int j = 0; j < N; ++j) {
        const auto& a = fp[static_cast<std::size_t>(j)];
        const auto& b = fp[static_cast<std::size_t>((j + 1) % N)];
        const double cr = a.x() * b.y() - b.x() * a.y();
        A2 += cr, cx += (a.x() + b.x()) * cr, cy += (a.y() + b.y()) * cr;
      }
      C = Vec2<double>(cx / (3 * A2), cy / (3 * A2));
    }
    const int centre = g.add_ring({Vec3<double>(C.x(), C.y(), z_f + R.dome_mm) - origin})[0];
    // chain[k]: interior vertex ids from C outward to the split vertex (exclusive of both ends).
    std::vector<std::vector<int>> chain(static_cast<std::size_t>(K));
    for (int k = 0; k < K; ++k) {
      const Vec3<double> e = fp[static_cast<std::size_t>(split[static_cast<std::size_t>(k)])];
      const double len = (e.template head<2>() - C).norm();
      const int m = std::max(1, static_cast<int>(std::ceil(len / h))) - 1;
      std::vector<Vec3<double>> pts;
      for (int i = 1; i <= m; ++i) {
        const double u = static_cast<double>(i) / (m + 1);
        const Vec2<double> q = C + u * (e.template head<2>() - C);
        pts.push_back(Vec3<double>(q.x(), q.y(), z_f + R.dome_mm * (1 - u * u)) - origin);
      }
      chain[static_cast<std::size_t>(k)] = g.add_ring(pts);
    }
    for (int k = 0; k < K; ++k) {
      const int a = split[static_cast<std::size_t>(k)], b = split[static_cast<std::size_t>((k + 1) % K)];
      Loop l;
      for (int j = a;; j = (j + 1) % N) {
        l.ids.push_back(furcation[static_cast<std::size_t>(j)]);
        if (j == b) break;
      }
      const auto& cb = chain[static_cast<std::size_t>((k + 1) % K)];
      for (auto it = cb.rbegin(); it != cb.rend(); ++it) l.ids.push_back(*it);
      l.ids.push_back(centre);
      for (int id : chain[static_cast<std::size_t>(k)]) l.ids.push_back(id);
      for (int id : l.ids) l.p.push_back(pos(id));
      loops.push_back(std::move(l));
    }
  }

  // Each root below its loop.
  for (std::size_t k = 0; k < loops.size(); ++k) {
    const Loop& lp = loops[k];
    const std::size_t M = lp.p.size();
    // Area centroid of the loop's XY polygon.
    double A2 = 0, cx = 0, cy = 0;
    for (std::size_t i = 0; i < M; ++i) {
      const auto& a = lp.p[i];
      const auto& b = lp.p[(i + 1) % M];
      const double cr = a.x() * b.y() - b.x() * a.y();
      A2 += cr, cx += (a.x() + b.x()) * cr, cy += (a.y() + b.y()) * cr;
    }
    const Vec2<double> cen(cx / (3 * A2), cy / (3 * A2));
    // Polar form of the loop about its centroid, and an ellipse (the loop's second moments) inside it.
    std::vector<Vec2<double>> dir(M);
    std::vector<double> r_loop(M), r_ell(M);
    Eigen::Matrix2d Sig = Eigen::Matrix2d::Zero();
    double wsum = 0;
    for (std::size_t i = 0; i < M; ++i) {
      const Vec2<double> d = lp.p[i].template head<2>() - cen;
      const double w = (lp.p[(i + 1) % M].template head<2>() - lp.p[(i + M - 1) % M].template head<2>()).norm();
      Sig += w * d * d.transpose();
      wsum += w;
      r_loop[i] = d.norm();
      dir[i] = d / r_loop[i];
    }
    Sig /= wsum;
    const Eigen::Matrix2d Si = Sig.inverse();
    double kappa = 1e300;
    for (std::size_t i = 0; i < M; ++i) kappa = std::min(kappa, r_loop[i] * std::sqrt(dir[i].dot(Si * dir[i])));
    for (std::size_t i = 0; i < M; ++i) r_ell[i] = 0.92 * kappa / std::sqrt(dir[i].dot(Si * dir[i]));

    const double z_apex = z_fl_min - R.length_mm[k];
    double z_top = 0, r_mean = 0;
    for (std::size_t i = 0; i < M; ++i) z_top += lp.p[i].z() / static_cast<double>(M), r_mean += r_loop[i] / static_cast<double>(M);
    const double depth = z_top - z_apex;
    const double blend_mm = R.count == 1 ? 3.0 : 1.5;
    const double w_max = R.count == 1 ? 0.5 : 0.6;
    const Vec2<double> shift = R.apex_shift_mm[k];
    auto ring_at = [&](double tau, const std::vector<std::size_t>& sub) {
      const double s = root_taper(tau);
      const double x = std::min(1.0, tau * depth / blend_mm);
      const double w = w_max * (1 - (1 - x) * (1 - x));
      const Vec2<double> c = cen + tau * shift;
      std::vector<Vec3<double>> r;
      for (std::size_t i : sub) {
        const Vec2<double> q = c + s * ((1 - w) * r_loop[i] + w * r_ell[i]) * dir[i];
        const double z = lp.p[i].z() + (z_apex - lp.p[i].z()) * tau;
        r.push_back(Vec3<double>(q.x(), q.y(), z) - origin);
      }
      return r;
    };
    // Rows at equal arc length of the mean profile (z, r_mean·σ).
    const int table = 2000;
    std::vector<double> cum(table + 1, 0.0);
    for (int i = 0; i < table; ++i) {
      const double t0 = static_cast<double>(i) / table, t1 = static_cast<double>(i + 1) / table;
      cum[static_cast<std::size_t>(i) + 1] =
          cum[static_cast<std::size_t>(i)] + std::hypot(depth * (t1 - t0), r_mean * (root_taper(t1) - root_taper(t0)));
    }
    const int rows = std::max(4, static_cast<int>(std::ceil(cum.back() / h)));
    std::vector<std::size_t> sub(M);
    for (std::size_t i = 0; i < M; ++i) sub[i] = i;
    std::vector<int> upper = lp.ids;
    std::size_t ti = 0;
    for (int r = 1; r < rows; ++r) {
      const double target = cum.back() * r / rows;
      while (ti + 1 < static_cast<std::size_t>(table) && cum[ti + 1] < target) ++ti;
      const double f = (target - cum[ti]) / (cum[ti + 1] - cum[ti]);
      const double tau = (static_cast<double>(ti) + f) / table;
      // Halve the ring while its edges stay shorter than h (keeping index 0, so ring starts align).
      for (;;) {
        if (sub.size() / 2 < 6) break;
        std::vector<std::size_t> half;
        for (std::size_t i = 0; i < sub.size(); i += 2) half.push_back(sub[i]);
        const auto pts = ring_at(tau, half);
        double perim = 0;
        for (std::size_t i = 0; i < pts.size(); ++i) perim += (pts[(i + 1) % pts.size()] - pts[i]).norm();
        if (perim / static_cast<double>(pts.size()) > h) break;
        sub = std::move(half);
      }
      const std::vector<int> cur = g.add_ring(ring_at(tau, sub));
      g.strip(cur, upper, 0);
      upper = cur;
    }
    const Vec2<double> c = cen + shift;
    const Vec3<double> apex(c.x(), c.y(), z_apex);
    const std::vector<int> pole = g.add_ring({apex - origin});
    g.strip(pole, upper, 0);
    out.apex.push_back(apex);
  }
  return out;
}

}  // namespace toothprep::phantom::detail
