// Full molar plans on phantoms of increasing size (state.range(0) = resolution in µm; 49 µm gives
// the issue's ≈ 200k-triangle molar: 212 542 triangles), default options (≥ 360 directions ≤ 0.05 mm
// apart, 0.1 mm layers, 0.1 mm occlusal step-over), state.range(1) threads. Time is wall clock
// (UseRealTime), CPU is the whole process's (MeasureProcessCPUTime: all threads). Counters:
// triangles, per-stage wall time (ms; ms_cm is the contact-mesh part of ms_setup), contact queries
// per stage (push / drop / overlap), the plan's total preparation time (min) and per-stage machining
// times (s) — the quantities of the paper's Fig. 7; with TOOTHPREP_PRINT_FEED_PROFILE=1 set, the
// feed profile over time is printed to stderr once per case.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning.hpp"

namespace {

using namespace toothprep;

struct Case {
  phantom::PhantomCase pc;
  PlanInputs<double> in;
};

const Case& molar_case(int resolution_um) {
  static std::map<int, Case> cache;
  auto it = cache.find(resolution_um);
  if (it != cache.end()) return it->second;
  phantom::PhantomOptions po;
  po.kind = ToothKind::molar;
  po.resolution_mm = resolution_um * 1e-3;
  Case c;
  c.pc = phantom::make_phantom(po);
  c.in.tooth = ToothKind::molar;
  c.in.X_ST = c.pc.X_ST;
  c.in.finishing_line_S = c.pc.finishing_line_S;
  c.in.occlusal_axial_loop_S = c.pc.occlusal_axial_edge_S;
  const Isometry3<double> X_TS = c.pc.X_ST.inverse();
  double top = -1e300;
  for (Eigen::Index i = 0; i < c.pc.unprepared.V.rows(); ++i)
    top = std::max(top, (X_TS * Eigen::Vector3d(c.pc.unprepared.V.row(i).transpose())).z());
  c.in.stock_top_z_T = top;
  return cache.emplace(resolution_um, std::move(c)).first->second;
}

void BM_PlanMolar(benchmark::State& state) {
  const Case& c = molar_case(int(state.range(0)));
  PlanOptions<double> opt;
  opt.threads = int(state.range(1));
  PlanResult<double> res;
  double ms[6] = {0, 0, 0, 0, 0, 0};   // per-stage wall, summed over the iterations
  for (auto _ : state) {
    res = plan_preparation(c.pc.prepared, c.in, opt);
    benchmark::DoNotOptimize(res.toolpath.points.data());
    const auto& d = res.diagnostics;
    const double t[6] = {d.ms_setup, d.ms_contact_mesh, d.ms_prefinishing, d.ms_axial, d.ms_occlusal, d.ms_assembly};
    for (int i = 0; i < 6; ++i) ms[i] += t[i];
  }
  const double it = double(std::max<benchmark::IterationCount>(1, state.iterations()));
  if (!res.ok) {
    state.SkipWithError(res.reason.c_str());
    return;
  }
  const auto& d = res.diagnostics;
  state.counters["triangles"] = double(c.pc.prepared.F.rows());
  state.counters["points"] = double(res.toolpath.points.size());
  state.counters["rays"] = d.rays;
  state.counters["turns"] = d.axial_turns;
  state.counters["ms_setup"] = ms[0] / it;   // per-stage means over the iterations
  state.counters["ms_cm"] = ms[1] / it;
  state.counters["ms_prefin"] = ms[2] / it;
  state.counters["ms_axial"] = ms[3] / it;
  state.counters["ms_occl"] = ms[4] / it;
  state.counters["ms_asm"] = ms[5] / it;
  state.counters["prep_min"] = res.toolpath.total_time_s() / 60;
  state.counters["t_prefin_s"] = res.summary[Segment::prefinishing].time_s;
  state.counters["t_axial_s"] = res.summary[Segment::axial].time_s;
  state.counters["t_trans_s"] = res.summary[Segment::transition].time_s;
  state.counters["t_occl_s"] = res.summary[Segment::occlusal].time_s;
  state.counters["t_other_s"] = res.summary[Segment::entry].time_s + res.summary[Segment::exit].time_s + res.summary[Segment::link].time_s;
  state.counters["protect"] = d.protection_points;
  state.counters["push_pre"] = double(d.q_prefinishing.push);
  state.counters["ovl_pre"] = double(d.q_prefinishing.overlap);
  state.counters["push_ax"] = double(d.q_axial.push);
  state.counters["ovl_ax"] = double(d.q_axial.overlap);
  state.counters["drop_occ"] = double(d.q_occlusal.drop + d.q_setup.drop + d.q_assembly.drop);
  state.counters["clear_pre"] = double(d.q_prefinishing.proved_clear);
  // The feed profile over time (the paper's Fig. 7), once per case, when asked for.
  static std::map<int, bool> printed;
  if (std::getenv("TOOTHPREP_PRINT_FEED_PROFILE") && !printed[int(state.range(0))]) {
    printed[int(state.range(0))] = true;
    std::fprintf(stderr, "feed profile, molar %d um (%ld triangles): total %.1f s = %.2f min\n", int(state.range(0)),
                 long(c.pc.prepared.F.rows()), res.toolpath.total_time_s(), res.toolpath.total_time_s() / 60);
    for (const auto& run : res.feed_profile)
      std::fprintf(stderr, "  %-13s %.2f mm/s  %8.1f .. %8.1f s  %7.1f mm\n", std::string(to_string(run.segment)).c_str(),
                   double(run.feed_mm_s), double(run.t_start_s), double(run.t_end_s), double(run.length_mm));
  }
}

BENCHMARK(BM_PlanMolar)
    ->ArgNames({"res_um", "threads"})
    ->Args({300, 2})
    ->Args({100, 2})
    ->Args({49, 2})
    ->Args({49, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
