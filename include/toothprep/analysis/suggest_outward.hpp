#pragma once
/// \file
/// A suggested outward direction for the tooth frame (out of the mouth: buccal for posterior teeth,
/// labial for anterior), read from an intraoral scan with neighbouring teeth. The paper picks it by
/// hand in a GUI; this suggestion is what such a GUI would pre-select, and the user can override it
/// (`tooth_frame` records which was used).
///
/// Method, in the plane normal to the tool axis z:
/// 1. The target's centre c (vertex mean of the prepared tooth) and outline radius r(φ) (the
///    prepared tooth's largest radius in each 10° sector around c).
/// 2. Neighbour crown samples: scan faces facing up (normal within `max_occlusal_tilt_rad` of z),
///    at crown height (above `min_crown_height` of the prepared tooth's height over its lowest
///    point), outside the target (horizontal distance > r(φ) + `exclusion_mm`) and within
///    `reach_mm` of its outline. Gingiva (lower), the target itself (inside) and the cheek (steep)
///    drop out.
/// 3. The mesiodistal direction m: the principal direction of the samples' area-weighted positions;
///    they split into two sides (neighbour centroids n₊, n₋) and m = n₊ − n₋. With one side only
///    (the last tooth of a scan), m = n₊ − c.
/// 4. The side. Two cues, each in [−1, 1] along p = z × m:
///    - arch convexity: a dental arch curves around the tongue, so the target stands on the outer
///      side of the chord through its neighbours, by a = (c₀ − (n₊+n₋)/2)·p' (a sagitta of 2–3 mm for
///      posterior teeth): e_arch = sign(a)·tanh(max(0, |a| − `arch_deadband_mm`) / `arch_scale_mm`),
///      c₀ the cervical centre (mean of the prepared tooth's boundary loop, where it stands in the arch),
///      p' = p made orthogonal to the neighbours' own up direction (their occlusal samples' mean
///      normal), so a target tipped against its neighbours does not fake an arch;
///    - the open side: steep soft tissue (cheek, lips, tongue) scanned beside the target (not towards
///      the neighbours) and facing it closes the mouth in every direction but the way out; the side
///      with less of it is outward: e_open = (A₋ − A₊)/(A₊ + A₋) · min(1, (A₊ + A₋)/`tissue_area_mm2`),
///      A± the areas on the ±p sides (this is how phantom::make_phantom models the cheek: a sheet
///      round the teeth with a window out of the mouth).
///    outward = sign(e_arch + e_open) · p, confidence = min(1, |e_arch + e_open|).
/// `found` is false (with a reason) when there are no neighbour samples or no cue at all; the
/// mesiodistal direction is still filled in when neighbours were found.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "toothprep/analysis/detail/sphere.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/mesh_traits.hpp"
#include "toothprep/mesh/topology.hpp"

