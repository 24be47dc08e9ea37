#pragma once
/// \file
/// `find_clinical_crown`: tells a whole tooth (crown and roots, e.g. segmented from a CBCT) from a
/// crown cut from an intraoral scan, finds a whole tooth's cervical line (cemento-enamel junction,
/// CEJ) and cuts the tooth there, so that a crown preparation is designed on the crown only.
///
/// Whole tooth: a closed surface without a flat cervical cap (its largest planar region — faces
/// within 8° of one normal — under `max_cap_fraction` of the area) and elongated (its length along
/// the long axis ≥ `min_elongation` × the widest cross-section's equivalent diameter). A crown from a
/// segmented scan is open at the cervical end or capped flat there, and wider than tall (molars,
/// premolars) or much less elongated than a whole tooth.
///
/// Long axis: the direction of largest spread of the surface (area-weighted second moment), pointing
/// to the crown: the end whose half holds the widest cross-section.
///
/// Cervical line: the cross-section profile along the long axis (area A(d) at depth d from the
/// crown's top, every `slice_step_mm`; equivalent radius ρ = √(A/π), smoothed over three slices)
/// bulges to the crown's height of contour, narrows steeply over the crown's cervical third (enamel
/// ends there), then more gently along the root trunk and the roots. Below the height of contour and
/// above the furcation (the first section with two loops of at least `root_loop_fraction` of the
/// widest section) or, for a single root, above the depth where A falls under a quarter of its
/// maximum, the CEJ is the first depth below the steepest narrowing where the narrowing rate has
/// fallen half way to its lowest value further down (the knee of the profile) — provided the rate
/// drops by at least `min_slope_drop_per_mm`. Otherwise, on a multi-rooted tooth, the CEJ is put
/// `root_trunk_mm` above the furcation. The crown height must lie in [`min_crown_height_mm`,
/// `max_crown_height_mm`] and the CEJ at least 1 mm above the furcation; else no crown is found
/// (`found = false` with the reason). The cut is the plane across the long axis at the CEJ (the real
/// cervical line is scalloped by ~1 mm on molars: the margin, 0.5 mm above the cut, then lies on the
/// root surface interproximally).
///
/// Frames: the scan frame S of the input throughout; millimetres.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/design/detail/cross_section.hpp"
#include "toothprep/mesh/components.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep {

/// Whether the designer looks for a clinical crown: `automatic` cuts a whole tooth at its cervical
/// line and leaves a crown alone; `crown` never cuts; `whole_tooth` always looks for the cervical
/// line (and fails if there is none).
enum class ClinicalCrownMode { automatic, crown, whole_tooth };

template <class S>
struct ClinicalCrownOptions {
  ClinicalCrownMode mode = ClinicalCrownMode::automatic;
  S slice_step_mm = S(0.25);          ///< spacing of the cross-sections along the long axis
  S min_elongation = S(1.4);          ///< length / widest equivalent diameter of a whole tooth
  S max_cap_fraction = S(0.05);       ///< a planar region larger than this (fraction of the area) is a cervical cap
  S root_loop_fraction = S(0.08);     ///< a section loop this large (fraction of the widest section) is a root
  S min_slope_drop_per_mm = S(0.1);   ///< the knee must drop the narrowing rate dρ/dd by this much
  S min_crown_height_mm = S(4.5), max_crown_height_mm = S(12);
  S root_trunk_mm = S(3);             ///< CEJ above the furcation when the profile shows no knee
};

template <class S>
struct ClinicalCrown {
  bool whole_tooth = false;   ///< the input is a whole tooth (crown and roots)
  bool found = false;         ///< a whole tooth whose crown was cut at the cervical line
  std::string reason;         ///< why the input counts as a crown, or why no cervical line was found
  std::string method;         ///< how the CEJ was placed: "cervical constriction" or "furcation − root trunk"
  Vec3<S> long_axis_S = Vec3<S>::UnitZ();  ///< unit, toward the crown
  Vec3<S> cut_point_S = Vec3<S>::Zero();   ///< on the long axis, in the cut plane (normal = long axis)
  S tooth_length_mm = 0;       ///< along the long axis
  S crown_height_mm = 0;       ///< from the crown's top to the cut
  S height_of_contour_mm = 0;  ///< depth of the widest section below the top
  S furcation_depth_mm = std::numeric_limits<S>::quiet_NaN();  ///< depth of the first split section (NaN: one root)
  S max_section_area_mm2 = 0, cej_section_area_mm2 = 0;
  S elongation = 0;            ///< length / widest equivalent diameter
  S cap_fraction = 0;          ///< largest planar region / area
  int roots = 1;               ///< most loops of root size in one section
  TriMesh<S> crown_S;          ///< the part above the cut, open there (found = true)
};

