// Phantom generation time over tooth kind and resolution.
// state.range(0): kind (0 molar, 1 premolar, 2 canine, 3 incisor); state.range(1): resolution in µm.
#include <benchmark/benchmark.h>

#include "toothprep/phantom.hpp"

namespace {

void BM_make_phantom(benchmark::State& state) {
  toothprep::phantom::PhantomOptions o;
  o.kind = static_cast<toothprep::ToothKind>(state.range(0));
  o.resolution_mm = double(state.range(1)) * 1e-3;
  o.cheek = true;
  long tris = 0, prep = 0;
  for (auto _ : state) {
    auto pc = toothprep::phantom::make_phantom(o);
    tris = long(pc.scan.F.rows());
    prep = long(pc.prepared.F.rows());
    benchmark::DoNotOptimize(pc.scan.V.data());
  }
  state.counters["prepared_tris"] = double(prep);
  state.counters["scan_tris"] = double(tris);
}
BENCHMARK(BM_make_phantom)->ArgsProduct({{0, 3}, {300, 150, 100, 50}})->Unit(benchmark::kMillisecond);

// Prepared + unprepared only (no neighbours): the cost of the grid itself.
void BM_make_phantom_tooth_only(benchmark::State& state) {
  toothprep::phantom::PhantomOptions o;
  o.resolution_mm = double(state.range(0)) * 1e-3;
  o.neighbours = false;
  o.gingiva = false;
  for (auto _ : state) {
    auto pc = toothprep::phantom::make_phantom(o);
    benchmark::DoNotOptimize(pc.prepared.V.data());
  }
}
BENCHMARK(BM_make_phantom_tooth_only)->Arg(100)->Arg(50)->Arg(22)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
