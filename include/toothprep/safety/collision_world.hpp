#pragma once
/// \file
/// Explicit collision checks of the bur and handpiece against the scan with FCL: the obstacle mesh as an
/// FCL `BVHModel<OBBRSSd>`, each handpiece solid (pose/handpiece.hpp) as an `fcl::Cylinderd` or
/// `fcl::Boxd` for the exact overlap test, grown by a margin for the broad phase, and as a circumscribed
/// tessellation (`BVHModel<OBBRSSd>`) for distances: FCL's shape–mesh distance runs GJK on almost every
/// triangle (measured 5–200 ms per query on a 125k-triangle scan), while its mesh–mesh OBBRSS distance
/// prunes well. The world is built once and then queried read-only (safe from several threads).
///
/// Frames: obstacles in the scan frame S; a pose is X_SH (handpiece frame in the scan, yaw_frame.hpp).
/// Distances in mm. Touching contact (distance 0 within FCL's GJK tolerance) counts as collision.
/// An open obstacle surface has no inside: a solid wholly enclosed by a closed obstacle without touching
/// its triangles reports a positive distance; path checks catch the crossing (`PathCheckOptions`).

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "toothprep/core/eigen_types.hpp"
#include "toothprep/core/error.hpp"
#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/mesh/tri_mesh.hpp"
#include "toothprep/pose/handpiece.hpp"

namespace toothprep::safety {

/// Distance of one solid to the obstacles at one pose.
struct PartClearance {
  double distance_mm = std::numeric_limits<double>::infinity();   ///< 0 when in collision
  bool collision = false;
  bool exact = true;        ///< false: a certified lower bound propagated from a nearby exact query
  Vec3<double> p_part_S = Vec3<double>::Zero();    ///< nearest point on the solid (exact queries only)
  Vec3<double> p_scan_S = Vec3<double>::Zero();    ///< nearest point on the obstacles (exact queries only)
  int face = -1;            ///< obstacle face id (ObstacleMesh index) of the nearest point, -1 if unknown
  /// Path checks: the solid grown by the clearance c (radius + c, length + 2c) overlaps the scan. Never
  /// misses a pose closer than c; near the rims of flat ends it may flag poses up to √2·c away (the
  /// grown cylinder's corners); at exact distance samples it is refined to distance < c.
  bool below_clearance = false;
};

class CollisionWorld {
 public:
  /// `obstacles_S`: the scan without the target tooth (safety/obstacles.hpp). Throws InputError if empty.
  /// `cull_margin_mm`: below this distance path checks query FCL exactly; beyond it they report the
  /// broad-phase lower bound (`lower_bound`); `tessellation`: polygon sides of the cylinders' distance meshes.
  CollisionWorld(const TriMesh<double>& obstacles_S, const pose::HandpieceModel& handpiece,
                 double cull_margin_mm = 2.0, int tessellation = 32)
      : solids_(pose::handpiece_solids(handpiece)), cull_margin_mm_(cull_margin_mm), tessellation_(std::max(tessellation, 8)) {
    if (!(cull_margin_mm >= 0)) throw InputError("CollisionWorld: cull_margin_mm must be >= 0");
    if (obstacles_S.F.rows() == 0) throw InputError("CollisionWorld: the obstacle mesh has no faces");
    std::vector<fcl::Vector3d> V(static_cast<std::size_t>(obstacles_S.V.rows()));
    for (Eigen::Index i = 0; i < obstacles_S.V.rows(); ++i) V[static_cast<std::size_t>(i)] = obstacles_S.V.row(i).transpose();
    std::vector<fcl::Triangle> T(static_cast<std::size_t>(obstacles_S.F.rows()));
    for (Eigen::Index f = 0; f < obstacles_S.F.rows(); ++f) {
      const auto r = obstacles_S.F.row(f);
      T[static_cast<std::size_t>(f)] = fcl::Triangle(static_cast<std::size_t>(r(0)), static_cast<std::size_t>(r(1)),
                                                      static_cast<std::size_t>(r(2)));
    }
    tree_ = AabbTree<double>(obstacles_S);
    bvh_ = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    bvh_->beginModel(static_cast<int>(T.size()), static_cast<int>(V.size()));
    bvh_->addSubModel(V, T);
    bvh_->endModel();
    bounds_min_ = obstacles_S.V.colwise().minCoeff().transpose();
    bounds_max_ = obstacles_S.V.colwise().maxCoeff().transpose();
    for (const auto& s : solids_) {
      shapes_.push_back(make_shape(s, 0.0));
      covers_.push_back(sphere_cover(s));
      meshes_.push_back(tessellate(s, tessellation_));
      const double circ = s.shape == pose::PartShape::cylinder
                              ? s.radius_mm * (1.0 / std::cos(std::numbers::pi / tessellation_) - 1.0)
                              : 0.0;
      tess_err_.push_back(circ);
    }
  }

