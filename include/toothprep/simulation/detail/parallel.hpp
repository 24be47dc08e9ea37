#pragma once
/// \file
/// The simulation's task loop: the library's threading rule (core/parallel_for.hpp). Tasks write
/// disjoint outputs, so results do not depend on the thread count or on which thread ran which task.

#include <cstddef>
#include <utility>

#include "toothprep/core/parallel_for.hpp"

namespace toothprep::simulation::detail {

using toothprep::resolve_threads;

/// Runs f(task) for every task in [0, n) on up to `threads` threads (0 = every hardware thread; the
/// caller's included), handing tasks out in increasing order. f must not throw.
template <class F>
void parallel_tasks(std::size_t n, int threads, F&& f) {
  toothprep::parallel_for(n, threads, std::forward<F>(f));
}

}  // namespace toothprep::simulation::detail
