#pragma once
/// \file
/// Rest material: the parts of the designed surface the planned bur does not reach, found from the
/// plan itself (its swept envelope), before any simulation.
///
/// The residual at a design vertex p is the thickness of tooth the plan leaves over it: the distance
/// from p to the nearest point the bur sweeps (every move of the toolpath, sampled at
/// `sample_spacing_mm`; the bur solid of `Toolpath::cutter` along the tooth frame's +z), bounded by
/// the distance to the unprepared tooth's surface when it is given (there is no more material than
/// that), and 0 where p lies outside the unprepared tooth or inside the swept bur. A region is a set of
/// design vertices above `tolerance_mm` connected through the design's faces; for each one the
/// analysis says where it is (margin, occlusal fossa, occluso-axial angle, axial wall…) and why the
/// bur leaves it:
/// - `protection`: the plan kept the bur off the design there to spare a neighbour or the gingiva;
/// - `undercut`: the design faces away from the insertion axis (no bur along it reaches it);
/// - `sharper_than_any_bur`: a concave corner of radius below `smallest_bur_radius_mm`;
/// - `narrower_than_bur`: a concavity whose radius is below the bur's: a bur that small reaches it;
/// - `flat_end_on_slope`: a flat end meeting an inclined surface leaves a step a round end would not;
/// - `between_passes`: within this bur's reach: the plan's layer spacing or step-over leaves it.
/// The concave radius of a region is the radius of the largest ball that touches the design at the
/// region's deepest vertices from outside without entering it (a morphological reach), at most the
/// bur's radius: a bur of that radius, brought along the surface normal, reaches them.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "toothprep/contact/cutter_profile.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/parallel_for.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/planning/toolpath.hpp"

namespace toothprep {

enum class RestCause { protection, undercut, sharper_than_any_bur, narrower_than_bur, flat_end_on_slope, between_passes };

inline std::string_view to_string(RestCause c) {
  switch (c) {
    case RestCause::protection: return "protection";
    case RestCause::undercut: return "undercut";
    case RestCause::sharper_than_any_bur: return "sharper_than_any_bur";
    case RestCause::narrower_than_bur: return "narrower_than_bur";
    case RestCause::flat_end_on_slope: return "flat_end_on_slope";
    case RestCause::between_passes: return "between_passes";
  }
  return "unknown";
}

template <class S>
struct RestMaterialOptions {
  S tolerance_mm = S(0.05);             ///< residual above which a design vertex is rest material
  S sample_spacing_mm = S(0.05);        ///< tool positions along each move (chord error ≈ spacing²/8R)
  S search_mm = S(1.0);                 ///< residuals are measured up to this; beyond it they read as this
  /// Residuals are exact above this; below it a vertex's search ends at the first bur position that
  /// close, so the value given is an upper bound (0 = exact everywhere, about 3× slower on a molar).
  S exact_above_mm = S(0.01);
  S smallest_bur_radius_mm = S(0.15);   ///< a concave radius below this is "sharper than any bur"
  S margin_band_mm = S(0.5);            ///< a region this close to the finishing line is at the margin
  S protection_radius_mm = S(-1);       ///< around protection points; < 0 = the bur radius + 0.2 mm
  int threads = 0;                      ///< 0 = all hardware threads, 1 = the caller only
};

template <class S>
struct RestRegion {
  std::vector<int> vertices;            ///< design vertex ids
  S area_mm2 = 0;                       ///< design area of the region (a third of each incident face per vertex)
  S max_mm = 0;                         ///< largest residual
  S mean_mm = 0;                        ///< area-weighted mean residual
  int deepest_vertex = -1;
  Vec3<S> deepest_S = Vec3<S>::Zero();  ///< the deepest vertex, scan frame
  std::string location;                 ///< margin, occlusal fossa, occlusal slope, occluso-axial angle, axial groove, axial wall
  RestCause cause = RestCause::between_passes;
  S concave_radius_mm = 0;              ///< narrowest reach radius over the region's deepest vertices (≤ the bur's radius)
  std::string reason;                   ///< one sentence for the user
};

template <class S>
struct RestMaterial {
  S tolerance_mm = 0;
  std::vector<S> residual_mm;           ///< per design vertex, ≥ 0
  std::vector<RestRegion<S>> regions;   ///< largest maximum first
  S design_area_mm2 = 0;
  S rest_area_mm2 = 0;                  ///< area of every region
  S max_mm = 0;
  double time_ms = 0;
  /// Share of the design area within tolerance of the plan's envelope.
  S coverage() const { return design_area_mm2 > 0 ? S(1) - rest_area_mm2 / design_area_mm2 : S(1); }
};

namespace detail {

/// Tool tip positions along every move of the path, at most `spacing` apart (tooth frame).
template <class S>
std::vector<Vec3<S>> tip_samples(const Toolpath<S>& tp, S spacing) {
  std::vector<Vec3<S>> tips;
  if (tp.points.empty()) return tips;
  tips.push_back(tp.points.front().p_T);
  for (std::size_t i = 1; i < tp.points.size(); ++i) {
    const Vec3<S>& a = tp.points[i - 1].p_T;
    const Vec3<S>& b = tp.points[i].p_T;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 1; k <= n; ++k) tips.push_back(a + (b - a) * (S(k) / S(n)));
  }
  return tips;
}

/// Tip positions bucketed on a square grid of the tooth frame's xy plane, each cell sorted by height,
/// for the query "every tip whose bur can come within d of p".
template <class S>
struct TipGrid {
  S cell = S(0.125);
  S x0 = 0, y0 = 0;
  int nx = 0, ny = 0;
  std::vector<int> offset;       // CSR over cells
  std::vector<Vec3<S>> tip;      // sorted by cell, then z