  std::size_t num_parts() const { return solids_.size(); }
  const std::vector<pose::PartSolid>& solids() const { return solids_; }
  const pose::PartSolid& solid(std::size_t i) const { return solids_[i]; }

  /// Index of the part named `name` (flute, shank, head, neck, body, or an extra's name); -1 if none.
  int part_index(const std::string& name) const {
    for (std::size_t i = 0; i < solids_.size(); ++i)
      if (solids_[i].name == name) return static_cast<int>(i);
    return -1;
  }

  /// The broad-phase margin: path checks query FCL only where a solid may be closer than this.
  double cull_margin_mm() const { return cull_margin_mm_; }
  /// How much the distance meshes of part i may understate the distance (circumscribed polygon), mm.
  double tessellation_error_mm(std::size_t i) const { return tess_err_[i]; }

  /// Minimum distance of part `i` at handpiece pose X_SH and its collision flag.
  /// Distance: FCL's mesh–mesh OBBRSS distance of the part's circumscribed tessellation against the
  /// obstacles: a lower bound of the true distance, low by at most `tessellation_error_mm(i)`.
  /// Collision: FCL's exact primitive test (fcl::Cylinderd / fcl::Boxd against the triangles), which also
  /// catches obstacle triangles wholly inside the solid; `distance_mm` is 0 when it collides.
  PartClearance part_clearance(std::size_t i, const Isometry3<double>& X_SH, double abs_err_mm = 0) const {
    if (part_collides(i, X_SH)) {
      PartClearance c;
      c.distance_mm = 0;
      c.collision = true;
      return c;
    }
    return part_distance(i, X_SH, abs_err_mm);
  }

  /// The distance half of `part_clearance` alone (no collision test; 0 if the meshes intersect).
  PartClearance part_distance(std::size_t i, const Isometry3<double>& X_SH, double abs_err_mm = 0) const {
    const fcl::Transform3d X_SP(X_SH * solids_[i].X_HP);
    PartClearance c;
    fcl::DistanceRequestd req;
    req.enable_nearest_points = true;
    req.abs_err = abs_err_mm;
    fcl::DistanceResultd res;
    fcl::distance(bvh_.get(), fcl::Transform3d::Identity(), meshes_[i].get(), X_SP, req, res);
    c.distance_mm = std::max(0.0, res.min_distance);
    c.p_scan_S = res.nearest_points[0];
    c.p_part_S = res.nearest_points[1];
    c.face = res.b1 >= 0 ? static_cast<int>(res.b1) : -1;
    return c;
  }

  /// Exact overlap test of part `i` (fcl::collide of the primitive against the obstacle BVH).
  bool part_collides(std::size_t i, const Isometry3<double>& X_SH) const {
    return collide_shape(*shapes_[i], X_SH * solids_[i].X_HP);
  }

