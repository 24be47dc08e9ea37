// Benchmarks of the explicit collision checks (safety/): a whole path of 50 400 handpiece poses
// checked against a phantom molar scan (neighbours, gingiva, cheek) with FCL.
#include <benchmark/benchmark.h>

#include "safety/safety_test_util.hpp"
#include "toothprep/phantom/make_phantom.hpp"
#include "toothprep/safety.hpp"

using namespace toothprep;
using namespace toothprep::safety;

namespace {

struct Scene {
  phantom::PhantomCase pc;
  TriMesh<double> obstacles;
  std::unique_ptr<CollisionWorld> world;
  Toolpath<double> path;
  std::vector<Isometry3<double>> X_SH;
};

/// 70 rings on the axial wall from z_T = 0.5 to 5.5 mm, 720 points each (≈ 0.05 mm apart): 50 400 poses.
const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    phantom::PhantomOptions o;
    o.cheek = true;
    o.resolution_mm = 0.15;
    sc.pc = phantom::make_phantom(o);
    TargetExclusion ex;
    ex.target_faces = sc.pc.scan_target_faces;
    sc.obstacles = obstacle_mesh(sc.pc.scan, ex).mesh;
    sc.world = std::make_unique<CollisionWorld>(sc.obstacles, pose::default_handpiece());
    const auto prepT = transformed(sc.pc.prepared, Isometry3<double>(sc.pc.X_ST.inverse()));
    sc.path.X_ST = sc.pc.X_ST;
    for (int layer = 0; layer < 70; ++layer) {
      const auto ring = safety_test::ring_around(prepT, sc.pc.X_ST, 0.5 + 5.0 * layer / 69.0, 0.55, 720);
      sc.path.points.insert(sc.path.points.end(), ring.points.begin(), ring.points.end());
    }
    sc.X_SH = pose::tool_poses_S(sc.path);
    return sc;
  }();
  return s;
}

void BM_CheckPath50k(benchmark::State& state) {
  const Scene& s = scene();
  PathCheckOptions opt;
  opt.threads = static_cast<int>(state.range(0));
  opt.clearance_mm = 0.3;
  PathClearance r;
  for (auto _ : state) {
    r = check_path(*s.world, s.X_SH, opt);
    benchmark::DoNotOptimize(r.profile_mm.data());
  }
  state.counters["poses"] = double(s.X_SH.size());
  state.counters["triangles"] = double(s.obstacles.F.rows());
  state.counters["exact"] = double(r.num_exact_queries);
  state.counters["broad"] = double(r.num_broad_phase_queries);
  state.counters["skipped"] = double(r.num_skipped);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * s.X_SH.size()));
}
BENCHMARK(BM_CheckPath50k)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

/// One exact FCL query (collision flag + tessellated distance) per part, at poses along the path.
void BM_ExactPartQuery(benchmark::State& state) {
  const Scene& s = scene();
  const auto part = static_cast<std::size_t>(state.range(0));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.world->part_clearance(part, s.X_SH[i]));
    i = (i + 997) % s.X_SH.size();
  }
  state.SetLabel(s.world->solid(part).name);
}
BENCHMARK(BM_ExactPartQuery)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

/// The free-yaw search from a yaw that sends the body into the cheek (90°), over 10 rings (7 200 poses).
void BM_YawSearchCheek(benchmark::State& state) {
  const Scene& s = scene();
  Toolpath<double> path = s.path;
  path.points.resize(7200);
  pose::apply_yaw<double>(path, std::vector<double>(path.points.size(), std::numbers::pi / 2));
  YawSearchOptions opt;
  YawPlan plan;
  for (auto _ : state) {
    plan = plan_yaw(*s.world, path, opt);
    benchmark::DoNotOptimize(plan.yaw_rad.data());
  }
  state.counters["keyframes"] = double(plan.num_keyframes);
  state.counters["problem_poses_after"] = double(plan.num_problem_poses);
}
BENCHMARK(BM_YawSearchCheek)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
BENCHMARK_MAIN();
