// Full molar plans on phantoms of increasing size (state.range(0) = resolution in µm), default
// options (≥ 360 directions ≤ 0.05 mm apart, 0.1 mm layers, 0.1 mm occlusal step-over, 2 threads).
// Counters: triangles, per-stage wall time (ms), the plan's total preparation time (min) and
// per-stage machining times (s) — the quantities of the paper's Fig. 7.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>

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
  opt.threads = 2;
  PlanResult<double> res;
  for (auto _ : state) {
    res = plan_preparation(c.pc.prepared, c.in, opt);
    benchmark::DoNotOptimize(res.toolpath.points.data());
  }
  if (!res.ok) {
    state.SkipWithError(res.reason.c_str());
    return;
  }
  const auto& d = res.diagnostics;
  state.counters["triangles"] = double(c.pc.prepared.F.rows());
  state.counters["points"] = double(res.toolpath.points.size());
  state.counters["rays"] = d.rays;
  state.counters["turns"] = d.axial_turns;
  state.counters["ms_setup"] = d.ms_setup;
  state.counters["ms_prefin"] = d.ms_prefinishing;
  state.counters["ms_axial"] = d.ms_axial;
  state.counters["ms_occl"] = d.ms_occlusal;
  state.counters["ms_asm"] = d.ms_assembly;
  state.counters["prep_min"] = res.toolpath.total_time_s() / 60;
  state.counters["t_prefin_s"] = res.summary[Segment::prefinishing].time_s;
  state.counters["t_axial_s"] = res.summary[Segment::axial].time_s;
  state.counters["t_trans_s"] = res.summary[Segment::transition].time_s;
  state.counters["t_occl_s"] = res.summary[Segment::occlusal].time_s;
  state.counters["t_other_s"] = res.summary[Segment::entry].time_s + res.summary[Segment::exit].time_s + res.summary[Segment::link].time_s;
  state.counters["protect"] = d.protection_points;
}

BENCHMARK(BM_PlanMolar)->Arg(300)->Arg(100)->Arg(52)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
