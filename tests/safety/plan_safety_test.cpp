// Tests of safety/plan_safety.hpp: each check on a constructed case that fails it and on the same case
// made safe. The design is a stump: an open cylinder of radius 3 mm from z = 0 to z = 5 with a flat top
// (tooth frame = scan frame); the bur is the default flat Ø1 mm × 4 mm flute, Ø1.6 mm shank exposed
// 5 mm, head from 9 mm above the tip.
#include "toothprep/safety/plan_safety.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "safety/safety_test_util.hpp"
#include "toothprep/pose/handpiece.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/pose/ur_kinematics.hpp"

using namespace toothprep;
using namespace toothprep::safety;

namespace {

constexpr double kR = 3.0, kH = 5.0;

/// The stump: side wall (n around × m up) and a top cap fan, normals outward, open at z = 0.
TriMesh<double> stump(int n = 96, int m = 20) {
  TriMesh<double> s;
  s.V.resize(n * (m + 1) + 1, 3);
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * std::numbers::pi * i / n;
      s.V.row(j * n + i) << kR * std::cos(a), kR * std::sin(a), kH * j / m;
    }
  s.V.row(n * (m + 1)) << 0, 0, kH;
  s.F.resize(2 * n * m + n, 3);
  int f = 0;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * n + i, b = j * n + (i + 1) % n, c = a + n, d = b + n;
      s.F.row(f++) << a, b, d;
      s.F.row(f++) << a, d, c;
    }
  for (int i = 0; i < n; ++i) s.F.row(f++) << m * n + i, m * n + (i + 1) % n, n * (m + 1);
  return s;
}

/// A closed axis-aligned box.
TriMesh<double> box(const Vec3<double>& lo, const Vec3<double>& hi) {
  TriMesh<double> b;
  b.V.resize(8, 3);
  for (int k = 0; k < 8; ++k) b.V.row(k) << ((k & 1) ? hi.x() : lo.x()), ((k & 2) ? hi.y() : lo.y()), ((k & 4) ? hi.z() : lo.z());
  b.F.resize(12, 3);
  b.F << 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5;
  return b;
}

/// Builds a path in the tooth frame with points at most 0.05 mm apart.
struct PathMaker {
  Toolpath<double> path;
  PathMaker() { path.X_ST = Isometry3<double>::Identity(); }
  void to(const Vec3<double>& q, Segment seg, bool contact = false) {
    if (!path.points.empty()) {
      const Vec3<double> p = path.points.back().p_T;
      const int k = std::max(1, static_cast<int>(std::ceil((q - p).norm() / 0.05)));
      for (int s = 1; s < k; ++s) push(p + (double(s) / k) * (q - p), seg, contact);
    }
    push(q, seg, contact);
  }
  /// A full ring at radius r and height z (starting and ending at angle 0), contact points.
  void ring(double r, double z, Segment seg = Segment::axial) {
    const int n = static_cast<int>(std::ceil(2 * std::numbers::pi * r / 0.05));
    for (int i = 0; i <= n; ++i) {
      const double a = 2 * std::numbers::pi * i / n;
      push(Vec3<double>(r * std::cos(a), r * std::sin(a), z), seg, true);
    }
  }
  void push(const Vec3<double>& p, Segment seg, bool contact) {
    ToolpathPoint<double> t;
    t.p_T = p;
    t.segment = seg;
    t.contact = contact;
    t.feed_mm_s = 1;
    t.time_s = path.points.empty() ? 0.0 : path.points.back().time_s + (p - path.points.back().p_T).norm();
    path.points.push_back(t);
  }
  Toolpath<double> done() {
    pose::yaw_frame(path);   // outward = +y of the tooth frame
    return path;
  }
};

/// Entry straight down beside the wall at angle 0, the ring around the stump at radius `ring_r` (3.5:
/// the flute touches the wall) and height z, then a link to the far side (straight through the stump, or
/// lifted 1 mm over its top), one axial point and the exit straight up.
Toolpath<double> ring_case(double z, bool dipped_link, double ring_r = kR + 0.5) {
  PathMaker m;
  m.to({ring_r, 0, 12}, Segment::entry);
  m.to({ring_r, 0, z}, Segment::entry);
  m.ring(ring_r, z);
  if (dipped_link) {
    m.to({-ring_r, 0, z}, Segment::link);
  } else {
    m.to({ring_r, 0, kH + 1}, Segment::link);
    m.to({-ring_r, 0, kH + 1}, Segment::link);
    m.to({-ring_r, 0, z}, Segment::link);
  }
  m.to({-ring_r, 0.001, z}, Segment::axial, true);
  m.to({-ring_r, 0.001, 12}, Segment::exit);
  return m.done();
}

