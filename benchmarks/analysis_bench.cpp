// Mesh analysis benchmarks on phantom molars: tool_axis (the ≤ 50 ms target is at 100k faces),
// finishing_line (with topology), occlusal_axial_split. range(0) = phantom resolution in µm.
#include <benchmark/benchmark.h>

#include <map>

#include "toothprep/analysis.hpp"
#include "toothprep/phantom/make_phantom.hpp"

using namespace toothprep;

namespace {
const phantom::PhantomCase& molar(int resolution_um) {
  static std::map<int, phantom::PhantomCase> cache;
  auto it = cache.find(resolution_um);
  if (it == cache.end()) {
    phantom::PhantomOptions o;
    o.kind = ToothKind::molar;
    o.neighbours = false;
    o.gingiva = false;
    o.resolution_mm = resolution_um / 1000.0;
    o.tilt_deg = 12;
    o.X_ST.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    it = cache.emplace(resolution_um, phantom::make_phantom(o)).first;
  }
  return it->second;
}

void BM_ToolAxis(benchmark::State& state) {
  const auto& pc = molar(static_cast<int>(state.range(0)));
  const auto g = face_geometry(pc.prepared);
  for (auto _ : state) benchmark::DoNotOptimize(tool_axis(pc.prepared, g));
  state.counters["faces"] = static_cast<double>(pc.prepared.F.rows());
}
void BM_ToolAxisAreaWeighted(benchmark::State& state) {
  const auto& pc = molar(static_cast<int>(state.range(0)));
  const auto g = face_geometry(pc.prepared);
  for (auto _ : state) benchmark::DoNotOptimize(tool_axis(pc.prepared, g, ToolAxisOptions<double>{.area_weighted = true}));
  state.counters["faces"] = static_cast<double>(pc.prepared.F.rows());
}
void BM_FinishingLineWithTopology(benchmark::State& state) {
  const auto& pc = molar(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const auto topo = build_topology(pc.prepared);
    benchmark::DoNotOptimize(finishing_line(pc.prepared, topo, Vec3<double>(pc.insertion_axis_S)));
  }
  state.counters["faces"] = static_cast<double>(pc.prepared.F.rows());
}
void BM_FinishingLineOnly(benchmark::State& state) {
  const auto& pc = molar(static_cast<int>(state.range(0)));
  const auto topo = build_topology(pc.prepared);
  for (auto _ : state)
    benchmark::DoNotOptimize(finishing_line(pc.prepared, topo, Vec3<double>(pc.insertion_axis_S),
                                            FinishingLineOptions<double>{.spacing_mm = 0.05}));
  state.counters["faces"] = static_cast<double>(pc.prepared.F.rows());
}
void BM_OcclusalAxialSplit(benchmark::State& state) {
  const auto& pc = molar(static_cast<int>(state.range(0)));
  const auto fl = finishing_line(pc.prepared, build_topology(pc.prepared), Vec3<double>(pc.insertion_axis_S));
  for (auto _ : state) benchmark::DoNotOptimize(occlusal_axial_split(pc.prepared, fl, pc.X_ST));
  state.counters["faces"] = static_cast<double>(pc.prepared.F.rows());
}
}  // namespace

// 150 µm ≈ 20k faces (the phantoms' default), 70 µm ≈ 100k faces (the target size).
BENCHMARK(BM_ToolAxis)->Arg(150)->Arg(70)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ToolAxisAreaWeighted)->Arg(70)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FinishingLineWithTopology)->Arg(150)->Arg(70)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FinishingLineOnly)->Arg(70)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OcclusalAxialSplit)->Arg(150)->Arg(70)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
