#pragma once
/// \file
/// Private: which faces of a FaceGeometry have a usable normal.

#include <cmath>
#include <cstddef>
#include <vector>

#include "toothprep/mesh/face_geometry.hpp"

namespace toothprep::analysis::detail {

/// A face is usable when its normal and area are finite, the normal is non-zero and the area is
/// positive. The normal is renormalised (callers may pass non-unit normals). Faces outside the
/// range of `g` (a FaceGeometry of another mesh) are unusable.
template <class S>
bool usable_normal(const FaceGeometry<S>& g, Eigen::Index f, Eigen::Vector3d& n) {
  if (f >= g.N.rows() || f >= g.A.size()) return false;
  n = g.N.row(f).transpose().template cast<double>();
  const double a = static_cast<double>(g.A(f));
  const double len = n.norm();
  if (!std::isfinite(len) || !(len > 1e-6) || !std::isfinite(a) || !(a > 0)) return false;
  n /= len;
  return true;
}

}  // namespace toothprep::analysis::detail
