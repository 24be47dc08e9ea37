// Tests of safety/obstacles.hpp: removing the target tooth from the scan three ways, on the phantom.
#include "toothprep/safety/obstacles.hpp"

#include <gtest/gtest.h>

#include <array>
#include <set>

#include "toothprep/phantom/make_phantom.hpp"

using namespace toothprep;
using namespace toothprep::safety;

namespace {
const phantom::PhantomCase& molar() {
  static const phantom::PhantomCase pc = [] {
    phantom::PhantomOptions o;
    o.resolution_mm = 0.3;
    return phantom::make_phantom(o);
  }();
  return pc;
}
}  // namespace

// By face ids: exactly the listed faces go; the rest keep their geometry.
TEST(Obstacles, TargetFacesRemoved) {
  const auto& pc = molar();
  TargetExclusion ex;
  ex.target_faces = pc.scan_target_faces;
  const auto ob = obstacle_mesh(pc.scan, ex);
  EXPECT_EQ(ob.num_removed, std::set<int>(pc.scan_target_faces.begin(), pc.scan_target_faces.end()).size());
  EXPECT_EQ(static_cast<std::size_t>(ob.mesh.F.rows()) + ob.num_removed, static_cast<std::size_t>(pc.scan.F.rows()));
  const std::set<int> target(pc.scan_target_faces.begin(), pc.scan_target_faces.end());
  for (std::size_t f = 0; f < ob.scan_face.size(); ++f) {
    ASSERT_EQ(target.count(ob.scan_face[f]), 0u);
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(ob.mesh.V.row(ob.mesh.F(Eigen::Index(f), k)), pc.scan.V.row(pc.scan.F(ob.scan_face[f], k)));
  }
  ex.target_faces.push_back(static_cast<int>(pc.scan.F.rows()));
  EXPECT_THROW(obstacle_mesh(pc.scan, ex), InputError);
}

// Given as the unprepared tooth mesh: the same faces go (the scan contains that mesh verbatim).
TEST(Obstacles, TargetMeshRemovesTheSameFaces) {
  const auto& pc = molar();
  TargetExclusion ex;
  ex.target_mesh = &pc.unprepared;
  const auto ob = obstacle_mesh(pc.scan, ex);
  const std::set<int> target(pc.scan_target_faces.begin(), pc.scan_target_faces.end());
  EXPECT_EQ(ob.num_removed, target.size());
  for (int f : ob.scan_face) ASSERT_EQ(target.count(f), 0u);
}

// Cropped by the finishing-line footprint (grown 0.05 mm): every target face whose centroid is at or
// above the finishing line's lowest point minus `footprint_below_mm` goes, except the crown's bulge
// outside the margin line (the unprepared crown overhangs the finishing line by about the shoulder
// width); the root-side faces below stay. No neighbour face is removed (they lie outside the footprint).
TEST(Obstacles, FootprintCropKeepsNeighbours) {
  const auto& pc = molar();
  TargetExclusion ex;
  ex.finishing_line_S = pc.finishing_line_S;
  ex.X_ST = pc.X_ST;
  ex.footprint_margin_mm = 0.05;
  const auto ob = obstacle_mesh(pc.scan, ex);
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  double zmin = 1e300;
  for (Eigen::Index i = 0; i < pc.finishing_line_S.rows(); ++i)
    zmin = std::min(zmin, (X_TS * Vec3<double>(pc.finishing_line_S.row(i).transpose())).z());
  const std::set<int> target(pc.scan_target_faces.begin(), pc.scan_target_faces.end());
  const std::set<int> kept(ob.scan_face.begin(), ob.scan_face.end());
  std::size_t removed_high = 0, high = 0;
  for (int f : target) {
    Vec3<double> c = Vec3<double>::Zero();
    for (int k = 0; k < 3; ++k) c += pc.scan.V.row(pc.scan.F(f, k)).transpose();
    const double z = (X_TS * (c / 3)).z();
    if (z >= zmin + 2.0) {   // the crown above the cervical bulge
      ++high;
      removed_high += kept.count(f) ? 0 : 1;
    }
  }
  ASSERT_GT(high, 100u);
  EXPECT_GT(double(removed_high), 0.5 * double(high));
  // Neighbour faces: identified by their exact vertex coordinates.
  std::set<std::array<double, 3>> nv;
  for (const auto& n : pc.neighbours)
    for (Eigen::Index i = 0; i < n.V.rows(); ++i) nv.insert({n.V(i, 0), n.V(i, 1), n.V(i, 2)});
  std::size_t neighbour_removed = 0;
  for (Eigen::Index f = 0; f < pc.scan.F.rows(); ++f) {
    if (kept.count(int(f))) continue;
    bool all = true;
    for (int k = 0; k < 3; ++k) {
      const auto v = pc.scan.V.row(pc.scan.F(f, k));
      all = all && nv.count({v(0), v(1), v(2)});
    }
    neighbour_removed += all ? 1 : 0;
  }
  EXPECT_EQ(neighbour_removed, 0u);
  MatX3<double> two(2, 3);
  two.setZero();
  ex.finishing_line_S = two;
  EXPECT_THROW(obstacle_mesh(pc.scan, ex), InputError);
}