  explicit TipGrid(const std::vector<Vec3<S>>& tips) {
    if (tips.empty()) return;
    S x1 = tips[0].x(), y1 = tips[0].y();
    x0 = x1, y0 = y1;
    for (const auto& t : tips) x0 = std::min(x0, t.x()), y0 = std::min(y0, t.y()), x1 = std::max(x1, t.x()), y1 = std::max(y1, t.y());
    nx = static_cast<int>((x1 - x0) / cell) + 1, ny = static_cast<int>((y1 - y0) / cell) + 1;
    std::vector<std::pair<int, std::size_t>> key(tips.size());
    for (std::size_t i = 0; i < tips.size(); ++i) key[i] = {cell_of(tips[i].x(), tips[i].y()), i};
    std::sort(key.begin(), key.end(), [&](const auto& a, const auto& b) {
      return a.first != b.first ? a.first < b.first : tips[a.second].z() < tips[b.second].z();
    });
    offset.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
    tip.reserve(tips.size());
    for (const auto& [c, i] : key) ++offset[static_cast<std::size_t>(c) + 1], tip.push_back(tips[i]);
    for (std::size_t c = 1; c < offset.size(); ++c) offset[c] += offset[c - 1];
  }
  int cell_of(S x, S y) const {
    const int ix = std::clamp(static_cast<int>((x - x0) / cell), 0, nx - 1), iy = std::clamp(static_cast<int>((y - y0) / cell), 0, ny - 1);
    return iy * nx + ix;
  }
  /// The tips of cell (ix, iy) with height in [z_lo, z_hi] (an empty range outside the grid).
  std::pair<const Vec3<S>*, const Vec3<S>*> cell_tips(int ix, int iy, S z_lo, S z_hi) const {
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) return {nullptr, nullptr};
    const auto c = static_cast<std::size_t>(iy * nx + ix);
    const Vec3<S>* b = tip.data() + offset[c];
    const Vec3<S>* e = tip.data() + offset[c + 1];
    b = std::lower_bound(b, e, z_lo, [](const Vec3<S>& t, S z) { return t.z() < z; });
    e = std::upper_bound(b, e, z_hi, [](S z, const Vec3<S>& t) { return z < t.z(); });
    return {b, e};
  }
  /// Squared horizontal distance from p to cell (ix, iy).
  S cell_sq_distance(const Vec3<S>& p, int ix, int iy) const {
    const S cx = std::clamp(p.x(), x0 + ix * cell, x0 + (ix + 1) * cell), cy = std::clamp(p.y(), y0 + iy * cell, y0 + (iy + 1) * cell);
    return (cx - p.x()) * (cx - p.x()) + (cy - p.y()) * (cy - p.y());
  }
};

