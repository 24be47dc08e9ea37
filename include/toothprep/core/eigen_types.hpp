#pragma once
/// \file
/// Short names for the Eigen types used across the library.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace toothprep {

template <class S> using Vec2 = Eigen::Matrix<S, 2, 1>;
template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
/// #V×3 row-major vertex positions (numpy's default layout, so arrays map without copies).
template <class S> using MatX3 = Eigen::Matrix<S, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F×3 row-major vertex indices.
using MatX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// A rigid transform; X_AB maps coordinates in frame B to frame A.
template <class S> using Isometry3 = Eigen::Transform<S, 3, Eigen::Isometry>;

}  // namespace toothprep
