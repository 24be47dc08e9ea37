// Tests of safety/yaw_search.hpp on phantoms: a cheek where a fixed yaw collides and the outward yaw
// framing clears; a yaw search that recovers from a bad yaw; a tilted molar whose shank hits the
// neighbour (reported with the pose and the distance; yaw cannot help a symmetric shank).
#include "toothprep/safety/yaw_search.hpp"

#include <gtest/gtest.h>

#include "safety/safety_test_util.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/pose/ur_kinematics.hpp"
#include "toothprep/safety/obstacles.hpp"

using namespace toothprep;
using namespace toothprep::safety;

namespace {

struct Case {
  phantom::PhantomCase pc;
  TriMesh<double> obstacles;
  TriMesh<double> prepared_T;
};

Case make_case(const phantom::PhantomOptions& o) {
  Case c{phantom::make_phantom(o), {}, {}};
  TargetExclusion ex;
  ex.target_faces = c.pc.scan_target_faces;
  c.obstacles = obstacle_mesh(c.pc.scan, ex).mesh;
  c.prepared_T = transformed(c.pc.prepared, Isometry3<double>(c.pc.X_ST.inverse()));
  return c;
}

const Case& cheek_case() {
  static const Case c = [] {
    phantom::PhantomOptions o;
    o.cheek = true;
    o.resolution_mm = 0.3;
    return make_case(o);
  }();
  return c;
}

std::vector<double> constant(std::size_t n, double v) { return std::vector<double>(n, v); }

}  // namespace

// Cheek (docs/phantom.md): a vertical cylindrical sheet of radius ≥ 14 mm around the arch frame's z,
// from 1 mm above the crowns up 25 mm, open only within ±65° of outward (+y). A ring on the axial wall
// at z_T = 1 mm: with the handpiece body held mesiodistally (fixed yaw 90°: body toward −x), the body
// crosses the cheek wall; with the outward yaw framing it leaves through the opening.
TEST(YawSearch, CheekFixedYawCollidesOutwardFramingClears) {
  const Case& c = cheek_case();
  ASSERT_TRUE(c.pc.cheek.has_value());
  const CollisionWorld w(c.obstacles, pose::default_handpiece());
  Toolpath<double> path = safety_test::ring_around(c.prepared_T, c.pc.X_ST, 1.0, 0.55, 360);
  YawSearchOptions fixed;
  fixed.fixed_yaw = true;
  fixed.clearance_mm = 0.5;
  // Outward framing (the paper's rule).
  const auto outward = plan_yaw(w, path, fixed);
  const auto body = std::size_t(w.part_index("body")), neck = std::size_t(w.part_index("neck")),
             adapter = std::size_t(w.part_index("adapter"));
  EXPECT_EQ(outward.clearance.parts[body].num_collisions, 0u);
  EXPECT_EQ(outward.clearance.parts[neck].num_collisions, 0u);
  EXPECT_EQ(outward.clearance.parts[adapter].num_collisions, 0u);
  EXPECT_GT(outward.clearance.parts[body].min_distance_mm, 0.5);
  // A fixed yaw of 90° (the body along −x, toward the mesial side).
  pose::apply_yaw<double>(path, constant(path.points.size(), std::numbers::pi / 2));
  const auto sideways = plan_yaw(w, path, fixed);
  const std::size_t hits = sideways.clearance.parts[body].num_collisions + sideways.clearance.parts[adapter].num_collisions +
                           sideways.clearance.parts[neck].num_collisions;
  EXPECT_GT(hits, path.points.size() / 2) << "the body should cross the cheek on most of the ring";
  // The search from that bad yaw finds collision-free yaws, departing smoothly, and reports where.
  YawSearchOptions search = fixed;
  search.fixed_yaw = false;
  const auto plan = plan_yaw(w, path, search);
  EXPECT_EQ(plan.clearance.parts[body].num_collisions + plan.clearance.parts[adapter].num_collisions +
                plan.clearance.parts[neck].num_collisions,
            0u);
  EXPECT_EQ(plan.num_infeasible_keyframes, 0u);
  ASSERT_FALSE(plan.departures.empty());
  double max_dev = 0;
  for (const auto& d : plan.departures) max_dev = std::max(max_dev, d.max_abs_offset_deg);
  EXPECT_GT(max_dev, 20.0);
  // Smooth: no yaw step between consecutive poses beyond the rate limit plus one grid step.
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    const double ds = (path.points[i].p_T - path.points[i - 1].p_T).norm();
    EXPECT_LE(std::abs(plan.yaw_rad[i] - plan.yaw_rad[i - 1]) * 180 / std::numbers::pi,
              search.max_yaw_rate_deg_per_mm * ds + search.yaw_step_deg + 1e-9)
        << i;
  }
}

