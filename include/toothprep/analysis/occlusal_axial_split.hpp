#pragma once
/// \file
/// Occluso-axial separation of a posterior (molar, premolar) preparation (paper §IV-A,
/// "Occlusal-axial separation"): a closed loop on the prepared surface along the line angle between
/// the axial walls and the occlusal surface, and a label per face (shoulder, axial, occlusal).
///
/// Method, in the tooth frame T (z = tool axis, origin on the finishing line's lowest z):
/// 1. Slicing. `planes` half-planes through the z axis at θⱼ = 2πj/planes. Each cuts the prepared
///    surface in a profile curve (r, z), chained through the mesh's edges and walked from the
///    finishing line inward. Faces are only tested against the planes their angular span covers.
/// 2. Slope. The profile is resampled by arc length and its outward normal angle from +z,
///    α(s) = atan2(dz/ds, −dr/ds), is measured over a window of ±`window_mm` (so vertex noise is
///    averaged out): α ≈ 0 on the shoulder and the occlusal table, ≈ 90° minus the taper on the
///    axial wall. α is the angle to z of the facet normals' component in the slicing plane.
/// 3. Candidates. Points above the shoulder (at least `min_height_mm` above the profile's
///    finishing-line point) where α falls through `slope_rad` (45°: facets facing about 45°
///    upward) while walking up and inward — a convex turn from wall to table. Each is ranked by
///    its transition strength q = (mean α over `transition_mm` below − mean α over
///    `transition_mm` above) / 90°, clamped to [0, 1]: a real line angle turns from steep to flat,
///    a cusp ripple does not. Planes with none get their best 45°-closest point (q = 0).
/// 4. Dynamic programming. One candidate per plane, minimising over the closed loop
///      Σⱼ [ |pⱼ − pⱼ₊₁| + λ_h |zⱼ − zⱼ₊₁| + λ_r |rⱼ − rⱼ₊₁| ] + μ Σⱼ (1 − qⱼ)
///    (a shortest smooth loop that prefers strong transitions), exactly, by trying every candidate
///    of the first plane as the loop's start. Planes without any profile are filled by linear
///    interpolation between their neighbours and flagged.
/// 5. Labels. A face is occlusal when its centroid (r, z) lies on the inner side of the 45° line
///    through the loop point at its angle, (z − z_L) − (r − r_L) > 0; otherwise it is a shoulder
///    face if its normal is within 45° of +z, else axial.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "toothprep/analysis/finishing_line.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep {

template <class S>
struct OcclusalAxialOptions {
  int planes = 360;                 ///< radial slicing planes (≥ 8)
  S slope_rad = S(std::numbers::pi / 4);  ///< the normal angle from +z that marks the line angle
  S window_mm = S(0.3);             ///< half-window for the profile slope (noise smoothing)
  S transition_mm = S(1.0);         ///< length below/above a candidate for its transition strength
  S min_height_mm = S(0.5);         ///< candidates this far above the finishing line at least
  S sample_mm = S(0.025);           ///< arc-length resampling step of the profiles
  int max_candidates = 8;           ///< per plane, strongest first
  S height_weight = S(1.0);         ///< λ_h, per mm of height jump between neighbouring planes
  S radius_weight = S(1.0);         ///< λ_r, per mm of radius jump
  S quality_weight_mm = S(0.5);     ///< μ, cost of a candidate with q = 0 relative to q = 1 (mm)
};

/// Per-face surface label.
enum class SurfaceLabel : std::uint8_t { shoulder, axial, occlusal };

template <class S>
struct OcclusalAxialSplit {
  bool found = false;              ///< false: no plane had a profile above the shoulder
  std::vector<S> angle_rad;        ///< θⱼ of each plane, j = 0..planes−1
  MatX3<S> loop_T;                 ///< #planes×3 loop, one point per plane, tooth frame, mm
  MatX3<S> loop_S;                 ///< the same points in the scan (mesh) frame
  std::vector<std::uint8_t> interpolated;  ///< 1 where the plane had no candidate and was filled in
  std::vector<S> quality;          ///< q of the chosen candidate per plane (0 for filled-in ones)
  S length_mm = S(0);              ///< length of the closed loop
  std::vector<SurfaceLabel> labels;  ///< per face of the mesh
  int shoulder_faces = 0, axial_faces = 0, occlusal_faces = 0;
  S shoulder_area_mm2 = S(0), axial_area_mm2 = S(0), occlusal_area_mm2 = S(0);
};

