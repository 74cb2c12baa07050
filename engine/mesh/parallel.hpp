#pragma once
/// @file parallel.hpp
/// Parallel loops for the object-space stage. Work is split into contiguous index ranges, one
/// per thread (parallelRanges) or chunks taken by whichever thread is free (parallelChunks,
/// parallelFor); callers write only to the elements of their own range or chunk, or to slots
/// read in range or chunk order, so results never depend on the thread count or on scheduling.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <iterator>
#include <memory>
#include <new>
#include <span>
#include <type_traits>
#include <thread>
#include <utility>
#include <vector>

#include <sys/mman.h>

namespace ar::detail {

/// An allocator whose value-less construct() default-initializes: a vector of trivial
/// elements resized through it is left untouched, so that a large scratch array is first
/// written (and its fresh pages faulted in) by the parallel loop that fills it, not zeroed by
/// one thread beforehand.
///
/// Arrays of 4 MiB and more are placed on 2 MiB boundaries and offered to the kernel for
/// transparent huge pages (madvise; a no-op where THP is off): the curvature precompute
/// gathers at random from arrays of 50–100 MB, where 4 KiB pages miss the TLB on nearly
/// every access (docs/PERFORMANCE.md: 1 thread 10%, 2 threads 18% faster on 2.2M vertices).
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
  static constexpr std::size_t kLargeBytes = std::size_t{4} << 20;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  template <typename U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kLargeBytes) return std::allocator<T>::allocate(n);
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = nullptr;
    if (rounded < bytes || ::posix_memalign(&p, kHugePage, rounded) != 0) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    ::madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kLargeBytes) std::allocator<T>::deallocate(p, n);
    else ::free(p);
  }
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// A scratch array whose resize(n) leaves trivial elements uninitialized (write every one).
template <typename T>
using ScratchVector = std::vector<T, DefaultInitAllocator<T>>;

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

/// The chunks parallelChunks() cuts [0, n) into for `threads` threads: chunk k is
/// [k·size, min(n, (k + 1)·size)). About 64 per thread, of at least 1024 items (or n / threads
/// where that is fewer, so that a few large items, parallelSort's merge pieces, still spread
/// over the threads): the shared counter is touched a few hundred times per call, and the last
/// chunk to finish is a small part of the range. The same (n, threads) gives the same chunks.
struct ChunkPlan {
  size_t n = 0, size = 1;
  size_t count() const { return (n + size - 1) / size; }
  size_t begin(size_t k) const { return k * size; }
  size_t end(size_t k) const { return std::min(n, (k + 1) * size); }
};
inline ChunkPlan chunkPlan(size_t n, unsigned threads) {
  threads = std::max(1u, threads);
  if (threads == 1) return {n, std::max<size_t>(n, 1)};
  constexpr size_t kChunksPerThread = 64, kMinChunk = 1024;
  return {n, std::max({size_t{1}, std::min(kMinChunk, (n + threads - 1) / threads), n / (size_t{threads} * kChunksPerThread)})};
}

/// Calls `body(t, k, begin, end)` for every chunk k of chunkPlan(n, threads) (nothing for
/// n = 0), from `threads` threads that each take the next chunk when done with one, so that a
/// thread slowed by its data (first-touch faults, cache misses) or by its core does not leave
/// the others waiting at the end. t (0..threads−1) names the calling thread, for per-thread
/// scratch or totals that do not depend on which chunks a thread got (integer counts; a body
/// called several times per thread adds to them); k names the chunk, for results that must
/// come in index order (one slot per chunk, read in order k: the sequential order for any
/// thread count).
template <typename Body>
void parallelChunks(size_t n, unsigned threads, Body&& body) {
  if (n == 0) return;
  threads = std::max(1u, threads);
  const ChunkPlan plan = chunkPlan(n, threads);  // one chunk for one thread
  std::atomic<size_t> next{0};
  parallelRanges(threads, threads, [&](unsigned t, size_t, size_t) {
    for (size_t k = next.fetch_add(1, std::memory_order_relaxed); k < plan.count(); k = next.fetch_add(1, std::memory_order_relaxed))
      body(t, k, plan.begin(k), plan.end(k));
  });
}