  /// Does part i grown by `grow_mm` overlap the obstacles (i.e. is its distance ≤ grow_mm)?
  bool collides_grown(std::size_t i, const Isometry3<double>& X_SH, double grow_mm) const {
    if (grow_mm <= 0) return part_collides(i, X_SH);
    return collide_shape(*make_shape(solids_[i], grow_mm), X_SH * solids_[i].X_HP);
  }

  /// Part i grown by `grow_mm` as an FCL shape, for repeated `collides_shape` calls.
  std::shared_ptr<fcl::CollisionGeometryd> grown_shape(std::size_t i, double grow_mm) const {
    return make_shape(solids_[i], std::max(0.0, grow_mm));
  }

  /// Overlap of a shape made by `grown_shape(i, ·)` placed like part i at X_SH.
  bool collides_shape(const fcl::CollisionGeometryd& g, std::size_t i, const Isometry3<double>& X_SH) const {
    return collide_shape(g, X_SH * solids_[i].X_HP);
  }

  /// Broad phase: a certified lower bound on part i's distance at pose X_SH from a cover of the solid
  /// by spheres (centres on its axis, each enclosing a slice): min_k |c_k − scan| − ρ_k, from the
  /// library's AABB tree (mesh/aabb_tree.hpp). Faces farther than `cap_mm` + ρ are not searched, so the
  /// result is min(bound, cap_mm) and costs little when the solid is far. Low by at most the cover's
  /// slack (ρ − cross-section radius; e.g. 0.12·r for a cylinder of radius r).
  double lower_bound(std::size_t i, const Isometry3<double>& X_SH, double cap_mm) const {
    const auto& cover = covers_[i];
    const Isometry3<double> X_SP = X_SH * solids_[i].X_HP;
    double lb = cap_mm;
    for (const auto& [z, rho] : cover) {
      const Vec3<double> c = X_SP * Vec3<double>(0, 0, z);
      const double lim = lb + rho;
      const auto cp = tree_.closest_point(c, lim * lim);
      if (cp.face < 0) continue;   // nothing within lb + ρ: this sphere does not lower the bound
      lb = std::min(lb, std::sqrt(cp.sq_distance) - rho);
      if (lb <= 0) return 0;
    }
    return std::max(0.0, lb);
  }

  /// Lower bound on part i's distance from the obstacles' bounding box (0 if it overlaps the box):
  /// a cheap broad-phase cull.
  double box_lower_bound(std::size_t i, const Isometry3<double>& X_SH) const {
    const Vec3<double> c = X_SH * solids_[i].X_HP.translation();
    const double r = bounding_radius(i);
    const Vec3<double> d = (bounds_min_ - c).cwiseMax(c - bounds_max_).cwiseMax(0.0);
    return std::max(0.0, d.norm() - r);
  }

  /// Radius of the sphere around the solid's centre that encloses it.
  double bounding_radius(std::size_t i) const {
    const auto& s = solids_[i];
    return s.shape == pose::PartShape::cylinder ? std::hypot(s.radius_mm, 0.5 * s.length_mm)
                                                : 0.5 * std::sqrt(s.width_mm * s.width_mm + s.height_mm * s.height_mm +
                                                                  s.length_mm * s.length_mm);
  }

