// Tests of safety/obstacles.hpp: removing the target tooth from the scan three ways, on the phantom.
#include "toothprep/safety/obstacles.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

// The tooth below its finishing line must stay: with keep_below_finishing_line_mm = 0.1 the target
// faces lying wholly more than 0.1 mm under the finishing line (the phantom's root stump, 2.8-3.2 mm
// long) stay obstacles, tagged as such; every kept target vertex is below its nearest finishing-line
// point by more than the band; every removed target face has a vertex within the band or above.
TEST(Obstacles, TheToothBelowTheFinishingLineStays) {
  const auto& pc = molar();
  TargetExclusion ex;
  ex.target_faces = pc.scan_target_faces;
  ex.finishing_line_S = pc.finishing_line_S;
  ex.X_ST = pc.X_ST;
  ex.crop_footprint = false;
  ex.keep_below_finishing_line_mm = 0.1;
  const auto ob = obstacle_mesh(pc.scan, ex);
  ASSERT_GT(ob.num_kept_below_margin, 100u);
  EXPECT_EQ(ob.num_removed + ob.num_kept_below_margin, pc.scan_target_faces.size());
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  std::vector<Vec3<double>> fl;
  for (Eigen::Index i = 0; i < pc.finishing_line_S.rows(); ++i) fl.push_back(X_TS * Vec3<double>(pc.finishing_line_S.row(i).transpose()));
  // Brute force: the height of the finishing line's nearest point in XY (its vertices are dense, 0.3 mm).
  auto margin_z = [&](const Vec3<double>& p) {
    double best = 1e300, z = 0;
    for (std::size_t i = 0; i < fl.size(); ++i) {
      const Vec3<double>& a = fl[i];
      const Vec3<double>& b = fl[(i + 1) % fl.size()];
      const Vec2<double> ab = (b - a).head<2>();
      const double t = std::clamp((p - a).head<2>().dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double d = ((a + t * (b - a)).head<2>() - p.head<2>()).norm();
      if (d < best) best = d, z = a.z() + t * (b.z() - a.z());
    }
    return z;
  };
  const std::set<int> target(pc.scan_target_faces.begin(), pc.scan_target_faces.end());
  std::size_t kept = 0;
  for (std::size_t f = 0; f < ob.scan_face.size(); ++f) {
    const int sf = ob.scan_face[f];
    const bool is_target = target.count(sf) > 0;
    ASSERT_EQ(ob.source[f] == ObstacleSource::target_below_margin, is_target) << "face " << sf;
    if (!is_target) continue;
    ++kept;
    for (int k = 0; k < 3; ++k) {
      const Vec3<double> p = X_TS * Vec3<double>(pc.scan.V.row(pc.scan.F(sf, k)).transpose());
      ASSERT_LT(p.z(), margin_z(p) - 0.1 + 1e-9) << "face " << sf;
    }
  }
  EXPECT_EQ(kept, ob.num_kept_below_margin);
  // Without the band every target face goes, as before.
  ex.keep_below_finishing_line_mm = -1;
  EXPECT_EQ(obstacle_mesh(pc.scan, ex).num_removed, target.size());
}

// A finishing line without crop_footprint removes nothing by itself.
TEST(Obstacles, FinishingLineWithoutCropRemovesNothing) {
  const auto& pc = molar();
  TargetExclusion ex;
  ex.finishing_line_S = pc.finishing_line_S;
  ex.X_ST = pc.X_ST;
  ex.crop_footprint = false;
  const auto ob = obstacle_mesh(pc.scan, ex);
  EXPECT_EQ(ob.num_removed, 0u);
  EXPECT_EQ(ob.mesh.F.rows(), pc.scan.F.rows());
}

// Appended meshes keep their geometry and source; out-of-range faces are input errors.
TEST(Obstacles, AppendKeepsGeometryAndSource) {
  const auto& pc = molar();
  TargetExclusion by_faces;
  by_faces.target_faces = pc.scan_target_faces;
  ObstacleMesh ob = obstacle_mesh(pc.scan, by_faces);
  const auto f0 = ob.mesh.F.rows(), v0 = ob.mesh.V.rows();
  append_obstacle(ob, pc.neighbours[0], ObstacleSource::neighbours);
  ASSERT_EQ(ob.mesh.F.rows(), f0 + pc.neighbours[0].F.rows());
  ASSERT_EQ(ob.source.size(), static_cast<std::size_t>(ob.mesh.F.rows()));
  ASSERT_EQ(ob.scan_face.size(), ob.source.size());
  for (Eigen::Index f = 0; f < pc.neighbours[0].F.rows(); ++f) {
    EXPECT_EQ(ob.source_of(static_cast<int>(f0 + f)), ObstacleSource::neighbours);
    EXPECT_EQ(ob.scan_face[static_cast<std::size_t>(f0 + f)], -1);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(ob.mesh.V.row(ob.mesh.F(f0 + f, k)), pc.neighbours[0].V.row(pc.neighbours[0].F(f, k)));
  }
  EXPECT_EQ(ob.mesh.V.rows(), v0 + pc.neighbours[0].V.rows());
  EXPECT_EQ(ob.source_of(0), ObstacleSource::scan);
  EXPECT_EQ(ob.source_of(-1), ObstacleSource::other);
  TriMesh<double> bad = pc.neighbours[0];
  bad.F(0, 0) = static_cast<int>(bad.V.rows());
  EXPECT_THROW(append_obstacle(ob, bad), InputError);
}

// The scene rules: given faces first, else the faces on the unprepared tooth, else the footprint; a
// target mesh that matches no scan face falls back to the footprint; the neighbours are appended.
TEST(Obstacles, SceneRules) {
  const auto& pc = molar();
  TriMesh<double> nb = pc.neighbours[0];
  ObstacleScene sc;
  sc.scan = &pc.scan;
  sc.finishing_line_S = pc.finishing_line_S;
  sc.X_ST = pc.X_ST;
  sc.target = &pc.unprepared;
  const auto by_mesh = scene_obstacles(sc);
  EXPECT_TRUE(by_mesh.any);
  EXPECT_NE(by_mesh.target_rule.find("unprepared"), std::string::npos) << by_mesh.target_rule;
  EXPECT_EQ(by_mesh.obstacles.num_removed + by_mesh.obstacles.num_kept_below_margin, pc.scan_target_faces.size());
  // Shifted 50 mm the tooth matches no scan face: the footprint decides.
  TriMesh<double> moved = pc.unprepared;
  moved.V.col(0).array() += 50.0;
  sc.target = &moved;
  const auto fallback = scene_obstacles(sc);
  EXPECT_NE(fallback.target_rule.find("footprint"), std::string::npos) << fallback.target_rule;
  EXPECT_GT(fallback.obstacles.num_removed, 0u);
  sc.target = nullptr;
  sc.neighbours = &nb;
  const auto with_nb = scene_obstacles(sc);
  std::size_t appended = 0;
  for (auto s : with_nb.obstacles.source) appended += s == ObstacleSource::neighbours ? 1 : 0;
  EXPECT_EQ(appended, static_cast<std::size_t>(nb.F.rows()));
  // Nothing given: nothing to check against.
  EXPECT_FALSE(scene_obstacles(ObstacleScene{}).any);
  ObstacleScene only_nb;
  only_nb.neighbours = &nb;
  EXPECT_TRUE(scene_obstacles(only_nb).any);
}