namespace toothprep {

template <class S>
struct SuggestOutwardOptions {
  S max_occlusal_tilt_rad = S(50.0 * std::numbers::pi / 180.0);  ///< neighbour samples face up within this
  S min_crown_height = S(0.4);   ///< fraction of the prepared tooth's height above its lowest point
  S exclusion_mm = S(1.5);       ///< samples closer than this to the target's outline are the target
  S reach_mm = S(12.0);          ///< neighbours are sought this far beyond the outline
  S arch_deadband_mm = S(0.6);   ///< arch offsets below this are crown asymmetry, not arch (no cue)
  S arch_scale_mm = S(1.0);      ///< offset beyond the dead band giving e_arch = tanh(1)
  S tissue_area_mm2 = S(20.0);   ///< steep soft-tissue area at which the open-side cue saturates
};

template <class S>
struct OutwardSuggestion {
  bool found = false;
  Vec3<S> outward_S = Vec3<S>::Zero();      ///< unit, orthogonal to the axis, scan frame
  S confidence = S(0);                      ///< in [0, 1]; below about 0.3 ask the user
  Vec3<S> mesiodistal_S = Vec3<S>::Zero();  ///< unit, orthogonal to the axis; = outward × axis (the
                                            ///< tooth frame's x) when found, else of arbitrary sign
  std::vector<Vec3<S>> neighbour_centroids_S;  ///< one or two, scan frame
  S arch_offset_mm = S(0);                  ///< (c − (n₊+n₋)/2)·outward; > 0 on a convex arch
  S arch_cue = S(0), open_side_cue = S(0);  ///< the two cues along the chosen outward (each in [−1, 1])
  std::string reason;                       ///< why nothing was found, or which cue decided
};

/// Suggests the outward direction of the tooth whose preparation is `prepared`, from `scan`
/// (the intraoral scan with neighbouring teeth, gingiva and possibly cheek; same frame, mm).
/// \throws InputError if the axis is zero or non-finite or the prepared tooth has no vertex.
template <TriangleMesh M, TriangleMesh M2, class S = mesh_scalar_t<M>>
OutwardSuggestion<S> suggest_outward(const M& prepared, const M2& scan, const Vec3<S>& axis,
                                     const SuggestOutwardOptions<S>& opt = {}) {
  const Eigen::Vector3d z0 = axis.template cast<double>();
  if (!(z0.norm() > 0) || !z0.allFinite()) throw InputError("suggest_outward: the axis must be a finite, non-zero vector");
  const Eigen::Vector3d z = z0.normalized();
  Eigen::Vector3d e1, e2;
  analysis::detail::tangent_basis(z, e1, e2);
  const std::size_t nv = num_vertices(prepared);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::size_t count = 0;
  double zlo = std::numeric_limits<double>::infinity(), zhi = -zlo;
  for (std::size_t v = 0; v < nv; ++v) {
    const Eigen::Vector3d p = vertex(prepared, v).template cast<double>();
    if (!p.allFinite()) continue;
    c += p;
    ++count;
    zlo = std::min(zlo, z.dot(p));
    zhi = std::max(zhi, z.dot(p));
  }
  if (count == 0) throw InputError("suggest_outward: the prepared tooth has no finite vertex");
  c /= static_cast<double>(count);
  // The cervical centre (mean of the longest boundary loop, i.e. the finishing line): where the
  // tooth stands in the arch even when its crown is tipped.
  Eigen::Vector3d cervical = c;
  {
    const Topology topo = build_topology(prepared);
    std::size_t best = 0;
    for (std::size_t i = 0; i < topo.boundary_loops.size(); ++i)
      if (topo.boundary_loops[i].size() > topo.boundary_loops[best].size()) best = i;
    if (!topo.boundary_loops.empty()) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int v : topo.boundary_loops[best]) sum += vertex(prepared, static_cast<std::size_t>(v)).template cast<double>();
      if (sum.allFinite()) cervical = sum / static_cast<double>(topo.boundary_loops[best].size());
    }
  }
  auto planar = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(e1.dot(p - c), e2.dot(p - c)); };
  constexpr int sectors = 36;
  std::vector<double> rmax(sectors, 0.0);
  auto sector = [&](const Eigen::Vector2d& d) {
    double a = std::atan2(d.y(), d.x());
    if (a < 0) a += 2 * std::numbers::pi;
    return std::min(sectors - 1, static_cast<int>(a / (2 * std::numbers::pi) * sectors));
  };
  for (std::size_t v = 0; v < nv; ++v) {
    const Eigen::Vector3d p = vertex(prepared, v).template cast<double>();
    if (!p.allFinite()) continue;
    const Eigen::Vector2d d = planar(p);
    auto& r = rmax[static_cast<std::size_t>(sector(d))];
    r = std::max(r, d.norm());
  }
  {  // fill sectors without vertices with their neighbours' maximum
    std::vector<double> filled = rmax;
    for (int s = 0; s < sectors; ++s)
      if (rmax[static_cast<std::size_t>(s)] == 0)
        filled[static_cast<std::size_t>(s)] = std::max(rmax[static_cast<std::size_t>((s + 1) % sectors)], rmax[static_cast<std::size_t>((s + sectors - 1) % sectors)]);
    rmax = filled;
  }

  struct Sample { Eigen::Vector2d d; Eigen::Vector3d p, n; double a; };
  std::vector<Sample> crown, steep;
  const double cos_tilt = std::cos(static_cast<double>(opt.max_occlusal_tilt_rad));
  const double hmin = zlo + static_cast<double>(opt.min_crown_height) * (zhi - zlo);
  const double excl = static_cast<double>(opt.exclusion_mm), reach = static_cast<double>(opt.reach_mm);
  const std::size_t nf = num_faces(scan), nsv = num_vertices(scan);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = face(scan, f);
    bool ok = true;
    for (int v : t) ok = ok && v >= 0 && static_cast<std::size_t>(v) < nsv;
    if (!ok) continue;
    const Eigen::Vector3d a = vertex(scan, static_cast<std::size_t>(t[0])).template cast<double>();
    const Eigen::Vector3d b = vertex(scan, static_cast<std::size_t>(t[1])).template cast<double>();
    const Eigen::Vector3d cc = vertex(scan, static_cast<std::size_t>(t[2])).template cast<double>();
    const Eigen::Vector3d cr = (b - a).cross(cc - a);
    const double area = 0.5 * cr.norm();
    if (!(area > 0) || !std::isfinite(area)) continue;
    const Eigen::Vector3d n = cr / (2 * area), p = (a + b + cc) / 3.0;
    const Eigen::Vector2d d = planar(p);
    const double rho = d.norm(), rout = rmax[static_cast<std::size_t>(sector(d))];
    if (rho < rout + excl || rho > rout + excl + reach) continue;
    if (n.dot(z) >= cos_tilt && z.dot(p) >= hmin) crown.push_back({d, p, n, area});
    else if (std::abs(n.dot(z)) < 0.5) steep.push_back({d, p, n, area});
  }
  OutwardSuggestion<S> res;
  double W = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& s : crown) { W += s.a; mean += s.a * s.d; }
  if (!(W > 1e-6)) {
    res.reason = "no neighbouring teeth found in the scan around the prepared tooth";
    return res;
  }
  mean /= W;
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const auto& s : crown) C += s.a * (s.d - mean) * (s.d - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
  Eigen::Vector2d m = es.eigenvectors().col(1);
  // Sides relative to the target (not the samples' mean): neighbours lie on either side of c.
  double Wp = 0, Wm = 0;
  Eigen::Vector3d np = Eigen::Vector3d::Zero(), nm = Eigen::Vector3d::Zero();
  for (const auto& s : crown) {
    if (s.d.dot(m) >= 0) { Wp += s.a; np += s.a * s.p; } else { Wm += s.a; nm += s.a * s.p; }
  }
  const double minor = 0.1 * W;
  bool two = Wp >= minor && Wm >= minor;
  if (two) {
    np /= Wp; nm /= Wm;
    m = (planar(np) - planar(nm)).normalized();
    res.neighbour_centroids_S = {nm.cast<S>(), np.cast<S>()};
  } else {
    const Eigen::Vector3d one = Wp >= Wm ? Eigen::Vector3d(np / Wp) : Eigen::Vector3d(nm / Wm);
    m = planar(one).normalized();
    res.neighbour_centroids_S = {one.cast<S>()};
  }
  const Eigen::Vector2d perp(-m.y(), m.x());
  const Eigen::Vector3d m3 = m.x() * e1 + m.y() * e2, p3 = perp.x() * e1 + perp.y() * e2;
  double e_arch = 0, arch = 0;
  if (two) {
    // Measure the offset in the neighbours' own horizontal plane (normal: their occlusal surfaces'
    // mean normal): a target tipped against its neighbours would otherwise shift the chord by
    // (height difference)·tan(tip).
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    for (const auto& s : crown) up += s.a * s.n;
    up = up.norm() > 0 ? Eigen::Vector3d(up.normalized()) : z;
    if (up.dot(z) < std::cos(40.0 * std::numbers::pi / 180.0)) up = z;
    Eigen::Vector3d across = p3 - p3.dot(up) * up;
    across = across.norm() > 0 ? Eigen::Vector3d(across.normalized()) : p3;
    arch = (cervical - 0.5 * (np + nm)).dot(across);
    const double excess = std::max(0.0, std::abs(arch) - static_cast<double>(opt.arch_deadband_mm));
    e_arch = std::copysign(std::tanh(excess / static_cast<double>(opt.arch_scale_mm)), arch);
  }
  // Steep soft tissue beside the target facing it (not in the neighbours' direction).
  double Ap = 0, Am = 0;
  const double half = std::max(rmax[static_cast<std::size_t>(sector(m))], rmax[static_cast<std::size_t>(sector(-m))]) + excl;
  const double side_p = rmax[static_cast<std::size_t>(sector(perp))] + excl, side_m = rmax[static_cast<std::size_t>(sector(-perp))] + excl;
  for (const auto& s : steep) {
    const double along = std::abs(s.d.dot(m)), across = s.d.dot(perp);
    // Beside the target (not towards the neighbours) and beyond its outline across the arch.
    if (along > half || (across >= 0 ? across < side_p : -across < side_m)) continue;
    const Eigen::Vector2d n2(e1.dot(s.n), e2.dot(s.n));
    if (n2.dot(-s.d) <= 0) continue;  // facing away from the target
    (across >= 0 ? Ap : Am) += s.a;
  }
  double e_open = 0;
  if (Ap + Am > 0) e_open = (Am - Ap) / (Ap + Am) * std::min(1.0, (Ap + Am) / static_cast<double>(opt.tissue_area_mm2));
  const double e = e_arch + e_open;
  res.mesiodistal_S = m3.cast<S>();
  if (std::abs(e) < 1e-3) {
    res.reason = "the scan does not tell buccal from lingual (straight arch, no soft tissue)";
    return res;
  }
  const double sgn = e > 0 ? 1.0 : -1.0;
  res.found = true;
  res.outward_S = (sgn * p3).cast<S>();
  res.mesiodistal_S = (sgn * p3).cross(z).cast<S>();  // the tooth frame's x = y × z
  res.confidence = static_cast<S>(std::min(1.0, std::abs(e)));
  res.arch_offset_mm = static_cast<S>(sgn * arch);
  res.arch_cue = static_cast<S>(sgn * e_arch);
  res.open_side_cue = static_cast<S>(sgn * e_open);
  res.reason = std::abs(e_arch) >= std::abs(e_open) ? "arch convexity" : "open side (soft tissue)";
  return res;
}

}  // namespace toothprep
