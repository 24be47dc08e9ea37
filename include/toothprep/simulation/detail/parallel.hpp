#pragma once
/// \file
/// Deterministic task parallelism for the simulation: tasks write disjoint outputs, so results do not
/// depend on the thread count or on which thread ran which task.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace toothprep::simulation::detail {

/// Worker count for a `threads` option: > 0 as given, 0 = hardware concurrency; clamped to [1, 64].
inline int resolve_threads(int threads) {
  int T = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, std::min(T, 64));
}

/// Runs f(task) for every task in [0, n) on up to `threads` threads (the caller's included), handing
/// tasks out in increasing order. f must not throw.
template <class F>
void parallel_tasks(std::size_t n, int threads, F&& f) {
  const std::size_t T = std::min(static_cast<std::size_t>(resolve_threads(threads)), n);
  if (T <= 1) {
    for (std::size_t t = 0; t < n; ++t) f(t);
    return;
  }
  std::atomic<std::size_t> next{0};
  const auto run = [&] {
    for (;;) {
      const std::size_t t = next.fetch_add(1, std::memory_order_relaxed);
      if (t >= n) return;
      f(t);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(T - 1);
  for (std::size_t t = 1; t < T; ++t) pool.emplace_back(run);
  run();
  for (auto& th : pool) th.join();
}

}  // namespace toothprep::simulation::detail
