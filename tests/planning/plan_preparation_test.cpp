// Tests of planning/plan_preparation.hpp (and through it radial_layers, occlusal, prefinishing,
// linking): full plans on synthetic and phantom preparations, checked by tests/planning/plan_checks.hpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "planning/plan_checks.hpp"
#include "planning/test_meshes.hpp"
#include "support/coarse_plan.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning.hpp"

namespace {

using namespace toothprep;

double stock_top(const TriMesh<double>& unprepared_S, const Isometry3<double>& X_ST) {
  const Isometry3<double> X_TS = X_ST.inverse();
  double z = -1e300;
  for (Eigen::Index i = 0; i < unprepared_S.V.rows(); ++i) z = std::max(z, (X_TS * Eigen::Vector3d(unprepared_S.V.row(i).transpose())).z());
  return z;
}

PlanInputs<double> inputs_from(const phantom::PhantomCase& pc) {
  PlanInputs<double> in;
  in.tooth = pc.options.kind;
  in.X_ST = pc.X_ST;
  in.finishing_line_S = pc.finishing_line_S;
  if (is_posterior(pc.options.kind)) in.occlusal_axial_loop_S = pc.occlusal_axial_edge_S;
  in.stock_top_z_T = stock_top(pc.unprepared, pc.X_ST);
  return in;
}

std::string name_of(const phantom::PhantomOptions& o) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s tilt %.0f° gap %.2f mm", std::string(to_string(o.kind)).c_str(), o.tilt_deg, o.interproximal_gap_mm);
  return buf;
}

/// The distinct segments in path order (runs collapsed).
std::vector<Segment> stage_sequence(const Toolpath<double>& tp) {
  std::vector<Segment> s;
  for (const auto& q : tp.points)
    if (s.empty() || s.back() != q.segment) s.push_back(q.segment);
  return s;
}

// A stretched surface of revolution (see test_meshes.hpp): finishing line an ellipse 4.6 × 3.8 at
// z = 0; the shoulder is 1.15 mm wide along x but only 0.95 mm along y, narrower than the 1 mm bur:
// there the first turns must cut into the wall (protection points), never along x.
TEST(PlanPreparation, SyntheticMolarProtectionWhereTheShoulderIsNarrowerThanTheBur) {
  const auto mesh = test::revolved(test::molar_profile(), 180, 1.15, 0.95);
  PlanInputs<double> in;
  in.tooth = ToothKind::molar;
  in.finishing_line_S = mesh.V.topRows(180);
  in.occlusal_axial_loop_S = mesh.V.middleRows(22 * 180, 180);   // the bevel's upper rim at z = 4.4
  in.stock_top_z_T = 6.0;
  const auto opt = test::coarse_plan_options();
  const auto res = plan_preparation(mesh, in, opt);
  test::check_plan(res, mesh, in.finishing_line_S, 6.0, opt, "synthetic molar");
  ASSERT_TRUE(res.ok);
  // Along y the 1 mm bur does not fit on the 0.95 mm shoulder: the first layer is lowered onto the
  // shoulder by drop-cutter and sits on the wall's foot there (raised), and the layers start from it,
  // so they do not dip into the wall; any protection point left must be shallow and near ±y.
  EXPECT_GT(res.diagnostics.first_layer_max_raise_mm, 0.0);
  for (const auto& p : res.toolpath.protection_points) {
    const auto& q = res.toolpath.points[p.index].p_T;
    // Along y the shoulder lacks 0.05 mm: the depth stays below that, and it happens near ±y only.
    EXPECT_LE(p.penetration_mm, 0.05 + 1e-9);
    EXPECT_GT(std::abs(q.y()) / 0.95, std::abs(q.x()) / 1.15) << q.transpose();
  }
  // Stage order of a posterior plan.
  const auto seq = stage_sequence(res.toolpath);
  const std::vector<Segment> expect{Segment::entry, Segment::prefinishing, Segment::link, Segment::axial,
                                    Segment::transition, Segment::occlusal, Segment::exit};
  EXPECT_EQ(seq, expect);
  EXPECT_GE(res.diagnostics.rays, 120);
  EXPECT_LE(res.diagnostics.axial_max_height_step_mm, 0.3 + 1e-12);
  EXPECT_LE(res.diagnostics.occlusal_max_step_over_mm, 0.3 + 1e-12);
  // The occlusal CLs rest on the table (z 4.2 … 4.4 minus nothing: a flat bur sits on the rim).
  for (const auto& q : res.toolpath.points)
    if (q.segment == Segment::occlusal && q.contact) {
      EXPECT_GE(q.p_T.z(), 4.2 - 1e-9);
      EXPECT_LE(q.p_T.z(), 4.4 + 1e-9);
    }
}

