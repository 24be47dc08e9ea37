// The arch sweep: every tooth of both bundled real arches (tests/data/real/sjtu-case0-arch, numbered by
// label_dental_arch) designed between its real neighbours with the rest of its arch as the scan, and
// phantom whole teeth with roots of every kind, run through design → plan → yaw framing → UR3e
// reachability → simulation → deviation (tests/arch/sweep.hpp). For each tooth, either the plan passes
// the safety verdict — and then, checked here figure by figure, the simulated bur leaves the neighbours
// untouched, no entry/link/exit point and no shank position lies inside the design, the bur keeps its
// clearance from the scan outside the target, the handpiece its own, and the robot reaches every pose —
// or the tooth is refused with a reason. No accepted plan may be unsafe; every molar and premolar
// must plan.
#include <gtest/gtest.h>

#include <iostream>

#include "arch/cases.hpp"
#include "arch/report.hpp"

namespace {

using namespace toothprep;
using namespace toothprep::sweep;

/// The figures of an accepted plan, each against its threshold (independent of how `accepted` was
/// decided, so a replacement of the verdict is held to the same facts).
void expect_safe_if_accepted(const SweepRow& r, const GateThresholds& g) {
  std::cout << row_line(r) << std::endl;
  ASSERT_FALSE(r.stage.empty());
  if (!r.accepted) {
    EXPECT_FALSE(r.reason.empty()) << r.name << ": refused without a reason";
    return;
  }
  EXPECT_TRUE(r.simulated) << r.name;
  EXPECT_EQ(r.neighbour_intersection_mm3, 0.0) << r.name << ": the simulated bur cuts the neighbours";
  EXPECT_EQ(r.noncutting_under_design, 0u) << r.name << ": non-cutting moves pass under the design (up to "
                                             << r.noncutting_max_depth_mm << " mm)";
  EXPECT_EQ(r.gouging_points, 0u) << r.name << ": cutting points gouge the design (up to " << r.max_gouge_mm << " mm)";
  EXPECT_EQ(r.shank_on_design, 0u) << r.name << ": the shank enters the design";
  EXPECT_GE(r.min_bur_clearance_mm, g.bur_clearance_mm) << r.name << ": bur clearance to the scan outside the target";
  EXPECT_GE(r.min_handpiece_clearance_mm, g.handpiece_clearance_mm) << r.name << ": handpiece clearance";
  EXPECT_TRUE(r.reachable) << r.name;
  EXPECT_GT(r.points, 0u);
  EXPECT_GT(r.planned_time_s, 0.0);
}

void expect_posterior_plans(const SweepRow& r) {
  if (is_posterior(r.kind)) {
    EXPECT_TRUE(r.accepted) << r.name << " (" << to_string(r.kind) << ") must plan; refused at " << r.stage << ": " << r.reason;
  }
}

class RealArchTooth : public testing::TestWithParam<int> {};

TEST_P(RealArchTooth, PlansSafelyOrIsRefused) {
  const RealArches& arches = real_arches(TOOTHPREP_TEST_DATA);
  const SweepCase c = real_case(arches, GetParam());
  ASSERT_EQ(c.kind, fdi_tooth_kind(GetParam()));
  ASSERT_FALSE(c.neighbours_S.empty());
  const SweepOptions opt = sweep_options();
  const SweepRow r = run_sweep_case(c, opt);
  expect_safe_if_accepted(r, opt.gate);
  expect_posterior_plans(r);
}

INSTANTIATE_TEST_SUITE_P(Fdi, RealArchTooth, testing::ValuesIn(real_arch_fdis()),
                         [](const testing::TestParamInfo<int>& i) { return "tooth" + std::to_string(i.param); });

class PhantomWholeTooth : public testing::TestWithParam<WholeTooth> {};

TEST_P(PhantomWholeTooth, PlansSafelyOrIsRefused) {
  const auto pc = make_whole_tooth(GetParam());
  ASSERT_EQ(int(pc.root_apex_S.size()), GetParam().roots);
  const SweepOptions opt = sweep_options();
  const SweepRow r = run_sweep_case(phantom_case(pc, whole_tooth_name(GetParam()), false), opt);
  expect_safe_if_accepted(r, opt.gate);
  expect_posterior_plans(r);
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

// The verdict refuses what it must: a path whose link dives through the design, and a path whose bur
// runs through a neighbour, built by hand on the phantom molar (so the checks cannot pass vacuously).
TEST(ArchSweepVerdict, RefusesLinksUnderTheDesignAndBurInTheNeighbour) {
  phantom::PhantomOptions po;
  po.resolution_mm = 0.3;
  const auto pc = phantom::make_phantom(po);
  const SweepCase c = phantom_case(pc, "phantom molar", true);
  Toolpath<double> tp;
  tp.X_ST = pc.X_ST;
  // A vertical link through the middle of the stump, from 8 mm above the margin's lowest point down to
  // 1 mm below it (the shank, 4–9 mm above the tip, then reaches into the occlusal table too).
  for (int i = 0; i <= 180; ++i) {
    ToolpathPoint<double> p;
    p.p_T = Vec3<double>(0, 0, 8.0 - 0.05 * i);
    p.segment = Segment::link;
    p.time_s = 0.01 * i;
    tp.points.push_back(p);
  }
  pose::yaw_frame(tp);
  auto hp = pose::default_handpiece();
  const DesignContact dc = design_contact(tp, pc.prepared, hp, GateThresholds{});
  const PartClearances cl = part_clearances(tp, c.rest_S, pc.prepared, hp, GateThresholds{});
  pose::ReachabilityReport<double> reach;   // empty report: reachable
  GateInputs gi;
  gi.path = &tp;
  gi.design_S = &pc.prepared;
  gi.obstacles_S = &c.rest_S;
  gi.handpiece = &hp;
  gi.reach = &reach;
  gi.neighbour_intersection_mm3 = 0.0;
  auto v = interim_plan_safety(gi, dc, cl);
  EXPECT_FALSE(v.safe());
  ASSERT_NE(v.find("non-cutting moves under the design"), nullptr);
  EXPECT_FALSE(v.find("non-cutting moves under the design")->pass);
  EXPECT_GT(v.find("non-cutting moves under the design")->worst, 0.4);   // the flute (r = 0.5) wholly inside
  EXPECT_TRUE(v.find("bur clearance")->pass) << v.find("bur clearance")->detail;
  // The same points as cutting moves gouge the design; the shank enters it too.
  for (auto& p : tp.points) p.segment = Segment::axial;
  v = interim_plan_safety(gi, design_contact(tp, pc.prepared, hp, GateThresholds{}), cl);
  EXPECT_FALSE(v.find("cutting points gouging the design")->pass);
  EXPECT_FALSE(v.find("shank on the design")->pass);
  // Moved into the distal neighbour (+x of T, past the tooth), at the contact's height: the bur check fails.
  Toolpath<double> tn = tp;
  for (auto& p : tn.points) p.p_T = Vec3<double>(pc.X_ST.inverse() * pc.neighbours[1].V.colwise().mean().transpose());
  const PartClearances cn = part_clearances(tn, c.rest_S, pc.prepared, hp, GateThresholds{});
  gi.path = &tn;
  gi.neighbour_intersection_mm3 = 1.0;
  v = interim_plan_safety(gi, design_contact(tn, pc.prepared, hp, GateThresholds{}), cn);
  EXPECT_FALSE(v.find("bur clearance")->pass);
  EXPECT_FALSE(v.find("neighbour intersection")->pass);
  EXPECT_NE(v.reasons().find("neighbours"), std::string::npos) << v.reasons();
}

}  // namespace
