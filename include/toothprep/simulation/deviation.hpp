#pragma once
/// \file
/// Signed surface deviation of a prepared tooth from its design (the paper's §V-C): points sampled on
/// the designed tooth, the closest point on the prepared mesh, the sign from the design's outward
/// normal (from the side of the prepared solid the sample lies on, when it lies on the normal line of
/// its closest face). Positive = material left (the prepared surface lies outside the design), negative =
/// over-reduction (it lies inside).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep::simulation {

/// The sign convention, as stored in every result.
inline constexpr const char* kDeviationConvention =
    "signed distance from the designed surface to the prepared surface along the design's outward normal, mm: "
    "positive = material left (prepared outside the design), negative = over-reduction (prepared inside)";

enum class SampleMode {
  area_uniform,   ///< `samples` points uniformly by area (seeded), normals of their faces
  vertices,       ///< every design vertex, area-weighted vertex normals
};

/// Points on the design with their outward unit normals (design frame D), and the design face of each.
template <class S>
struct SurfaceSamples {
  MatX3<S> points;
  MatX3<S> normals;
  std::vector<int> face;   ///< -1 for vertex samples
};

template <class S>
struct SamplingOptions {
  SampleMode mode = SampleMode::area_uniform;
  std::size_t samples = 20000;
  std::uint64_t seed = 1;
};

namespace detail {
// Uniform double in [0, 1) from a 64-bit engine, identical on every platform.
inline double unit_uniform(std::mt19937_64& g) { return double(g() >> 11) * (1.0 / 9007199254740992.0); }
}  // namespace detail

/// Samples the design. Area-uniform sampling draws faces by area (CDF + binary search) and uniform
/// barycentric coordinates (√ trick) from std::mt19937_64(seed): the same seed gives the same points
/// everywhere. Degenerate faces are never drawn. Throws InputError for a mesh without area.
template <class S, TriangleMesh M>
SurfaceSamples<S> sample_surface(const M& design, const SamplingOptions<S>& opt = {}) {
  const auto g = face_geometry(design);
  const std::size_t nf = num_faces(design), nv = num_vertices(design);
  SurfaceSamples<S> out;
  if (opt.mode == SampleMode::vertices) {
    MatX3<S> vn = MatX3<S>::Zero(static_cast<Eigen::Index>(nv), 3);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = face(design, f);
      const auto r = static_cast<Eigen::Index>(f);
      for (int c : t) vn.row(c) += S(g.A(r)) * g.N.row(r).template cast<S>();
    }
    out.points.resize(static_cast<Eigen::Index>(nv), 3);
    out.normals.resize(static_cast<Eigen::Index>(nv), 3);
    out.face.assign(nv, -1);
    for (std::size_t i = 0; i < nv; ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      out.points.row(r) = vertex(design, i).template cast<S>().transpose();
      const S len = vn.row(r).norm();
      if (len > 0) out.normals.row(r) = vn.row(r) / len;
      else out.normals.row(r).setZero();
    }
    return out;
  }
  std::vector<double> cdf(nf);
  double acc = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    acc += double(g.A(static_cast<Eigen::Index>(f)));
    cdf[f] = acc;
  }
  if (!(acc > 0)) throw InputError("sample_surface: the design mesh has no area");
  std::mt19937_64 gen(opt.seed);
  const auto n = static_cast<Eigen::Index>(opt.samples);
  out.points.resize(n, 3);
  out.normals.resize(n, 3);
  out.face.resize(opt.samples);
  for (Eigen::Index s = 0; s < n; ++s) {
    const double u = detail::unit_uniform(gen) * acc;
    std::size_t f = static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    f = std::min(f, nf - 1);
    while (g.A(static_cast<Eigen::Index>(f)) <= 0 && f + 1 < nf) ++f;
    const double r1 = std::sqrt(detail::unit_uniform(gen)), r2 = detail::unit_uniform(gen);
    const auto t = face(design, f);
    const Vec3<double> a = vertex(design, static_cast<std::size_t>(t[0])).template cast<double>();
    const Vec3<double> b = vertex(design, static_cast<std::size_t>(t[1])).template cast<double>();
    const Vec3<double> c = vertex(design, static_cast<std::size_t>(t[2])).template cast<double>();
    const Vec3<double> p = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c;
    out.points.row(s) = p.cast<S>().transpose();
    out.normals.row(s) = g.N.row(static_cast<Eigen::Index>(f)).template cast<S>();
    out.face[static_cast<std::size_t>(s)] = static_cast<int>(f);
  }
  return out;
}

/// A histogram of signed deviations over [−range, range] in equal bins, with under- and overflow.
template <class S>
struct Histogram {
  std::vector<S> edges_mm;              ///< bins + 1 edges
  std::vector<std::size_t> counts;      ///< per bin
  std::size_t below = 0, above = 0;     ///< outside the range
};

