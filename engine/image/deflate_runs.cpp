#include "engine/image/deflate_runs.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include <libdeflate.h>

namespace ar::detail {

namespace {

// Input per block: one set of Huffman codes (its construction is a cost per block); a block that
// would not shrink is stored as pieces of at most 65535 bytes (a stored block's limit).
constexpr std::size_t kStoredBytes = 65535, kBlockBytes = 4 * kStoredBytes;
constexpr int kLitLenSymbols = 286, kDistSymbols = 30, kCodeLenSymbols = 19;

// Length 3..258 -> (symbol 257..285, extra bits, extra value), RFC 1951 3.2.5.
struct LengthCode {
  uint16_t symbol;
  uint8_t extraBits;
  uint16_t extra;
};
constexpr std::array<LengthCode, 259> kLengthCodes = [] {
  constexpr uint16_t base[29] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  constexpr uint8_t bits[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  std::array<LengthCode, 259> t{};
  for (int s = 0; s < 29; ++s) {
    const int last = s == 28 ? 258 : (s == 27 ? 257 : base[s] + (1 << bits[s]) - 1);
    for (int len = base[s]; len <= last; ++len) t[size_t(len)] = {uint16_t(257 + s), bits[s], uint16_t(len - base[s])};
  }
  return t;
}();

} // namespace

void limitedHuffmanLengths(std::span<const uint32_t> frequencies, int limit, std::span<uint8_t> lengths) {
  constexpr size_t kMax = kLitLenSymbols;
  const size_t n = std::min({frequencies.size(), lengths.size(), kMax});
  std::fill(lengths.begin(), lengths.end(), uint8_t{0});
  std::array<uint32_t, kMax> freq{};
  std::copy_n(frequencies.begin(), n, freq.begin());
  std::array<uint16_t, kMax> order;
  std::array<uint64_t, 2 * kMax> weight;
  std::array<uint32_t, 2 * kMax> parent;
  std::array<uint8_t, 2 * kMax> depth;
  for (;;) {
    size_t used = 0;
    for (size_t s = 0; s < n; ++s)
      if (freq[s]) order[used++] = uint16_t(s);
    if (used == 0) return;
    if (used == 1) {
      lengths[order[0]] = 1;
      return;
    }
    std::sort(order.begin(), order.begin() + std::ptrdiff_t(used),
              [&](uint16_t a, uint16_t b) { return freq[a] != freq[b] ? freq[a] < freq[b] : a < b; });
    // Nodes 0..used-1 are the leaves (in order), used.. the merged ones, in creation order
    // (which is also ascending weight: the two-queue merge).
    for (size_t i = 0; i < used; ++i) weight[i] = freq[order[i]];
    size_t leaf = 0, node = used, next = used;
    const auto pick = [&]() {
      if (leaf < used && (node >= next || weight[leaf] <= weight[node])) return leaf++;
      return node++;
    };
    for (size_t k = 0; k + 1 < used; ++k) {
      const size_t a = pick(), b = pick();
      weight[next] = weight[a] + weight[b];
      parent[a] = parent[b] = uint32_t(next);
      ++next;
    }
    // Depths from the root (the last node) down: a node's parent always comes later.
    const size_t root = next - 1;
    depth[root] = 0;
    int deepest = 0;
    for (size_t i = root; i-- > 0;) {
      depth[i] = uint8_t(depth[parent[i]] + 1);
      if (i < used) deepest = std::max<int>(deepest, depth[i]);
    }
    if (deepest <= limit) {
      for (size_t i = 0; i < used; ++i) lengths[order[i]] = depth[i];
      return;
    }
    // Too deep: flatten the distribution (used symbols stay used) and build again.
    for (size_t s = 0; s < n; ++s)
      if (freq[s]) freq[s] = std::max<uint32_t>(1, freq[s] >> 1);
  }
}

namespace {

// Canonical codes (RFC 1951 3.2.2), bit-reversed for the LSB-first bit writer.
template <size_t N>
void canonicalCodes(const std::array<uint8_t, N>& lengths, std::array<uint16_t, N>& codes) {
  std::array<uint16_t, 16> count{}, next{};
  for (uint8_t l : lengths) ++count[l];
  count[0] = 0;
  uint16_t code = 0;
  for (int bits = 1; bits < 16; ++bits) {
    code = uint16_t((code + count[size_t(bits - 1)]) << 1);
    next[size_t(bits)] = code;
  }
  for (size_t s = 0; s < N; ++s) {
    const int l = lengths[s];
    codes[s] = 0;
    if (!l) continue;
    uint16_t c = next[size_t(l)]++, r = 0;
    for (int b = 0; b < l; ++b) r = uint16_t(r | (((c >> b) & 1u) << (l - 1 - b)));
    codes[s] = r;
  }
}

// Bits into bytes, least significant first. Writes whole 64-bit words: callers keep 8 bytes of
// slack after what they intend to write.
struct BitWriter {
  uint8_t* out;
  size_t pos = 0;
  uint64_t acc = 0;
  int bits = 0;
  void put(uint32_t value, int n) {  // n <= 32
    acc |= uint64_t(value) << bits;
    bits += n;
    if (bits >= 32) {
      std::memcpy(out + pos, &acc, 8);
      pos += 4;
      acc >>= 32;
      bits -= 32;
    }
  }
  void alignToByte() {
    const int pad = (8 - bits % 8) % 8;
    put(0, pad);
  }
  void flush() {
    std::memcpy(out + pos, &acc, 8);
    pos += size_t(bits + 7) / 8;
    acc = 0;
    bits = 0;
  }
};

// The code-length sequence of a dynamic block, run-length coded (symbols 16, 17, 18).
struct CodeLengthRun {
  uint8_t symbol, extra;
};
void runLengthCode(const uint8_t* lens, int count, std::vector<CodeLengthRun>& out) {
  out.clear();
  for (int i = 0; i < count;) {
    const uint8_t l = lens[i];
    int run = 1;
    while (i + run < count && lens[i + run] == l) ++run;
    if (l == 0) {
      int left = run;
      while (left >= 11) {
        const int r = std::min(left, 138);
        out.push_back({18, uint8_t(r - 11)});
        left -= r;
      }
      if (left >= 3) {
        out.push_back({17, uint8_t(left - 3)});
        left = 0;
      }
      while (left-- > 0) out.push_back({0, 0});
    } else {
      out.push_back({l, 0});
      int left = run - 1;
      while (left >= 3) {
        const int r = std::min(left, 6);
        out.push_back({16, uint8_t(r - 3)});
        left -= r;
      }
      while (left-- > 0) out.push_back({l, 0});
    }
    i += run;
  }
}

constexpr uint8_t kCodeLenOrder[kCodeLenSymbols] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
constexpr uint8_t kCodeLenExtraBits[kCodeLenSymbols] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 3, 7};

// Per byte of a 64-bit word: 0x80 where the byte is zero.
inline uint64_t zeroBytes(uint64_t x) {
  constexpr uint64_t lo = 0x7f7f7f7f7f7f7f7fULL;
  return ~(((x & lo) + lo) | x | lo);
}

inline uint64_t load64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

// How many bytes from `a` on equal those from `b` on, at most maxLen; eight at a time.
inline size_t matchLength(const uint8_t* a, const uint8_t* b, size_t maxLen) {
  size_t len = 0;
  for (; len + 8 <= maxLen; len += 8)
    if (const uint64_t x = load64(a + len) ^ load64(b + len)) return len + size_t(__builtin_ctzll(x)) / 8;
  while (len < maxLen && a[len] == b[len]) ++len;
  return len;
}

} // namespace

size_t RunDeflater::zlibCompress(const uint8_t* in, size_t n, uint8_t* out, size_t capacity, size_t farDistance) {
  constexpr size_t kSlack = 8;
  const size_t far = farDistance >= 3 && farDistance <= 32768 ? farDistance : 2;
  // The three candidate distances (1, 2, far): symbol, extra bits and their value.
  uint8_t distSym[3], distExtraBits[3];
  uint16_t distExtra[3];
  for (int k = 0; k < 3; ++k) {
    const uint32_t d = k < 2 ? uint32_t(k + 1) : uint32_t(far);
    if (d <= 4) {
      distSym[k] = uint8_t(d - 1);
      distExtraBits[k] = 0;
      distExtra[k] = 0;
    } else {
      const int hb = 31 - __builtin_clz(d - 1);  // d − 1 in [2^hb, 2^(hb+1))
      const int eb = hb - 1;
      const uint32_t half = ((d - 1) >> eb) & 1u;
      distSym[k] = uint8_t(2 * hb + half);
      distExtraBits[k] = uint8_t(eb);
      distExtra[k] = uint16_t((d - 1) & ((1u << eb) - 1));
    }
  }
  if (capacity < 2 + 4 + kSlack) return 0;
  out[0] = 0x78;  // deflate, 32 KiB window
  out[1] = 0x01;  // fastest; (0x78 * 256 + 0x01) % 31 == 0
  BitWriter bw{out};
  bw.pos = 2;
  std::vector<CodeLengthRun> runs;
  for (size_t b0 = 0; b0 < n || n == 0; b0 += kBlockBytes) {
    const size_t b1 = std::min(n, b0 + kBlockBytes);
    const bool last = b1 == n;
    // Tokens: the matches (at distance 1, 2 or far, length 3..258); every other byte is a literal.
    matches_.clear();
    std::array<uint32_t, kLitLenSymbols> litFreq{};
    std::array<uint32_t, kDistSymbols> distFreq{};
    uint64_t extraBits = 0;  // the matches' length and distance extra bits
    size_t i = b0;
    while (i < b1) {
      // Skip six literals at a time while no three bytes in a row repeat the bytes one, two or
      // `far` before them (what a match needs): one 8-byte word tests six starts.
      while (i >= far && i + 10 <= b1) {
        const uint64_t x = load64(in + i);
        const uint64_t z1 = zeroBytes(x ^ load64(in + i - 1));
        const uint64_t z2 = zeroBytes(x ^ load64(in + i - 2));
        const uint64_t z3 = zeroBytes(x ^ load64(in + i - far));
        const uint64_t t1 = z1 & (z1 >> 8) & (z1 >> 16), t2 = z2 & (z2 >> 8) & (z2 >> 16), t3 = z3 & (z3 >> 8) & (z3 >> 16);
        if ((t1 | t2 | t3) & 0x0000808080808080ULL) break;  // a match may start in the first 6 bytes
        for (int k = 0; k < 6; ++k) ++litFreq[in[i + size_t(k)]];
        i += 6;
      }
      if (i >= b1) break;
      size_t bestLen = 0;
      uint8_t bestDist = 0;
      const size_t maxLen = std::min<size_t>(258, b1 - i);
      for (uint8_t k = 0; k < 3 && bestLen < maxLen; ++k) {
        const size_t d = k < 2 ? k + 1 : far;
        if (i < d) break;
        const size_t len = matchLength(in + i, in + i - d, maxLen);
        if (len > bestLen) {
          bestLen = len;
          bestDist = k;
        }
      }
      if (bestLen >= 3) {
        matches_.push_back({uint32_t(i), uint16_t(bestLen), bestDist});
        ++litFreq[kLengthCodes[bestLen].symbol];
        ++distFreq[distSym[bestDist]];
        extraBits += kLengthCodes[bestLen].extraBits + distExtraBits[bestDist];
        i += bestLen;
      } else {
        ++litFreq[in[i]];
        ++i;
      }
    }
    litFreq[256] = 1;  // end of block
    // Two distance codes at least (a complete code of 1-bit lengths: some inflaters refuse an
    // incomplete one), and at least two literal/length symbols.
    for (int d = 0; d < 2; ++d) distFreq[size_t(d)] = std::max<uint32_t>(distFreq[size_t(d)], 1);
    if (std::count_if(litFreq.begin(), litFreq.begin() + 256, [](uint32_t f) { return f != 0; }) == 0) litFreq[0] = 1;

    std::array<uint8_t, kLitLenSymbols> litLen;
    std::array<uint8_t, kDistSymbols> distLen;
    limitedHuffmanLengths(litFreq, 15, litLen);
    limitedHuffmanLengths(distFreq, 15, distLen);
    int hlit = kLitLenSymbols, hdist = kDistSymbols;
    while (hlit > 257 && litLen[size_t(hlit - 1)] == 0) --hlit;
    while (hdist > 1 && distLen[size_t(hdist - 1)] == 0) --hdist;
    uint8_t lens[kLitLenSymbols + kDistSymbols];
    std::copy(litLen.begin(), litLen.begin() + hlit, lens);
    std::copy(distLen.begin(), distLen.begin() + hdist, lens + hlit);
    runLengthCode(lens, hlit + hdist, runs);
    std::array<uint32_t, kCodeLenSymbols> clFreq{};
    for (const auto& r : runs) ++clFreq[r.symbol];
    std::array<uint8_t, kCodeLenSymbols> clLen;
    limitedHuffmanLengths(clFreq, 7, clLen);
    int hclen = kCodeLenSymbols;
    while (hclen > 4 && clLen[kCodeLenOrder[hclen - 1]] == 0) --hclen;

    // The dynamic block's exact size against a stored block's.
    uint64_t bits = 3 + 5 + 5 + 4 + 3 * uint64_t(hclen);
    for (const auto& r : runs) bits += clLen[r.symbol] + kCodeLenExtraBits[r.symbol];
    bits += extraBits;
    for (int s = 0; s < kLitLenSymbols; ++s) bits += uint64_t(litFreq[size_t(s)]) * litLen[size_t(s)];
    for (int s = 0; s < kDistSymbols; ++s) bits += uint64_t(distFreq[size_t(s)]) * distLen[size_t(s)];
    // The padding counts (distFreq floors, an unused literal) are over-counted by a few bits: harmless.
    const size_t pieces = std::max<size_t>(1, (b1 - b0 + kStoredBytes - 1) / kStoredBytes);
    const uint64_t storedBits = (3 + 7 + 32) * uint64_t(pieces) + 8 * uint64_t(b1 - b0);
    const bool stored = bits >= storedBits;
    if (bw.pos + (std::min(bits, storedBits) + 7) / 8 + 4 + kSlack + 8 > capacity) return 0;

    if (stored) {
      for (size_t p0 = b0, k = 0; k < pieces; ++k) {
        const size_t p1 = std::min(b1, p0 + kStoredBytes);
        bw.put(last && p1 == b1 ? 1u : 0u, 1);
        bw.put(0, 2);
        bw.alignToByte();
        const uint32_t len = uint32_t(p1 - p0);
        bw.put(len | ((~len & 0xffffu) << 16), 32);
        bw.flush();
        if (p1 > p0) std::memcpy(out + bw.pos, in + p0, p1 - p0);  // `in` may be null for n = 0
        bw.pos += p1 - p0;
        p0 = p1;
      }
    } else {
      std::array<uint16_t, kLitLenSymbols> litCode;
      std::array<uint16_t, kDistSymbols> distCode;
      std::array<uint16_t, kCodeLenSymbols> clCode;
      canonicalCodes(litLen, litCode);
      canonicalCodes(distLen, distCode);
      canonicalCodes(clLen, clCode);
      bw.put(last ? 1u : 0u, 1);
      bw.put(2, 2);  // dynamic Huffman codes
      bw.put(uint32_t(hlit - 257), 5);
      bw.put(uint32_t(hdist - 1), 5);
      bw.put(uint32_t(hclen - 4), 4);
      for (int k = 0; k < hclen; ++k) bw.put(clLen[kCodeLenOrder[k]], 3);
      for (const auto& r : runs) {
        bw.put(clCode[r.symbol], clLen[r.symbol]);
        if (kCodeLenExtraBits[r.symbol]) bw.put(r.extra, kCodeLenExtraBits[r.symbol]);
      }
      size_t at = b0;
      const auto literals = [&](size_t end) {
        for (; at < end; ++at) bw.put(litCode[in[at]], litLen[in[at]]);
      };
      for (const Match& m : matches_) {
        literals(m.at);
        const LengthCode& lc = kLengthCodes[m.len];
        bw.put(litCode[lc.symbol], litLen[lc.symbol]);
        if (lc.extraBits) bw.put(lc.extra, lc.extraBits);
        const uint8_t ds = distSym[m.dist];
        bw.put(distCode[ds], distLen[ds]);
        if (distExtraBits[m.dist]) bw.put(distExtra[m.dist], distExtraBits[m.dist]);
        at += m.len;
      }
      literals(b1);
      bw.put(litCode[256], litLen[256]);
      if (last) bw.flush();
    }
    if (last) break;
  }
  const uint32_t adler = libdeflate_adler32(1, in, n);  // room checked with the last block
  out[bw.pos++] = uint8_t(adler >> 24);
  out[bw.pos++] = uint8_t(adler >> 16);
  out[bw.pos++] = uint8_t(adler >> 8);
  out[bw.pos++] = uint8_t(adler);
  return bw.pos;
}

} // namespace ar::detail
