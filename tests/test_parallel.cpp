// The object-space stage's parallel helpers (engine/mesh/parallel.hpp): results that do not
// depend on the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/mesh/parallel.hpp"

namespace {

// Keys from a small range (many ties) with their input position as payload: a stable sort
// keeps equal keys in input order, which any unstable merge or a wrong merge split breaks.
std::vector<std::pair<int, int>> tiedKeys(size_t n, int range, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> key(0, range - 1);
  std::vector<std::pair<int, int>> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = {key(rng), int(i)};
  return v;
}

TEST(ParallelSort, StableSortGivesStdStableSortForAnyThreadCount) {
  const auto byKey = [](const std::pair<int, int>& a, const std::pair<int, int>& b) { return a.first < b.first; };
  // Sizes that give 1 to 7 chunks (4096 elements at least per chunk), uneven splits, and
  // key ranges from all-equal to almost unique; every round of merges, the last included.
  for (size_t n : {size_t(0), size_t(5), size_t(4096 * 2 + 3), size_t(4096 * 7 + 11), size_t(100000)})
    for (int range : {1, 3, 1000, 1 << 30})
      for (unsigned threads = 1; threads <= 7; ++threads) {
        auto v = tiedKeys(n, range, unsigned(n * 31 + range + threads));
        auto expected = v;
        std::stable_sort(expected.begin(), expected.end(), byKey);
        ar::detail::parallelSort(v.begin(), v.end(), threads, byKey, /*stable=*/true);
        ASSERT_EQ(v, expected) << "n " << n << ", key range " << range << ", " << threads << " threads";
      }
}

TEST(ParallelSort, UnstableSortOrdersDistinctKeys) {
  for (unsigned threads = 1; threads <= 5; ++threads) {
    std::vector<uint64_t> v(50000);
    std::mt19937_64 rng(threads);
    for (auto& x : v) x = rng();
    auto expected = v;
    std::sort(expected.begin(), expected.end());
    ar::detail::parallelSort(v.begin(), v.end(), threads);
    ASSERT_EQ(v, expected) << threads << " threads";
  }
}

TEST(ParallelSort, MergeSplitTakesTiesFromTheFirstRun) {
  // a = [1 2 2 3], b = [2 2 4]: the stable merge is a1 a2 a2 b2 b2 a3 b4.
  const std::vector<int> a = {1, 2, 2, 3}, b = {2, 2, 4};
  std::less<int> comp;
  const size_t expected[] = {0, 1, 2, 3, 3, 3, 4, 4};  // a's share of the first k, k = 0..7
  for (size_t k = 0; k <= 7; ++k)
    EXPECT_EQ(ar::detail::mergeSplit(a.begin(), a.size(), b.begin(), b.size(), k, comp), expected[k]) << "k " << k;
}

TEST(ParallelSelect, GivesTheElementNthElementGives) {
  // Ties, zeros (also −0), values spread over many exponents and clustered in one bucket of
  // the histogram, sizes below and above the parallel threshold, every rank class.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (size_t n : {size_t(1), size_t(2), size_t(1000), size_t(300000)})
    for (int kind = 0; kind < 4; ++kind) {
      std::vector<double> v(n);
      for (size_t i = 0; i < n; ++i) {
        const double u = unit(rng);
        v[i] = kind == 0 ? std::ldexp(u, int(rng() % 60) - 30)  // many exponents
               : kind == 1 ? 1.0 + u * 1e-6                     // one bucket
               : kind == 2 ? double(rng() % 4)                  // ties and zeros
                           : (i % 2 ? -0.0 : u);                // −0 beside positives
      }
      for (size_t k : {size_t(0), (n - 1) / 2, n * 9 / 10, n - 1})
        for (unsigned threads : {1u, 2u, 3u}) {
          auto sorted = v;
          std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
          EXPECT_EQ(ar::detail::parallelSelectNonNegative(v, k, threads), sorted[k])
              << "n " << n << ", kind " << kind << ", k " << k << ", " << threads << " threads";
        }
    }
}

TEST(ParallelCompact, KeepsTheOrderForAnyThreadCount) {
  const size_t n = 100003;
  for (unsigned threads = 1; threads <= 5; ++threads) {
    std::vector<size_t> out(n, SIZE_MAX);
    const size_t kept = ar::detail::parallelCompact(
        n, threads, [](size_t i) { return i % 3 == 1 || i % 7 == 0; }, [&](size_t i, size_t slot) { out[slot] = i; });
    std::vector<size_t> expected;
    for (size_t i = 0; i < n; ++i)
      if (i % 3 == 1 || i % 7 == 0) expected.push_back(i);
    out.resize(kept);
    EXPECT_EQ(out, expected) << threads << " threads";
  }
}

// parallelFor hands out chunks to whichever thread is free: every index must be visited
// exactly once, in chunks that are contiguous and inside [0, n), for any n and thread count
// (fewer items than threads, one chunk, many chunks, a remainder); parallelSort's merge
// pieces (a few items) must still spread over the threads.
TEST(ParallelFor, VisitsEveryIndexOnceInContiguousChunks) {
  for (size_t n : {size_t{1}, size_t{3}, size_t{7}, size_t{1023}, size_t{1025}, size_t{100003}, size_t{1} << 20}) {
    for (unsigned threads = 1; threads <= 5; ++threads) {
      std::vector<std::atomic<uint32_t>> seen(n);
      std::atomic<size_t> longest{0}, bad{0};
      ar::detail::parallelFor(n, threads, [&](size_t b, size_t e) {
        if (!(b < e && e <= n)) ++bad;
        for (size_t m = longest.load(); e - b > m && !longest.compare_exchange_weak(m, e - b);) {
        }
        for (size_t i = b; i < e; ++i) ++seen[i];
      });
      size_t wrong = 0;
      for (size_t i = 0; i < n; ++i) wrong += seen[i].load() != 1;
      EXPECT_EQ(bad.load(), 0u) << n << " items, " << threads << " threads";
      EXPECT_EQ(wrong, 0u) << n << " items, " << threads << " threads";
      // No chunk larger than a thread's share: the work can spread over every thread.
      EXPECT_LE(longest.load(), (n + threads - 1) / threads) << n << " items, " << threads << " threads";
    }
  }
  bool called = false;
  ar::detail::parallelFor(0, 4, [&](size_t, size_t) { called = true; });
  EXPECT_FALSE(called);
}

// parallelCount sums its chunks' counts: the same total for any thread count, every index
// counted once (a body may write per item too).
TEST(ParallelCount, SumsEveryChunkOnceForAnyThreadCount) {
  for (size_t n : {size_t{0}, size_t{1}, size_t{1025}, size_t{100003}}) {
    for (unsigned threads = 1; threads <= 5; ++threads) {
      std::vector<uint8_t> hit(n, 0);
      const size_t multiplesOf3 = ar::detail::parallelCount(n, threads, [&](size_t b, size_t e) {
        size_t c = 0;
        for (size_t i = b; i < e; ++i) {
          ++hit[i];
          c += i % 3 == 0;
        }
        return c;
      });
      EXPECT_EQ(multiplesOf3, (n + 2) / 3) << n << " items, " << threads << " threads";
      EXPECT_EQ(size_t(std::count(hit.begin(), hit.end(), uint8_t{1})), n) << n << " items, " << threads << " threads";
    }
  }
}

TEST(ParallelFor, RethrowsWhatABodyThrows) {
  EXPECT_THROW(ar::detail::parallelFor(size_t{1} << 16, 3,
                                       [](size_t b, size_t e) {
                                         if (b <= 40000 && 40000 < e) throw std::runtime_error("item 40000");
                                       }),
               std::runtime_error);
}

} // namespace