namespace design::detail {

/// The fraction of the surface area in its largest planar region: the most area within 8° of one
/// face normal (of up to 400 evenly picked faces).
template <class S>
S largest_planar_fraction(const FaceGeometry<S>& g) {
  const Eigen::Index nf = g.N.rows();
  const Eigen::Index stride = std::max<Eigen::Index>(1, nf / 400);
  const S cos8 = S(std::cos(8 * std::numbers::pi / 180));
  S best = 0, total = g.A.sum();
  for (Eigen::Index i = 0; i < nf; i += stride) {
    S a = 0;
    for (Eigen::Index f = 0; f < nf; ++f)
      if (g.N.row(f).dot(g.N.row(i)) > cos8) a += g.A(f);
    best = std::max(best, a);
  }
  return total > 0 ? best / total : S(0);
}

/// The part of closed or open `mesh` at or above the plane through `p` with unit normal `n`, faces
/// crossing it split exactly on it (cut vertices shared between neighbouring faces, so the result is
/// manifold with its cut boundary on the plane). Vertices within 1e-7 mm of the plane are moved onto
/// its upper side first, by shifting the plane down, to avoid slivers.
template <class S>
TriMesh<S> clip_above(const TriMesh<S>& mesh, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  std::vector<double> h(static_cast<std::size_t>(mesh.V.rows()));
  double shift = 0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    bool near = false;
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      h[std::size_t(i)] = (mesh.V.row(i).transpose().template cast<double>() - p).dot(n) + shift;
      if (std::abs(h[std::size_t(i)]) < 1e-7) near = true;
    }
    if (!near) break;
    shift += 1e-6;
  }
  TriMesh<S> out;
  std::vector<Eigen::Matrix<S, 1, 3>> V;
  std::vector<int> remap(static_cast<std::size_t>(mesh.V.rows()), -1);
  std::map<std::pair<int, int>, int> cut;
  const auto keep = [&](int v) {
    int& r = remap[std::size_t(v)];
    if (r < 0) {
      r = int(V.size());
      V.push_back(mesh.V.row(v));
    }
    return r;
  };
  const auto on_edge = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    const auto it = cut.find({key.first, key.second});
    if (it != cut.end()) return it->second;
    const double ha = h[std::size_t(key.first)], hb = h[std::size_t(key.second)];
    const double u = ha / (ha - hb);
    const Eigen::Matrix<S, 1, 3> q = (mesh.V.row(key.first).template cast<double>() + u * (mesh.V.row(key.second).template cast<double>() - mesh.V.row(key.first).template cast<double>())).template cast<S>();
    const int id = int(V.size());
    V.push_back(q);
    cut.emplace(std::pair{key.first, key.second}, id);
    return id;
  };
  std::vector<std::array<int, 3>> F;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int v[3] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
    const bool up[3] = {h[std::size_t(v[0])] > 0, h[std::size_t(v[1])] > 0, h[std::size_t(v[2])] > 0};
    const int nu = int(up[0]) + int(up[1]) + int(up[2]);
    if (nu == 0) continue;
    if (nu == 3) {
      F.push_back({keep(v[0]), keep(v[1]), keep(v[2])});
      continue;
    }
    // Rotate so that the odd vertex is first.
    int s = 0;
    for (int k = 0; k < 3; ++k)
      if ((nu == 1) == up[k]) s = k;
    const int a = v[s], b = v[(s + 1) % 3], c = v[(s + 2) % 3];
    if (nu == 1) {  // a above, b and c below
      F.push_back({keep(a), on_edge(a, b), on_edge(c, a)});
    } else {  // a below, b and c above
      const int ab = on_edge(a, b), ca = on_edge(c, a);
      F.push_back({ab, keep(b), keep(c)});
      F.push_back({ab, keep(c), ca});
    }
  }
  out.V.resize(Eigen::Index(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) out.V.row(Eigen::Index(i)) = V[i];
  out.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) out.F.row(Eigen::Index(f)) << F[f][0], F[f][1], F[f][2];
  return out;
}

}  // namespace design::detail

