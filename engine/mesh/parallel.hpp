#pragma once
/// @file parallel.hpp
/// A minimal static-partition parallel loop for the object-space stage. Work is split into
/// contiguous index ranges, one per thread; callers write only to the elements of their own
/// range, so results never depend on the thread count or on scheduling.

#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace ar::detail {

/// Number of worker threads to use: `requested`, or the hardware concurrency when 0,
/// never more than one per `minPerThread` items and never less than 1.
inline unsigned resolveThreadCount(unsigned requested, size_t items, size_t minPerThread = 256) {
  unsigned t = requested ? requested : std::max(1u, std::thread::hardware_concurrency());
  size_t cap = std::max<size_t>(1, items / std::max<size_t>(1, minPerThread));
  return static_cast<unsigned>(std::min<size_t>(t, cap));
}

/// Calls `body(begin, end)` on `threads` disjoint contiguous sub-ranges covering [0, n).
/// The calling thread runs the first range. An exception thrown by any range is rethrown
/// here after every thread has joined.
template <typename Body>
void parallelFor(size_t n, unsigned threads, Body&& body) {
  if (n == 0) return;
  threads = std::max(1u, threads);
  if (threads == 1) {
    body(size_t{0}, n);
    return;
  }
  std::vector<std::exception_ptr> errors(threads);
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  auto range = [&](unsigned t) {
    size_t begin = n * t / threads, end = n * (t + 1) / threads;
    try {
      body(begin, end);
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(range, t);
  range(0);
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// Sorts [first, last) with `comp` on `threads` threads: each sorts one contiguous chunk, then
/// neighbouring chunks are merged pairwise (std::inplace_merge, stable), the merges of one
/// round in parallel. With `stable` the chunks are stable-sorted, so the result is that of
/// std::stable_sort for any thread count; without, the order of equivalent elements may
/// depend on the thread count (use it for keys without ties, or where ties are identical).
template <typename It, typename Comp>
void parallelSort(It first, It last, unsigned threads, Comp comp, bool stable = false) {
  const size_t n = static_cast<size_t>(last - first);
  threads = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(std::max<size_t>(1, n / 4096))));
  std::vector<size_t> bounds(threads + 1);
  for (unsigned t = 0; t <= threads; ++t) bounds[t] = n * t / threads;
  parallelFor(threads, threads, [&](size_t b, size_t e) {
    for (size_t t = b; t < e; ++t) {
      if (stable) std::stable_sort(first + bounds[t], first + bounds[t + 1], comp);
      else std::sort(first + bounds[t], first + bounds[t + 1], comp);
    }
  });
  for (size_t width = 1; width < threads; width *= 2) {
    const size_t merges = (threads + 2 * width - 1) / (2 * width);
    parallelFor(merges, static_cast<unsigned>(merges), [&](size_t b, size_t e) {
      for (size_t m = b; m < e; ++m) {
        const size_t lo = m * 2 * width, mid = std::min<size_t>(lo + width, threads),
                     hi = std::min<size_t>(lo + 2 * width, threads);
        if (mid < hi) std::inplace_merge(first + bounds[lo], first + bounds[mid], first + bounds[hi], comp);
      }
    });
  }
}

template <typename It>
void parallelSort(It first, It last, unsigned threads) {
  parallelSort(first, last, threads, std::less<>{});
}

} // namespace ar::detail