  /// Upper bound on how far any point of part i moves between handpiece poses A and B (both X_SH):
  /// |Δt| + θ·r, with θ the rotation angle of R_B R_Aᵀ and r the solid's largest distance from the tip.
  double motion_bound(std::size_t i, const Isometry3<double>& A, const Isometry3<double>& B) const {
    const double dt = (B.translation() - A.translation()).norm();
    const Eigen::Quaterniond q(Mat3<double>(B.linear() * A.linear().transpose()));
    const double angle = 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));   // accurate for small angles
    return dt + angle * solids_[i].max_radius_from_tip_mm;
  }

 private:
  /// Spheres along the solid's local z covering it: slices no longer than the cross-section radius.
  static std::vector<std::pair<double, double>> sphere_cover(const pose::PartSolid& s) {
    const double cross = s.shape == pose::PartShape::cylinder ? s.radius_mm : 0.5 * std::hypot(s.width_mm, s.height_mm);
    const int k = std::max(1, static_cast<int>(std::ceil(s.length_mm / std::max(cross, 1e-3))));
    const double seg = s.length_mm / k;
    std::vector<std::pair<double, double>> out;
    for (int j = 0; j < k; ++j) out.emplace_back(-0.5 * s.length_mm + (j + 0.5) * seg, std::hypot(cross, 0.5 * seg));
    return out;
  }

  bool collide_shape(const fcl::CollisionGeometryd& g, const Isometry3<double>& X_SP) const {
    fcl::CollisionRequestd req;
    req.gjk_solver_type = fcl::GST_INDEP;
    fcl::CollisionResultd res;
    fcl::collide(bvh_.get(), fcl::Transform3d::Identity(), &g, fcl::Transform3d(X_SP), req, res);
    return res.isCollision();
  }

  static std::shared_ptr<fcl::CollisionGeometryd> make_shape(const pose::PartSolid& s, double grow) {
    if (s.shape == pose::PartShape::cylinder)
      return std::make_shared<fcl::Cylinderd>(s.radius_mm + grow, s.length_mm + 2 * grow);
    return std::make_shared<fcl::Boxd>(s.width_mm + 2 * grow, s.height_mm + 2 * grow, s.length_mm + 2 * grow);
  }

  /// A closed triangle mesh enclosing the solid (cylinder: circumscribed n-gon prism), local frame.
  static std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> tessellate(const pose::PartSolid& s, int n) {
    std::vector<fcl::Vector3d> V;
    std::vector<fcl::Triangle> T;
    const double h = 0.5 * s.length_mm;
    auto tri = [&](std::size_t a, std::size_t b, std::size_t c) { T.emplace_back(a, b, c); };
    if (s.shape == pose::PartShape::cylinder) {
      const double rc = s.radius_mm / std::cos(std::numbers::pi / n);
      for (int k = 0; k < n; ++k) {
        const double a = 2 * std::numbers::pi * k / n;
        V.emplace_back(rc * std::cos(a), rc * std::sin(a), -h);
        V.emplace_back(rc * std::cos(a), rc * std::sin(a), h);
      }
      V.emplace_back(0, 0, -h);
      V.emplace_back(0, 0, h);
      const auto N = static_cast<std::size_t>(n);
      for (std::size_t k = 0; k < N; ++k) {
        const std::size_t a = 2 * k, b = 2 * k + 1, c = 2 * ((k + 1) % N), d = c + 1;
        tri(a, c, b);
        tri(b, c, d);
        tri(2 * N, c, a);
        tri(2 * N + 1, b, d);
      }
    } else {
      const double x = 0.5 * s.width_mm, y = 0.5 * s.height_mm;
      for (int k = 0; k < 8; ++k) V.emplace_back((k & 1) ? x : -x, (k & 2) ? y : -y, (k & 4) ? h : -h);
      const std::size_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& f : q) {
        tri(f[0], f[1], f[2]);
        tri(f[0], f[2], f[3]);
      }
    }
    auto m = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    m->beginModel(static_cast<int>(T.size()), static_cast<int>(V.size()));
    m->addSubModel(V, T);
    m->endModel();
    return m;
  }

  std::vector<pose::PartSolid> solids_;
  double cull_margin_mm_ = 2.0;
  int tessellation_ = 32;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> shapes_;
  std::vector<std::vector<std::pair<double, double>>> covers_;   // per part: (local z, radius)
  AabbTree<double> tree_;
  std::vector<std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>> meshes_;
  std::vector<double> tess_err_;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> bvh_;
  Vec3<double> bounds_min_, bounds_max_;
};

}  // namespace toothprep::safety