/// Finds the clinical crown of `tooth_S` (see the file comment). A crown (open, capped or not
/// elongated) comes back with `whole_tooth = false` and no cut in `automatic` mode. Throws
/// InputError for a mesh with no area or bad options.
template <class S = double, TriangleMesh M>
ClinicalCrown<S> find_clinical_crown(const M& tooth_S, const ClinicalCrownOptions<S>& opt = {}) {
  if (!(opt.slice_step_mm > 0)) throw InputError("find_clinical_crown: slice_step_mm must be positive");
  if (!(opt.min_crown_height_mm > 0 && opt.max_crown_height_mm > opt.min_crown_height_mm))
    throw InputError("find_clinical_crown: the crown height range must be positive and non-empty");
  ClinicalCrown<S> cc;
  const TriMesh<S> m = to_trimesh<S>(tooth_S);
  const FaceGeometry<S> g = face_geometry(m);
  if (!(g.A.sum() > 0)) throw InputError("find_clinical_crown: the mesh has no area");
  if (opt.mode == ClinicalCrownMode::crown) {
    cc.reason = "treated as a crown (clinical crown search off)";
    return cc;
  }
  const bool forced = opt.mode == ClinicalCrownMode::whole_tooth;
  const Topology topo = build_topology(m);
  cc.cap_fraction = design::detail::largest_planar_fraction(g);
  if (!forced && !topo.boundary_loops.empty()) {
    cc.reason = "open surface: a crown cut from a scan";
    return cc;
  }
  if (!forced && cc.cap_fraction > opt.max_cap_fraction) {
    cc.reason = "a flat cervical cap (" + std::to_string(100 * double(cc.cap_fraction)) + " % of the surface): a crown cut from a scan";
    return cc;
  }
  // Long axis: largest spread of the area-weighted second moment.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  double area = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const double a = double(g.A(f));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d q = m.V.row(m.F(f, k)).transpose().template cast<double>();
      c += a / 3 * q;
      C += a / 3 * q * q.transpose();
    }
    area += a;
  }
  c /= area;
  C = C / area - c * c.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Vector3d z = es.eigenvectors().col(2);
  double lo = 1e300, hi = -1e300;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const double d = (m.V.row(i).transpose().template cast<double>() - c).dot(z);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  const double step = double(opt.slice_step_mm);
  const double L = hi - lo;
  if (!(L > 4 * step)) {
    cc.reason = "too short along its long axis for a cross-section profile";
    return cc;
  }
  // Sections from the top (hi) down; flip the axis if the widest one lies in the lower half.
  std::vector<double> hs;
  for (double d = step / 2; d < L; d += step) hs.push_back(hi - d);
  auto secs = design::detail::cross_sections(m, z, c, hs);
  std::size_t kmax = 0;
  for (std::size_t k = 0; k < secs.size(); ++k)
    if (secs[k].area_mm2 > secs[kmax].area_mm2) kmax = k;
  if (double(kmax) > 0.5 * double(secs.size())) {
    z = -z;
    std::swap(lo, hi);
    lo = -lo;
    hi = -hi;
    hs.clear();
    for (double d = step / 2; d < L; d += step) hs.push_back(hi - d);
    secs = design::detail::cross_sections(m, z, c, hs);
  }
  const std::size_t n = secs.size();
  std::vector<double> A(n), rho(n), sm(n), depth(n);
  for (std::size_t k = 0; k < n; ++k) {
    A[k] = std::max(0.0, secs[k].area_mm2);
    rho[k] = std::sqrt(A[k] / std::numbers::pi);
    depth[k] = hi - hs[k];
  }
  for (std::size_t k = 0; k < n; ++k) sm[k] = k == 0 || k + 1 == n ? rho[k] : (rho[k - 1] + rho[k] + rho[k + 1]) / 3;
  std::size_t k_hc = 0;
  for (std::size_t k = 0; k < n && depth[k] <= 0.5 * L; ++k)
    if (A[k] > A[k_hc]) k_hc = k;
  const double a_max = A[k_hc];
  cc.long_axis_S = z.cast<S>();
  cc.tooth_length_mm = S(L);
  cc.max_section_area_mm2 = S(a_max);
  cc.height_of_contour_mm = S(depth[k_hc]);
  cc.elongation = S(L / (2 * std::sqrt(a_max / std::numbers::pi)));
  if (!forced && cc.elongation < opt.min_elongation) {
    cc.reason = "not elongated like a whole tooth (length " + std::to_string(L) + " mm = " + std::to_string(double(cc.elongation)) + " × its widest section's diameter)";
    return cc;
  }
  cc.whole_tooth = true;
  // Furcation and the end of the search window.
  const double root_area = double(opt.root_loop_fraction) * a_max;
  std::size_t k_f = n, k_end = n - 1;
  for (std::size_t k = k_hc + 1; k < n; ++k) {
    cc.roots = std::max(cc.roots, secs[k].loops(root_area));
    if (k_f == n && secs[k].loops(root_area) >= 2) k_f = k;
  }
  if (k_f < n) {
    k_end = k_f;
    cc.furcation_depth_mm = S(depth[k_f]);
  } else {
    for (std::size_t k = k_hc + 1; k < n; ++k)
      if (A[k] < 0.25 * a_max) { k_end = k; break; }
  }
  // Narrowing rate dρ/dd on the smoothed profile, and the knee below its maximum.
  std::vector<double> s(n, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) s[k] = (sm[k - 1] - sm[k + 1]) / (2 * step);
  std::size_t k_cej = n;
  std::size_t k_s = k_hc + 1;
  for (std::size_t k = k_hc + 1; k < k_end; ++k)
    if (s[k] > s[k_s]) k_s = k;
  if (k_s + 1 < k_end) {
    double s_lo = 1e300;
    for (std::size_t k = k_s + 1; k < k_end; ++k) s_lo = std::min(s_lo, s[k]);
    if (s[k_s] - s_lo >= double(opt.min_slope_drop_per_mm)) {
      const double half = (s[k_s] + s_lo) / 2;
      for (std::size_t k = k_s + 1; k < k_end; ++k)
        if (s[k] <= half) { k_cej = k; break; }
    }
  }
  double d_cej = k_cej < n ? depth[k_cej] : -1;
  const auto acceptable = [&](double d) {
    return d >= double(opt.min_crown_height_mm) && d <= double(opt.max_crown_height_mm) && (k_f == n || depth[k_f] - d >= 1.0);
  };
  cc.method = "cervical constriction";
  if (!(d_cej > 0 && acceptable(d_cej))) {
    const double d_trunk = k_f < n ? depth[k_f] - double(opt.root_trunk_mm) : -1;
    if (k_f < n && acceptable(d_trunk)) {
      d_cej = d_trunk;
      cc.method = "furcation − root trunk";
    } else {
      cc.reason = "no cervical line found: the cross-section profile shows no constriction below the crown's height of contour" +
                  std::string(k_cej < n ? " giving a crown height in [" + std::to_string(double(opt.min_crown_height_mm)) + ", " + std::to_string(double(opt.max_crown_height_mm)) + "] mm (found " + std::to_string(d_cej) + " mm)" : "") +
                  (k_f < n ? ", nor a furcation " + std::to_string(depth[k_f]) + " mm deep leaving room for a root trunk" : "");
      return cc;
    }
  }
  cc.crown_height_mm = S(d_cej);
  {
    const std::size_t k = std::min(n - 1, static_cast<std::size_t>(std::max(0.0, std::round((d_cej - step / 2) / step))));
    cc.cej_section_area_mm2 = S(A[k]);
  }
  const Eigen::Vector3d p = c + (hi - d_cej) * z;
  cc.cut_point_S = p.cast<S>();
  TriMesh<S> cut = design::detail::clip_above(m, p, z);
  auto comps = split_components<S>(cut, 1);
  if (comps.empty()) {
    cc.reason = "nothing left above the cervical line";
    return cc;
  }
  std::size_t big = 0;
  for (std::size_t i = 1; i < comps.size(); ++i)
    if (comps[i].mesh.F.rows() > comps[big].mesh.F.rows()) big = i;
  cc.crown_S = std::move(comps[big].mesh);
  cc.found = true;
  return cc;
}

}  // namespace toothprep