/// Distance from p to the nearest bur position of the grid, searched up to d; d + 1 when none is that
/// close. Cells are visited in square rings about p's cell, and the search radius shrinks to the best
/// distance found, so the rings end as soon as no farther tip can be nearer. The search ends at the
/// first position closer than `enough` (that distance is returned).
template <class S>
S distance_to_cut(const TipGrid<S>& grid, const CutterSpec& c, const Vec3<S>& p, S d, S enough) {
  const S R = cutter_max_radius<S>(c), L = S(c.flute_length_mm);
  S best = d + 1;
  if (grid.tip.empty()) return best;
  const int cx = static_cast<int>(std::floor((p.x() - grid.x0) / grid.cell)), cy = static_cast<int>(std::floor((p.y() - grid.y0) / grid.cell));
  const int rings = static_cast<int>(std::ceil((R + d) / grid.cell)) + 1;
  for (int k = 0; k <= rings; ++k) {
    const S bound = std::min(best, d);
    if (S(std::max(0, k - 1)) * grid.cell > R + bound) break;  // every cell of ring k lies farther than R + bound
    for (int iy = cy - k; iy <= cy + k; ++iy)
      for (int ix = cx - k; ix <= cx + k; ix += (iy == cy - k || iy == cy + k) ? 1 : 2 * k) {
        const S r = R + std::min(best, d);
        if (grid.cell_sq_distance(p, ix, iy) > r * r) continue;
        const S b = std::min(best, d);
        const auto [t0, t1] = grid.cell_tips(ix, iy, p.z() - L - b, p.z() + b);
        // Highest first: on a wall the nearest bur is usually the layer just below p.
        for (const Vec3<S>* t = t1; t != t0;) {
          --t;
          best = std::min(best, cutter_distance<S>(c, std::hypot(p.x() - t->x(), p.y() - t->y()), p.z() - t->z()));
          if (best <= enough) return best;
        }
        if (k == 0) break;
      }
  }
  return best;
}

/// Area-weighted vertex normals and a third of each incident face's area per vertex.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
void vertex_normals_and_areas(const M& m, MatX3<S>& N, std::vector<S>& area) {
  const auto g = face_geometry(m);
  N.setZero(static_cast<Eigen::Index>(num_vertices(m)), 3);
  area.assign(num_vertices(m), S(0));
  for (std::size_t f = 0; f < num_faces(m); ++f) {
    const auto t = face(m, f);
    for (int v : t) {
      N.row(v) += g.A(static_cast<Eigen::Index>(f)) * g.N.row(static_cast<Eigen::Index>(f));
      area[static_cast<std::size_t>(v)] += g.A(static_cast<Eigen::Index>(f)) / S(3);
    }
  }
  for (Eigen::Index v = 0; v < N.rows(); ++v)
    if (N.row(v).norm() > 0) N.row(v).normalize();
}

/// The unprepared tooth as the bound of the material: its tree and face normals.
template <class S>
struct StockBound {
  AabbTree<S> tree;
  MatX3<S> face_normal;
  /// The thickness of tooth over p_S: 0 outside the tooth (judged by the closest face's normal), else
  /// the distance to its surface.
  S thickness(const Vec3<S>& p_S) const {
    const auto cp = tree.closest_point(p_S);
    if (cp.face < 0) return std::numeric_limits<S>::infinity();
    const S d = std::sqrt(cp.sq_distance);
    const S along = face_normal.row(cp.face).dot((p_S - cp.point).transpose());
    return along > S(0.5) * d ? S(0) : d;
  }
};

template <TriangleMesh K, class S = mesh_scalar_t<K>>
StockBound<S> stock_bound(const K& stock_S) {
  return {AabbTree<S>(stock_S), face_geometry(stock_S).N};
}

/// Residual per design vertex: distance to the nearest cut, bounded by the unprepared tooth.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
std::vector<S> residuals(const M& design_S, const Toolpath<S>& tp, const StockBound<S>* stock, const RestMaterialOptions<S>& opt) {
  const TipGrid<S> grid(tip_samples(tp, opt.sample_spacing_mm));
  const Isometry3<S> X_TS = tp.X_ST.inverse();
  std::vector<S> res(num_vertices(design_S), S(0));
  parallel_chunks(res.size(), opt.threads, 256, [&](std::size_t a, std::size_t b) {
    for (std::size_t v = a; v < b; ++v) {
      const Vec3<S> p_S = vertex(design_S, v);
      const Vec3<S> p_T = X_TS * p_S;
      S d = std::min(opt.search_mm, distance_to_cut(grid, tp.cutter, p_T, opt.search_mm, opt.exact_above_mm));
      if (stock && d > opt.exact_above_mm) d = std::min(d, stock->thickness(p_S));  // below: an upper bound anyway
      res[v] = d;
    }
  });
  return res;
}

