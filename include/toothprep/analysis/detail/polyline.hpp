#pragma once
/// \file
/// Private helpers on closed polylines (#P×3, first point not repeated): vector area, perimeter,
/// length-weighted centroid and arc-length resampling. All accumulate in double.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "toothprep/core/eigen_types.hpp"

namespace toothprep::analysis::detail {

/// Newell's vector area of a closed polyline: its direction is the best-fit plane normal by the
/// right-hand rule along the point order, its norm the area enclosed in that plane (mm²). The
/// projection onto a unit vector u is the signed area enclosed in the plane normal to u.
template <class S>
Eigen::Vector3d vector_area(const MatX3<S>& P) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  const Eigen::Index n = P.rows();
  if (n < 3) return a;
  const Eigen::Vector3d o = P.row(0).transpose().template cast<double>();
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    const Eigen::Vector3d p = P.row(i).transpose().template cast<double>() - o;
    const Eigen::Vector3d q = P.row(i + 1).transpose().template cast<double>() - o;
    a += p.cross(q);
  }
  return 0.5 * a;
}

template <class S>
double perimeter(const MatX3<S>& P) {
  double L = 0;
  const Eigen::Index n = P.rows();
  for (Eigen::Index i = 0; i < n; ++i) L += (P.row((i + 1) % n) - P.row(i)).template cast<double>().norm();
  return L;
}

/// Centroid of the polyline as a curve (each segment weighted by its length); the vertex mean when
/// all segments have zero length.
template <class S>
Eigen::Vector3d curve_centroid(const MatX3<S>& P) {
  const Eigen::Index n = P.rows();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  if (n == 0) return c;
  double L = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d a = P.row(i).transpose().template cast<double>();
    const Eigen::Vector3d b = P.row((i + 1) % n).transpose().template cast<double>();
    const double l = (b - a).norm();
    c += l * 0.5 * (a + b);
    L += l;
  }
  if (L > 0) return c / L;
  return P.template cast<double>().colwise().mean().transpose();
}

/// Uniform arc-length resampling of a closed polyline starting at its first point: n = max(3,
/// round(L / spacing)) points, spaced L / n apart along the curve. Returns P unchanged when it
/// has fewer than two points or zero length.
template <class S>
MatX3<S> resample_closed(const MatX3<S>& P, double spacing) {
  const Eigen::Index n = P.rows();
  const double L = perimeter(P);
  if (n < 2 || !(L > 0) || !(spacing > 0)) return P;
  const auto m = static_cast<Eigen::Index>(std::max(3.0, std::round(L / spacing)));
  const double step = L / static_cast<double>(m);
  MatX3<S> out(m, 3);
  Eigen::Index seg = 0;
  double seg_start = 0;  // arc length at P[seg]
  double seg_len = (P.row(1) - P.row(0)).template cast<double>().norm();
  for (Eigen::Index k = 0; k < m; ++k) {
    const double s = step * static_cast<double>(k);
    while (seg < n - 1 && seg_start + seg_len < s) {
      seg_start += seg_len;
      ++seg;
      seg_len = (P.row((seg + 1) % n) - P.row(seg)).template cast<double>().norm();
    }
    const double t = seg_len > 0 ? std::clamp((s - seg_start) / seg_len, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d a = P.row(seg).transpose().template cast<double>();
    const Eigen::Vector3d b = P.row((seg + 1) % n).transpose().template cast<double>();
    out.row(k) = (a + t * (b - a)).template cast<S>().transpose();
  }
  return out;
}

/// Reverses a closed polyline in place, keeping its first point first.
template <class S>
void reverse_closed(MatX3<S>& P, std::vector<int>* ids = nullptr) {
  const Eigen::Index n = P.rows();
  for (Eigen::Index i = 1, j = n - 1; i < j; ++i, --j) P.row(i).swap(P.row(j));
  if (ids && ids->size() > 1) std::reverse(ids->begin() + 1, ids->end());
}

}  // namespace toothprep::analysis::detail