const SafetyCheck& check(const PlanSafety& s, std::string_view id) {
  const SafetyCheck* c = s.find(id);
  EXPECT_NE(c, nullptr) << id;
  return *c;
}

PlanSafety verdict(const Toolpath<double>& path, const ObstacleMesh* ob, const PlanSafetyOptions& opt = {}) {
  return plan_safety(stump(), path, ob, pose::default_handpiece(), nullptr, opt);
}

}  // namespace

// Every check is reported once, in order, with its id.
TEST(PlanSafety, ReportsEveryCheckInOrder) {
  const auto s = verdict(ring_case(2.0, false), nullptr);
  ASSERT_EQ(s.checks.size(), 7u);
  const std::string_view ids[] = {check_id::plan_size, check_id::reachable, check_id::non_cutting_moves, check_id::cutting_depth,
                                  check_id::shank_design, check_id::bur_clearance, check_id::handpiece_clearance};
  for (std::size_t k = 0; k < 7; ++k) EXPECT_EQ(s.checks[k].id, ids[k]);
}

// A link straight through the stump at z = 2: the tip passes under the top (3 mm of design above it)
// and the flute through the wall. Lifted over the top (flute bottom 1 mm above it), the link is clear.
TEST(PlanSafety, LinkDippedUnderTheDesignFails) {
  const auto bad = verdict(ring_case(2.0, true), nullptr);
  const auto& c = check(bad, check_id::non_cutting_moves);
  EXPECT_EQ(c.status, CheckStatus::failed);
  ASSERT_FALSE(c.where.empty());
  // The tip at the stump's centre lies kH − z = 3 mm under the top: the deepest measure.
  EXPECT_NEAR(c.value, kH - 2.0, 1e-6);
  EXPECT_EQ(c.where.front().segment, "link");
  EXPECT_LE(std::abs(c.where.front().p_tip_S.x()), kR + 1e-9);   // the first point of the deepest stretch: under the top
  EXPECT_NE(c.message.find("link"), std::string::npos) << c.message;
  EXPECT_FALSE(bad.safe());

  const auto good = verdict(ring_case(2.0, false), nullptr);
  const auto& g = check(good, check_id::non_cutting_moves);
  EXPECT_EQ(g.status, CheckStatus::passed) << g.message;
  EXPECT_LE(g.value, 1e-9);
  // The ring touches the wall (contact points): no cut beyond the (zero) recorded depth.
  EXPECT_EQ(check(good, check_id::cutting_depth).status, CheckStatus::passed) << check(good, check_id::cutting_depth).message;
}

// The ring pulled 0.2 mm into the wall (radius 3.3): a cut 0.2 mm deep. Without a recorded protection
// depth it fails by 0.2 mm; recorded at every ring point it passes.
TEST(PlanSafety, CutDeeperThanRecordedFails) {
  auto path = ring_case(2.0, false, kR + 0.3);
  const auto bad = verdict(path, nullptr);
  const auto& c = check(bad, check_id::cutting_depth);
  EXPECT_EQ(c.status, CheckStatus::failed);
  // The wall is a 96-gon: the flute meets it at most 0.2 mm + the polygon's sagitta deep.
  EXPECT_NEAR(c.value, 0.2, 3e-3);
  for (std::size_t i = 0; i < path.points.size(); ++i)
    if (path.points[i].segment == Segment::axial) path.protection_points.push_back({i, 0.2 + 3e-3});
  const auto good = verdict(path, nullptr);
  EXPECT_EQ(check(good, check_id::cutting_depth).status, CheckStatus::passed) << check(good, check_id::cutting_depth).message;
}

// Interpolated points (no contact, no record) between two recorded cutter locations inherit the
// larger recorded depth; an interpolated point next to unrecorded contacts does not.
TEST(PlanSafety, InterpolatedPointsInheritTheirCutterLocationsDepth) {
  PathMaker m;
  m.to({kR + 0.3, -0.5, 2}, Segment::axial, true);
  m.to({kR + 0.3, 0.5, 2}, Segment::axial, false);   // interpolated points inside the wall
  m.path.points.back().contact = true;
  auto path = m.done();
  path.protection_points.push_back({0, 0.25});
  path.protection_points.push_back({path.points.size() - 1, 0.25});
  EXPECT_EQ(check(verdict(path, nullptr), check_id::cutting_depth).status, CheckStatus::passed);
  path.protection_points.clear();
  EXPECT_EQ(check(verdict(path, nullptr), check_id::cutting_depth).status, CheckStatus::failed);
}