/// Statistics of the used samples (mm). p90_abs_mm: the 90 % quantile of |deviation| (nearest rank).
template <class S>
struct DeviationStats {
  std::size_t count = 0;
  S min_mm = 0, max_mm = 0, mean_mm = 0, mean_abs_mm = 0, rmse_mm = 0, p90_abs_mm = 0;
  Histogram<S> histogram;
};

template <class S>
struct DeviationOptions {
  S histogram_range_mm = S(0.5);
  int histogram_bins = 50;
  /// Beyond this distance from the prepared surface, a sample whose closest point lies on an edge or a
  /// corner of it takes its sign from rays (is it inside the prepared solid?), mm.
  S side_by_rays_beyond_mm = S(0.02);
  /// Samples within this distance of any of `exclude_points` (design frame) are left out of the
  /// statistics (e.g. the tool positions of protection points, where the plan trades conformity).
  std::vector<Vec3<S>> exclude_points = {};
  S exclude_radius_mm = S(0);
  /// Samples farther than this from the prepared mesh are left out (unmatched); +inf keeps all.
  S max_distance_mm = std::numeric_limits<S>::infinity();
  int threads = 0;   ///< closest-point queries; results do not depend on it
};

/// Per-sample signed deviations (design frame) and their statistics.
template <class S>
struct DeviationResult {
  std::string convention = kDeviationConvention;
  MatX3<S> points;            ///< sample points, design frame D
  MatX3<S> closest;           ///< their closest points on the prepared mesh, design frame D
  std::vector<S> signed_mm;   ///< per sample, see `convention`
  std::vector<char> used;     ///< 1 where the sample enters the statistics
  DeviationStats<S> stats;
};

/// Statistics of a set of signed values (those with used[i] != 0; all when `used` is empty).
template <class S>
DeviationStats<S> deviation_stats(const std::vector<S>& v, const std::vector<char>& used, S range, int bins) {
  DeviationStats<S> st;
  std::vector<S> absv;
  absv.reserve(v.size());
  double sum = 0, sum_abs = 0, sum2 = 0;
  st.min_mm = std::numeric_limits<S>::infinity();
  st.max_mm = -std::numeric_limits<S>::infinity();
  bins = std::max(1, bins);
  st.histogram.counts.assign(static_cast<std::size_t>(bins), 0);
  for (int b = 0; b <= bins; ++b) st.histogram.edges_mm.push_back(-range + S(2) * range * S(b) / S(bins));
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!used.empty() && !used[i]) continue;
    const S x = v[i];
    ++st.count;
    st.min_mm = std::min(st.min_mm, x);
    st.max_mm = std::max(st.max_mm, x);
    sum += double(x);
    sum_abs += std::abs(double(x));
    sum2 += double(x) * double(x);
    absv.push_back(std::abs(x));
    if (x < -range) ++st.histogram.below;
    else if (x > range) ++st.histogram.above;
    else {
      auto b = static_cast<int>(std::floor((x + range) / (S(2) * range) * S(bins)));
      st.histogram.counts[static_cast<std::size_t>(std::clamp(b, 0, bins - 1))]++;
    }
  }
  if (st.count == 0) {
    st.min_mm = st.max_mm = 0;
    return st;
  }
  const double n = double(st.count);
  st.mean_mm = S(sum / n);
  st.mean_abs_mm = S(sum_abs / n);
  st.rmse_mm = S(std::sqrt(sum2 / n));
  const std::size_t k = static_cast<std::size_t>(std::ceil(0.9 * n)) - 1;
  std::nth_element(absv.begin(), absv.begin() + static_cast<std::ptrdiff_t>(k), absv.end());
  st.p90_abs_mm = absv[k];
  return st;
}