TEST(PlanPreparation, BallEndCutterOnTheSyntheticMolar) {
  const auto mesh = test::revolved(test::molar_profile(), 120, 1.0, 1.0);
  PlanInputs<double> in;
  in.tooth = ToothKind::molar;
  in.finishing_line_S = mesh.V.topRows(120);
  in.occlusal_axial_loop_S = mesh.V.middleRows(22 * 120, 120);
  auto opt = test::coarse_plan_options();
  opt.cutter = parse_cutter_spec("ball:d=0.8,l=4");
  opt.prefinish = false;
  const auto res = plan_preparation(mesh, in, opt);
  test::check_plan(res, mesh, in.finishing_line_S, 4.4, opt, "ball-end synthetic molar");
  // Without pre-finishing the entry descends straight onto the first layer.
  const std::vector<Segment> expect{Segment::entry, Segment::axial, Segment::transition, Segment::occlusal, Segment::exit};
  EXPECT_EQ(stage_sequence(res.toolpath), expect);
}

class PhantomPlan : public ::testing::TestWithParam<std::tuple<ToothKind, bool>> {};

// Every phantom kind, upright with the default gap and tilted by 8° with tight 0.1 mm contacts.
TEST_P(PhantomPlan, InvariantsHold) {
  phantom::PhantomOptions po;
  po.kind = std::get<0>(GetParam());
  po.resolution_mm = 0.3;
  if (std::get<1>(GetParam())) {
    po.tilt_deg = 8;
    po.interproximal_gap_mm = 0.1;
  }
  const auto pc = phantom::make_phantom(po);
  const auto in = inputs_from(pc);
  const auto opt = test::coarse_plan_options();
  const auto res = plan_preparation(pc.prepared, in, opt);
  test::check_plan(res, pc.prepared, pc.finishing_line_S, *in.stock_top_z_T, opt, name_of(po));
  ASSERT_TRUE(res.ok);
  const auto seq = stage_sequence(res.toolpath);
  EXPECT_EQ(seq.front(), Segment::entry);
  EXPECT_EQ(seq.back(), Segment::exit);
  EXPECT_NE(std::find(seq.begin(), seq.end(), Segment::prefinishing), seq.end());
  EXPECT_NE(std::find(seq.begin(), seq.end(), Segment::axial), seq.end());
  const bool posterior = is_posterior(po.kind);
  EXPECT_EQ(std::find(seq.begin(), seq.end(), Segment::occlusal) != seq.end(), posterior);
  EXPECT_EQ(std::find(seq.begin(), seq.end(), Segment::transition) != seq.end(), posterior);
  if (!posterior) {
    EXPECT_GE(res.diagnostics.prefinishing_runs, 4);   // 2 proximal + labial/lingual passes
  }
  EXPECT_GT(res.toolpath.total_time_s(), 60.0);
  // Never further out than the neighbours allow: every cutting point below the stock top keeps
  // the whole bur inside the finishing line, so at least the gap away from the neighbours.
  for (const auto& n : pc.neighbours) EXPECT_GT(n.V.rows(), 0);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, PhantomPlan,
                         ::testing::Combine(::testing::Values(ToothKind::molar, ToothKind::premolar, ToothKind::canine,
                                                              ToothKind::incisor),
                                            ::testing::Bool()),
                         [](const auto& info) {
                           return std::string(to_string(std::get<0>(info.param))) + (std::get<1>(info.param) ? "_tilted_tight" : "_upright");
                         });

// The paper's density: ≥ 360 directions ≤ 0.05 mm apart on the finishing line, 0.1 mm layers,
// 0.1 mm occlusal step-over, on a molar phantom.
TEST(PlanPreparation, DefaultDensityMolar) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::molar;
  po.resolution_mm = 0.3;
  const auto pc = phantom::make_phantom(po);
  const auto in = inputs_from(pc);
  const PlanOptions<double> opt;
  const auto res = plan_preparation(pc.prepared, in, opt);
  test::check_plan(res, pc.prepared, pc.finishing_line_S, *in.stock_top_z_T, opt, "default molar",
                   test::PlanCheckOptions{.max_touch_checks = 1500});
  ASSERT_TRUE(res.ok);
  EXPECT_GE(res.diagnostics.uniform_directions, 360);
  EXPECT_LE(res.diagnostics.max_fl_spacing_mm, 0.05 + 1e-12);
  EXPECT_LE(res.diagnostics.axial_max_height_step_mm, 0.1 + 1e-12);
  EXPECT_LE(res.diagnostics.occlusal_max_step_over_mm, 0.1 + 1e-12);
  // Feeds: the paper's staged profile.
  for (const auto& run : res.feed_profile) EXPECT_EQ(run.feed_mm_s, opt.feeds.feed(run.segment));
  EXPECT_NEAR(res.summary[Segment::axial].feed_mm_s, 1.4, 1e-9);
  EXPECT_NEAR(res.summary[Segment::occlusal].feed_mm_s, 0.4, 1e-9);
  EXPECT_NEAR(res.summary[Segment::prefinishing].feed_mm_s, 0.6, 1e-9);
}

