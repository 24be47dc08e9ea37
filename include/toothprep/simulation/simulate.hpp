#pragma once
/// \file
/// The whole simulation in one call: build the stock, sweep the plan, check the neighbours, extract the
/// prepared surface. Run time is for the caller to measure (the library does not time itself).

#include <optional>
#include <vector>

#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/planning/toolpath.hpp"
#include "toothprep/simulation/dexel_stock.hpp"
#include "toothprep/simulation/dexel_surface.hpp"
#include "toothprep/simulation/removal.hpp"

namespace toothprep::simulation {

template <class S>
struct SimulationOptions {
  S resolution_mm = S(0.02);        ///< dexel spacing, mm
  S margin_mm = S(-1);              ///< empty border of the grid; < 0: two spacings
  S sweep_tolerance_mm = S(-1);     ///< see RemovalOptions; < 0: resolution / 10
  int threads = 0;                  ///< 0: hardware concurrency; results do not depend on it
  bool extract_surface = true;      ///< build `prepared_T` (skip for volume-only studies)
};

template <class S>
struct SimulationResult {
  DexelVolume<S> volume;            ///< the simulated prepared stock (tooth frame)
  TriMesh<S> prepared_T;            ///< its surface, tooth frame, outward oriented, closed
  RemovalResult<S> removal;         ///< per-point and per-stage removal, rates, neighbour intersection
  S stock_volume_mm3 = 0;           ///< before cutting (z-dexel volume)
  S prepared_volume_mm3 = 0;        ///< after cutting
  /// Prepared surface in the scan frame (X_ST · prepared_T).
  TriMesh<S> prepared_S(const Toolpath<S>& path) const { return transformed(prepared_T, path.X_ST); }
};

namespace detail {

template <class S>
Eigen::AlignedBox<S, 3> swept_bounds(const Toolpath<S>& path) {
  Eigen::AlignedBox<S, 3> b;
  for (const auto& p : path.points) b.extend(p.p_T);
  if (b.isEmpty()) return b;
  const S R = cutter_max_radius<S>(path.cutter), L = S(path.cutter.flute_length_mm);
  b.min() -= Vec3<S>(R, R, S(0));
  b.max() += Vec3<S>(R, R, L);
  return b;
}

template <class S>
SimulationResult<S> run(DexelVolume<S> stock, const Toolpath<S>& path, const std::vector<TriMesh<S>>& neighbours_S,
                        const SimulationOptions<S>& opt) {
  SimulationResult<S> res;
  res.stock_volume_mm3 = stock.volume_mm3();
  std::optional<DexelVolume<S>> nb;
  const auto swept = swept_bounds(path);
  if (!neighbours_S.empty() && !swept.isEmpty()) {
    const Isometry3<S> X_TS = path.X_ST.inverse();
    TriMesh<S> all;
    for (const auto& n : neighbours_S) all = concatenate(all, transformed(n, X_TS));
    Eigen::AlignedBox<S, 3> nbox;
    for (Eigen::Index i = 0; i < all.V.rows(); ++i) nbox.extend(Vec3<S>(all.V.row(i).transpose()));
    const auto region = nbox.intersection(swept);
    if (!region.isEmpty() && all.F.rows() > 0) {
      StockOptions<S> so{.resolution_mm = opt.resolution_mm, .margin_mm = S(0), .tri_dexel = false,
                         .region_T = region, .threads = opt.threads};
      nb = make_mesh_stock(all, so);
    }
  }
  RemovalOptions<S> ro{.sweep_tolerance_mm = opt.sweep_tolerance_mm, .threads = opt.threads};
  res.removal = sweep_toolpath(stock, path, ro, nb ? &*nb : nullptr);
  res.removal.neighbours_checked = !neighbours_S.empty();
  res.prepared_volume_mm3 = stock.volume_mm3();
  if (opt.extract_surface) res.prepared_T = extract_surface(stock, SurfaceOptions{.threads = opt.threads});
  res.volume = std::move(stock);
  return res;
}

}  // namespace detail

/// Simulates `path` on the unprepared tooth `stock_S` (a closed mesh in the scan frame, e.g. the
/// phantom's `unprepared`) and checks the swept bur against `neighbours_S` (closed meshes, scan frame;
/// empty: not checked). Everything is computed in the tooth frame `path.X_ST`.
template <class S, TriangleMesh M>
SimulationResult<S> simulate_preparation(const Toolpath<S>& path, const M& stock_S,
                                         const std::vector<TriMesh<S>>& neighbours_S = {},
                                         const SimulationOptions<S>& opt = {}) {
  const TriMesh<S> stock_T = transformed(to_trimesh<S>(stock_S), Isometry3<S>(path.X_ST.inverse()));
  StockOptions<S> so{.resolution_mm = opt.resolution_mm, .margin_mm = opt.margin_mm, .threads = opt.threads};
  return detail::run(make_mesh_stock(stock_T, so), path, neighbours_S, opt);
}

/// Simulates `path` on a box stock given in the tooth frame (e.g. the design's bounds plus a margin).
template <class S>
SimulationResult<S> simulate_preparation_box(const Toolpath<S>& path, const Eigen::AlignedBox<S, 3>& box_T,
                                             const std::vector<TriMesh<S>>& neighbours_S = {},
                                             const SimulationOptions<S>& opt = {}) {
  StockOptions<S> so{.resolution_mm = opt.resolution_mm, .margin_mm = opt.margin_mm};
  return detail::run(make_box_stock(box_T, so), path, neighbours_S, opt);
}

}  // namespace toothprep::simulation
