#pragma once
/// \file
/// Private helper of `plan_preparation`: the obstacles (everything the bur must not touch besides the
/// design) prepared once in the tooth frame — cropped to the faces the bur can reach, as a contact
/// mesh for exact queries and as an inner polar envelope that proves most placements clear without
/// one.

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <vector>

#include "toothprep/contact/contact_mesh.hpp"
#include "toothprep/core/eigen_types.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/planning/detail/polar_envelope.hpp"

namespace toothprep::planning::detail {

template <class S>
struct ObstacleField {
  ContactMesh<S> mesh;               ///< tooth frame, the faces within reach
  PolarEnvelope<S> envelope;         ///< inner envelope about the tooth axis
  std::size_t faces = 0;             ///< faces kept
  bool empty() const { return faces == 0; }
};

/// Keeps the faces of `obstacles_S` (scan frame) whose box, seen in the tooth frame (X_TS), comes
/// within `reach_xy` of `pole` in XY and reaches above `z_min`: no cutter location lies further out
/// (every one is inside the finishing line) or lower. The rest are built into a contact mesh and an
/// inner envelope with one window per entry of `windows_mm`.
template <class S>
ObstacleField<S> make_obstacle_field(const TriMesh<S>& obstacles_S, const Isometry3<S>& X_TS, const Vec2<S>& pole, S reach_xy,
                                     S z_min, std::initializer_list<S> windows_mm) {
  ObstacleField<S> out;
  const Eigen::Index nv = obstacles_S.V.rows(), nf = obstacles_S.F.rows();
  std::vector<Vec3<S>> V(static_cast<std::size_t>(nv));
  for (Eigen::Index i = 0; i < nv; ++i) V[std::size_t(i)] = X_TS * Vec3<S>(obstacles_S.V.row(i).transpose());
  std::vector<int> remap(static_cast<std::size_t>(nv), -1);
  std::vector<std::array<int, 3>> F;
  int next = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    std::array<int, 3> t{int(obstacles_S.F(f, 0)), int(obstacles_S.F(f, 1)), int(obstacles_S.F(f, 2))};
    Vec3<S> lo = V[std::size_t(t[0])], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(V[std::size_t(t[std::size_t(k)])]);
      hi = hi.cwiseMax(V[std::size_t(t[std::size_t(k)])]);
    }
    if (hi.z() < z_min) continue;
    const S ex = std::max({S(0), lo.x() - pole.x(), pole.x() - hi.x()}), ey = std::max({S(0), lo.y() - pole.y(), pole.y() - hi.y()});
    if (ex * ex + ey * ey > reach_xy * reach_xy) continue;
    for (int& v : t) {
      int& r = remap[std::size_t(v)];
      if (r < 0) r = next++;
      v = r;
    }
    F.push_back(t);
  }
  if (F.empty()) return out;
  TriMesh<S> m;
  m.V.resize(next, 3);
  for (Eigen::Index i = 0; i < nv; ++i)
    if (remap[std::size_t(i)] >= 0) m.V.row(remap[std::size_t(i)]) = V[std::size_t(i)].transpose();
  m.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) m.F.row(Eigen::Index(f)) << F[f][0], F[f][1], F[f][2];
  out.faces = F.size();
  out.mesh = ContactMesh<S>(m);
  out.envelope = PolarEnvelope<S>(m, Isometry3<S>::Identity(), pole, windows_mm, EnvelopeSide::inner);
  return out;
}

}  // namespace toothprep::planning::detail