namespace detail {
template <class F>
void parallel_chunks(std::size_t n, int threads, F&& f) {
  int T = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  T = std::max(1, std::min(T, 64));
  if (T == 1 || n < 2048) {
    f(std::size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + std::size_t(T) - 1) / std::size_t(T);
  for (int t = 0; t < T; ++t) {
    const std::size_t a = std::size_t(t) * chunk, b = std::min(n, a + chunk);
    if (a < b) pool.emplace_back([&f, a, b] { f(a, b); });
  }
  for (auto& th : pool) th.join();
}
}  // namespace detail

namespace detail {

/// Whether `p` lies inside the closed, outward-oriented prepared mesh: three rays (along the design's
/// normal `n`, against it, and askew) each vote inside when the first face they meet faces away from
/// them (they leave the solid there); no hit votes outside. The majority decides, so one ray grazing
/// an edge does not.
template <class S>
bool inside_prepared(const AabbTree<S>& prepared, const std::vector<std::size_t>& leaf_of, const Vec3<S>& p, const Vec3<S>& n) {
  const Vec3<S> skew = (n + Vec3<S>(S(0.31), S(-0.57), S(0.76))).normalized();
  int inside = 0;
  for (const Vec3<S>& d : {n, Vec3<S>(-n), skew}) {
    const auto h = prepared.ray(p, d);
    if (!h.hit || h.face < 0) continue;
    const auto& t = prepared.triangle(leaf_of[static_cast<std::size_t>(h.face)]);
    inside += (t.b - t.a).cross(t.c - t.a).dot(d) > 0;
  }
  return inside >= 2;
}

}  // namespace detail

/// Deviations of design samples (design frame D) against a prepared mesh held in `prepared` (frame P),
/// with the design placed in P by X_PD. Results stay in D. Signs follow `kDeviationConvention`;
/// a sample exactly on the prepared surface gives 0.
template <class S>
DeviationResult<S> signed_deviation(const SurfaceSamples<S>& samples, const AabbTree<S>& prepared,
                                    const Isometry3<S>& X_PD = Isometry3<S>::Identity(),
                                    const DeviationOptions<S>& opt = {}) {
  DeviationResult<S> out;
  const auto n = samples.points.rows();
  out.points = samples.points;
  out.closest.resize(n, 3);
  out.signed_mm.assign(static_cast<std::size_t>(n), S(0));
  out.used.assign(static_cast<std::size_t>(n), 1);
  if (prepared.empty()) throw InputError("signed_deviation: the prepared mesh is empty");
  const Isometry3<S> X_DP = X_PD.inverse();
  const S ex2 = opt.exclude_radius_mm * opt.exclude_radius_mm;
  std::vector<std::size_t> leaf_of(prepared.num_faces());
  for (std::size_t i = 0; i < leaf_of.size(); ++i) leaf_of[static_cast<std::size_t>(prepared.face_id(i))] = i;
  detail::parallel_chunks(static_cast<std::size_t>(n), opt.threads, [&](std::size_t a, std::size_t b) {
    for (std::size_t s = a; s < b; ++s) {
      const auto r = static_cast<Eigen::Index>(s);
      const Vec3<S> p = samples.points.row(r).transpose();
      const Vec3<S> nD = samples.normals.row(r).transpose();
      const auto cp = prepared.closest_point(Vec3<S>(X_PD * p));
      const Vec3<S> c = X_DP * cp.point;
      out.closest.row(r) = c.transpose();
      const S dist = std::sqrt(cp.sq_distance);
      S side = nD.dot(c - p);
      if (cp.face >= 0 && dist > 0) {
        // When the sample lies (nearly) on the normal line of the closest face (straight above or
        // below it, within 26 deg), the sample's side of the prepared solid decides the sign: it
        // stays right where the design has a feature thinner than the distance (a fin standing in
        // uncut stock), across which the design's own normal points sideways. Otherwise the closest
        // point is on an edge or a corner of the prepared surface, off to the side, and which side of
        // the design it lies on says nothing about the material at the sample: the sample's side of
        // the prepared solid is asked of rays instead (`inside_prepared`).
        const Vec3<S> pP = X_PD * p;
        const auto& t = prepared.triangle(leaf_of[static_cast<std::size_t>(cp.face)]);
        const Vec3<S> nP = (t.b - t.a).cross(t.c - t.a);
        const S nn = nP.norm();
        const S along = nn > 0 ? nP.dot(pP - cp.point) / nn : S(0);
        if (nn > 0 && std::abs(along) >= S(0.9) * dist)
          side = -along;
        else if (dist > opt.side_by_rays_beyond_mm)
          side = detail::inside_prepared(prepared, leaf_of, pP, Vec3<S>(X_PD.linear() * nD)) ? S(1) : S(-1);
      }
      out.signed_mm[s] = side < 0 ? -dist : dist;
      if (!(dist <= opt.max_distance_mm)) out.used[s] = 0;
      if (ex2 > 0)
        for (const auto& q : opt.exclude_points)
          if ((q - p).squaredNorm() <= ex2) { out.used[s] = 0; break; }
    }
  });
  out.stats = deviation_stats(out.signed_mm, out.used, opt.histogram_range_mm, opt.histogram_bins);
  return out;
}

/// One-off form: samples `design` (frame D) and measures against `prepared` (frame P).
template <class S, TriangleMesh D, TriangleMesh P>
DeviationResult<S> signed_deviation(const D& design, const P& prepared, const Isometry3<S>& X_PD = Isometry3<S>::Identity(),
                                    const SamplingOptions<S>& sampling = {}, const DeviationOptions<S>& opt = {}) {
  const AabbTree<S> tree(prepared);
  return signed_deviation(sample_surface<S>(design, sampling), tree, X_PD, opt);
}

}  // namespace toothprep::simulation