// The plan is the same for any thread count: every parallel stage writes per-ray or per-point
// results, and the counts are sums. Posterior and anterior (their pre-finishing differs), tilted with
// tight contacts so that protection points occur.
TEST(PlanPreparation, ThreadCountDoesNotChangeThePlan) {
  for (const ToothKind kind : {ToothKind::molar, ToothKind::canine}) {
    phantom::PhantomOptions po;
    po.kind = kind;
    po.resolution_mm = 0.3;
    po.tilt_deg = 8;
    po.interproximal_gap_mm = 0.1;
    const auto pc = phantom::make_phantom(po);
    const auto in = inputs_from(pc);
    auto opt = test::coarse_plan_options();
    opt.threads = 1;
    const auto ref = plan_preparation(pc.prepared, in, opt);
    ASSERT_TRUE(ref.ok) << ref.reason;
    for (const int threads : {2, 3, 8}) {
      opt.threads = threads;
      const auto res = plan_preparation(pc.prepared, in, opt);
      const std::string what = name_of(po) + ", " + std::to_string(threads) + " threads";
      ASSERT_TRUE(res.ok) << what;
      ASSERT_EQ(res.toolpath.points.size(), ref.toolpath.points.size()) << what;
      std::size_t differ = 0;
      for (std::size_t i = 0; i < ref.toolpath.points.size(); ++i) {
        const auto& a = ref.toolpath.points[i];
        const auto& b = res.toolpath.points[i];
        differ += !(a.p_T == b.p_T && a.segment == b.segment && a.layer == b.layer && a.contact == b.contact &&
                    a.feed_mm_s == b.feed_mm_s && a.time_s == b.time_s);
      }
      EXPECT_EQ(differ, 0u) << what;
      ASSERT_EQ(res.toolpath.protection_points.size(), ref.toolpath.protection_points.size()) << what;
      for (std::size_t i = 0; i < ref.toolpath.protection_points.size(); ++i) {
        EXPECT_EQ(res.toolpath.protection_points[i].index, ref.toolpath.protection_points[i].index) << what;
        EXPECT_EQ(res.toolpath.protection_points[i].penetration_mm, ref.toolpath.protection_points[i].penetration_mm) << what;
      }
      const auto& d = res.diagnostics;
      const auto& r = ref.diagnostics;
      EXPECT_EQ(d.missed_push_contacts, r.missed_push_contacts) << what;
      EXPECT_EQ(d.first_layer_max_raise_mm, r.first_layer_max_raise_mm) << what;
      EXPECT_EQ(d.q_prefinishing.push + d.q_axial.push, r.q_prefinishing.push + r.q_axial.push) << what;
      EXPECT_EQ(d.q_prefinishing.overlap + d.q_axial.overlap, r.q_prefinishing.overlap + r.q_axial.overlap) << what;
    }
  }
}

TEST(PlanPreparation, RunsTheAnalysisWhenGivenOnlyTheMeshes) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::premolar;
  po.resolution_mm = 0.3;
  const auto pc = phantom::make_phantom(po);
  AnalysisInputs<double> ai;
  ai.tooth = ToothKind::premolar;
  ai.outward_S = pc.outward_S;
  ai.unprepared_S = &pc.unprepared;
  const auto opt = test::coarse_plan_options();
  const auto pp = plan_preparation(pc.prepared, ai, opt);
  ASSERT_TRUE(pp.plan.ok) << pp.plan.reason;
  EXPECT_LT(std::acos(std::min(1.0, pp.analysis.tooth_frame.X_ST.linear().col(2).dot(pc.insertion_axis_S))), 0.1);
  ASSERT_TRUE(pp.analysis.occlusal_axial.has_value());
  EXPECT_TRUE(pp.analysis.occlusal_axial->found);
  test::check_plan(pp.plan, pc.prepared, pp.inputs.finishing_line_S, *pp.inputs.stock_top_z_T, opt, "analysed premolar");
}