// Tilted molar (20° mesiodistal tipping, the neighbours upright, 1 mm interproximal gaps): the bur
// follows the tilted insertion axis, so on the side the crown tips toward the shank leans over the
// neighbour's crown. The check reports the shank's collision with the pose index and distance; the
// untilted molar's shank keeps ≥ 0.3 mm (measured 0.44 mm) on the same ring.
TEST(YawSearch, TiltedMolarShankHitsNeighbourReported) {
  phantom::PhantomOptions o;
  o.resolution_mm = 0.3;
  o.interproximal_gap_mm = 1.0;
  o.tilt_deg = 20;
  const Case c = make_case(o);
  const CollisionWorld w(c.obstacles, pose::default_handpiece());
  const Toolpath<double> path = safety_test::ring_around(c.prepared_T, c.pc.X_ST, 1.0, 0.55, 360);
  YawSearchOptions fixed;
  fixed.fixed_yaw = true;
  fixed.clearance_mm = 0.3;
  const auto plan = plan_yaw(w, path, fixed);
  const auto shank = std::size_t(w.part_index("shank"));
  const auto& s = plan.clearance.parts[shank];
  EXPECT_LT(s.min_distance_mm, 0.3) << "shank min distance " << s.min_distance_mm << " at pose " << s.at;
  bool reported = false;
  for (const auto& v : plan.clearance.violations)
    if (v.part == shank) {
      reported = true;
      EXPECT_LE(v.first, v.at);
      EXPECT_LE(v.at, v.last);
      EXPECT_LT(v.min_distance_mm, 0.3);
      // The reported pose is on the distal (+x of the arch) side, where the crown tips.
      const Vec3<double> p_A = c.pc.X_SA.inverse() * path.p_S(v.at);
      EXPECT_GT(std::abs(p_A.x()), 2.0) << "pose " << v.at << " at " << p_A.transpose();
    }
  EXPECT_TRUE(reported);
  // A yaw search cannot move a shank that is symmetric about the bur axis: still reported.
  YawSearchOptions search = fixed;
  search.fixed_yaw = false;
  const auto searched = plan_yaw(w, path, search);
  EXPECT_LT(searched.clearance.parts[shank].min_distance_mm, 0.3);
  EXPECT_GT(searched.num_problem_poses, 0u);

  phantom::PhantomOptions upright = o;
  upright.tilt_deg = 0;
  const Case u = make_case(upright);
  const CollisionWorld wu(u.obstacles, pose::default_handpiece());
  const auto pu = plan_yaw(wu, safety_test::ring_around(u.prepared_T, u.pc.X_ST, 1.0, 0.55, 360), fixed);
  EXPECT_GT(pu.clearance.parts[shank].min_distance_mm, 0.3);
  EXPECT_EQ(pu.clearance.parts[shank].num_collisions, 0u);
  EXPECT_GT(s.num_collisions, 0u);
}

// With a robot: the outward framing at a placement where the arm reaches every pose stays; the
// reachability report is attached to the plan.
TEST(YawSearch, RobotReachabilityAttached) {
  const Case& c = cheek_case();
  const auto hp = pose::default_handpiece();
  const CollisionWorld w(c.obstacles, hp);
  const Toolpath<double> path = safety_test::ring_around(c.prepared_T, c.pc.X_ST, 1.0, 0.55, 180);
  const auto robot = pose::ur3e();
  RobotCheck<pose::UrModel<double>> rc;
  rc.robot = &robot;
  rc.X_BS.translation() << 40, -420, 60;
  rc.X_HF = hp.X_HF;
  YawSearchOptions opt;
  const auto plan = plan_yaw(w, path, opt, &rc);
  ASSERT_TRUE(plan.reach.has_value());
  ASSERT_TRUE(plan.baseline_reach.has_value());
  EXPECT_EQ(plan.reach->poses.size(), path.points.size());
  EXPECT_EQ(plan.reach->num_unreachable, 0u);
  EXPECT_TRUE(plan.departures.empty());
  // Far away: every pose unreachable at every yaw: the search reports infeasible keyframes.
  rc.X_BS.translation() << 0, -900, 60;
  const auto far = plan_yaw(w, path, opt, &rc);
  EXPECT_EQ(far.reach->num_unreachable, path.points.size());
  EXPECT_GT(far.num_infeasible_keyframes, 0u);
  EXPECT_EQ(far.num_problem_poses, path.points.size());
}
