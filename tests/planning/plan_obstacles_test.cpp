// Tests of planning/plan_preparation.hpp with what the bur must not touch: the neighbours, the gingiva
// and the cheek (PlanInputs::obstacles_S), the stump under the non-cutting moves, the shank, and the
// bounds on a plan's size. Every geometric claim is checked with the independent oracle of
// tests/planning/bur_oracle.hpp (exact cylinders, subdivided triangles), not the planner's kernels.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "planning/bur_oracle.hpp"
#include "planning/plan_checks.hpp"
#include "planning/test_meshes.hpp"
#include "support/coarse_plan.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning.hpp"

namespace {

using namespace toothprep;

double obstacle_stock_top(const TriMesh<double>& unprepared_S, const Isometry3<double>& X_ST) {
  const Isometry3<double> X_TS = X_ST.inverse();
  double z = -1e300;
  for (Eigen::Index i = 0; i < unprepared_S.V.rows(); ++i) z = std::max(z, (X_TS * Eigen::Vector3d(unprepared_S.V.row(i).transpose())).z());
  return z;
}

/// The scan without the target tooth: neighbours, gingiva, cheek.
TriMesh<double> obstacles_of(const phantom::PhantomCase& pc) {
  TriMesh<double> m;
  for (const auto& n : pc.neighbours) m = m.F.rows() ? concatenate(m, n) : n;
  if (pc.gingiva) m = concatenate(m, *pc.gingiva);
  if (pc.cheek) m = concatenate(m, *pc.cheek);
  return m;
}

TriMesh<double> in_frame(const TriMesh<double>& m_S, const Isometry3<double>& X_TS) {
  TriMesh<double> m = m_S;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) m.V.row(i) = (X_TS * Eigen::Vector3d(m_S.V.row(i).transpose())).transpose();
  return m;
}

bool cutting(Segment s) {
  return s == Segment::prefinishing || s == Segment::axial || s == Segment::transition || s == Segment::occlusal;
}

test::BurSolid bur_of(const PlanOptions<double>& o) {
  return {o.cutter.radius_mm, o.cutter.flute_length_mm, o.shank.radius_mm, o.shank.length_mm};
}

struct OracleReport {
  double min_obstacle_mm = 1e300;        ///< smallest lower bound of the bur–obstacle distance over all points
  std::size_t worst_obstacle_point = 0;
  double max_move_depth_mm = 0;          ///< largest design depth inside the bur at a non-cutting point
  std::size_t worst_move_point = 0;
  std::size_t moves = 0;
};

/// Every point of the plan against the obstacles (distance) and, for non-cutting points, the design
/// (depth), with the oracle.
OracleReport check_with_oracle(const Toolpath<double>& tp, const TriMesh<double>& design_S, const TriMesh<double>* obstacles_S,
                               const PlanOptions<double>& opt) {
  OracleReport r;
  const Isometry3<double> X_TS = tp.X_ST.inverse();
  const auto bur = bur_of(opt);
  const TriMesh<double> design_T = in_frame(design_S, X_TS);
  test::MeshOracle design(design_T);
  std::optional<TriMesh<double>> obs_T;
  std::optional<test::MeshOracle> obstacles;
  if (obstacles_S) {
    obs_T = in_frame(*obstacles_S, X_TS);
    obstacles.emplace(*obs_T);
  }
  for (std::size_t i = 0; i < tp.points.size(); ++i) {
    const Eigen::Vector3d& p = tp.points[i].p_T;
    if (obstacles) {
      const double d = obstacles->min_distance(bur, p, opt.obstacle_clearance_mm);
      if (d < r.min_obstacle_mm) r.min_obstacle_mm = d, r.worst_obstacle_point = i;
    }
    if (!cutting(tp.points[i].segment)) {
      ++r.moves;
      const double d = design.max_depth(bur, p);
      if (d > r.max_move_depth_mm) r.max_move_depth_mm = d, r.worst_move_point = i;
    }
  }
  return r;
}

std::string obstacle_case_name(const phantom::PhantomOptions& o) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s tilt %.0f° gap %.2f mm%s", std::string(to_string(o.kind)).c_str(), o.tilt_deg, o.interproximal_gap_mm,
                o.cheek ? " cheek" : "");
  return buf;
}

using ObstacleCase = std::tuple<ToothKind, double, double>;
class ObstaclePlan : public ::testing::TestWithParam<ObstacleCase> {};