/// Vertices above the tolerance, grouped into regions connected through faces.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
std::vector<std::vector<int>> rest_components(const M& m, const std::vector<S>& res, S tol) {
  const std::size_t nv = num_vertices(m);
  std::vector<int> parent(nv);
  for (std::size_t v = 0; v < nv; ++v) parent[v] = static_cast<int>(v);
  const auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) v = parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
    return v;
  };
  const auto over = [&](int v) { return res[static_cast<std::size_t>(v)] > tol; };
  for (std::size_t f = 0; f < num_faces(m); ++f) {
    const auto t = face(m, f);
    for (int j = 0; j < 3; ++j) {
      const int a = t[j], b = t[(j + 1) % 3];
      if (over(a) && over(b)) parent[static_cast<std::size_t>(find(a))] = find(b);
    }
  }
  std::vector<int> slot(nv, -1);
  std::vector<std::vector<int>> out;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!over(static_cast<int>(v))) continue;
    const int r = find(static_cast<int>(v));
    if (slot[static_cast<std::size_t>(r)] < 0) slot[static_cast<std::size_t>(r)] = static_cast<int>(out.size()), out.emplace_back();
    out[static_cast<std::size_t>(slot[static_cast<std::size_t>(r)])].push_back(static_cast<int>(v));
  }
  return out;
}

