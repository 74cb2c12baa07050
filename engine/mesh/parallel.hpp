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
#include <utility>
#include <vector>

namespace ar::detail {

/// Number of worker threads to use: `requested`, or the hardware concurrency when 0,
/// never more than one per `minPerThread` items and never less than 1.
inline unsigned resolveThreadCount(unsigned requested, size_t items, size_t minPerThread = 256) {
  unsigned t = requested ? requested : std::max(1u, std::thread::hardware_concurrency());
  size_t cap = std::max<size_t>(1, items / std::max<size_t>(1, minPerThread));
  return static_cast<unsigned>(std::min<size_t>(t, cap));
}

/// Calls `body(t, begin, end)` for t = 0..threads−1 on the disjoint contiguous ranges
/// [n·t/threads, n·(t+1)/threads) covering [0, n) (some empty when n < threads), each on its
/// own thread, so that a range can fill output slot t and the slots read in order t are the
/// sequential order. The calling thread runs range 0. An exception thrown by any range is
/// rethrown here after every thread has joined.
template <typename Body>
void parallelRanges(size_t n, unsigned threads, Body&& body) {
  threads = std::max(1u, threads);
  auto bounds = [&](unsigned t) { return std::pair<size_t, size_t>(n * t / threads, n * (t + 1) / threads); };
  if (threads == 1) {
    body(0u, size_t{0}, n);
    return;
  }
  std::vector<std::exception_ptr> errors(threads);
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  auto range = [&](unsigned t) {
    try {
      const auto [begin, end] = bounds(t);
      body(t, begin, end);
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

/// Calls `body(begin, end)` on `threads` disjoint contiguous sub-ranges covering [0, n)
/// (parallelRanges() without the range index; nothing for n = 0).
template <typename Body>
void parallelFor(size_t n, unsigned threads, Body&& body) {
  if (n == 0) return;
  parallelRanges(n, threads, [&](unsigned, size_t begin, size_t end) { body(begin, end); });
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
  auto bound = [&](size_t t) { return first + static_cast<std::ptrdiff_t>(n * t / threads); };  // chunk t's start
  parallelRanges(n, threads, [&](unsigned, size_t b, size_t e) {
    if (stable) std::stable_sort(first + static_cast<std::ptrdiff_t>(b), first + static_cast<std::ptrdiff_t>(e), comp);
    else std::sort(first + static_cast<std::ptrdiff_t>(b), first + static_cast<std::ptrdiff_t>(e), comp);
  });
  for (size_t width = 1; width < threads; width *= 2) {
    const size_t merges = (threads + 2 * width - 1) / (2 * width);
    parallelFor(merges, static_cast<unsigned>(merges), [&](size_t b, size_t e) {
      for (size_t m = b; m < e; ++m) {
        const size_t lo = m * 2 * width, mid = std::min<size_t>(lo + width, threads),
                     hi = std::min<size_t>(lo + 2 * width, threads);
        if (mid < hi) std::inplace_merge(bound(lo), bound(mid), bound(hi), comp);
      }
    });
  }
}

template <typename It>
void parallelSort(It first, It last, unsigned threads) {
  parallelSort(first, last, threads, std::less<>{});
}

} // namespace ar::detail