/// parallelChunks() for per-item bodies: `body(begin, end)`. A body with per-call setup
/// (scratch the size of the input) belongs in parallelRanges(), which calls it once per
/// thread, or in parallelChunks() with the scratch kept per thread.
template <typename Body>
void parallelFor(size_t n, unsigned threads, Body&& body) {
  parallelChunks(n, threads, [&](unsigned, size_t, size_t begin, size_t end) { body(begin, end); });
}

/// The sum of `body(begin, end)`, a count for the chunk [begin, end), over the chunks of
/// parallelChunks(): one total per thread, added to once per chunk (so that the threads'
/// totals, which share a cache line, are not written per item), then summed. A body may also
/// write per item, as parallelFor's do; the total does not depend on the thread count.
template <typename Body>
size_t parallelCount(size_t n, unsigned threads, Body&& body) {
  threads = std::max(1u, threads);
  std::vector<size_t> totals(threads, 0);
  parallelChunks(n, threads, [&](unsigned t, size_t, size_t begin, size_t end) { totals[t] += body(begin, end); });
  size_t sum = 0;
  for (size_t c : totals) sum += c;
  return sum;
}

/// Stable parallel compaction: `keep(i)` for every i in [0, n) (once each, in parallel),
/// then `emit(i, slot)` for the kept i with slot = the number of kept indices before i, so
/// the kept ones keep their order. Returns how many were kept.
template <typename Keep, typename Emit>
size_t parallelCompact(size_t n, unsigned threads, Keep&& keep, Emit&& emit) {
  threads = std::max(1u, threads);
  ScratchVector<uint8_t> kept(n);  // every entry set by the first pass
  std::vector<size_t> start(threads + 1, 0);
  parallelRanges(n, threads, [&](unsigned t, size_t b, size_t e) {
    size_t c = 0;
    for (size_t i = b; i < e; ++i) c += kept[i] = keep(i) ? 1 : 0;
    start[t + 1] = c;
  });
  for (unsigned t = 0; t < threads; ++t) start[t + 1] += start[t];
  parallelRanges(n, threads, [&](unsigned t, size_t b, size_t e) {
    size_t slot = start[t];
    for (size_t i = b; i < e; ++i)
      if (kept[i]) emit(i, slot++);
  });
  return start[threads];
}

/// The k-th smallest (0-based) of `values`, which must be non-negative and not NaN, the same
/// element std::nth_element gives, found in parallel: the values' bit patterns order like the
/// values, so a histogram of their top 16 bits (per range, summed) names the bucket that holds
/// rank k, and only that bucket's values are selected among. `values` is left unchanged.
inline double parallelSelectNonNegative(std::span<const double> values, size_t k, unsigned threads) {
  const size_t n = values.size();
  threads = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(std::max<size_t>(1, n / 65536))));
  auto bucketOf = [](double v) {
    v += 0.0;  // −0 → +0
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    return static_cast<uint32_t>(bits >> 48);  // sign bit 0: 0 .. 0x7FFF
  };
  constexpr size_t kBuckets = 1u << 15;
  std::vector<std::vector<size_t>> hist(threads);
  parallelRanges(n, threads, [&](unsigned t, size_t b, size_t e) {
    hist[t].assign(kBuckets, 0);
    for (size_t i = b; i < e; ++i) ++hist[t][std::min<uint32_t>(bucketOf(values[i]), kBuckets - 1)];
  });
  size_t below = 0, bucket = 0;
  for (; bucket < kBuckets; ++bucket) {
    size_t c = 0;
    for (unsigned t = 0; t < threads; ++t) c += hist[t][bucket];
    if (below + c > k) break;
    below += c;
  }
  ScratchVector<double> in(n);
  in.resize(parallelCompact(
      n, threads, [&](size_t i) { return std::min<uint32_t>(bucketOf(values[i]), kBuckets - 1) == bucket; },
      [&](size_t i, size_t slot) { in[slot] = values[i]; }));
  std::nth_element(in.begin(), in.begin() + static_cast<std::ptrdiff_t>(k - below), in.end());
  return in[k - below];
}

