#pragma once
/// @file parallel.hpp
/// A minimal static-partition parallel loop for the object-space stage. Work is split into
/// contiguous index ranges, one per thread; callers write only to the elements of their own
/// range, so results never depend on the thread count or on scheduling.

#include <algorithm>
#include <cstddef>
#include <exception>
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

} // namespace ar::detail