namespace analysis::detail {

struct ProfileSeg {
  std::int64_t key[2];  // edge keys of the two ends (negative: a clip on the z axis, unique)
  double r[2], z[2];
};

struct Candidate {
  double r, z, q;
};

/// Uniform arc-length resampling of an open (r, z) polyline.
inline void resample_open(const std::vector<double>& r, const std::vector<double>& z, double h,
                          std::vector<double>& ro, std::vector<double>& zo) {
  ro.clear(); zo.clear();
  if (r.empty()) return;
  std::vector<double> s(r.size(), 0.0);
  for (std::size_t i = 1; i < r.size(); ++i) s[i] = s[i - 1] + std::hypot(r[i] - r[i - 1], z[i] - z[i - 1]);
  const double L = s.back();
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(L / h)));
  std::size_t k = 0;
  for (std::size_t i = 0; i <= n; ++i) {
    const double si = L * static_cast<double>(i) / static_cast<double>(n);
    while (k + 2 < s.size() && s[k + 1] < si) ++k;
    const double len = k + 1 < s.size() ? s[k + 1] - s[k] : 0.0;
    const double t = len > 0 ? std::clamp((si - s[k]) / len, 0.0, 1.0) : 0.0;
    const std::size_t k1 = std::min(k + 1, s.size() - 1);
    ro.push_back(r[k] + t * (r[k1] - r[k]));
    zo.push_back(z[k] + t * (z[k1] - z[k]));
  }
}

/// Chains a plane's segments and returns the profile starting at the outermost chain end.
inline bool chain_profile(const std::vector<ProfileSeg>& segs, std::vector<double>& r, std::vector<double>& z) {
  r.clear(); z.clear();
  if (segs.empty()) return false;
  std::vector<std::pair<std::int64_t, int>> ends;  // (key, seg*2 + end)
  ends.reserve(segs.size() * 2);
  for (std::size_t i = 0; i < segs.size(); ++i)
    for (int e = 0; e < 2; ++e) ends.push_back({segs[i].key[e], static_cast<int>(2 * i) + e});
  std::sort(ends.begin(), ends.end());
  auto partner = [&](std::int64_t key, int self) -> int {
    auto it = std::lower_bound(ends.begin(), ends.end(), std::pair<std::int64_t, int>{key, std::numeric_limits<int>::min()});
    for (; it != ends.end() && it->first == key; ++it)
      if (it->second / 2 != self / 2) return it->second;
    return -1;
  };
  // Start at the free end with the largest radius (the finishing line is outermost).
  int start = -1;
  double best_r = -1;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    const bool single = (i == 0 || ends[i - 1].first != ends[i].first) &&
                        (i + 1 == ends.size() || ends[i + 1].first != ends[i].first);
    if (!single) continue;
    const int se = ends[i].second;
    const double rr = segs[static_cast<std::size_t>(se / 2)].r[se % 2];
    if (rr > best_r) { best_r = rr; start = se; }
  }
  if (start < 0) return false;
  std::vector<char> used(segs.size(), 0);
  int cur = start;
  while (cur >= 0 && !used[static_cast<std::size_t>(cur / 2)]) {
    const auto& sg = segs[static_cast<std::size_t>(cur / 2)];
    used[static_cast<std::size_t>(cur / 2)] = 1;
    const int a = cur % 2, b = 1 - a;
    if (r.empty()) { r.push_back(sg.r[a]); z.push_back(sg.z[a]); }
    r.push_back(sg.r[b]); z.push_back(sg.z[b]);
    cur = sg.key[b] < 0 ? -1 : partner(sg.key[b], cur);
  }
  return r.size() >= 2;
}

}  // namespace analysis::detail