// Every phantom kind, tilted 0, 12 and 25° against its neighbours with 0.05 or 0.2 mm contacts, with
// gingiva (and the cheek on the tight cases): the plan keeps the whole bur (flute and shank) at least
// the clearance from every obstacle at every point, no non-cutting move reaches into the design, every
// cutting point's overlap with the design is within its recorded protection depth, and the planner's
// own invariants hold.
TEST_P(ObstaclePlan, TheBurKeepsTheClearanceAndNoMoveCutsTheStump) {
  const auto [kind, tilt, gap] = GetParam();
  phantom::PhantomOptions po;
  po.kind = kind;
  po.resolution_mm = 0.3;
  po.tilt_deg = tilt;
  po.interproximal_gap_mm = gap;
  po.cheek = gap < 0.1;
  const auto pc = phantom::make_phantom(po);
  const std::string what = obstacle_case_name(po);
  const TriMesh<double> obstacles = obstacles_of(pc);
  PlanInputs<double> in;
  in.tooth = kind;
  in.X_ST = pc.X_ST;
  in.finishing_line_S = pc.finishing_line_S;
  if (is_posterior(kind)) in.occlusal_axial_loop_S = pc.occlusal_axial_edge_S;
  in.stock_top_z_T = obstacle_stock_top(pc.unprepared, pc.X_ST);
  in.obstacles_S = &obstacles;
  const auto opt = test::coarse_plan_options();
  const auto res = plan_preparation(pc.prepared, in, opt);
  ASSERT_TRUE(res.ok) << what << ": " << res.reason;
  EXPECT_GT(res.diagnostics.obstacle_faces, 0) << what;
  test::check_plan(res, pc.prepared, pc.finishing_line_S, *in.stock_top_z_T, opt, what);
  const auto rep = check_with_oracle(res.toolpath, pc.prepared, &obstacles, opt);
  EXPECT_GE(rep.min_obstacle_mm, opt.obstacle_clearance_mm)
      << what << ": point " << rep.worst_obstacle_point << " (" << to_string(res.toolpath.points[rep.worst_obstacle_point].segment) << ") at "
      << res.toolpath.points[rep.worst_obstacle_point].p_T.transpose() << " is " << rep.min_obstacle_mm << " mm from an obstacle";
  EXPECT_GT(rep.moves, 10u) << what;
  EXPECT_LE(rep.max_move_depth_mm, 1e-6) << what << ": non-cutting point " << rep.worst_move_point << " ("
                                         << to_string(res.toolpath.points[rep.worst_move_point].segment) << ") at "
                                         << res.toolpath.points[rep.worst_move_point].p_T.transpose() << " is "
                                         << rep.max_move_depth_mm << " mm inside the design";
  // Cutting points: the design reaches into the bur no deeper than recorded (interpolated points: the
  // chordal tolerance), checked with the oracle on a sample of points.
  std::map<std::size_t, double> prot;
  for (const auto& p : res.toolpath.protection_points) prot[p.index] = p.penetration_mm;
  const Isometry3<double> X_TS = pc.X_ST.inverse();
  const TriMesh<double> design_T = in_frame(pc.prepared, X_TS);
  test::MeshOracle design(design_T);
  const auto bur = bur_of(opt);
  int bad = 0;
  for (std::size_t i = 0; i < res.toolpath.points.size(); i += 3) {
    const auto& q = res.toolpath.points[i];
    if (!cutting(q.segment)) continue;
    const auto it = prot.find(i);
    const double allowed = (it != prot.end() ? it->second : 0.0) + (q.contact ? 1e-6 : 2e-3);
    const double d = design.max_depth(bur, q.p_T);
    if (d > allowed && bad++ < 5)
      ADD_FAILURE() << what << ": cutting point " << i << " (" << to_string(q.segment) << ") at " << q.p_T.transpose() << " is " << d
                    << " mm inside the design, allowed " << allowed;
  }
  EXPECT_EQ(bad, 0) << what;
  // Protection points pulled in by the neighbours carry that cause; the diagnostics agree.
  int neighbour = 0;
  for (const auto& p : res.toolpath.protection_points) neighbour += p.cause == ProtectionCause::neighbour;
  EXPECT_EQ(neighbour, res.diagnostics.protection_points_neighbour) << what;
}

INSTANTIATE_TEST_SUITE_P(AllKindsTiltsGaps, ObstaclePlan,
                         ::testing::Combine(::testing::Values(ToothKind::molar, ToothKind::premolar, ToothKind::canine, ToothKind::incisor),
                                            ::testing::Values(0.0, 12.0, 25.0), ::testing::Values(0.05, 0.2)),
                         [](const auto& info) {
                           char buf[96];
                           std::snprintf(buf, sizeof buf, "%s_tilt%02.0f_gap%03.0f", std::string(to_string(std::get<0>(info.param))).c_str(),
                                         std::get<1>(info.param), 100 * std::get<2>(info.param));
                           return std::string(buf);
                         });

