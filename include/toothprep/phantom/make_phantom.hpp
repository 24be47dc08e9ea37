#pragma once
/// \file
/// `make_phantom`: a deterministic, seeded full-crown preparation case (prepared and unprepared tooth,
/// neighbours at a given gap, gingiva band, optional cheek) with its ground truth, in millimetres.
/// The geometry, the frames and every truth definition are in docs/phantom.md and phantom_case.hpp.

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/core/tooth_kind.hpp"
#include "toothprep/mesh/face_geometry.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/phantom/detail/grid.hpp"
#include "toothprep/phantom/detail/mesh_distance.hpp"
#include "toothprep/phantom/detail/random.hpp"
#include "toothprep/phantom/detail/tooth_builder.hpp"
#include "toothprep/phantom/phantom_case.hpp"

namespace toothprep::phantom {

/// The neighbours' kinds (mesial at −x, distal at +x): molar → premolar, molar; premolar → premolar,
/// molar; canine → incisor, premolar; incisor → incisor, incisor.
constexpr std::array<ToothKind, 2> neighbour_kinds(ToothKind k) {
  switch (k) {
    case ToothKind::molar: return {ToothKind::premolar, ToothKind::molar};
    case ToothKind::premolar: return {ToothKind::premolar, ToothKind::molar};
    case ToothKind::canine: return {ToothKind::incisor, ToothKind::premolar};
    case ToothKind::incisor: return {ToothKind::incisor, ToothKind::incisor};
  }
  return {ToothKind::premolar, ToothKind::molar};
}

namespace detail {

inline void check_range(double v, double lo, double hi, const char* name) {
  if (!(v >= lo && v <= hi))
    throw InputError(std::string("make_phantom: ") + name + " = " + std::to_string(v) + " is outside [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

inline TriMesh<double> translated(TriMesh<double> m, const Vec3<double>& d) {
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) += d.transpose();
  return m;
}

/// Places `neighbour` (given in its own tooth frame, origin at its finishing line) on side s = ±1 of
/// `target` (in A) along x so that their min distance equals `gap` (Newton on the exact mesh distance,
/// safeguarded by bisection). Returns the translation and the measured gap.
inline std::pair<Vec3<double>, double> place_neighbour(const TriMesh<double>& target, const BoxTree& target_tree,
                                                       const TriMesh<double>& neighbour, double s, double gap) {
  const BoxTree ntree(neighbour);
  double ext_t = -1e300, ext_n = -1e300;
  for (Eigen::Index i = 0; i < target.V.rows(); ++i) ext_t = std::max(ext_t, s * target.V(i, 0));
  for (Eigen::Index i = 0; i < neighbour.V.rows(); ++i) ext_n = std::max(ext_n, -s * neighbour.V(i, 0));
  // u = s·x of the neighbour's origin. Boxes separated by `gap` along x: distance ≥ gap.
  double hi = ext_t + gap + ext_n, lo = -1e300;
  double u = hi;
  for (int it = 0; it < 80; ++it) {
    const Vec3<double> off(s * u, 0, 0);
    const MeshDistance md = mesh_distance(target_tree, ntree, off);
    const double err = md.distance - gap;
    if (std::abs(err) <= 1e-9) break;
    if (err > 0) hi = std::min(hi, u);
    else lo = std::max(lo, u);
    double slope = 0.1;
    if (md.distance > 0) slope = std::max(slope, s * (md.pb - md.pa).x() / md.distance);
    double next = u - err / slope;
    if (lo > -1e299 && !(next > lo && next < hi)) next = (lo + hi) / 2;
    if (lo <= -1e299 && next >= hi) next = hi - std::abs(err);
    u = next;
  }
  const Vec3<double> off(s * u, 0, 0);
  return {off, mesh_distance(target_tree, ntree, off).distance};
}

/// The cheek sheet in A: a vertical cylinder part about A's z axis, open towards +y.
inline TriMesh<double> make_cheek(const CheekGeometry& c, double h) {
  const double hc = std::clamp(3 * h, 0.3, 1.0);
  const double a0 = kPi / 2 + c.window_half_angle_rad, span = 2 * kPi - 2 * c.window_half_angle_rad;
  const int na = std::max(8, static_cast<int>(std::ceil(c.radius_mm * span / hc)));
  const int nz = std::max(2, static_cast<int>(std::ceil((c.z_max_mm - c.z_min_mm) / hc)));
  GridBuilder g;
  std::vector<int> prev;
  for (int k = 0; k <= nz; ++k) {
    const double z = c.z_min_mm + (c.z_max_mm - c.z_min_mm) * k / nz;
    std::vector<Vec3<double>> row;
    for (int i = 0; i <= na; ++i) {
      const double a = a0 + span * i / na;
      row.emplace_back(c.radius_mm * std::cos(a), c.radius_mm * std::sin(a), z);
    }
    const std::vector<int> cur = g.add_ring(row);
    if (k > 0) g.open_strip(prev, cur, 0, /*flip=*/true);  // normals towards the axis
    prev = cur;
  }
  return g.mesh();
}

}  // namespace detail

/// Generates a phantom case. Deterministic: the same options give bit-identical arrays on every
/// platform with IEEE doubles and a conforming libm (only std::mt19937_64 and our own uniform mapping
/// are used). Throws InputError for options out of range (the message names the option) or for
/// combinations the chosen kind cannot realise (e.g. a shoulder so wide the walls would fold).
///
/// Cost: O(#triangles); at resolution_mm = 0.15 a molar case (all parts) takes a few tens of ms.
inline PhantomCase make_phantom(const PhantomOptions& opt) {
  using detail::kPi;
  detail::check_range(opt.shoulder_width_mm, 0.0, 2.0, "shoulder_width_mm");
  detail::check_range(opt.convergence_deg, 0.0, 30.0, "convergence_deg");
  detail::check_range(opt.interproximal_gap_mm, 0.0, 3.0, "interproximal_gap_mm");
  detail::check_range(opt.tilt_deg, 0.0, 30.0, "tilt_deg");
  detail::check_range(opt.undercut_deg, 0.0, 15.0, "undercut_deg");
  detail::check_range(opt.resolution_mm, 0.005, 1.0, "resolution_mm");
  detail::check_range(opt.tilt_axis_deg, -360.0, 360.0, "tilt_axis_deg");
  if (!opt.X_ST.matrix().allFinite()) throw InputError("make_phantom: X_ST is not finite");
  {
    const bool ok_count = opt.root_count == 0 ||
                          (opt.kind == ToothKind::molar && (opt.root_count == 2 || opt.root_count == 3)) ||
                          (opt.kind == ToothKind::premolar && (opt.root_count == 1 || opt.root_count == 2)) ||
                          (!is_posterior(opt.kind) && opt.root_count == 1);
    if (!ok_count)
      throw InputError("make_phantom: root_count = " + std::to_string(opt.root_count) + " is not possible for a " +
                       std::string(to_string(opt.kind)) + " (0 = none; molar 2 or 3, premolar 1 or 2, canine and incisor 1)");
    if (opt.root_length_mm != 0) detail::check_range(opt.root_length_mm, 8.0, 20.0, "root_length_mm");
    if (opt.root_trunk_mm != 0) detail::check_range(opt.root_trunk_mm, 1.5, 10.0, "root_trunk_mm");
  }

  const double deg = kPi / 180;
  const double h = opt.resolution_mm;
  const detail::ToothParams params = detail::draw_params(opt.kind, opt.seed, opt.shoulder_width_mm,
                                                         opt.convergence_deg / 2 * deg, opt.undercut_deg * deg);
  const detail::RootParams roots =
      detail::draw_root_params(opt.kind, opt.root_count, opt.root_length_mm, opt.root_trunk_mm, opt.seed);
  detail::ToothMeshes tooth = detail::build_tooth(params, h, opt.gingiva, &roots);

  PhantomCase pc;
  pc.options = opt;
  pc.X_ST = opt.X_ST;
  const Eigen::AngleAxisd tilt(opt.tilt_deg * deg,
                               Vec3<double>(std::cos(opt.tilt_axis_deg * deg), std::sin(opt.tilt_axis_deg * deg), 0));
  Isometry3<double> X_AT = Isometry3<double>::Identity();
  X_AT.linear() = tilt.toRotationMatrix();
  pc.X_SA = pc.X_ST * X_AT.inverse();

  // Undercut area in T (exact, over the generated faces).
  {
    const auto fg = face_geometry(tooth.prepared);
    double a = 0;
    for (Eigen::Index f = 0; f < fg.N.rows(); ++f)
      if (fg.N(f, 2) < 0) a += fg.A(f);
    pc.undercut_area_mm2 = a;
  }

  // Neighbours in A.
  const TriMesh<double> unprep_A = transformed(tooth.unprepared, X_AT);
  std::vector<TriMesh<double>> neigh_A;
  pc.neighbour_kinds = neighbour_kinds(opt.kind);
  if (opt.neighbours) {
    const detail::BoxTree ttree(unprep_A);
    for (int side = 0; side < 2; ++side) {
      const ToothKind nk = pc.neighbour_kinds[static_cast<std::size_t>(side)];
      const auto np = detail::draw_params(nk, detail::mix_seed(opt.seed + 0x1000u + static_cast<std::uint64_t>(side)),
                                          1.0, 5.0 * deg, 0.0);
      const TriMesh<double> crown = detail::build_tooth(np, h, false).unprepared;
      const double s = side == 0 ? -1.0 : 1.0;
      const auto [off, gap] = detail::place_neighbour(unprep_A, ttree, crown, s, opt.interproximal_gap_mm);
      neigh_A.push_back(detail::translated(crown, off));
      pc.neighbour_gap_mm[static_cast<std::size_t>(side)] = gap;
    }
  }

  // Cheek in A, above every crown, open towards +y.
  std::optional<TriMesh<double>> cheek_A;
  if (opt.cheek) {
    double rmax = 0, ztop = -1e300;
    for (Eigen::Index i = 0; i < unprep_A.V.rows(); ++i) {
      rmax = std::max(rmax, unprep_A.V.row(i).head<2>().norm());
      ztop = std::max(ztop, unprep_A.V(i, 2));
    }
    for (const auto& n : neigh_A)
      for (Eigen::Index i = 0; i < n.V.rows(); ++i) ztop = std::max(ztop, n.V(i, 2));
    CheekGeometry cg;
    cg.radius_mm = std::max(14.0, rmax + 4.0);
    cg.z_min_mm = ztop + 1.0;
    cg.z_max_mm = cg.z_min_mm + 25.0;
    cg.window_half_angle_rad = 65.0 * deg;
    cheek_A = detail::make_cheek(cg, h);
    pc.cheek_geometry = cg;
  }

  // Everything in S.
  pc.prepared = transformed(tooth.prepared, pc.X_ST);
  pc.unprepared = transformed(tooth.unprepared, pc.X_ST);
  for (const auto& n : neigh_A) pc.neighbours.push_back(transformed(n, pc.X_SA));
  if (opt.gingiva) pc.gingiva = transformed(tooth.gingiva, pc.X_ST);
  if (cheek_A) pc.cheek = transformed(*cheek_A, pc.X_SA);

  pc.prepared_face_region.resize(tooth.prepared_labels.size());
  for (std::size_t f = 0; f < tooth.prepared_labels.size(); ++f)
    pc.prepared_face_region[f] = static_cast<PreparedRegion>(tooth.prepared_labels[f]);

  pc.insertion_axis_S = pc.X_ST.linear().col(2);
  pc.outward_S = pc.X_ST.linear().col(1);
  pc.finishing_line_S.resize(static_cast<Eigen::Index>(tooth.margin_vertices.size()), 3);
  for (std::size_t i = 0; i < tooth.margin_vertices.size(); ++i)
    pc.finishing_line_S.row(static_cast<Eigen::Index>(i)) = pc.prepared.V.row(tooth.margin_vertices[i]);
  pc.occlusal_axial_edge_vertices = tooth.edge_vertices;
  pc.occlusal_axial_edge_S.resize(static_cast<Eigen::Index>(tooth.edge_vertices.size()), 3);
  for (std::size_t i = 0; i < tooth.edge_vertices.size(); ++i)
    pc.occlusal_axial_edge_S.row(static_cast<Eigen::Index>(i)) = pc.prepared.V.row(tooth.edge_vertices[i]);

  pc.root_names = roots.names;
  pc.root_trunk_mm = roots.count >= 2 ? roots.trunk_mm : 0.0;
  for (std::size_t k = 0; k < tooth.root_apex.size(); ++k) {
    pc.root_apex_S.push_back(pc.X_ST * tooth.root_apex[k]);
    pc.root_length_mm.push_back(-tooth.root_apex[k].z());
  }

  pc.scan = pc.unprepared;
  for (const auto& n : pc.neighbours) pc.scan = concatenate(pc.scan, n);
  if (pc.gingiva) pc.scan = concatenate(pc.scan, *pc.gingiva);
  if (pc.cheek) pc.scan = concatenate(pc.scan, *pc.cheek);
  pc.scan_target_faces.resize(static_cast<std::size_t>(pc.unprepared.F.rows()));
  for (std::size_t f = 0; f < pc.scan_target_faces.size(); ++f) pc.scan_target_faces[f] = static_cast<int>(f);
  return pc;
}

}  // namespace toothprep::phantom
