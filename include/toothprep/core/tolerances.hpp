#pragma once
/// \file
/// Explicit tolerances passed down to kernels; there is no global epsilon.

#include <limits>

namespace toothprep {

/// Geometric tolerances in millimetres. Defaults suit teeth (about 10 mm across) in double precision;
/// `for_scalar<float>()` widens them to what single precision can resolve on such coordinates.
template <class S>
struct Tolerances {
  S length_mm = S(1e-9);     ///< two points closer than this are the same point
  S parameter = S(1e-12);    ///< slack on barycentric and path parameters in [0, 1]
  S angle_rad = S(1e-12);    ///< directions closer than this are parallel

  static constexpr Tolerances for_scalar() {
    if constexpr (std::numeric_limits<S>::digits < 30) {
      return Tolerances{S(1e-4), S(1e-5), S(1e-5)};
    } else {
      return Tolerances{};
    }
  }
};

}  // namespace toothprep
