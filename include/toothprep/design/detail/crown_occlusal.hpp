#pragma once
/// \file
/// Stage 4 of `design_crown_preparation`: the occlusal (incisal) surface. The unprepared top is
/// sampled as a height field by vertical rays (faces flatter than 60° only) and offset exactly by the
/// occlusal reduction (+ safety) as the lower envelope of spheres; it is held `min_wall_height_mm`
/// above the margin where a high margin meets a low marginal ridge.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "toothprep/design/crown_design.hpp"
#include "toothprep/design/detail/crown_frame.hpp"
#include "toothprep/design/detail/crown_margin.hpp"

namespace toothprep::design::detail {

/// Bilinear height field over a regular grid; NaN marks cells with no sample.
struct HeightField {
  double x0 = 0, y0 = 0, h = 1;
  int nx = 0, ny = 0;
  std::vector<double> z;
  double at(int i, int j) const { return z[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i)]; }
  /// Interpolated value; NaN corners are ignored (weights renormalised); NaN if all four are.
  double operator()(double x, double y) const {
    const double u = (x - x0) / h, v = (y - y0) / h;
    const int i = std::clamp(static_cast<int>(std::floor(u)), 0, nx - 2), j = std::clamp(static_cast<int>(std::floor(v)), 0, ny - 2);
    const double fu = std::clamp(u - i, 0.0, 1.0), fv = std::clamp(v - j, 0.0, 1.0);
    const double w[4] = {(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv};
    const double s[4] = {at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)};
    double acc = 0, ws = 0;
    for (int k = 0; k < 4; ++k)
      if (!std::isnan(s[k])) { acc += w[k] * s[k]; ws += w[k]; }
    return ws > 1e-9 ? acc / ws : std::numeric_limits<double>::quiet_NaN();
  }
};

/// The occlusal surface of the design in D.
struct CrownOcclusal {
  HeightField top;            ///< the unprepared top (faces flatter than 60°)
  HeightField occ;            ///< its inward offset by the occlusal reduction + safety
  std::vector<double> th, zm; ///< the half-planes and margin heights it is held above
  double min_wall = 0;        ///< `min_wall_height_mm`
  double apex_z = 0;          ///< the surface's height on the axis (the apex of the mesh fan)
  double clearance_mm = 0;    ///< apex_z above the highest margin point
  std::string failure;        ///< non-empty: no occlusal surface (the design's reason)

  /// The design's occlusal height in half-plane j at radius r: the offset surface, held
  /// `min_wall` above the margin; +inf where the height field has no sample.
  double z(int j, double r) const {
    const double v = occ(r * std::cos(th[std::size_t(j)]), r * std::sin(th[std::size_t(j)]));
    return std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(v, zm[std::size_t(j)] + min_wall);
  }
};

/// Occlusal stage (docs/design.md, Construction 3).
template <class S>
CrownOcclusal design_occlusal(const CrownFrame& fr, const CrownMargin& mg, const CrownDesignOptions<S>& opt) {
  CrownOcclusal oc;
  HeightField &top = oc.top, &occ = oc.occ;
  const double rmax = fr.rmax, zmax = fr.zmax;
  const double o_red = double(opt.occlusal_reduction_mm), safety = double(opt.safety_mm);
  {
    const double h = double(opt.grid_step_mm);
    top.h = h;
    top.x0 = top.y0 = -rmax - h;
    top.nx = top.ny = static_cast<int>(std::ceil(2 * (rmax + h) / h)) + 1;
    top.z.assign(std::size_t(top.nx) * std::size_t(top.ny), std::numeric_limits<double>::quiet_NaN());
    for (int j = 0; j < top.ny; ++j)
      for (int i = 0; i < top.nx; ++i) {
        const auto hit = fr.tree.ray(Eigen::Vector3d(top.x0 + i * h, top.y0 + j * h, zmax + 1), Eigen::Vector3d(0, 0, -1), zmax + 2);
        // Only the occlusal table counts (faces flatter than 60° to the axis); the steep sides are the
        // axial walls' business.
        if (hit.hit && std::abs(fr.ug.N(hit.face, 2)) >= 0.5) top.z[std::size_t(j) * std::size_t(top.nx) + std::size_t(i)] = zmax + 1 - hit.t;
      }
    occ = top;
    const double od = o_red + safety;
    const int k = static_cast<int>(std::ceil(od / h));
    for (int j = 0; j < top.ny; ++j)
      for (int i = 0; i < top.nx; ++i) {
        double best = std::numeric_limits<double>::quiet_NaN();
        for (int b = std::max(0, j - k); b <= std::min(top.ny - 1, j + k); ++b)
          for (int a = std::max(0, i - k); a <= std::min(top.nx - 1, i + k); ++a) {
            const double q = top.at(a, b);
            if (std::isnan(q)) continue;
            const double d2 = h * h * double((a - i) * (a - i) + (b - j) * (b - j));
            if (d2 > od * od) continue;
            const double c = q - std::sqrt(od * od - d2);
            if (!(c >= best)) best = c;  // NaN-aware min
          }
        occ.z[std::size_t(j) * std::size_t(occ.nx) + std::size_t(i)] = best;
      }
  }
  // Low (interproximal) stretches of a scalloped margin keep at least `min_wall_height_mm` of axial
  // wall: the occlusal surface is raised there (less occlusal reduction, reported).
  oc.th = fr.th;
  oc.zm = mg.zm;
  oc.min_wall = double(opt.min_wall_height_mm);
  oc.apex_z = std::max(occ(0, 0), mg.zm_max + oc.min_wall);
  if (std::isnan(oc.apex_z)) {
    oc.failure = "the insertion axis does not pass through the occlusal surface";
    return oc;
  }
  oc.clearance_mm = oc.apex_z - mg.zm_max;
  return oc;
}

}  // namespace toothprep::design::detail
