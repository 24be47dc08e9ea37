#pragma once
/// \file
/// Stage 7 of `design_crown_preparation`: the report, measured on the designed mesh against the
/// unprepared tooth (closest points; in D, distances are frame-independent), and its warnings.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "toothprep/analysis/undercut_report.hpp"
#include "toothprep/design/crown_design.hpp"
#include "toothprep/design/detail/crown_frame.hpp"
#include "toothprep/design/detail/crown_margin.hpp"
#include "toothprep/design/detail/crown_occlusal.hpp"
#include "toothprep/design/detail/crown_walls.hpp"
#include "toothprep/mesh/face_geometry.hpp"

namespace toothprep::design::detail {

/// Fills the measured fields of `rep` (reductions, shoulder, convergence, tilt, undercut, stump,
/// outside vertices, thin points) for the mesh P (in D) built from `walls`.
template <class S>
void measure_crown_design(const CrownFrame& fr, const CrownMargin& mg, const CrownOcclusal& oc, const CrownWalls& walls, const TriMesh<double>& P,
                          const CrownDesignOptions<S>& opt, CrownDesignReport<S>& rep) {
  using std::numbers::pi;
  const std::vector<Profile>& prof = walls.prof;
  const std::vector<double>& zm = mg.zm;
  const int nt = fr.num_angles();
  const int L = int(prof[0].pts.size());
  const int n_sh = walls.n_sh;
  const double a_red = double(opt.axial_reduction_mm), w_sh = double(opt.shoulder_width_mm);
  const double min_wall = double(opt.min_wall_height_mm);
  const auto lateral = lateral_closest_point;
  const FaceGeometry<double> pg = face_geometry(P);
  {
    double mn = 1e300, sum = 0;
    int cnt = 0;
    double omn = 1e300, osum = 0, umn = 1e300;
    int ocnt = 0, raised = 0;
    double smn = 1e300, ssum = 0, smx = 0, stump = 1e300;
    for (int j = 0; j < nt; ++j) {
      const Profile& p = prof[std::size_t(j)];
      const double sw = p.pts[0].r - p.pts[std::size_t(p.wall_begin)].r;
      smn = std::min(smn, sw);
      smx = std::max(smx, sw);
      ssum += sw;
      for (int i = 0; i < L; ++i) {
        const P2& q = p.pts[std::size_t(i)];
        const Eigen::Vector3d x = fr.point(j, q.r, q.z);
        if (i > 0) {
          if (i >= p.wall_begin && i < p.occ_begin) stump = std::min(stump, q.r);
          const auto cp = fr.tree.closest_point(x);
          const double d = std::sqrt(cp.sq_distance);
          if ((x - cp.point).dot(fr.ug.N.row(cp.face).transpose()) > 1e-9 && d > 1e-6) {
            ++rep.outside_vertices;
            rep.max_outside_mm = std::max(rep.max_outside_mm, S(d));
          }
          // Closest points on the cervical cap (a cut, not enamel: faces turned > 60° downward) are
          // not reductions.
          const bool on_cap = fr.ug.N(cp.face, 2) < -0.5;
          if (i >= p.wall_begin && !on_cap && q.z - zm[std::size_t(j)] >= std::max(0.0, a_red - w_sh)) {
            if (lateral(x, cp.point, d)) {
              mn = std::min(mn, d);
              sum += d;
              ++cnt;
            } else {
              omn = std::min(omn, d);
              osum += d;
              ++ocnt;
              const double raw = oc.occ(x.x(), x.y());
              if (!std::isnan(raw) && raw < zm[std::size_t(j)] + min_wall - 1e-9) {
                ++raised;
              } else {
                umn = std::min(umn, d);
              }
            }
          }
          if (i >= p.wall_begin && i < p.occ_begin && q.r < double(opt.min_remaining_mm)) rep.thin_points_S.push_back((fr.X_SD * x).cast<S>());
        }
      }
    }
    {
      const double d = std::sqrt(fr.tree.closest_point(Eigen::Vector3d(0, 0, oc.apex_z)).sq_distance);
      omn = std::min(omn, d);
      osum += d;
      ++ocnt;
    }
    rep.min_axial_reduction_mm = S(cnt ? mn : 0);
    rep.mean_axial_reduction_mm = S(cnt ? sum / cnt : 0);
    rep.min_occlusal_reduction_mm = S(omn);
    rep.min_unraised_occlusal_reduction_mm = S(umn < 1e300 ? umn : omn);
    rep.raised_occlusal_fraction = S(double(raised) / ocnt);
    rep.mean_occlusal_reduction_mm = S(osum / ocnt);
    rep.min_shoulder_width_mm = S(smn);
    rep.max_shoulder_width_mm = S(smx);
    rep.mean_shoulder_width_mm = S(ssum / nt);
    rep.min_stump_radius_mm = S(stump);
    // Convergence measured on the wall vertices of opposite half-planes.
    double cmin = 1e300, cmax = 0, csum = 0;
    int ccnt = 0;
    auto half = [&](int j) {
      const Profile& p = prof[std::size_t(j)];
      const P2 &a = p.pts[std::size_t(p.wall_begin)], &b = p.pts[std::size_t(p.wall_end - 1)];
      return std::atan2(a.r - b.r, b.z - a.z);
    };
    for (int j = 0; j < nt / 2; ++j) {
      const double c = (half(j) + half(j + nt / 2)) * 180 / pi;
      cmin = std::min(cmin, c);
      cmax = std::max(cmax, c);
      csum += c;
      ++ccnt;
    }
    rep.convergence_deg = S(csum / ccnt);
    rep.min_convergence_deg = S(cmin);
    rep.max_convergence_deg = S(cmax);
    double tilt = 0;
    for (int j = 0; j < nt; ++j)
      for (int i = 0; i < n_sh; ++i)
        for (int s = 0; s < 2; ++s) {
          const Eigen::Index f = Eigen::Index(j) * (2 * (L - 1) + 1) + 2 * i + s;
          tilt = std::max(tilt, std::acos(std::clamp(pg.N.row(f).dot(Eigen::RowVector3d(0, 0, 1)), -1.0, 1.0)));
        }
    rep.max_shoulder_tilt_rad = S(tilt);
    const auto uc = undercut_report(P, pg, Eigen::Vector3d(0, 0, 1), UndercutOptions<double>{.tolerance_rad = 1e-6});
    rep.undercut_area_mm2 = S(uc.area_mm2);
  }
}

/// Appends the warnings of the failed checks to `rep.warnings` (in a fixed order).
template <class S>
void crown_design_warnings(const CrownDesignOptions<S>& opt, CrownDesignReport<S>& rep) {
  const double a_red = double(opt.axial_reduction_mm), o_red = double(opt.occlusal_reduction_mm);
  const double min_wall = double(opt.min_wall_height_mm);
  const auto num = [](double v) { return std::to_string(v); };
  if (rep.undercut_area_mm2 > 0) rep.warnings.push_back("undercut along the insertion axis: " + num(double(rep.undercut_area_mm2)) + " mm²");
  if (std::abs(double(rep.convergence_deg) - double(opt.convergence_deg)) > 1)
    rep.warnings.push_back("convergence " + num(double(rep.convergence_deg)) + "° differs from the requested " + num(double(opt.convergence_deg)) + "° by more than 1°");
  if (double(rep.min_axial_reduction_mm) < a_red - 1e-3)
    rep.warnings.push_back("axial reduction " + num(double(rep.min_axial_reduction_mm)) + " mm is below the requested " + num(a_red) + " mm");
  if (rep.raised_occlusal_fraction > 0)
    rep.warnings.push_back(num(100 * double(rep.raised_occlusal_fraction)) + "% of the occlusal samples are raised to keep a " + num(min_wall) + " mm axial wall above a high margin");
  if (double(rep.min_occlusal_reduction_mm) < o_red - 1e-3)
    rep.warnings.push_back("occlusal reduction " + num(double(rep.min_occlusal_reduction_mm)) + " mm is below the requested " + num(o_red) + " mm");
  if (rep.outside_vertices > 0) rep.warnings.push_back(std::to_string(rep.outside_vertices) + " prepared vertices lie outside the unprepared tooth");
  if (!rep.thin_points_S.empty())
    rep.warnings.push_back(std::to_string(rep.thin_points_S.size()) + " axial-wall points are closer than " + num(double(opt.min_remaining_mm)) + " mm to the long axis (thin remaining structure)");
  if (!opt.neighbours_S.empty() && rep.min_neighbour_clearance_mm < opt.neighbour_clearance_mm)
    rep.warnings.push_back("the finishing line's footprint comes within " + num(double(rep.min_neighbour_clearance_mm)) + " mm of a neighbour's (requested " + num(double(opt.neighbour_clearance_mm)) +
                           " mm; negative: overlap) even with the margin at the cervical end there: a bur kept inside it can touch the neighbour");
  if (rep.occlusal_clearance_mm < opt.min_remaining_mm)
    rep.warnings.push_back("the occlusal surface is only " + num(double(rep.occlusal_clearance_mm)) + " mm above the margin");
}

}  // namespace toothprep::design::detail