/// The split of a stable merge of sorted [a, a + na) and [b, b + nb) at output position k:
/// the i (so j = k − i) for which the merge's first k elements are a[0, i) and b[0, j), ties
/// taken from a first (std::merge's order).
template <typename It, typename Comp>
size_t mergeSplit(It a, size_t na, It b, size_t nb, size_t k, Comp& comp) {
  size_t lo = k > nb ? k - nb : 0, hi = std::min(k, na);
  // The smallest i whose a[i] comes after b[k − i − 1] (a[i] > b[k − i − 1]): every a before
  // it goes first. Within the loop i < na and j = k − i ≥ 1.
  while (lo < hi) {
    const size_t i = lo + (hi - lo) / 2, j = k - i;
    if (!comp(*(b + static_cast<std::ptrdiff_t>(j - 1)), *(a + static_cast<std::ptrdiff_t>(i)))) lo = i + 1;
    else hi = i;
  }
  return lo;
}

/// Sorts [first, last) with `comp` on `threads` threads: each sorts one contiguous chunk, then
/// neighbouring chunks are merged pairwise round by round, every merge split at its output
/// positions (mergeSplit) so that all threads work in every round, the last included. With
/// `stable` the chunks are stable-sorted and the merges keep the order of equal elements, so
/// the result is that of std::stable_sort for any thread count; without, the order of
/// equivalent elements may depend on the thread count (use it for keys without ties, or where
/// ties are identical). Needs a buffer of last − first elements beside the range.
template <typename It, typename Comp>
void parallelSort(It first, It last, unsigned threads, Comp comp, bool stable = false) {
  using T = typename std::iterator_traits<It>::value_type;
  const size_t n = static_cast<size_t>(last - first);
  threads = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(std::max<size_t>(1, n / 4096))));
  auto at = [](auto base, size_t i) { return base + static_cast<std::ptrdiff_t>(i); };
  auto bound = [&](size_t t) { return n * t / threads; };  // chunk t's start
  parallelRanges(n, threads, [&](unsigned, size_t b, size_t e) {
    if (stable) std::stable_sort(at(first, b), at(first, e), comp);
    else std::sort(at(first, b), at(first, e), comp);
  });
  if (threads == 1) return;
  ScratchVector<T> buffer(n);  // every element written by the first round of merges
  bool inBuffer = false;  // where the current round's sorted runs are
  for (size_t width = 1; width < threads; width *= 2) {
    // Every merge of this round (runs [lo, mid) and [mid, hi) of chunks) cut into output
    // pieces of about n / threads elements; each thread merges its pieces.
    struct Piece {
      size_t lo, mid, hi, from, to;  // chunk bounds as element offsets; output [from, to)
    };
    std::vector<Piece> pieces;
    for (size_t lo = 0; lo < threads; lo += 2 * width) {
      const size_t mid = std::min<size_t>(lo + width, threads), hi = std::min<size_t>(lo + 2 * width, threads);
      const size_t b = bound(lo), m = bound(mid), e = bound(hi);
      const size_t parts = std::max<size_t>(1, hi - lo);
      for (size_t p = 0; p < parts; ++p) pieces.push_back({b, m, e, b + (e - b) * p / parts, b + (e - b) * (p + 1) / parts});
    }
    auto run = [&](auto src, auto dst) {
      parallelFor(pieces.size(), threads, [&](size_t pb, size_t pe) {
        for (size_t q = pb; q < pe; ++q) {
          const Piece& p = pieces[q];
          const size_t na = p.mid - p.lo, nb = p.hi - p.mid;
          const size_t i0 = mergeSplit(at(src, p.lo), na, at(src, p.mid), nb, p.from - p.lo, comp);
          const size_t i1 = mergeSplit(at(src, p.lo), na, at(src, p.mid), nb, p.to - p.lo, comp);
          const size_t j0 = p.from - p.lo - i0, j1 = p.to - p.lo - i1;
          std::merge(std::make_move_iterator(at(src, p.lo + i0)), std::make_move_iterator(at(src, p.lo + i1)),
                     std::make_move_iterator(at(src, p.mid + j0)), std::make_move_iterator(at(src, p.mid + j1)),
                     at(dst, p.from), comp);
        }
      });
    };
    if (inBuffer) run(buffer.begin(), first);
    else run(first, buffer.begin());
    inBuffer = !inBuffer;
  }
  if (inBuffer)
    parallelFor(n, threads, [&](size_t b, size_t e) { std::move(at(buffer.begin(), b), at(buffer.begin(), e), at(first, b)); });
}

template <typename It>
void parallelSort(It first, It last, unsigned threads) {
  parallelSort(first, last, threads, std::less<>{});
}

} // namespace ar::detail