/// Radius of the largest ball (at most r_max) touching the design at p from outside along n without
/// entering it by more than `slack` (bisection on the closest-point distance of the ball's centre).
template <class S>
S reach_radius(const AabbTree<S>& design, const Vec3<S>& p, const Vec3<S>& n, S r_max, S slack) {
  const auto fits = [&](S r) { return std::sqrt(design.closest_point(p + r * n).sq_distance) >= r - slack; };
  if (fits(r_max)) return r_max;
  S lo = 0, hi = r_max;
  for (int it = 0; it < 12; ++it) {
    const S mid = S(0.5) * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

inline std::string rest_mm(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x);
  return b;
}

/// What the analysis of a region needs of the design, computed once.
template <class S>
struct RestContext {
  MatX3<S> normal_S;                    // vertex normals, scan frame
  std::vector<S> area;                  // per vertex
  Vec3<S> axis_S;                       // the bur axis (+z of the tooth frame)
  std::vector<Vec3<S>> margin_S;        // vertices of the design's boundary (the finishing line)
  std::vector<Vec3<S>> protection_S;    // the plan's protection points
  AabbTree<S> tree;                     // the design
  std::vector<S> umbrella;              // (mean of the face neighbours − p)·n per vertex: > 0 where concave
};

/// Where on the tooth a region lies, from its deepest vertex: near the finishing line, else by how its
/// normal faces the axis (occlusal ≥ 0.7, occluso-axial 0.3–0.7, axial below) and whether the surface
/// is concave there (its neighbours stand above its tangent plane).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
std::string rest_location(const M& m, const RestContext<S>& ctx, int v, S margin_band) {
  const Vec3<S> p = vertex(m, static_cast<std::size_t>(v));
  if (margin_band > 0)
    for (const auto& q : ctx.margin_S)
      if ((q - p).squaredNorm() <= margin_band * margin_band) return "margin";
  const Vec3<S> n = ctx.normal_S.row(v).transpose();
  const bool concave = ctx.umbrella[static_cast<std::size_t>(v)] > 0;
  const S up = n.dot(ctx.axis_S);
  if (up >= S(0.7)) return concave ? "occlusal fossa" : "occlusal slope";
  if (up >= S(0.3)) return "occluso-axial angle";
  return concave ? "axial groove" : "axial wall";
}

/// Why the bur leaves a region, and the narrowest reach radius of its deepest vertices.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
void rest_cause(const M& m, const RestContext<S>& ctx, const std::vector<S>& res, const CutterSpec& bur, const RestMaterialOptions<S>& opt,
                RestRegion<S>& r) {
  std::vector<int> core;
  for (int v : r.vertices)
    if (res[static_cast<std::size_t>(v)] >= S(0.5) * r.max_mm) core.push_back(v);
  std::sort(core.begin(), core.end(), [&](int a, int b) { return res[static_cast<std::size_t>(a)] > res[static_cast<std::size_t>(b)]; });
  if (core.size() > 16) core.resize(16);
  const S R = cutter_max_radius<S>(bur);
  S reach = R, under = 0, facing = 0, core_area = 0;
  for (int v : core) {
    const Vec3<S> n = ctx.normal_S.row(v).transpose();
    reach = std::min(reach, reach_radius(ctx.tree, Vec3<S>(vertex(m, static_cast<std::size_t>(v))), n, R, S(0.1) * opt.tolerance_mm));
    const S a = ctx.area[static_cast<std::size_t>(v)], up = n.dot(ctx.axis_S);
    core_area += a, under += up < S(-0.02) ? a : S(0), facing += a * up;
  }
  facing = core_area > 0 ? facing / core_area : S(0);
  r.concave_radius_mm = reach;
  const S pr = opt.protection_radius_mm >= 0 ? opt.protection_radius_mm : R + S(0.2);
  const bool flat_end = bur.kind == CutterKind::flat || bur.kind == CutterKind::taper_flat ||
                        (bur.kind == CutterKind::bull && bur.corner_radius_mm < bur.radius_mm);
  bool protected_here = false;
  for (const auto& q : ctx.protection_S) protected_here |= (q - r.deepest_S).squaredNorm() <= pr * pr;
  if (protected_here) {
    r.cause = RestCause::protection;
    r.reason = "left to protect a neighbour or the gingiva: the plan kept the bur off the design here";
  } else if (core_area > 0 && under >= S(0.5) * core_area) {
    r.cause = RestCause::undercut;
    r.reason = "an undercut from the insertion axis: no bur along this axis reaches it (change the design or the axis)";
  } else if (reach < opt.smallest_bur_radius_mm) {
    r.cause = RestCause::sharper_than_any_bur;
    r.reason = "a corner sharper than any bur (concave radius " + rest_mm(reach) + " mm): round the design's internal angles";
  } else if (reach < R - S(0.01)) {
    r.cause = RestCause::narrower_than_bur;
    r.reason = "narrower than the bur: concave radius " + rest_mm(reach) + " mm against the bur's " + rest_mm(R) + " mm; a bur of radius " +
               rest_mm(reach) + " mm or less reaches it";
  } else if (flat_end && facing > S(0.2) && facing < S(0.98)) {
    r.cause = RestCause::flat_end_on_slope;
    r.reason = "the flat end leaves a step on this slope: a round-end bur, or a finer step-over, reaches it";
  } else {
    r.cause = RestCause::between_passes;
    r.reason = "within this bur's reach: left between the plan's passes; a finer layer spacing or step-over clears it";
  }
}

/// The regions above the tolerance, each measured, placed and explained; largest maximum first.
template <TriangleMesh M, class S = mesh_scalar_t<M>>
std::vector<RestRegion<S>> rest_regions(const M& m, const RestContext<S>& ctx, const std::vector<S>& res, const CutterSpec& bur,
                                        const RestMaterialOptions<S>& opt) {
  std::vector<RestRegion<S>> out;
  for (auto& vs : rest_components(m, res, opt.tolerance_mm)) {
    RestRegion<S> r;
    r.vertices = std::move(vs);
    S weighted = 0;
    for (int v : r.vertices) {
      const S x = res[static_cast<std::size_t>(v)], a = ctx.area[static_cast<std::size_t>(v)];
      r.area_mm2 += a, weighted += a * x;
      if (x > r.max_mm) r.max_mm = x, r.deepest_vertex = v;
    }
    r.mean_mm = r.area_mm2 > 0 ? weighted / r.area_mm2 : r.max_mm;
    r.deepest_S = vertex(m, static_cast<std::size_t>(r.deepest_vertex));
    r.location = rest_location(m, ctx, r.deepest_vertex, opt.margin_band_mm);
    rest_cause(m, ctx, res, bur, opt, r);
    out.push_back(std::move(r));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.max_mm > b.max_mm; });
  return out;
}