// Without obstacles the non-cutting moves still never pass through the design (the incisor's links
// between its pre-finishing runs used to go straight through the stump), on every kind.
TEST(PlanObstacles, NoMoveReachesIntoTheDesign) {
  for (const ToothKind kind : {ToothKind::molar, ToothKind::premolar, ToothKind::canine, ToothKind::incisor}) {
    phantom::PhantomOptions po;
    po.kind = kind;
    po.resolution_mm = 0.3;
    const auto pc = phantom::make_phantom(po);
    PlanInputs<double> in;
    in.tooth = kind;
    in.X_ST = pc.X_ST;
    in.finishing_line_S = pc.finishing_line_S;
    if (is_posterior(kind)) in.occlusal_axial_loop_S = pc.occlusal_axial_edge_S;
    in.stock_top_z_T = obstacle_stock_top(pc.unprepared, pc.X_ST);
    const auto opt = test::coarse_plan_options();
    const auto res = plan_preparation(pc.prepared, in, opt);
    ASSERT_TRUE(res.ok) << to_string(kind) << ": " << res.reason;
    const auto rep = check_with_oracle(res.toolpath, pc.prepared, nullptr, opt);
    EXPECT_LE(rep.max_move_depth_mm, 1e-6) << to_string(kind) << ": non-cutting point " << rep.worst_move_point << " at "
                                           << res.toolpath.points[rep.worst_move_point].p_T.transpose() << " is " << rep.max_move_depth_mm
                                           << " mm inside the design";
    if (!is_posterior(kind)) {
      EXPECT_GE(res.diagnostics.lifted_links, 3) << to_string(kind);   // between the anterior runs
    }
  }
}

// A block overhanging the synthetic molar's footprint on +x (the finishing line has radius 4; the
// block's inner face is at x = 3.6, from z = 2 to 7): the layers there are pulled inward until the bur
// keeps the clearance, cutting into the design (protection points, cause "neighbour", all on the +x
// side), and the clearance holds; without the block there is no such point.
TEST(PlanObstacles, AnOverhangingNeighbourMakesNeighbourProtectionPoints) {
  const auto mesh = test::revolved(test::molar_profile(), 180);
  PlanInputs<double> in;
  in.tooth = ToothKind::molar;
  in.finishing_line_S = mesh.V.topRows(180);
  in.occlusal_axial_loop_S = mesh.V.middleRows(22 * 180, 180);
  in.stock_top_z_T = 6.0;
  auto opt = test::coarse_plan_options();
  const auto plain = plan_preparation(mesh, in, opt);
  ASSERT_TRUE(plain.ok) << plain.reason;
  for (const auto& p : plain.toolpath.protection_points) EXPECT_EQ(p.cause, ProtectionCause::footprint);
  // The block: x ∈ [3.6, 6], y ∈ [−1.5, 1.5], z ∈ [2, 7], as a closed box.
  const TriMesh<double> block = test::box({3.6, -1.5, 2.0}, {6.0, 1.5, 7.0});
  in.obstacles_S = &block;
  const auto res = plan_preparation(mesh, in, opt);
  ASSERT_TRUE(res.ok) << res.reason;
  EXPECT_GT(res.diagnostics.protection_points_neighbour, 10);
  EXPECT_GT(res.diagnostics.pulled_points, 10);
  // The wall at the block's height is at r ≈ 2.6 … 2.9: the bur pulled to x ≤ 3.6 − 0.8 − clearance
  // cuts into it by about 0.3 mm at most.
  EXPECT_GT(res.diagnostics.max_penetration_neighbour_mm, 0.05);
  EXPECT_LT(res.diagnostics.max_penetration_neighbour_mm, 1.0);
  for (const auto& p : res.toolpath.protection_points)
    if (p.cause == ProtectionCause::neighbour) {
      const auto& q = res.toolpath.points[p.index].p_T;
      EXPECT_GT(q.x(), 1.0) << q.transpose();
      EXPECT_LT(std::abs(q.y()), 1.5 + 0.9) << q.transpose();
    }
  test::check_plan(res, mesh, in.finishing_line_S, 6.0, opt, "synthetic molar with a block");
  const auto rep = check_with_oracle(res.toolpath, mesh, &block, opt);
  EXPECT_GE(rep.min_obstacle_mm, opt.obstacle_clearance_mm) << "point " << rep.worst_obstacle_point << " at "
                                                            << res.toolpath.points[rep.worst_obstacle_point].p_T.transpose();
  EXPECT_LE(rep.max_move_depth_mm, 1e-6);
  // The toolpath file keeps the causes.
  const auto j = toolpath_to_json(res.toolpath);
  int in_file = 0;
  for (const auto& p : j["protection_points"]) in_file += p["cause"] == "neighbour";
  EXPECT_EQ(in_file, res.diagnostics.protection_points_neighbour);
}

