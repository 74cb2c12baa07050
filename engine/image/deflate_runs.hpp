#pragma once
/// @file deflate_runs.hpp
/// A zlib (RFC 1950) / deflate (RFC 1951) encoder for the bytes of an OpenEXR ZIP chunk after
/// OpenEXR's split and delta predictor (and of PNG rows under the Sub filter), built for speed:
/// it looks for matches only at distances 1 and 2, where those bytes repeat (a channel that
/// holds one value along a line: the background beside the object), and at one more distance
/// the caller names (the line before), and codes everything else as literals with Huffman codes
/// made for each block of 262140 input bytes (the predictor leaves the exponent bytes of smooth
/// channels near 128: few bits each), or stores a block that would not shrink (in pieces of
/// 65535). A general LZ77 matcher (zlib's, libdeflate's) hashes every position for matches up to
/// 32 KiB back, which float data seldom has; this one skips noise six bytes at a time. Any
/// inflater reads the result.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace ar::detail {

/// Huffman code lengths for symbol frequencies (at most 286 symbols), none longer than `limit`
/// bits (15 for deflate's literal/length and distance codes, 7 for its code-length code); 0 for
/// an unused symbol, and 1 for a lone used one. Where the optimal code is deeper than `limit`, the
/// frequencies are halved (used symbols kept at 1) until it is not: a complete prefix code still.
void limitedHuffmanLengths(std::span<const uint32_t> frequencies, int limit, std::span<uint8_t> lengths);

/// The zlib encoder; one per thread (it keeps its scratch between calls).
class RunDeflater {
 public:
  /// Writes the zlib stream of `in[0..n)` to `out` and returns its size, or 0 when it would not
  /// fit in `capacity` bytes (nothing of use is left in `out` then; nothing is written past it).
  /// `farDistance` (3..32768, else none) is a third match distance: for an EXR chunk 2·width,
  /// the same line of the channel before (a gray style's R, G and B lines are equal).
  std::size_t zlibCompress(const uint8_t* in, std::size_t n, uint8_t* out, std::size_t capacity,
                           std::size_t farDistance = 0);

 private:
  struct Match {
    uint32_t at;   // input position
    uint16_t len;  // 3..258
    uint8_t dist;  // which candidate: 0, 1 (distances 1, 2) or 2 (the far one)
  };
  std::vector<Match> matches_;
};

} // namespace ar::detail
