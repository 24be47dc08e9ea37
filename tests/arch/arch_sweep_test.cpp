// The arch sweep: every tooth of both bundled real arches (tests/data/real/sjtu-case0-arch, numbered by
// label_dental_arch) designed between its real neighbours with the rest of its arch as the scan, and
// phantom whole teeth with roots of every kind, run through design → plan → yaw framing → UR3e
// reachability → the library's safety gate (safety::plan_safety on the CLI's obstacles) → simulation →
// deviation (tests/arch/sweep.hpp). For each tooth, either the plan passes the gate — and then,
// independently of the gate, the simulated bur removes 0 mm³ of the neighbours, and the gate's own
// figures meet their thresholds — or the tooth is refused with a reason. No accepted plan may be
// unsafe, and every molar and premolar of the real arches must plan.
#include <gtest/gtest.h>

#include <iostream>
#include <map>
#include <string>

#include "arch/cases.hpp"
#include "arch/report.hpp"

namespace {

using namespace toothprep;
using namespace toothprep::sweep;

/// An accepted plan held to the facts: every gate check passed with its value on the right side of its
/// threshold, the path reachable, and the simulation (which the gate does not run) leaving the
/// neighbours untouched. A refused tooth must name its reason; one refused by the gate, a blocking check.
void expect_safe_if_accepted(const SweepRow& r, const safety::PlanSafetyOptions& g) {
  std::cout << row_line(r) << std::endl;
  ASSERT_FALSE(r.stage.empty());
  if (!r.accepted) {
    EXPECT_FALSE(r.reason.empty()) << r.name << ": refused without a reason";
    if (r.stage == "gate") {
      EXPECT_FALSE(r.gate.blocking().empty()) << r.name << ": refused by the gate, yet no check blocks";
    }
    return;
  }
  ASSERT_TRUE(r.gated) << r.name;
  for (const auto& c : r.gate.checks) {
    EXPECT_TRUE(c.passed()) << r.name << ": " << c.id << " " << c.message;
    EXPECT_TRUE(c.upper_limit ? c.value <= c.threshold : c.value >= c.threshold)
        << r.name << ": " << c.id << " passed with " << c.value << " against " << c.threshold;
  }
  EXPECT_GE(r.min_bur_clearance_mm, g.bur_clearance_mm) << r.name << ": bur clearance to the obstacles";
  EXPECT_GE(r.min_handpiece_clearance_mm, g.handpiece_clearance_mm) << r.name << ": handpiece clearance";
  EXPECT_TRUE(r.reachable) << r.name;
  EXPECT_GT(r.points, 0u);
  EXPECT_GT(r.planned_time_s, 0.0);
  ASSERT_TRUE(r.simulated) << r.name;
  EXPECT_EQ(r.neighbour_intersection_mm3, 0.0) << r.name << ": passed the gate, yet the simulated bur cuts "
                                               << r.neighbour_intersection_mm3 << " mm³ of the neighbours";
  EXPECT_GE(r.min_in_situ_excl_mm, -0.1) << r.name << ": accepted, yet the simulated tooth lies " << -r.min_in_situ_excl_mm
                                         << " mm inside the design";
}

/// Every molar and premolar plans (the bar for the real arches); an incisor or canine may be
/// refused, safely and with its reason, asserted above, and is printed as "REFUSED" so the table shows it.
void expect_posterior_planned(const SweepRow& r) {
  if (is_posterior(r.kind))
    EXPECT_TRUE(r.accepted) << r.name << " (" << to_string(r.kind) << ") was refused at " << r.stage << ": " << r.reason;
  else if (!r.accepted)
    std::cout << "REFUSED: " << r.name << " (" << to_string(r.kind) << ") at " << r.stage << ": " << r.reason << std::endl;
}

/// The arch test's options: the sweep's, without simulating a plan the gate refused.
SweepOptions arch_options() {
  SweepOptions o = sweep_options();
  o.stop_at_first_refusal = true;
  return o;
}

class RealArchTooth : public testing::TestWithParam<int> {};

TEST_P(RealArchTooth, PlansSafelyOrIsRefused) {
  const RealArches& arches = real_arches(TOOTHPREP_TEST_DATA);
  const SweepCase c = real_case(arches, GetParam());
  ASSERT_EQ(c.kind, fdi_tooth_kind(GetParam()));
  ASSERT_FALSE(c.neighbours_S.empty());
  const SweepOptions opt = arch_options();
  const SweepRow r = run_sweep_case(c, opt);
  expect_safe_if_accepted(r, opt.gate);
  expect_posterior_planned(r);
}

INSTANTIATE_TEST_SUITE_P(Fdi, RealArchTooth, testing::ValuesIn(real_arch_fdis()),
                         [](const testing::TestParamInfo<int>& i) { return "tooth" + std::to_string(i.param); });

class PhantomWholeTooth : public testing::TestWithParam<WholeTooth> {};

TEST_P(PhantomWholeTooth, PlansSafelyOrIsRefused) {
  const auto pc = make_whole_tooth(GetParam());
  ASSERT_EQ(int(pc.root_apex_S.size()), GetParam().roots);
  const SweepOptions opt = arch_options();
  const SweepRow r = run_sweep_case(phantom_case(pc, whole_tooth_name(GetParam()), false), opt);
  expect_safe_if_accepted(r, opt.gate);
  // The designer may refuse a whole tooth whose clinical crown it cannot find (with its reason, asserted
  // above); the phantom roots are synthetic, so a refusal here is reported, not failed.
  if (!r.accepted) std::cout << "REFUSED: " << r.name << " at " << r.stage << ": " << r.reason << std::endl;
}

INSTANTIATE_TEST_SUITE_P(Kinds, PhantomWholeTooth, testing::ValuesIn(whole_teeth()), [](const testing::TestParamInfo<WholeTooth>& i) {
  return std::string(to_string(i.param.kind)) + "_" + std::to_string(i.param.roots) + "roots";
});

// The arch data behind the sweep: both jaws hold the 14 crowns 11–17, 21–27 / 31–37, 41–47, each
// with one or two arch neighbours (the last molars one).
TEST(ArchSweepCases, BothArchesHoldFourteenNumberedCrowns) {
  const RealArches& arches = real_arches(TOOTHPREP_TEST_DATA);
  EXPECT_EQ(arches.upper.teeth.size(), 14u);
  EXPECT_EQ(arches.lower.teeth.size(), 14u);
  for (int fdi : real_arch_fdis()) {
    const SweepCase c = real_case(arches, fdi);
    EXPECT_EQ(c.neighbours_S.size(), fdi % 10 == 7 ? 1u : 2u) << fdi;
    EXPECT_GT(c.rest_S.F.rows(), 10 * c.unprepared_S.F.rows() / 2) << fdi;
  }
}

// The harness's verdict refuses what it must: on the phantom molar's obstacles as the harness builds
// them (case_obstacles), a hand-made link diving through the design, the same points as cutting moves,
// and a bur sitting inside the distal neighbour are each blocked by the gate with the right check (so
// neither the obstacle scene nor the verdict can pass vacuously).
TEST(ArchSweepVerdict, RefusesLinksUnderTheDesignAndBurInTheNeighbour) {
  phantom::PhantomOptions po;
  po.resolution_mm = 0.3;
  const auto pc = phantom::make_phantom(po);
  const SweepCase c = phantom_case(pc, "phantom molar", true);
  const TriMesh<double> scan = concatenate(c.unprepared_S, c.rest_S);
  const TriMesh<double> neighbours = concatenate(pc.neighbours[0], pc.neighbours[1]);
  const auto ob = case_obstacles(scan, c.unprepared_S, neighbours, pc.finishing_line_S, pc.X_ST);
  ASSERT_TRUE(ob.any);
  EXPECT_GT(ob.obstacles.num_removed, 0u) << "the target's crown is told apart in the scan";
  Toolpath<double> tp;
  tp.X_ST = pc.X_ST;
  // A vertical link through the middle of the stump, from 8 mm above the tooth frame's origin down to
  // 1 mm below it (the shank, above the 4 mm flutes, then reaches into the occlusal table too).
  for (int i = 0; i <= 180; ++i) {
    ToolpathPoint<double> p;
    p.p_T = Vec3<double>(0, 0, 8.0 - 0.05 * i);
    p.segment = Segment::link;
    p.time_s = 0.01 * i;
    tp.points.push_back(p);
  }
  pose::yaw_frame(tp);
  const auto hp = pose::default_handpiece();
  auto v = safety::plan_safety(pc.prepared, tp, &ob.obstacles, hp, nullptr);
  EXPECT_FALSE(v.safe());
  ASSERT_NE(v.find(safety::check_id::non_cutting_moves), nullptr);
  EXPECT_EQ(v.find(safety::check_id::non_cutting_moves)->status, safety::CheckStatus::failed);
  EXPECT_GT(v.find(safety::check_id::non_cutting_moves)->value, 0.4);   // the flute (r = 0.5) wholly inside
  EXPECT_EQ(v.find(safety::check_id::reachable)->status, safety::CheckStatus::not_checked);
  EXPECT_NE(gate_reasons(v).find("non_cutting_moves"), std::string::npos) << gate_reasons(v);
  // The same points as cutting moves cut the design deeper than any protection depth; the shank enters it too.
  for (auto& p : tp.points) p.segment = Segment::axial;
  v = safety::plan_safety(pc.prepared, tp, &ob.obstacles, hp, nullptr);
  EXPECT_EQ(v.find(safety::check_id::cutting_depth)->status, safety::CheckStatus::failed);
  EXPECT_EQ(v.find(safety::check_id::shank_design)->status, safety::CheckStatus::failed);
  // Moved into the distal neighbour's centre: the bur check fails with the bur overlapping an obstacle.
  Toolpath<double> tn = tp;
  const Vec3<double> in_nb_T = pc.X_ST.inverse() * Vec3<double>(pc.neighbours[1].V.colwise().mean().transpose());
  for (auto& p : tn.points) p.p_T = in_nb_T;
  pose::yaw_frame(tn);
  v = safety::plan_safety(pc.prepared, tn, &ob.obstacles, hp, nullptr);
  const auto* bur = v.find(safety::check_id::bur_clearance);
  ASSERT_NE(bur, nullptr);
  EXPECT_EQ(bur->status, safety::CheckStatus::failed) << bur->message;
  ASSERT_FALSE(bur->where.empty());
  EXPECT_TRUE(bur->where.front().collision) << bur->where.front().touches;
  EXPECT_NE(bur->where.front().touches, "the design");
}

}  // namespace
