#pragma once
/// \file
/// Sorted disjoint closed intervals on a line, stored as a flat endpoint list {a0, b0, a1, b1, ...}
/// with a0 < b0 < a1 < b1 ... (touching intervals are merged).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace toothprep::simulation::detail {

/// Removes [a, b] from the interval set; returns the length removed (0 if disjoint).
template <class S>
S subtract_interval(std::vector<S>& e, S a, S b) {
  if (!(a < b) || e.empty() || b <= e.front() || a >= e.back()) return S(0);
  const std::size_t n = e.size() / 2;
  // First interval whose end is > a.
  std::size_t first = 0;
  while (first < n && e[2 * first + 1] <= a) ++first;
  if (first == n) return S(0);
  std::size_t last = first;  // one past the last interval whose start is < b
  while (last < n && e[2 * last] < b) ++last;
  if (last == first) return S(0);
  S removed = 0;
  for (std::size_t m = first; m < last; ++m) removed += std::min(b, e[2 * m + 1]) - std::max(a, e[2 * m]);
  const S lo = e[2 * first], hi = e[2 * (last - 1) + 1];
  // Replace intervals [first, last) with the remainders [lo, a] and [b, hi] where non-empty.
  S rem[4];
  int nr = 0;
  if (lo < a) { rem[nr++] = lo; rem[nr++] = a; }
  if (b < hi) { rem[nr++] = b; rem[nr++] = hi; }
  const auto it0 = e.begin() + static_cast<std::ptrdiff_t>(2 * first);
  const auto it1 = e.begin() + static_cast<std::ptrdiff_t>(2 * last);
  const std::ptrdiff_t old_count = it1 - it0;
  if (old_count == nr) {
    std::copy(rem, rem + nr, it0);
  } else {
    const auto pos = e.erase(it0, it1);
    e.insert(pos, rem, rem + nr);
  }
  return removed;
}

/// Total length of the interval set.
template <class S>
S total_length(const std::vector<S>& e) {
  S s = 0;
  for (std::size_t m = 0; m + 1 < e.size(); m += 2) s += e[m + 1] - e[m];
  return s;
}

/// Whether coordinate w lies in the half-open set (a ≤ w < b for some interval).
template <class S>
bool contains_half_open(const std::vector<S>& e, S w) {
  const auto it = std::upper_bound(e.begin(), e.end(), w);
  return ((it - e.begin()) & 1) != 0;
}

}  // namespace toothprep::simulation::detail