// A shank into a wall: the ring at z = 0.5 puts the shank (radius 0.8, from 4.5 to 9.5) against the
// wall up to its top at 5, 0.3 mm deep (0.8 − 0.5). At z = 2 the shank starts above the top.
TEST(PlanSafety, ShankInTheWallFails) {
  const auto bad = verdict(ring_case(0.5, false), nullptr);
  const auto& c = check(bad, check_id::shank_design);
  EXPECT_EQ(c.status, CheckStatus::failed);
  EXPECT_NEAR(c.value, 0.3, 3e-3);
  ASSERT_FALSE(c.where.empty());
  EXPECT_EQ(c.where.front().part, "shank");
  const auto good = verdict(ring_case(2.0, false), nullptr);
  EXPECT_EQ(check(good, check_id::shank_design).status, CheckStatus::passed) << check(good, check_id::shank_design).message;
}

// A neighbour (a box face at x = 4.03) 0.03 mm from the flute on the ring at angle 0 (flute surface at
// x = 4.0): below the 0.05 mm bur clearance; moved to x = 4.08 it passes, with its distance reported.
TEST(PlanSafety, BurPoseCloserThanTheClearanceToANeighbourFails) {
  for (const double gap : {0.03, 0.08}) {
    ObstacleMesh ob;
    append_obstacle(ob, box({kR + 1.0 + gap, -1, 0}, {kR + 3.0, 1, 4}), ObstacleSource::neighbours);
    const auto s = verdict(ring_case(2.0, false), &ob);
    const auto& c = check(s, check_id::bur_clearance);
    if (gap < 0.05) {
      EXPECT_EQ(c.status, CheckStatus::failed) << c.message;
      ASSERT_FALSE(c.where.empty());
      const auto& w = c.where.front();
      EXPECT_EQ(w.part, "flute");
      EXPECT_EQ(w.touches, "the neighbouring teeth");
      EXPECT_NEAR(w.value, gap, 3e-3);   // low by at most the distance mesh's tessellation error
      EXPECT_FALSE(w.collision);
      EXPECT_NEAR(w.p_tip_S.x(), kR + 0.5, 0.05);
      EXPECT_NE(c.message.find("neighbouring teeth"), std::string::npos) << c.message;
    } else {
      EXPECT_EQ(c.status, CheckStatus::passed) << c.message;
      // The closest exact distance sampled: the gap, low at most by the tessellation error.
      EXPECT_NEAR(c.value, gap, 3e-3);
    }
    // The handpiece is far from the box (head 9 mm up): that check passes either way.
    EXPECT_EQ(check(s, check_id::handpiece_clearance).status, CheckStatus::passed) << check(s, check_id::handpiece_clearance).message;
  }
}

// The flute cutting 0.2 mm into an obstacle: a collision, with the overlap depth measured.
TEST(PlanSafety, BurCuttingAnObstacleReportsTheDepth) {
  ObstacleMesh ob;
  append_obstacle(ob, box({kR + 0.8, -1, 0}, {kR + 3.0, 1, 4}), ObstacleSource::scan);
  const auto s = verdict(ring_case(2.0, false), &ob);
  const auto& c = check(s, check_id::bur_clearance);
  ASSERT_EQ(c.status, CheckStatus::failed);
  const auto& w = c.where.front();
  EXPECT_TRUE(w.collision);
  EXPECT_EQ(w.value, 0.0);
  EXPECT_NEAR(w.depth_mm, 0.2, 1e-6);
  EXPECT_NE(c.message.find("cuts 0.200 mm into"), std::string::npos) << c.message;
}

// A step of 6 mm across a thin sheet (obstacle at x = 0, between two far poses): the per-pose check sees
// both poses clear; the tunnelling test flags the step and resampling finds the collision.
TEST(PlanSafety, LongStepThroughAThinObstacleIsResampled) {
  PathMaker m;
  m.to({-3, 20, 20}, Segment::link);
  m.push({3, 20, 20}, Segment::link, false);   // one 6 mm step
  m.to({3, 20, 25}, Segment::exit);
  const auto path = m.done();
  ObstacleMesh ob;
  const TriMesh<double> flat = safety_test::sheet(1.0, 2);   // z = 0 square ±1 mm, turned to the plane x = 0
  TriMesh<double> sheet = flat;
  for (Eigen::Index i = 0; i < sheet.V.rows(); ++i) sheet.V.row(i) << 0, 20 + flat.V(i, 0), 22 + flat.V(i, 1);
  append_obstacle(ob, sheet, ObstacleSource::scan);
  const auto s = verdict(path, &ob);
  const auto& c = check(s, check_id::bur_clearance);
  ASSERT_EQ(c.status, CheckStatus::failed) << c.message;
  bool step = false;
  for (const auto& w : c.where) step = step || (w.first + 1 == w.last && w.part == "flute");
  EXPECT_TRUE(step) << c.message;
}

