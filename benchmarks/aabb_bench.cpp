// AabbTree: build time and closest-point / ray queries per second on phantom molars (prepared tooth) of
// ~23k, ~190k and ~1M triangles (PhantomOptions::resolution_mm = 0.15, 0.05, 0.022). Query points lie
// within 1 mm of the surface (the planning and simulation use case). Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "toothprep/mesh/aabb_tree.hpp"
#include "toothprep/phantom/make_phantom.hpp"

using namespace toothprep;

namespace {

double resolution_for(int64_t k) { return k == 0 ? 0.15 : k == 1 ? 0.05 : 0.022; }

const TriMesh<double>& phantom_tooth(double res) {
  static std::map<double, TriMesh<double>> cache;
  auto it = cache.find(res);
  if (it == cache.end()) {
    phantom::PhantomOptions o;
    o.resolution_mm = res;
    o.neighbours = false;
    o.gingiva = false;
    it = cache.emplace(res, phantom::make_phantom(o).prepared).first;
  }
  return it->second;
}

const AabbTree<double>& tree_for(double res) {
  static std::map<double, AabbTree<double>> cache;
  auto it = cache.find(res);
  if (it == cache.end()) it = cache.emplace(res, AabbTree<double>(phantom_tooth(res))).first;
  return it->second;
}

std::vector<Vec3<double>> near_surface_points(const TriMesh<double>& m, int n) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<Vec3<double>> p;
  for (int i = 0; i < n; ++i) {
    const auto v = static_cast<Eigen::Index>(rng() % static_cast<unsigned>(m.V.rows()));
    p.push_back(m.V.row(v).transpose() + Vec3<double>(d(rng), d(rng), d(rng)));
  }
  return p;
}

void BM_AabbBuild(benchmark::State& state) {
  const auto& m = phantom_tooth(resolution_for(state.range(0)));
  for (auto _ : state) {
    AabbTree<double> t(m);
    benchmark::DoNotOptimize(t.nodes().data());
  }
  state.counters["faces"] = static_cast<double>(m.F.rows());
}
BENCHMARK(BM_AabbBuild)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_AabbClosestPoint(benchmark::State& state) {
  const double res = resolution_for(state.range(0));
  const auto& tree = tree_for(res);
  const auto pts = near_surface_points(phantom_tooth(res), 4096);
  for (auto _ : state)
    for (const auto& p : pts) benchmark::DoNotOptimize(tree.closest_point(p));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(pts.size()));
  state.counters["faces"] = static_cast<double>(tree.num_faces());
}
BENCHMARK(BM_AabbClosestPoint)->DenseRange(0, 2);

void BM_AabbRay(benchmark::State& state) {
  const double res = resolution_for(state.range(0));
  const auto& tree = tree_for(res);
  const auto pts = near_surface_points(phantom_tooth(res), 4096);
  const Vec3<double> c = tree.bounds().center();
  for (auto _ : state)
    for (const auto& p : pts) benchmark::DoNotOptimize(tree.ray(p + 3.0 * (p - c).normalized(), c - p));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(pts.size()));
}
BENCHMARK(BM_AabbRay)->DenseRange(0, 2);

}  // namespace
BENCHMARK_MAIN();
