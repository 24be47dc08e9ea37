// Contact kernels: ns per facet, edge and vertex test (flat-end d = 1 mm, random features near the
// cutter), and push-cutter / drop-cutter queries per second on phantom molars (prepared tooth, tooth
// frame) of ~23k, ~190k and ~1M triangles (PhantomOptions::resolution_mm = 0.15, 0.05, 0.022), with one
// and two threads. Push: radial pushes from 8 mm towards the tooth axis (the paper's axial strategy) at
// layers z0 ∈ [0.3, 5] mm; drop: points over the occlusal surface. Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "toothprep/contact.hpp"
#include "toothprep/phantom/make_phantom.hpp"

using namespace toothprep;

namespace {

const ContactMesh<double>& phantom_mesh(double resolution_mm) {
  static std::map<double, std::unique_ptr<ContactMesh<double>>> cache;
  auto& slot = cache[resolution_mm];
  if (!slot) {
    phantom::PhantomOptions o;
    o.resolution_mm = resolution_mm;
    o.neighbours = false;
    o.gingiva = false;
    const auto c = phantom::make_phantom(o);
    slot = std::make_unique<ContactMesh<double>>(c.prepared, Isometry3<double>(c.X_ST.inverse()));
  }
  return *slot;
}

double resolution_for(int64_t k) { return k == 0 ? 0.15 : k == 1 ? 0.05 : 0.022; }

std::vector<PushQuery<double>> radial_pushes(int n, const ContactMesh<double>& cm) {
  std::mt19937 rng(42);
  const auto bb = cm.tree().bounds();
  std::uniform_real_distribution<double> ang(0, 2 * 3.14159265358979323846), z(bb.min().z() + 0.3, bb.min().z() + 5.0);
  const Vec2<double> c = bb.center().head<2>();
  std::vector<PushQuery<double>> q;
  for (int i = 0; i < n; ++i) {
    const double a = ang(rng);
    q.push_back({c + 8.0 * Vec2<double>(std::cos(a), std::sin(a)), c, z(rng)});
  }
  return q;
}

std::vector<Vec2<double>> occlusal_points(int n, const ContactMesh<double>& cm) {
  std::mt19937 rng(43);
  const auto bb = cm.tree().bounds();
  std::uniform_real_distribution<double> u(-1, 1);
  const Vec2<double> c = bb.center().head<2>(), h = 0.4 * (bb.max() - bb.min()).head<2>();
  std::vector<Vec2<double>> p;
  for (int i = 0; i < n; ++i) p.emplace_back(c.x() + h.x() * u(rng), c.y() + h.y() * u(rng));
  return p;
}

void BM_PushCutter(benchmark::State& state) {
  const auto& cm = phantom_mesh(resolution_for(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  const FlatEndCutter<double> cutter(0.5, 4.0);
  const auto qs = radial_pushes(4096, cm);
  std::size_t hits = 0;
  for (auto _ : state) {
    const auto r = push_cutter_batch(cutter, cm, std::span<const PushQuery<double>>(qs), threads);
    hits = 0;
    for (const auto& x : r) hits += x.has_value();
    benchmark::DoNotOptimize(r.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(qs.size()));
  state.counters["faces"] = static_cast<double>(cm.num_faces());
  state.counters["hit_ratio"] = static_cast<double>(hits) / static_cast<double>(qs.size());
  state.counters["us_per_query"] = benchmark::Counter(static_cast<double>(qs.size()) * 1e-6,
                                                      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PushCutter)->ArgsProduct({{0, 1, 2}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DropCutter(benchmark::State& state) {
  const auto& cm = phantom_mesh(resolution_for(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  const FlatEndCutter<double> cutter(0.5, 4.0);
  const auto xy = occlusal_points(4096, cm);
  for (auto _ : state) {
    const auto r = drop_cutter_batch(cutter, cm, std::span<const Vec2<double>>(xy), threads);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(xy.size()));
  state.counters["faces"] = static_cast<double>(cm.num_faces());
  state.counters["us_per_query"] = benchmark::Counter(static_cast<double>(xy.size()) * 1e-6,
                                                      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_DropCutter)->ArgsProduct({{0, 1, 2}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Preparing a mesh for queries (topology, tree, face boxes, node octagons): a plan pays it once.
void BM_ContactMeshBuild(benchmark::State& state) {
  phantom::PhantomOptions o;
  o.resolution_mm = resolution_for(state.range(0));
  o.neighbours = false;
  o.gingiva = false;
  const auto c = phantom::make_phantom(o);
  const Isometry3<double> X_TS(c.X_ST.inverse());
  for (auto _ : state) {
    const ContactMesh<double> cm(c.prepared, X_TS);
    benchmark::DoNotOptimize(cm.faces().data());
  }
  state.counters["faces"] = static_cast<double>(c.prepared.F.rows());
}
BENCHMARK(BM_ContactMeshBuild)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

void BM_PushCutterBallEnd(benchmark::State& state) {  // other shapes, 23k mesh, one thread
  const auto& cm = phantom_mesh(0.15);
  const auto qs = radial_pushes(1024, cm);
  const CutterSpec spec = parse_cutter_spec(state.range(0) == 0 ? "ball:d=1" : state.range(0) == 1 ? "bull:d=1,rc=0.2" : "taper_round:d=0.8,angle=3");
  visit_cutter(spec, [&](const auto& c) {
    for (auto _ : state) {
      for (const auto& q : qs) benchmark::DoNotOptimize(push_cutter(c, cm, q));
    }
  });
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(qs.size()));
  state.SetLabel(std::string(to_string(spec.kind)));
}
BENCHMARK(BM_PushCutterBallEnd)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_DropCutterOtherShapes(benchmark::State& state) {
  const auto& cm = phantom_mesh(0.15);
  const auto xy = occlusal_points(1024, cm);
  const CutterSpec spec = parse_cutter_spec(state.range(0) == 0 ? "ball:d=1" : state.range(0) == 1 ? "bull:d=1,rc=0.2" : "taper_round:d=0.8,angle=3");
  visit_cutter(spec, [&](const auto& c) {
    for (auto _ : state) {
      for (const auto& p : xy) benchmark::DoNotOptimize(drop_cutter(c, cm, p));
    }
  });
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(xy.size()));
  state.SetLabel(std::string(to_string(spec.kind)));
}
BENCHMARK(BM_DropCutterOtherShapes)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// --- per-feature tests: 1024 random features within reach of the query, flat-end d = 1 mm -----------
struct Features {
  std::vector<std::array<Vec3<double>, 3>> tris;
  std::vector<Vec3<double>> normals;
};
const Features& features() {
  static const Features f = [] {
    Features out;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> c(1, 3), y(-0.6, 0.6), z(-0.5, 4.5), d(-0.4, 0.4);
    for (int i = 0; i < 1024; ++i) {
      const Vec3<double> p(c(rng), y(rng), z(rng));
      std::array<Vec3<double>, 3> t{p, p + Vec3<double>(d(rng), d(rng), d(rng)), p + Vec3<double>(d(rng), d(rng), d(rng))};
      out.tris.push_back(t);
      out.normals.push_back((t[1] - t[0]).cross(t[2] - t[0]).normalized());
    }
    return out;
  }();
  return f;
}

void BM_PushFacetTest(benchmark::State& state) {
  const auto& f = features();
  const FlatEndCutter<double> c(0.5, 4.0);
  const detail::PushFrame<double> fr(PushQuery<double>{Vec2<double>(0, 0), Vec2<double>(4, 0), 0.0});
  const Tolerances<double> tol;
  double sink = 0;
  for (auto _ : state)
    for (std::size_t i = 0; i < f.tris.size(); ++i) {
      const auto& t = f.tris[i];
      detail::push_facet_part(c.parts()[0], fr.local(t[0]), fr.local(t[1]), fr.local(t[2]), f.normals[i], tol,
                              [&](double s, const Vec3<double>&) { sink += s; });
    }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.tris.size()));
}
BENCHMARK(BM_PushFacetTest);

void BM_PushEdgeTest(benchmark::State& state) {
  const auto& f = features();
  const FlatEndCutter<double> c(0.5, 4.0);
  const detail::PushFrame<double> fr(PushQuery<double>{Vec2<double>(0, 0), Vec2<double>(4, 0), 0.0});
  double sink = 0;
  for (auto _ : state)
    for (const auto& t : f.tris) {
      Vec3<double> cc;
      sink += std::min(1e3, detail::push_edge_part(c.parts()[0], fr.local(t[0]), fr.local(t[1]), cc));
    }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.tris.size()));
}
BENCHMARK(BM_PushEdgeTest);

void BM_PushVertexTest(benchmark::State& state) {
  const auto& f = features();
  const FlatEndCutter<double> c(0.5, 4.0);
  const detail::PushFrame<double> fr(PushQuery<double>{Vec2<double>(0, 0), Vec2<double>(4, 0), 0.0});
  double sink = 0;
  for (auto _ : state)
    for (const auto& t : f.tris) sink += std::min(1e3, detail::push_vertex_part(c.parts()[0], fr.local(t[0])));
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.tris.size()));
}
BENCHMARK(BM_PushVertexTest);

void BM_DropFacetTest(benchmark::State& state) {
  const auto& f = features();
  const FlatEndCutter<double> c(0.5, 4.0);
  const Tolerances<double> tol;
  const Vec3<double> o(2, 0, 0);
  double sink = 0;
  for (auto _ : state)
    for (std::size_t i = 0; i < f.tris.size(); ++i) {
      const auto& t = f.tris[i];
      detail::drop_facet_part(c.parts()[0], Vec3<double>(t[0] - o), Vec3<double>(t[1] - o), Vec3<double>(t[2] - o), f.normals[i], tol,
                              [&](double z, const Vec3<double>&) { sink += z; });
    }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.tris.size()));
}
BENCHMARK(BM_DropFacetTest);

void BM_DropEdgeTest(benchmark::State& state) {
  const auto& f = features();
  const FlatEndCutter<double> c(0.5, 4.0);
  const Vec3<double> o(2, 0, 0);
  double sink = 0;
  for (auto _ : state)
    for (const auto& t : f.tris) {
      Vec3<double> cc;
      sink += std::max(-1e3, detail::drop_edge_part(c.parts()[0], Vec3<double>(t[0] - o), Vec3<double>(t[1] - o), cc));
    }
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.tris.size()));
}
BENCHMARK(BM_DropEdgeTest);

void BM_DropVertexTest(benchmark::State& state) {
  const auto& f = features();
  const FlatEndCutter<double> c(0.5, 4.0);
  const Vec3<double> o(2, 0, 0);
  double sink = 0;
  for (auto _ : state)
    for (const auto& t : f.tris) sink += std::max(-1e3, detail::drop_vertex_part(c.parts()[0], Vec3<double>(t[0] - o)));
  benchmark::DoNotOptimize(sink);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.tris.size()));
}
BENCHMARK(BM_DropVertexTest);

}  // namespace
BENCHMARK_MAIN();