// Scratch arrays of 4 MiB and more come from the huge-page path of DefaultInitAllocator
// (2 MiB aligned, madvise); smaller ones from std::allocator. Both must hold what is written,
// survive growth across the threshold (a reallocation from one path to the other) and copies,
// and be freed by the path that allocated them (the sanitizer build checks the frees).
TEST(ScratchVector, LargeArraysAreHugePageAlignedAndBehaveLikeVectors) {
  using ar::detail::ScratchVector;
  constexpr size_t kHuge = size_t{2} << 20;
  ScratchVector<uint32_t> small(1000);
  for (size_t i = 0; i < small.size(); ++i) small[i] = uint32_t(i * 7);
  ScratchVector<uint32_t> large((size_t{4} << 20) / sizeof(uint32_t) + 3);  // just above 4 MiB
  EXPECT_EQ(reinterpret_cast<uintptr_t>(large.data()) % kHuge, 0u);
  for (size_t i = 0; i < large.size(); ++i) large[i] = uint32_t(i ^ 0x5a5a5a5au);
  small.resize(3u << 20);  // 12 MiB: moves from the ordinary to the huge-page path
  EXPECT_EQ(reinterpret_cast<uintptr_t>(small.data()) % kHuge, 0u);
  for (size_t i = 0; i < 1000; ++i) ASSERT_EQ(small[i], uint32_t(i * 7)) << i;
  ScratchVector<uint32_t> copy = large;
  ASSERT_EQ(copy.size(), large.size());
  EXPECT_TRUE(std::equal(copy.begin(), copy.end(), large.begin()));
  EXPECT_EQ(copy.back(), uint32_t((large.size() - 1) ^ 0x5a5a5a5au));
  copy.clear();
  copy.shrink_to_fit();  // back below the threshold: freed by the huge-page path
  EXPECT_EQ(copy.capacity(), 0u);
}
