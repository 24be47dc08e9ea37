#pragma once
/// \file
/// Stage 6 of `design_crown_preparation`: the mesh. A structured (θ × profile) grid of the wall
/// profiles, closed by a fan at the axis; vertex (j, i) = j·L + i (L points per profile), the apex
/// last; faces oriented outward (the shoulder faces +z). Its only boundary is the finishing line
/// (i = 0).

#include <array>
#include <utility>
#include <vector>

#include "toothprep/design/detail/crown_frame.hpp"
#include "toothprep/design/detail/crown_walls.hpp"
#include "toothprep/mesh/tri_mesh.hpp"

namespace toothprep::design::detail {

/// The prepared tooth in D from the profiles of `walls` and the apex height.
inline TriMesh<double> profile_mesh(const CrownFrame& fr, const CrownWalls& walls, double apex_z) {
  const std::vector<Profile>& prof = walls.prof;
  const int nt = fr.num_angles();
  const int L = int(prof[0].pts.size());
  TriMesh<double> P;
  P.V.resize(Eigen::Index(nt) * L + 1, 3);
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i < L; ++i) P.V.row(Eigen::Index(j) * L + i) = fr.point(j, prof[std::size_t(j)].pts[std::size_t(i)].r, prof[std::size_t(j)].pts[std::size_t(i)].z).transpose();
  const int apex = nt * L;
  P.V.row(apex) = Eigen::RowVector3d(0, 0, apex_z);
  std::vector<std::array<int, 3>> tris;
  for (int j = 0; j < nt; ++j) {
    const int jn = (j + 1) % nt;
    for (int i = 0; i + 1 < L; ++i) {
      const int a = j * L + i, b = jn * L + i, c = jn * L + i + 1, d = j * L + i + 1;
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
    tris.push_back({j * L + L - 1, jn * L + L - 1, apex});
  }
  P.F.resize(Eigen::Index(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f) P.F.row(Eigen::Index(f)) << tris[f][0], tris[f][1], tris[f][2];
  // Orientation: θ increases counter-clockwise about +z and i runs outside-in, so (a, b, c) above has
  // normal ∝ e_θ × (inward) which on the shoulder is +z: outward for the stump. Verify on face 0.
  {
    const Eigen::Vector3d n = (P.V.row(P.F(0, 1)) - P.V.row(P.F(0, 0))).transpose().cross((P.V.row(P.F(0, 2)) - P.V.row(P.F(0, 0))).transpose());
    if (n.z() < 0)
      for (Eigen::Index f = 0; f < P.F.rows(); ++f) std::swap(P.F(f, 1), P.F(f, 2));
  }
  return P;
}

}  // namespace toothprep::design::detail
