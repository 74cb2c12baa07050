// RunDeflater (engine/image/deflate_runs.hpp), the EXR ZIP chunks' level-1 deflate: every stream
// must inflate, through zlib (the inflater OpenEXR 3.1's reader uses), to its input, for inputs
// around the block size, runs that cross blocks, repeats at the far distance and bytes that do
// not compress, with Huffman codes within deflate's length limits; it
// never writes past the capacity it is given, and returns 0 when the stream would not fit.

#include <gtest/gtest.h>

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <algorithm>
#include <random>
#include <vector>

#include "engine/image/deflate_runs.hpp"
#include "tests/support/random_gbuffer.hpp"

using ar::detail::RunDeflater;

namespace {

std::vector<uint8_t> inflated(const std::vector<uint8_t>& stream, size_t n) {
  std::vector<uint8_t> out(n + 1);
  uLongf size = uLongf(out.size());
  if (uncompress(out.data(), &size, stream.data(), uLong(stream.size())) != Z_OK) return {0xde, 0xad};
  out.resize(size);
  return out;
}

// The stream of `in`, written into a buffer with guard bytes after `capacity`; fails the test
// when a guard byte changed.
std::vector<uint8_t> deflated(RunDeflater& d, const std::vector<uint8_t>& in, size_t capacity, size_t far) {
  constexpr size_t kGuard = 64;
  std::vector<uint8_t> out(capacity + kGuard, 0xa5);
  const size_t z = d.zlibCompress(in.data(), in.size(), out.data(), capacity, far);
  for (size_t i = capacity; i < out.size(); ++i)
    if (out[i] != 0xa5) {
      ADD_FAILURE() << "wrote past the capacity (" << capacity << ") at " << i;
      break;
    }
  out.resize(z);
  return out;
}

std::vector<uint8_t> randomBytes(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> v(n);
  for (auto& b : v) b = uint8_t(rng());
  return v;
}

// Bytes like a predicted EXR chunk: lines of noise around 128 (the exponent bytes of a smooth
// channel), stretches of a two-byte pattern (a background value), some lines repeated at `far`.
std::vector<uint8_t> chunkLike(size_t n, size_t far, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> near128(128.0, 3.0);
  std::vector<uint8_t> v(n);
  size_t i = 0;
  while (i < n) {
    const size_t len = std::min(n - i, size_t(rng() % 5000 + 1));
    switch (rng() % 4) {
      case 0:
        for (size_t k = 0; k < len; ++k) v[i + k] = uint8_t(std::clamp(near128(rng), 0.0, 255.0));
        break;
      case 1: {
        const uint8_t a = uint8_t(rng()), b = uint8_t(rng());
        for (size_t k = 0; k < len; ++k) v[i + k] = k % 2 ? b : a;
        break;
      }
      case 2:
        for (size_t k = 0; k < len; ++k) v[i + k] = uint8_t(rng());
        break;
      default:
        for (size_t k = 0; k < len; ++k) v[i + k] = i + k >= far ? v[i + k - far] : uint8_t(rng());
    }
    i += len;
  }
  return v;
}

} // namespace

TEST(RunDeflater, StreamsInflateToTheirInputThroughZlib) {
  RunDeflater d;
  const size_t far = 3840;
  for (size_t n : {size_t{0}, size_t{1}, size_t{2}, size_t{3}, size_t{9}, size_t{65534}, size_t{65535}, size_t{65536},
                   size_t{65537}, size_t{200003}, size_t{262140}, size_t{262141}, size_t{600001}}) {
    std::vector<std::pair<const char*, std::vector<uint8_t>>> inputs = {
        {"zeros", std::vector<uint8_t>(n, 0)},
        {"chunk-like", chunkLike(n, far, unsigned(n))},
        {"random", randomBytes(n, unsigned(n) + 1)},
    };
    std::vector<uint8_t> period2(n);
    for (size_t i = 0; i < n; ++i) period2[i] = i % 2 ? 0x3f : 0x80;
    inputs.emplace_back("period 2", period2);
    for (const auto& [name, in] : inputs)
      for (size_t f : {size_t{0}, size_t{3}, far, size_t{32768}, size_t{40000}}) {
        const std::vector<uint8_t> z = deflated(d, in, in.size() + in.size() / 8 + 64, f);
        ASSERT_FALSE(z.empty()) << name << " n " << n << " far " << f;
        EXPECT_EQ(inflated(z, in.size()), in) << name << " n " << n << " far " << f;
      }
  }
}