template <TriangleMesh M, class S = mesh_scalar_t<M>>
RestContext<S> rest_context(const M& design_S, const Toolpath<S>& tp) {
  RestContext<S> ctx{MatX3<S>{}, {}, tp.axis_S(), {}, {}, AabbTree<S>(design_S), {}};
  vertex_normals_and_areas(design_S, ctx.normal_S, ctx.area);
  // The umbrella vector of each vertex: its face neighbours' mean (each neighbour once per shared face).
  const std::size_t nv = num_vertices(design_S);
  std::vector<Vec3<S>> sum(nv, Vec3<S>::Zero());
  std::vector<int> count(nv, 0);
  for (std::size_t f = 0; f < num_faces(design_S); ++f) {
    const auto t = face(design_S, f);
    for (int j = 0; j < 3; ++j)
      for (int k = 1; k < 3; ++k) sum[static_cast<std::size_t>(t[j])] += vertex(design_S, static_cast<std::size_t>(t[(j + k) % 3])), ++count[static_cast<std::size_t>(t[j])];
  }
  ctx.umbrella.assign(nv, S(0));
  for (std::size_t v = 0; v < nv; ++v)
    if (count[v] > 0) ctx.umbrella[v] = (sum[v] / S(count[v]) - vertex(design_S, v)).dot(ctx.normal_S.row(static_cast<Eigen::Index>(v)).transpose());
  const Topology topo = build_topology(design_S);
  for (const auto& loop : topo.boundary_loops)
    for (int v : loop) ctx.margin_S.push_back(vertex(design_S, static_cast<std::size_t>(v)));
  for (const auto& pp : tp.protection_points) ctx.protection_S.push_back(tp.p_S(pp.index));
  return ctx;
}

template <class S>
void check_rest_options(const RestMaterialOptions<S>& opt) {
  if (!(opt.tolerance_mm > 0) || !(opt.tolerance_mm <= S(5)))
    throw InputError("rest material: tolerance_mm must be in (0, 5] mm, got " + std::to_string(double(opt.tolerance_mm)));
  if (!(opt.sample_spacing_mm > 0) || !(opt.sample_spacing_mm <= S(0.5)))
    throw InputError("rest material: sample_spacing_mm must be in (0, 0.5] mm");
  if (!(opt.search_mm > opt.tolerance_mm) || !std::isfinite(opt.search_mm))
    throw InputError("rest material: search_mm must be finite and above the tolerance");
  if (!(opt.exact_above_mm >= 0) || !(opt.exact_above_mm < opt.tolerance_mm))
    throw InputError("rest material: exact_above_mm must be in [0, tolerance_mm)");
  if (!(opt.smallest_bur_radius_mm >= 0) || !(opt.margin_band_mm >= 0)) throw InputError("rest material: radii and bands must be >= 0");
}

}  // namespace detail

/// Rest material of a plan over its design (both in the scan frame), bounded by the unprepared tooth
/// `stock_S` when given (without it, every design vertex is taken to lie under material).
template <TriangleMesh M, class S = mesh_scalar_t<M>>
RestMaterial<S> rest_material(const M& design_S, const Toolpath<S>& tp, const RestMaterialOptions<S>& opt = {},
                              const detail::StockBound<S>* stock = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  detail::check_rest_options(opt);
  if (num_vertices(design_S) == 0 || num_faces(design_S) == 0) throw InputError("rest material: the design mesh is empty");
  validate_cutter_profile(tp.cutter);
  RestMaterial<S> out;
  out.tolerance_mm = opt.tolerance_mm;
  out.residual_mm = detail::residuals(design_S, tp, stock, opt);
  const auto ctx = detail::rest_context(design_S, tp);
  for (S a : ctx.area) out.design_area_mm2 += a;
  out.regions = detail::rest_regions(design_S, ctx, out.residual_mm, tp.cutter, opt);
  for (const auto& r : out.regions) out.rest_area_mm2 += r.area_mm2;
  for (S x : out.residual_mm) out.max_mm = std::max(out.max_mm, x);
  out.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

/// The same, bounded by the unprepared tooth (any closed or open mesh of it, scan frame).
template <TriangleMesh M, TriangleMesh K, class S = mesh_scalar_t<M>>
RestMaterial<S> rest_material(const M& design_S, const Toolpath<S>& tp, const K& stock_S, const RestMaterialOptions<S>& opt = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto stock = detail::stock_bound(stock_S);
  auto out = rest_material(design_S, tp, opt, &stock);
  out.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace toothprep