// An unreachable pose: the UR3e with the tooth 2 m away finds no IK solution; on the nominal set-up
// every pose of the case is reached.
TEST(PlanSafety, UnreachablePoseFails) {
  const auto path = ring_case(2.0, false);
  const auto robot = pose::ur3e<double>();
  const auto hp = pose::default_handpiece();
  auto reach_at = [&](const Isometry3<double>& X_BS) {
    const auto X_BF = pose::flange_poses<double>(pose::tool_poses_B(path, X_BS), hp.X_HF);
    std::vector<double> t;
    for (const auto& p : path.points) t.push_back(p.time_s * 10);   // slow: no speed limit in play
    return pose::check_reachability(robot, std::span<const Isometry3<double>>(X_BF), std::span<const double>(t));
  };
  Isometry3<double> far = nominal_X_BS(path.X_ST);
  far.translation() += Vec3<double>(0, -2000, 0);
  const auto r_far = reach_at(far);
  const auto bad = plan_safety(stump(), path, nullptr, hp, &r_far);
  const auto& c = check(bad, check_id::reachable);
  EXPECT_EQ(c.status, CheckStatus::failed);
  EXPECT_EQ(c.value, double(path.points.size()));
  EXPECT_NE(c.message.find("no IK solution"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("first at point 0"), std::string::npos) << c.message;
  const auto r_near = reach_at(nominal_X_BS(path.X_ST));
  ASSERT_TRUE(r_near.ok());
  EXPECT_EQ(check(plan_safety(stump(), path, nullptr, hp, &r_near), check_id::reachable).status, CheckStatus::passed);
  // Without a report the check is not run, and that blocks the plan.
  const auto none = plan_safety(stump(), path, nullptr, hp, nullptr);
  EXPECT_EQ(check(none, check_id::reachable).status, CheckStatus::not_checked);
  EXPECT_FALSE(none.safe());
  std::vector<Isometry3<double>> one(1);
  const auto short_report = pose::check_reachability(robot, std::span<const Isometry3<double>>(one), std::span<const double>(std::vector<double>{0.0}));
  EXPECT_THROW(plan_safety(stump(), path, nullptr, hp, &short_report), InputError);
}

// A plan beyond the size limit is refused at once; the other checks are not run.
TEST(PlanSafety, PlanBeyondTheSizeLimitIsRefused) {
  const auto path = ring_case(2.0, false);
  PlanSafetyOptions o;
  o.max_points = path.points.size() - 1;
  const auto s = verdict(path, nullptr, o);
  EXPECT_EQ(check(s, check_id::plan_size).status, CheckStatus::failed);
  EXPECT_EQ(check(s, check_id::plan_size).value, double(path.points.size()));
  for (std::size_t k = 1; k < s.checks.size(); ++k) EXPECT_EQ(s.checks[k].status, CheckStatus::not_checked) << s.checks[k].id;
  o.max_points = path.points.size();
  EXPECT_EQ(check(verdict(path, nullptr, o), check_id::plan_size).status, CheckStatus::passed);
}

// Everything safe: the lifted case with a distant neighbour and a reachable set-up passes every check.
TEST(PlanSafety, SafeCasePassesEveryCheck) {
  const auto path = ring_case(2.0, false);
  ObstacleMesh ob;
  append_obstacle(ob, box({kR + 1.5, -1, 0}, {kR + 3.0, 1, 4}), ObstacleSource::neighbours);
  const auto robot = pose::ur3e<double>();
  const auto hp = pose::default_handpiece();
  const auto X_BF = pose::flange_poses<double>(pose::tool_poses_B(path, nominal_X_BS(path.X_ST)), hp.X_HF);
  std::vector<double> t;
  for (const auto& p : path.points) t.push_back(p.time_s * 10);
  const auto reach = pose::check_reachability(robot, std::span<const Isometry3<double>>(X_BF), std::span<const double>(t));
  const auto s = plan_safety(stump(), path, &ob, hp, &reach);
  for (const auto& c : s.checks) EXPECT_TRUE(c.passed()) << c.id << ": " << c.message;
  EXPECT_TRUE(s.safe());
  EXPECT_TRUE(s.blocking().empty());
  ASSERT_EQ(s.clearance_mm.size(), path.points.size());
  const double closest = *std::min_element(s.clearance_mm.begin(), s.clearance_mm.end());
  EXPECT_GE(closest, 0.05);          // lower bounds, never below a clearance they were proven to keep …
  EXPECT_LE(closest, 0.5 + 1e-9);    // … nor above the flute's true distance to the box
}

// Bad options are input errors.
TEST(PlanSafety, BadOptionsThrow) {
  const auto path = ring_case(2.0, false);
  PlanSafetyOptions o;
  o.bur_clearance_mm = -1;
  EXPECT_THROW(verdict(path, nullptr, o), InputError);
  o = {};
  o.design_tolerance_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(verdict(path, nullptr, o), InputError);
  EXPECT_THROW(plan_safety(TriMesh<double>{}, path, nullptr, pose::default_handpiece(), nullptr), InputError);
}

// Named degenerate cases of the closed form: a face touching the slab's bottom plane only along an
// edge or a vertex (the stump's top row and cap at the shank's lower end) is not inside; a floor exactly
// at the flute's bottom is excluded (h > tol), one just above it is in by the full radius.
TEST(PlanSafety, CylinderOverlapDegenerateCases) {
  const ContactMesh<double> cm(stump());
  const auto tol = Tolerances<double>::for_scalar();
  // Axis 0.5 outside the wall, the slab's bottom exactly at the top (z = 5): nothing is inside.
  EXPECT_EQ(safety::detail::cylinder_overlap_depth(0.8, 4, 9, cm, Vec3<double>(kR + 0.5, 0, 1.0), tol), 0.0);
  // The slab's bottom 0.5 below the top: the wall and the cap are 0.5 from the axis: 0.3 deep.
  EXPECT_NEAR(safety::detail::cylinder_overlap_depth(0.8, 4, 9, cm, Vec3<double>(kR + 0.5, 0, 0.5), tol), 0.3, 1e-12);
  // The axis over the cap: the flute bottom exactly on it, then 1e-6 below it.
  EXPECT_EQ(safety::detail::cylinder_overlap_depth(0.5, 0, 4, cm, Vec3<double>(0.2, 0.1, kH), tol), 0.0);
  EXPECT_NEAR(safety::detail::cylinder_overlap_depth(0.5, 0, 4, cm, Vec3<double>(0.2, 0.1, kH - 1e-6), tol), 0.5, 1e-12);
}

// The closed-form cylinder overlap equals the contact kernel's flat-end overlap (golden-section search
// per face) on the stump and on the phantom molar's design, at seeded random cutter locations near them.
TEST(PlanSafety, CylinderOverlapMatchesTheKernel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto pc = [] {
    phantom::PhantomOptions o;
    o.resolution_mm = 0.3;
    return phantom::make_phantom(o);
  }();
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  for (const TriMesh<double>* m : {static_cast<const TriMesh<double>*>(nullptr), &pc.prepared}) {
    const TriMesh<double> mesh = m ? *m : stump();
    const ContactMesh<double> cm(mesh, m ? X_TS : Isometry3<double>::Identity());
    const auto bb = cm.tree().bounds();
    for (const double r : {0.5, 0.8})
      for (const double L : {4.0, 1.0}) {
        const FlatEndCutter<double> cutter(r, L);
        int inside = 0;
        for (int k = 0; k < 400; ++k) {
          const Vec3<double> c = 0.5 * (bb.min() + bb.max());
          const Vec3<double> h = 0.5 * (bb.max() - bb.min()) + Vec3<double>(1, 1, 1);
          const Vec3<double> cl(c.x() + h.x() * u(rng), c.y() + h.y() * u(rng), c.z() + h.z() * u(rng));
          const double want = cutter_overlap_depth(cutter, cm, cl);
          const double got = safety::detail::cylinder_overlap_depth(r, 0, L, cm, cl, Tolerances<double>::for_scalar());
          ASSERT_NEAR(got, want, 1e-7) << "r " << r << " L " << L << " cl " << cl.transpose();
          // Raised by h0 it is the kernel's cutter placed h0 higher (the shank above the flute).
          const double h0 = 0.5 * L;
          ASSERT_NEAR(safety::detail::cylinder_overlap_depth(r, h0, h0 + L, cm, cl, Tolerances<double>::for_scalar()),
                      cutter_overlap_depth(cutter, cm, Vec3<double>(cl + Vec3<double>(0, 0, h0))), 1e-7)
              << "r " << r << " L " << L << " cl " << cl.transpose();
          inside += want > 0 ? 1 : 0;
        }
        EXPECT_GT(inside, 40) << "the sampled locations must often overlap the mesh";
      }
  }
}
