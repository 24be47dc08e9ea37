// Simulation of a whole molar plan (the planner's default, paper-density plan on the molar phantom):
// tri-dexel stock from the unprepared tooth, sweep of every move, neighbour check, prepared surface.
// Args: dexel resolution in micrometres, threads. Times are wall clock (UseRealTime); the CPU column
// is the whole process's CPU time (MeasureProcessCPUTime), all threads included.
#include <benchmark/benchmark.h>

#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/planning/plan_preparation.hpp"
#include "toothprep/simulation.hpp"

using namespace toothprep;
using namespace toothprep::simulation;

namespace {
struct Case {
  phantom::PhantomCase pc;
  Toolpath<double> path;
};

const Case& molar() {
  static const Case c = [] {
    phantom::PhantomOptions po;
    po.kind = ToothKind::molar;
    po.resolution_mm = 0.15;
    Case k{phantom::make_phantom(po), {}};
    PlanInputs<double> in;
    in.tooth = ToothKind::molar;
    in.X_ST = k.pc.X_ST;
    in.finishing_line_S = k.pc.finishing_line_S;
    in.occlusal_axial_loop_S = k.pc.occlusal_axial_edge_S;
    double zt = -1e300;
    for (Eigen::Index i = 0; i < k.pc.unprepared.V.rows(); ++i)
      zt = std::max(zt, (k.pc.X_ST.inverse() * Vec3<double>(k.pc.unprepared.V.row(i).transpose())).z());
    in.stock_top_z_T = zt;
    k.path = plan_preparation(k.pc.prepared, in, PlanOptions<double>{}).toolpath;
    return k;
  }();
  return c;
}

void BM_SimulateMolarPlan(benchmark::State& state) {
  const Case& c = molar();
  SimulationOptions<double> opt;
  opt.resolution_mm = double(state.range(0)) * 1e-3;
  opt.threads = static_cast<int>(state.range(1));
  std::size_t tris = 0;
  double removed = 0, nb = 0;
  for (auto _ : state) {
    const auto sim = simulate_preparation(c.path, c.pc.unprepared, c.pc.neighbours, opt);
    tris = static_cast<std::size_t>(sim.prepared_T.F.rows());
    removed = sim.removal.removed_total_mm3;
    nb = sim.removal.neighbour_intersection_mm3;
    benchmark::DoNotOptimize(sim.prepared_volume_mm3);
  }
  state.counters["points"] = double(c.path.points.size());
  state.counters["triangles"] = double(tris);
  state.counters["removed_mm3"] = removed;
  state.counters["neighbour_mm3"] = nb;
}
BENCHMARK(BM_SimulateMolarPlan)
    ->Args({20, 2})
    ->Args({20, 1})
    ->Args({40, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Iterations(3);

// The phases alone, same case: the tri-dexel stock from the unprepared tooth; the sweep (stock copied
// in, no neighbours); the surface of the swept stock.
void BM_StockMolarPlan(benchmark::State& state) {
  const Case& c = molar();
  const TriMesh<double> stock_T = transformed(c.pc.unprepared, Isometry3<double>(c.path.X_ST.inverse()));
  const StockOptions<double> so{.resolution_mm = double(state.range(0)) * 1e-3, .threads = static_cast<int>(state.range(1))};
  for (auto _ : state) {
    const auto v = make_mesh_stock(stock_T, so);
    benchmark::DoNotOptimize(v.inconsistent_rows);
  }
}
BENCHMARK(BM_StockMolarPlan)->Args({20, 2})->Args({20, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(3);

void BM_SweepMolarPlan(benchmark::State& state) {
  const Case& c = molar();
  const TriMesh<double> stock_T = transformed(c.pc.unprepared, Isometry3<double>(c.path.X_ST.inverse()));
  const auto stock = make_mesh_stock(stock_T, StockOptions<double>{.resolution_mm = double(state.range(0)) * 1e-3});
  for (auto _ : state) {
    state.PauseTiming();
    auto v = stock;
    state.ResumeTiming();
    const auto r = sweep_toolpath(v, c.path, RemovalOptions<double>{.threads = static_cast<int>(state.range(1))});
    benchmark::DoNotOptimize(r.removed_total_mm3);
  }
}
BENCHMARK(BM_SweepMolarPlan)->Args({20, 2})->Args({20, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(3);

void BM_SurfaceMolarPlan(benchmark::State& state) {
  const Case& c = molar();
  const TriMesh<double> stock_T = transformed(c.pc.unprepared, Isometry3<double>(c.path.X_ST.inverse()));
  auto stock = make_mesh_stock(stock_T, StockOptions<double>{.resolution_mm = double(state.range(0)) * 1e-3});
  sweep_toolpath(stock, c.path);
  std::size_t tris = 0;
  for (auto _ : state) {
    const auto mesh = extract_surface(stock, SurfaceOptions{.threads = static_cast<int>(state.range(1))});
    tris = static_cast<std::size_t>(mesh.F.rows());
  }
  state.counters["triangles"] = double(tris);
}
BENCHMARK(BM_SurfaceMolarPlan)->Args({20, 2})->Args({20, 1})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(3);
}  // namespace

BENCHMARK_MAIN();
