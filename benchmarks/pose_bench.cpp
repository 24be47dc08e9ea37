// Benchmarks of the pose module: UR3e inverse kinematics per pose, reachability of a 50 400-pose path.
#include <benchmark/benchmark.h>

#include <numbers>
#include <random>

#include "toothprep/pose.hpp"

using namespace toothprep;
using namespace toothprep::pose;

namespace {

void BM_Ur3eInverse(benchmark::State& state) {
  const auto m = ur3e();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  std::vector<Isometry3<double>> X(1024);
  for (auto& x : X) {
    JointVector<double> q;
    for (int j = 0; j < 6; ++j) q[j] = u(rng);
    x = forward(m, q);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(inverse(m, X[i]));
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_Ur3eInverse);

void BM_Ur3eForward(benchmark::State& state) {
  const auto m = ur3e();
  JointVector<double> q;
  q << 0.1, -1.2, 1.0, -0.8, 1.3, 0.4;
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(forward(m, q));
  }
}
BENCHMARK(BM_Ur3eForward);

/// Rings around a tooth 420 mm in front of the base: 70 × 720 = 50 400 poses, yaw framed, checked for
/// branch continuity, limits, speeds and accelerations at 1 mm/s.
void BM_Reachability50k(benchmark::State& state) {
  Toolpath<double> path;
  double t = 0;
  for (int layer = 0; layer < 70; ++layer)
    for (int k = 0; k < 720; ++k) {
      ToolpathPoint<double> p;
      const double a = 2 * std::numbers::pi * k / 720;
      p.p_T << 5 * std::cos(a), 5 * std::sin(a), 0.5 + 5.0 * layer / 69.0;
      if (!path.points.empty()) t += (p.p_T - path.points.back().p_T).norm();
      p.time_s = t;
      path.points.push_back(p);
    }
  yaw_frame(path);
  Isometry3<double> X_BS = Isometry3<double>::Identity();
  X_BS.translation() << 40, -420, 60;
  const auto hp = default_handpiece();
  const auto XF = flange_poses<double>(tool_poses_B(path, X_BS), hp.X_HF);
  std::vector<double> ts;
  for (const auto& p : path.points) ts.push_back(p.time_s);
  ReachabilityOptions<double> opt;
  opt.start_branch = 0;
  const auto robot = ur3e();
  for (auto _ : state) {
    auto r = check_reachability<UrModel<double>>(robot, XF, ts, opt);
    benchmark::DoNotOptimize(r.poses.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * XF.size()));
}
BENCHMARK(BM_Reachability50k)->Unit(benchmark::kMillisecond);

}  // namespace
BENCHMARK_MAIN();