/// Occluso-axial split of a posterior preparation.
///
/// \param prepared  the prepared tooth in the scan frame S (mm), faces oriented outward
/// \param fl        its finishing line (used to check the input and for the shoulder height)
/// \param X_ST      the tooth frame in the scan frame (z = tool axis, e.g. from `tooth_frame`)
/// \throws InputError if planes < 8, max_candidates < 1, or a length option is not positive.
/// Degenerate outcomes are values: `found` = false (and every face labelled by its normal only)
/// when no plane has a profile above the shoulder, e.g. a flat disc.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
OcclusalAxialSplit<S> occlusal_axial_split(const M& prepared, const FinishingLine<S>& fl, const Isometry3<S>& X_ST,
                                           const OcclusalAxialOptions<S>& opt = {}) {
  namespace d = analysis::detail;
  if (opt.planes < 8) throw InputError("occlusal_axial_split: planes must be >= 8");
  if (opt.max_candidates < 1) throw InputError("occlusal_axial_split: max_candidates must be >= 1");
  if (!(opt.window_mm > 0) || !(opt.transition_mm > 0) || !(opt.sample_mm > 0))
    throw InputError("occlusal_axial_split: window_mm, transition_mm and sample_mm must be positive");
  if (fl.points.rows() < 3) throw InputError("occlusal_axial_split: the finishing line has fewer than 3 points");
  const int P = opt.planes;
  const double dth = 2 * std::numbers::pi / P;
  const Eigen::Isometry3d X_TS = X_ST.template cast<double>().inverse();
  const std::size_t nv = num_vertices(prepared), nf = num_faces(prepared);
  std::vector<Eigen::Vector3d> V(nv);
  std::vector<double> ang(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    V[i] = X_TS * vertex(prepared, i).template cast<double>();
    ang[i] = std::atan2(V[i].y(), V[i].x());
  }

  // 1. Slice every face against the planes its angular span covers.
  std::vector<std::vector<d::ProfileSeg>> segs(static_cast<std::size_t>(P));
  std::int64_t clip_key = -1;
  const auto nvl = static_cast<std::int64_t>(nv);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = face(prepared, f);
    bool ok = true;
    for (int v : t) ok = ok && v >= 0 && static_cast<std::size_t>(v) < nv && V[static_cast<std::size_t>(v)].allFinite();
    if (!ok || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    const Eigen::Vector3d* p[3] = {&V[static_cast<std::size_t>(t[0])], &V[static_cast<std::size_t>(t[1])], &V[static_cast<std::size_t>(t[2])]};
    // Angular span (minimal arc covering the three vertex angles); all planes near the axis.
    int j0 = 0, j1 = P - 1;
    {
      double a[3];
      bool near_axis = false;
      for (int i = 0; i < 3; ++i) {
        a[i] = ang[static_cast<std::size_t>(t[static_cast<std::size_t>(i)])];
        near_axis = near_axis || p[i]->head<2>().norm() < 1e-12;
      }
      std::sort(a, a + 3);
      const double gaps[3] = {a[1] - a[0], a[2] - a[1], a[0] + 2 * std::numbers::pi - a[2]};
      int gi = 0;
      for (int i = 1; i < 3; ++i) if (gaps[i] > gaps[gi]) gi = i;
      const double len = 2 * std::numbers::pi - gaps[gi];
      if (!near_axis && len < std::numbers::pi * 0.9) {
        const double start = a[(gi + 1) % 3];
        j0 = static_cast<int>(std::floor(start / dth)) - 1;
        j1 = static_cast<int>(std::ceil((start + len) / dth)) + 1;
      }
    }
    for (int jj = j0; jj <= j1; ++jj) {
      const int j = ((jj % P) + P) % P;
      const double th = dth * j, c = std::cos(th), s = std::sin(th);
      double dist[3];
      bool pos[3];
      for (int i = 0; i < 3; ++i) {
        dist[i] = -s * p[i]->x() + c * p[i]->y();
        pos[i] = dist[i] >= 0;
      }
      if (pos[0] == pos[1] && pos[1] == pos[2]) continue;
      d::ProfileSeg sg{};
      double rho[2];
      int k = 0;
      for (int e = 0; e < 3 && k < 2; ++e) {
        int a = e, b = (e + 1) % 3;
        if (pos[a] == pos[b]) continue;
        if (t[static_cast<std::size_t>(a)] > t[static_cast<std::size_t>(b)]) std::swap(a, b);  // canonical direction
        const double u = dist[a] / (dist[a] - dist[b]);
        const Eigen::Vector3d q = *p[a] + u * (*p[b] - *p[a]);
        rho[k] = c * q.x() + s * q.y();
        sg.r[k] = rho[k];
        sg.z[k] = q.z();
        sg.key[k] = static_cast<std::int64_t>(t[static_cast<std::size_t>(a)]) * nvl + t[static_cast<std::size_t>(b)];
        ++k;
      }
      if (k != 2 || (rho[0] < 0 && rho[1] < 0)) continue;
      for (int e = 0; e < 2; ++e)
        if (rho[e] < 0) {  // clip at the z axis
          const int o = 1 - e;
          const double u = rho[o] / (rho[o] - rho[e]);
          sg.z[e] = sg.z[o] + u * (sg.z[e] - sg.z[o]);
          sg.r[e] = 0;
          sg.key[e] = clip_key--;
        }
      segs[static_cast<std::size_t>(j)].push_back(sg);
    }
  }

  // 2.–3. Profiles, slopes and candidates per plane.
  const double target = static_cast<double>(opt.slope_rad);
  const double h = static_cast<double>(opt.sample_mm);
  const auto wn = static_cast<std::ptrdiff_t>(std::max(1.0, std::round(static_cast<double>(opt.window_mm) / h)));
  const auto tn = static_cast<std::ptrdiff_t>(std::max(1.0, std::round(static_cast<double>(opt.transition_mm) / h)));
  std::vector<std::vector<d::Candidate>> cand(static_cast<std::size_t>(P));
  std::vector<double> pr, pz, r, z, alpha, csum;
  for (int j = 0; j < P; ++j) {
    if (!d::chain_profile(segs[static_cast<std::size_t>(j)], pr, pz)) continue;
    d::resample_open(pr, pz, h, r, z);
    const auto n = static_cast<std::ptrdiff_t>(r.size());
    if (n < 3) continue;
    alpha.assign(static_cast<std::size_t>(n), 0.0);
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const auto a = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, i - wn));
      const auto b = static_cast<std::size_t>(std::min<std::ptrdiff_t>(n - 1, i + wn));
      alpha[static_cast<std::size_t>(i)] = std::atan2(z[b] - z[a], -(r[b] - r[a]));
    }
    csum.assign(static_cast<std::size_t>(n) + 1, 0.0);
    for (std::ptrdiff_t i = 0; i < n; ++i) csum[static_cast<std::size_t>(i) + 1] = csum[static_cast<std::size_t>(i)] + alpha[static_cast<std::size_t>(i)];
    auto mean = [&](std::ptrdiff_t a, std::ptrdiff_t b) {  // mean of alpha[a..b)
      a = std::clamp<std::ptrdiff_t>(a, 0, n); b = std::clamp<std::ptrdiff_t>(b, 0, n);
      return b > a ? (csum[static_cast<std::size_t>(b)] - csum[static_cast<std::size_t>(a)]) / static_cast<double>(b - a) : 0.0;
    };
    const double zmin = z[0] + static_cast<double>(opt.min_height_mm);
    struct C { std::ptrdiff_t i; d::Candidate c; };
    std::vector<C> found;
    for (std::ptrdiff_t i = 0; i + 1 < n; ++i) {
      const double a0 = alpha[static_cast<std::size_t>(i)], a1 = alpha[static_cast<std::size_t>(i) + 1];
      if (!(a0 >= target && a1 < target)) continue;
      const double u = (a0 - target) / (a0 - a1);
      const double cr = r[static_cast<std::size_t>(i)] + u * (r[static_cast<std::size_t>(i) + 1] - r[static_cast<std::size_t>(i)]);
      const double cz = z[static_cast<std::size_t>(i)] + u * (z[static_cast<std::size_t>(i) + 1] - z[static_cast<std::size_t>(i)]);
      if (cz < zmin) continue;
      const double q = std::clamp((mean(i - tn, i + 1) - mean(i + 1, i + 1 + tn)) / (std::numbers::pi / 2), 0.0, 1.0);
      found.push_back({i, {cr, cz, q}});
    }
    // Non-maximum suppression within two windows along the profile, strongest first.
    std::stable_sort(found.begin(), found.end(), [](const C& a, const C& b) { return a.c.q > b.c.q; });
    auto& out = cand[static_cast<std::size_t>(j)];
    std::vector<std::ptrdiff_t> kept;
    for (const C& c : found) {
      if (static_cast<int>(out.size()) >= opt.max_candidates) break;
      bool far = true;
      for (auto k : kept) far = far && std::abs(k - c.i) > 2 * wn;
      if (!far) continue;
      kept.push_back(c.i);
      out.push_back(c.c);
    }
    if (out.empty()) {  // fallback: the point above the shoulder whose slope is closest to the target
      std::ptrdiff_t best = -1;
      for (std::ptrdiff_t i = 0; i < n; ++i)
        if (z[static_cast<std::size_t>(i)] >= zmin &&
            (best < 0 || std::abs(alpha[static_cast<std::size_t>(i)] - target) < std::abs(alpha[static_cast<std::size_t>(best)] - target)))
          best = i;
      if (best >= 0) out.push_back({r[static_cast<std::size_t>(best)], z[static_cast<std::size_t>(best)], 0.0});
    }
  }

  OcclusalAxialSplit<S> res;
  res.angle_rad.resize(static_cast<std::size_t>(P));
  for (int j = 0; j < P; ++j) res.angle_rad[static_cast<std::size_t>(j)] = static_cast<S>(dth * j);
  res.labels.assign(nf, SurfaceLabel::axial);
  std::vector<int> planes;
  for (int j = 0; j < P; ++j) if (!cand[static_cast<std::size_t>(j)].empty()) planes.push_back(j);

  // 4. Closed-loop dynamic programming over the planes that have candidates.
  std::vector<double> Lr(static_cast<std::size_t>(P), 0.0), Lz(static_cast<std::size_t>(P), 0.0), Lq(static_cast<std::size_t>(P), 0.0);
  if (!planes.empty()) {
    const double lh = static_cast<double>(opt.height_weight), lr = static_cast<double>(opt.radius_weight);
    const double mu = static_cast<double>(opt.quality_weight_mm);
    auto pt = [&](int j, const d::Candidate& c) {
      return Eigen::Vector3d(c.r * std::cos(dth * j), c.r * std::sin(dth * j), c.z);
    };
    auto pair = [&](int ja, const d::Candidate& a, int jb, const d::Candidate& b) {
      return (pt(ja, a) - pt(jb, b)).norm() + lh * std::abs(a.z - b.z) + lr * std::abs(a.r - b.r);
    };
    const std::size_t m = planes.size();
    std::vector<int> best_choice(m, 0);
    double best_total = std::numeric_limits<double>::infinity();
    std::vector<std::vector<double>> cost(m);
    std::vector<std::vector<int>> back(m);
    const auto& C0 = cand[static_cast<std::size_t>(planes[0])];
    for (std::size_t s0 = 0; s0 < C0.size(); ++s0) {
      cost[0].assign(C0.size(), std::numeric_limits<double>::infinity());
      cost[0][s0] = mu * (1 - C0[s0].q);
      for (std::size_t k = 1; k < m; ++k) {
        const auto& Ck = cand[static_cast<std::size_t>(planes[k])];
        const auto& Cp = cand[static_cast<std::size_t>(planes[k - 1])];
        cost[k].assign(Ck.size(), std::numeric_limits<double>::infinity());
        back[k].assign(Ck.size(), 0);
        for (std::size_t b = 0; b < Ck.size(); ++b)
          for (std::size_t a = 0; a < Cp.size(); ++a) {
            if (!std::isfinite(cost[k - 1][a])) continue;
            const double v = cost[k - 1][a] + pair(planes[k - 1], Cp[a], planes[k], Ck[b]) + mu * (1 - Ck[b].q);
            if (v < cost[k][b]) { cost[k][b] = v; back[k][b] = static_cast<int>(a); }
          }
      }
      const auto& Cl = cand[static_cast<std::size_t>(planes[m - 1])];
      for (std::size_t b = 0; b < Cl.size(); ++b) {
        if (!std::isfinite(cost[m - 1][b])) continue;
        const double total = cost[m - 1][b] + (m > 1 ? pair(planes[m - 1], Cl[b], planes[0], C0[s0]) : 0.0);
        if (total < best_total) {
          best_total = total;
          std::size_t c = b;
          for (std::size_t k = m - 1; k > 0; --k) { best_choice[k] = static_cast<int>(c); c = static_cast<std::size_t>(back[k][c]); }
          best_choice[0] = static_cast<int>(s0);
        }
      }
    }
    res.interpolated.assign(static_cast<std::size_t>(P), 1);
    for (std::size_t k = 0; k < m; ++k) {
      const auto j = static_cast<std::size_t>(planes[k]);
      const auto& c = cand[j][static_cast<std::size_t>(best_choice[k])];
      Lr[j] = c.r; Lz[j] = c.z; Lq[j] = c.q;
      res.interpolated[j] = 0;
    }
    // Fill planes without a profile by interpolating between the chosen neighbours.
    for (std::size_t k = 0; k < m; ++k) {
      const int ja = planes[k], jb = planes[(k + 1) % m];
      const int gap = ((jb - ja) % P + P) % P;
      for (int g = 1; g < (gap == 0 ? P : gap); ++g) {
        const double u = static_cast<double>(g) / (gap == 0 ? P : gap);
        const auto j = static_cast<std::size_t>((ja + g) % P);
        Lr[j] = (1 - u) * Lr[static_cast<std::size_t>(ja)] + u * Lr[static_cast<std::size_t>(jb)];
        Lz[j] = (1 - u) * Lz[static_cast<std::size_t>(ja)] + u * Lz[static_cast<std::size_t>(jb)];
      }
    }
    res.found = true;
    res.loop_T.resize(P, 3);
    res.loop_S.resize(P, 3);
    res.quality.resize(static_cast<std::size_t>(P));
    for (int j = 0; j < P; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const Eigen::Vector3d pT(Lr[ju] * std::cos(dth * j), Lr[ju] * std::sin(dth * j), Lz[ju]);
      res.loop_T.row(j) = pT.cast<S>().transpose();
      res.loop_S.row(j) = (X_ST.template cast<double>() * pT).template cast<S>().transpose();
      res.quality[ju] = static_cast<S>(Lq[ju]);
    }
    for (int j = 0; j < P; ++j) res.length_mm += static_cast<S>((res.loop_T.row((j + 1) % P) - res.loop_T.row(j)).template cast<double>().norm());
  }

  // 5. Labels.
  const double cos_shoulder = std::cos(std::numbers::pi / 4);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = face(prepared, f);
    bool ok = true;
    for (int v : t) ok = ok && v >= 0 && static_cast<std::size_t>(v) < nv && V[static_cast<std::size_t>(v)].allFinite();
    if (!ok) continue;
    const Eigen::Vector3d& a = V[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = V[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = V[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d cr = (b - a).cross(c - a);
    const double area = 0.5 * cr.norm();
    const Eigen::Vector3d n = area > 0 ? Eigen::Vector3d(cr.normalized()) : Eigen::Vector3d::Zero();
    SurfaceLabel lab = n.z() > cos_shoulder ? SurfaceLabel::shoulder : SurfaceLabel::axial;
    if (res.found) {
      const Eigen::Vector3d g = (a + b + c) / 3.0;
      const double rr = g.head<2>().norm();
      double th = std::atan2(g.y(), g.x());
      if (th < 0) th += 2 * std::numbers::pi;
      const double u = th / dth;
      const int j = std::min(static_cast<int>(std::floor(u)), P - 1);
      const double w = u - j;
      const auto j0 = static_cast<std::size_t>(j), j1 = static_cast<std::size_t>((j + 1) % P);
      const double lr_ = (1 - w) * Lr[j0] + w * Lr[j1], lz_ = (1 - w) * Lz[j0] + w * Lz[j1];
      if ((g.z() - lz_) - (rr - lr_) > 0) lab = SurfaceLabel::occlusal;
    }
    res.labels[f] = lab;
    switch (lab) {
      case SurfaceLabel::shoulder: ++res.shoulder_faces; res.shoulder_area_mm2 += static_cast<S>(area); break;
      case SurfaceLabel::axial: ++res.axial_faces; res.axial_area_mm2 += static_cast<S>(area); break;
      case SurfaceLabel::occlusal: ++res.occlusal_faces; res.occlusal_area_mm2 += static_cast<S>(area); break;
    }
  }
  return res;
}

}  // namespace toothprep