// An obstacle over the whole tooth leaves no clear position: the plan is refused with the reason.
TEST(PlanObstacles, AnObstacleOverTheAxisIsRefused) {
  const auto mesh = test::revolved(test::molar_profile(), 120);
  PlanInputs<double> in;
  in.tooth = ToothKind::molar;
  in.finishing_line_S = mesh.V.topRows(120);
  in.occlusal_axial_loop_S = mesh.V.middleRows(22 * 120, 120);
  in.stock_top_z_T = 6.0;
  const TriMesh<double> lid = test::box({-6, -6, 6.5}, {6, 6, 7.0});
  in.obstacles_S = &lid;
  const auto res = plan_preparation(mesh, in, test::coarse_plan_options());
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.reason.find("obstacle"), std::string::npos) << res.reason;
}

// The shank: on a design whose wall rises straight (no convergence) 6 mm above a 1.05 mm shoulder,
// a 1.6 mm shank cannot follow a 1.0 mm flute down to the shoulder (it would enter the wall 4 mm
// above the tip). The drop onto the shoulder is the shank's: the first layer rises until the shank
// clears the wall's top (tip at 6 − 4 = 2 mm), material is left under it, and the shank never enters
// the design anywhere.
TEST(PlanObstacles, TheShankKeepsTheFluteOffAStraightWall) {
  std::vector<std::array<double, 2>> prof{{4.0, 0.0}, {3.5, 0.0}, {2.95, 0.0}};
  for (int i = 1; i <= 30; ++i) prof.push_back({2.95, 6.0 * i / 30.0});
  for (int i = 1; i <= 10; ++i) prof.push_back({2.95 * (1 - i / 10.0), 6.0});
  const auto mesh = test::revolved(prof, 120);
  PlanInputs<double> in;
  in.tooth = ToothKind::molar;
  in.finishing_line_S = mesh.V.topRows(120);
  in.occlusal_axial_loop_S = mesh.V.middleRows(32 * 120, 120);   // the wall's top rim at z = 6
  in.stock_top_z_T = 7.0;
  auto opt = test::coarse_plan_options();
  opt.prefinish = false;
  const auto res = plan_preparation(mesh, in, opt);
  ASSERT_TRUE(res.ok) << res.reason;
  EXPECT_NEAR(res.diagnostics.first_layer_max_raise_mm, 2.0, 1e-6);
  const TriMesh<double> design_T = in_frame(mesh, res.toolpath.X_ST.inverse());
  test::MeshOracle design(design_T);
  const test::BurSolid shank_only{0.0, 4.0, 0.8, 5.0};
  double worst_shank = 0, lowest_cut = 1e300;
  for (const auto& q : res.toolpath.points) {
    worst_shank = std::max(worst_shank, design.max_depth(shank_only, q.p_T));
    if (cutting(q.segment)) lowest_cut = std::min(lowest_cut, q.p_T.z());
  }
  EXPECT_LE(worst_shank, 1e-6);
  EXPECT_NEAR(lowest_cut, 2.0, 1e-6);
  // Without the shank (a long-necked bur) the flute reaches the shoulder.
  opt.shank = BurShank{0.0, 0.0};
  const auto bare = plan_preparation(mesh, in, opt);
  ASSERT_TRUE(bare.ok) << bare.reason;
  EXPECT_NEAR(bare.diagnostics.first_layer_max_raise_mm, 0.0, 1e-9);
}