// Fresh chunk-like inputs every run (the seed printed on failure), at random sizes and far
// distances, deflated into exactly the room their stored form needs.
TEST(RunDeflater, FreshRandomInputsInflateToThemselves) {
  const uint32_t seed = ar::test::freshSeed();
  SCOPED_TRACE(ar::test::seedTrace(seed));
  std::mt19937 rng(seed);
  RunDeflater d;
  for (int k = 0; k < 12; ++k) {
    const size_t n = rng() % 700000, far = rng() % 9000;
    const std::vector<uint8_t> in = chunkLike(n, std::max<size_t>(far, 1), unsigned(rng()));
    const size_t room = 2 + n + 6 * (n / 65535 + 1) + 4 + 24;  // stored pieces: 5 bytes each
    const std::vector<uint8_t> z = deflated(d, in, room, far);
    ASSERT_FALSE(z.empty()) << "n " << n << " far " << far;
    EXPECT_EQ(inflated(z, n), in) << "n " << n << " far " << far;
  }
}

// Frequencies in a Fibonacci progression give an optimal code as deep as it has symbols; the
// lengths must stay within the limit and still form a complete prefix code (Kraft sum 1).
TEST(RunDeflater, HuffmanLengthsStayWithinTheLimitAndComplete) {
  for (auto [symbols, limit] : {std::pair{30, 15}, std::pair{19, 7}, std::pair{286, 15}, std::pair{2, 1}}) {
    std::vector<uint32_t> freq(size_t(symbols), 0);
    uint32_t a = 1, b = 1;
    for (int s = 0; s < symbols; ++s) {
      freq[size_t(s)] = s < 40 ? a : 0;  // beyond 40 unused (and no overflow)
      const uint32_t c = a + b;
      a = b;
      b = c;
    }
    std::vector<uint8_t> lengths(size_t(symbols), 99);
    ar::detail::limitedHuffmanLengths(freq, limit, lengths);
    double kraft = 0.0;
    int deepest = 0;
    for (int s = 0; s < symbols; ++s) {
      EXPECT_EQ(lengths[size_t(s)] == 0, freq[size_t(s)] == 0) << symbols << " symbols, symbol " << s;
      deepest = std::max<int>(deepest, lengths[size_t(s)]);
      if (lengths[size_t(s)]) kraft += std::ldexp(1.0, -lengths[size_t(s)]);
    }
    EXPECT_LE(deepest, limit) << symbols << " symbols";
    EXPECT_DOUBLE_EQ(kraft, 1.0) << symbols << " symbols";
  }
  // Without a need to limit, the optimal lengths: 1/2, 1/4, 1/8, 1/8.
  std::vector<uint8_t> lengths(4);
  ar::detail::limitedHuffmanLengths(std::vector<uint32_t>{8, 4, 2, 2}, 15, lengths);
  EXPECT_EQ(lengths, (std::vector<uint8_t>{1, 2, 3, 3}));
}

TEST(RunDeflater, CompressesRunsAndFarRepeatsAndStoresNoise) {
  RunDeflater d;
  const std::vector<uint8_t> zeros(1 << 20, 0);
  EXPECT_LT(deflated(d, zeros, zeros.size(), 0).size(), zeros.size() / 100);

  // A line of noise repeated ten times: only the far distance finds the repeats.
  const size_t far = 3840;
  const std::vector<uint8_t> line = randomBytes(far, 9);
  std::vector<uint8_t> lines;
  for (int k = 0; k < 10; ++k) lines.insert(lines.end(), line.begin(), line.end());
  const std::vector<uint8_t> withFar = deflated(d, lines, lines.size() + 1024, far);
  const std::vector<uint8_t> without = deflated(d, lines, lines.size() + 1024, 0);
  EXPECT_LT(withFar.size(), 2 * far);
  EXPECT_GT(without.size(), 9 * far);
  EXPECT_EQ(inflated(withFar, lines.size()), lines);

  // Noise is stored: its own size and a few bytes per block, so it does not fit in n − 1 bytes.
  const std::vector<uint8_t> noise = randomBytes(150000, 4);
  const std::vector<uint8_t> stored = deflated(d, noise, noise.size() + 64, far);
  EXPECT_LE(stored.size(), noise.size() + 6 + 5 * 3);
  EXPECT_EQ(inflated(stored, noise.size()), noise);
  EXPECT_TRUE(deflated(d, noise, noise.size() - 1, far).empty());
  for (size_t capacity : {size_t{0}, size_t{5}, size_t{13}, size_t{100}, size_t{1000}})
    EXPECT_TRUE(deflated(d, zeros, capacity, 0).empty()) << capacity;  // each checks its guard bytes
}
