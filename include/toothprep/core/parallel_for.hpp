#pragma once
/// \file
/// The library's threading rule: one meaning of a `threads` option — 0 = every hardware thread,
/// 1 = the calling thread only, n = at most n threads, the caller's included — and two loops over an
/// index range. Work items write disjoint outputs, so a result never depends on the thread count or on
/// which thread ran which item. The body must not throw (an exception would end the program).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace toothprep {

/// Worker count for a `threads` option: > 0 as given, 0 = hardware concurrency; clamped to [1, 64].
inline int resolve_threads(int threads) {
  const int T = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, std::min(T, 64));
}

/// f(i) for every i in [0, n), items handed out in increasing order to up to `threads` threads.
template <class F>
void parallel_for(std::size_t n, int threads, F&& f) {
  const std::size_t T = std::min(static_cast<std::size_t>(resolve_threads(threads)), n);
  if (T <= 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  const auto run = [&] {
    for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < n;) f(i);
  };
  std::vector<std::thread> pool;
  pool.reserve(T - 1);
  for (std::size_t t = 1; t < T; ++t) pool.emplace_back(run);
  run();
  for (auto& th : pool) th.join();
}

/// f(begin, end) over contiguous chunks of [0, n) of at most `chunk` items, for bodies that keep
/// per-chunk state (a query cache, a scratch buffer).
template <class F>
void parallel_chunks(std::size_t n, int threads, std::size_t chunk, F&& f) {
  chunk = std::max<std::size_t>(chunk, 1);
  parallel_for((n + chunk - 1) / chunk, threads, [&](std::size_t c) { f(c * chunk, std::min(n, (c + 1) * chunk)); });
}

}  // namespace toothprep
