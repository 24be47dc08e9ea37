// Mesh I/O throughput. A closed torus (R = 10 mm, r = 4 mm, tooth-sized) of n triangles is written
// once per size to the temp directory as binary STL, binary PLY and OBJ; the benchmarks then read
// it back: read_stl (soup), read_mesh (STL + weld at the automatic tolerance), the in-memory parse
// alone, weld alone, and the PLY and OBJ readers. Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>

#include "toothprep/io.hpp"
#include "toothprep/mesh/weld.hpp"

using namespace toothprep;

namespace {

/// A torus grid of nu × nv vertices and 2·nu·nv triangles, outward-facing.
TriMesh<double> torus(int nu, int nv) {
  TriMesh<double> m;
  m.V.resize(nu * nv, 3);
  m.F.resize(2 * nu * nv, 3);
  const double R = 10, r = 4, tau = 2 * std::numbers::pi;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = tau * i / nu, v = tau * j / nv;
      m.V.row(i * nv + j) << (R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v);
    }
  int f = 0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      m.F.row(f++) << a, b, c;
      m.F.row(f++) << a, c, d;
    }
  return m;
}

struct Files {
  std::filesystem::path stl, ply, obj;
  std::size_t stl_bytes = 0;
  std::int64_t triangles = 0;  ///< actual count (the torus grid rounds the requested one)
};

/// Writes the test files for `triangles` (rounded to the torus grid) once per process.
const Files& files(std::int64_t triangles) {
  static std::map<std::int64_t, Files> cache;
  auto it = cache.find(triangles);
  if (it != cache.end()) return it->second;
  const int nu = static_cast<int>(std::lround(std::sqrt(double(triangles))));  // nu = 2 nv
  const int nv = static_cast<int>(triangles / (2 * nu));
  const TriMesh<double> m = torus(nu, nv);
  const auto dir = std::filesystem::temp_directory_path();
  Files f;
  const std::string stem = "toothprep_io_bench_" + std::to_string(triangles);
  f.stl = dir / (stem + ".stl");
  f.ply = dir / (stem + ".ply");
  f.obj = dir / (stem + ".obj");
  write_stl(f.stl, m);
  write_ply(f.ply, m);
  write_obj(f.obj, m);
  f.stl_bytes = std::filesystem::file_size(f.stl);
  f.triangles = m.F.rows();
  return cache[triangles] = f;
}

void BM_ReadStl(benchmark::State& state) {
  const Files& f = files(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(read_stl(f.stl));
  state.SetItemsProcessed(state.iterations() * files(state.range(0)).triangles);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(f.stl_bytes));
}

void BM_ReadMeshStlWelded(benchmark::State& state) {
  const Files& f = files(state.range(0));
  std::int64_t nv = 0;
  for (auto _ : state) {
    const auto m = read_mesh(f.stl);
    nv = m.V.rows();
    benchmark::DoNotOptimize(m);
  }
  state.counters["vertices"] = static_cast<double>(nv);
  state.SetItemsProcessed(state.iterations() * files(state.range(0)).triangles);
}

void BM_ParseStlInMemory(benchmark::State& state) {
  const auto bytes = io_detail::read_file(files(state.range(0)).stl);
  for (auto _ : state) benchmark::DoNotOptimize(parse_stl(bytes.view(), "bench.stl"));
  state.SetItemsProcessed(state.iterations() * files(state.range(0)).triangles);
}

void BM_WeldSoup(benchmark::State& state) {
  const TriMesh<double> soup = read_stl(files(state.range(0)).stl);
  for (auto _ : state) benchmark::DoNotOptimize(weld(soup));
  state.SetItemsProcessed(state.iterations() * files(state.range(0)).triangles);
}

void BM_ReadPlyBinary(benchmark::State& state) {
  const Files& f = files(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(read_ply(f.ply));
  state.SetItemsProcessed(state.iterations() * files(state.range(0)).triangles);
}

void BM_ReadObj(benchmark::State& state) {
  const Files& f = files(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(read_obj(f.obj));
  state.SetItemsProcessed(state.iterations() * files(state.range(0)).triangles);
}

}  // namespace

BENCHMARK(BM_ReadStl)->Arg(1 << 17)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseStlInMemory)->Arg(1 << 17)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadMeshStlWelded)->Arg(1 << 17)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WeldSoup)->Arg(1 << 17)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPlyBinary)->Arg(1 << 17)->Arg(1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadObj)->Arg(1 << 17)->Arg(1000000)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (std::int64_t n : {std::int64_t(1) << 17, std::int64_t(1000000)}) {
    std::error_code ec;
    const auto dir = std::filesystem::temp_directory_path();
    const std::string stem = "toothprep_io_bench_" + std::to_string(n);
    for (const char* ext : {".stl", ".ply", ".obj"}) std::filesystem::remove(dir / (stem + ext), ec);
  }
  return 0;
}