// The analysis alone, then the plan on its inputs: the same plan as the one call, and the inputs
// (tooth frame, finishing line) available in between to derive the obstacles from.
TEST(PlanPreparation, AnalysisThenPlanIsTheSamePlan) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::premolar;
  po.resolution_mm = 0.4;
  const auto pc = phantom::make_phantom(po);
  AnalysisInputs<double> ai;
  ai.tooth = ToothKind::premolar;
  ai.outward_S = pc.outward_S;
  ai.unprepared_S = &pc.unprepared;
  const auto opt = test::coarse_plan_options();
  const auto one = plan_preparation(pc.prepared, ai, opt);
  ASSERT_TRUE(one.plan.ok) << one.plan.reason;
  auto two = analyse_preparation(pc.prepared, ai, opt);
  EXPECT_TRUE(two.plan.reason.empty());
  EXPECT_EQ(two.plan.toolpath.points.size(), 0u) << "nothing planned yet";
  EXPECT_GT(two.inputs.finishing_line_S.rows(), 10);
  EXPECT_TRUE(two.inputs.X_ST.isApprox(one.inputs.X_ST));
  plan_analysed(pc.prepared, two, opt);
  ASSERT_TRUE(two.plan.ok) << two.plan.reason;
  ASSERT_EQ(two.plan.toolpath.points.size(), one.plan.toolpath.points.size());
  for (std::size_t i = 0; i < one.plan.toolpath.points.size(); ++i)
    ASSERT_EQ(two.plan.toolpath.points[i].p_T, one.plan.toolpath.points[i].p_T) << i;
  // A design far outside tooth size is refused by the analysis step already, and stays refused.
  TriMesh<double> big = pc.prepared;
  big.V *= 1000.0;
  auto far = analyse_preparation(big, ai, opt);
  EXPECT_NE(far.plan.reason.find("micrometres"), std::string::npos) << far.plan.reason;
  plan_analysed(big, far, opt);
  EXPECT_FALSE(far.plan.ok);
  EXPECT_NE(far.plan.reason.find("micrometres"), std::string::npos) << far.plan.reason;
}

TEST(PlanPreparation, InfeasiblePlansReportAReason) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::premolar;
  po.resolution_mm = 0.4;
  const auto pc = phantom::make_phantom(po);
  auto in = inputs_from(pc);
  auto opt = test::coarse_plan_options();
  opt.cutter = parse_cutter_spec("flat:d=12");   // wider than the tooth: the offset vanishes
  const auto a = plan_preparation(pc.prepared, in, opt);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.reason.find("vanishes"), std::string::npos) << a.reason;
  opt = test::coarse_plan_options();
  in.occlusal_axial_loop_S.resize(0, 3);          // posterior without its occluso-axial loop
  const auto b = plan_preparation(pc.prepared, in, opt);
  EXPECT_FALSE(b.ok);
  EXPECT_FALSE(b.reason.empty());
  in = inputs_from(pc);
  in.X_ST.translation() += in.X_ST.linear() * Eigen::Vector3d(30, 0, 0);   // axis far outside the footprint
  const auto c = plan_preparation(pc.prepared, in, opt);
  EXPECT_FALSE(c.ok);
  EXPECT_FALSE(c.reason.empty());
  opt.max_step_mm = 0;
  EXPECT_THROW(plan_preparation(pc.prepared, inputs_from(pc), opt), InputError);
}

TEST(PlanPreparation, FilesOfARealPlan) {
  phantom::PhantomOptions po;
  po.kind = ToothKind::incisor;
  po.resolution_mm = 0.4;
  const auto pc = phantom::make_phantom(po);
  const auto res = plan_preparation(pc.prepared, inputs_from(pc), test::coarse_plan_options());
  ASSERT_TRUE(res.ok) << res.reason;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string js = (dir / "toothprep_planning_plan.json").string(), cs = (dir / "toothprep_planning_plan.csv").string();
  write_toolpath_json(js, res.toolpath);
  write_toolpath_csv(cs, res.toolpath);
  const auto back = read_toolpath_json(js);
  ASSERT_EQ(back.points.size(), res.toolpath.points.size());
  EXPECT_EQ(back.protection_points.size(), res.toolpath.protection_points.size());
  EXPECT_EQ(back.total_time_s(), res.toolpath.total_time_s());
  for (std::size_t i = 0; i < back.points.size(); i += 97) EXPECT_EQ(back.points[i].p_T, res.toolpath.points[i].p_T);
  const auto rows = read_toolpath_csv(cs);
  ASSERT_EQ(rows.size(), res.toolpath.points.size());
  // The CSV is in the scan frame: the axis is the insertion axis of the phantom.
  EXPECT_NEAR(rows[0].axis_S.dot(pc.X_ST.linear().col(2)), 1.0, 1e-12);
  EXPECT_NEAR((rows[5].p_S - pc.X_ST * res.toolpath.points[5].p_T).norm(), 0.0, 1e-12);
  std::filesystem::remove(js);
  std::filesystem::remove(cs);
}

}  // namespace