// Size bounds: a design given in micrometres (×1000) or metres (×0.001) is refused before any query
// with the unit it looks like; a tooth-sized design with a small max_points is refused before the
// stages with the bound named.
TEST(PlanObstacles, ADesignFarOutsideToothSizeOrAPathTooLargeIsRefused) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::premolar;
  po.resolution_mm = 0.4;
  const auto pc = phantom::make_phantom(po);
  PlanInputs<double> in;
  in.tooth = ToothKind::premolar;
  in.X_ST = pc.X_ST;
  in.finishing_line_S = pc.finishing_line_S;
  in.occlusal_axial_loop_S = pc.occlusal_axial_edge_S;
  for (const auto& [scale, unit] : {std::pair{1000.0, "micrometres"}, std::pair{0.001, "metres"}}) {
    TriMesh<double> m = pc.prepared;
    m.V *= scale;
    PlanInputs<double> s = in;
    s.finishing_line_S *= scale;
    s.occlusal_axial_loop_S *= scale;
    s.X_ST.translation() *= scale;
    const auto res = plan_preparation(m, s, test::coarse_plan_options());
    EXPECT_FALSE(res.ok) << scale;
    EXPECT_NE(res.reason.find(unit), std::string::npos) << res.reason;
    EXPECT_NE(res.reason.find("tooth size"), std::string::npos) << res.reason;
    EXPECT_EQ(res.diagnostics.q_setup.drop + res.diagnostics.q_axial.push, 0) << "refused before any query";
    // The analysis entry point refuses before the analysis.
    AnalysisInputs<double> ai;
    ai.tooth = ToothKind::premolar;
    ai.outward_S = pc.outward_S;
    const auto pp = plan_preparation(m, ai, test::coarse_plan_options());
    EXPECT_FALSE(pp.plan.ok);
    EXPECT_NE(pp.plan.reason.find(unit), std::string::npos) << pp.plan.reason;
  }
  auto opt = test::coarse_plan_options();
  opt.max_points = 5000;
  const auto res = plan_preparation(pc.prepared, in, opt);
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.reason.find("max_points = 5000"), std::string::npos) << res.reason;
  EXPECT_GT(res.diagnostics.estimated_points, 5000);
  EXPECT_EQ(res.diagnostics.q_axial.push, 0) << "refused before the stages";
  // The estimate is close to the real size: within a factor of two of the plan's points.
  opt.max_points = 0;
  const auto full = plan_preparation(pc.prepared, in, opt);
  ASSERT_TRUE(full.ok) << full.reason;
  const double ratio = double(full.diagnostics.estimated_points) / double(full.toolpath.points.size());
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
}

// The plan with obstacles is the same for any thread count.
TEST(PlanObstacles, ThreadCountDoesNotChangeThePlan) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::premolar;
  po.resolution_mm = 0.3;
  po.tilt_deg = 25;
  po.interproximal_gap_mm = 0.05;
  const auto pc = phantom::make_phantom(po);
  const TriMesh<double> obstacles = obstacles_of(pc);
  PlanInputs<double> in;
  in.tooth = po.kind;
  in.X_ST = pc.X_ST;
  in.finishing_line_S = pc.finishing_line_S;
  in.occlusal_axial_loop_S = pc.occlusal_axial_edge_S;
  in.stock_top_z_T = obstacle_stock_top(pc.unprepared, pc.X_ST);
  in.obstacles_S = &obstacles;
  auto opt = test::coarse_plan_options();
  opt.threads = 1;
  const auto ref = plan_preparation(pc.prepared, in, opt);
  ASSERT_TRUE(ref.ok) << ref.reason;
  EXPECT_GT(ref.diagnostics.protection_points_neighbour, 0);
  for (const int threads : {2, 3}) {
    opt.threads = threads;
    const auto res = plan_preparation(pc.prepared, in, opt);
    ASSERT_TRUE(res.ok);
    ASSERT_EQ(res.toolpath.points.size(), ref.toolpath.points.size()) << threads;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < ref.toolpath.points.size(); ++i)
      differ += !(res.toolpath.points[i].p_T == ref.toolpath.points[i].p_T && res.toolpath.points[i].segment == ref.toolpath.points[i].segment);
    EXPECT_EQ(differ, 0u) << threads;
    ASSERT_EQ(res.toolpath.protection_points.size(), ref.toolpath.protection_points.size());
    for (std::size_t i = 0; i < ref.toolpath.protection_points.size(); ++i) {
      EXPECT_EQ(res.toolpath.protection_points[i].index, ref.toolpath.protection_points[i].index);
      EXPECT_EQ(res.toolpath.protection_points[i].cause, ref.toolpath.protection_points[i].cause);
    }
    EXPECT_EQ(res.diagnostics.q_axial.obstacle + res.diagnostics.q_prefinishing.obstacle,
              ref.diagnostics.q_axial.obstacle + ref.diagnostics.q_prefinishing.obstacle);
  }
}

}  // namespace
