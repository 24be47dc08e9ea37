#pragma once
/// \file
/// Private helpers of `plan_preparation`: the checks that refuse a plan within seconds, before any
/// contact query — a design far outside tooth size (with a hint when a unit scale would make it
/// tooth-sized) and a path whose estimated size exceeds the bound.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/mesh_traits.hpp"

namespace toothprep::planning::detail {

/// Largest side of the axis-aligned bounding box of the mesh (its frame), mm; 0 for no vertices.
template <TriangleMesh M>
double largest_extent(const M& mesh) {
  const std::size_t nv = toothprep::num_vertices(mesh);
  if (nv == 0) return 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = toothprep::vertex(mesh, i).template cast<double>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).maxCoeff();
}

/// Why a design `extent_mm` across cannot be a tooth (outside [lo, hi]), with the unit it looks like
/// when one of metres, centimetres, inches or micrometres scaled to millimetres lands in the range
/// (the nearest to 10 mm on a log scale); nullopt when it is in the range.
inline std::optional<std::string> size_problem(double extent_mm, double lo, double hi) {
  if (extent_mm >= lo && extent_mm <= hi && std::isfinite(extent_mm)) return std::nullopt;
  char buf[256];
  std::snprintf(buf, sizeof buf, "the design is %.4g mm across, far outside tooth size (%.3g to %.3g mm)", extent_mm, lo, hi);
  std::string why = buf;
  struct Unit {
    const char* name;
    double to_mm;
  };
  static constexpr std::array<Unit, 4> units{{{"metres", 1000.0}, {"centimetres", 10.0}, {"inches", 25.4}, {"micrometres", 0.001}}};
  const Unit* best = nullptr;
  double best_err = std::numeric_limits<double>::infinity();
  for (const auto& u : units) {
    const double e = extent_mm * u.to_mm;
    if (!(e >= lo && e <= hi)) continue;
    const double err = std::abs(std::log(e / 10.0));
    if (err < best_err) best_err = err, best = &u;
  }
  if (best && extent_mm > 0) {
    std::snprintf(buf, sizeof buf, ": the mesh looks like %s (scaled by %g it would be %.3g mm across); give it in millimetres", best->name,
                  best->to_mm, extent_mm * best->to_mm);
    why += buf;
  }
  return why;
}

/// Length of a closed polyline (rows x, y, z).
template <class S>
double loop_length(const MatX3<S>& P) {
  double L = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) L += double((P.row((i + 1) % P.rows()) - P.row(i)).norm());
  return L;
}

/// Area enclosed by a closed polyline's XY projection (absolute shoelace).
template <class S>
double loop_area_xy(const MatX3<S>& P) {
  double a = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Index j = (i + 1) % P.rows();
    a += double(P(i, 0)) * double(P(j, 1)) - double(P(j, 0)) * double(P(i, 1));
  }
  return std::abs(a) / 2;
}

}  // namespace toothprep::planning::detail
