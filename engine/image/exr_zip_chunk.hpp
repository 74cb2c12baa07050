#pragma once
/// @file exr_zip_chunk.hpp
/// The pixel data of one OpenEXR ZIP or ZIPS chunk of float32 channels, encoded the way
/// OpenEXR's own writer lays it out, with libdeflate in place of zlib (several times faster at
/// the same level; OpenEXR 3.2 made the same switch), or at level 1 with the module's RunDeflater
/// (deflate_runs.hpp). The container (header, offset table) is
/// still written by OpenEXR's core library (exr_writer.cpp).
///
/// A chunk holds the lines y0..y1−1; each line holds every channel in the file's channel order
/// (names sorted byte-wise), `width` little-endian floats per channel. OpenEXR then splits the
/// bytes (all even-indexed bytes, then all odd-indexed ones), replaces each byte after the first
/// by its difference to the previous one plus 128 (mod 256), and deflates the result as one zlib
/// stream. A chunk whose stream would not be smaller than its unpacked bytes is stored unpacked,
/// which is how every OpenEXR reader tells the two apart.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/core/result.hpp"
#include "engine/image/deflate_runs.hpp"

struct libdeflate_compressor;

namespace ar::detail {

/// Encodes chunks for one thread; move-only (it owns a libdeflate compressor and scratch).
class ExrZipChunkEncoder {
 public:
  /// `level`: deflate level 1 (fastest: the module's RunDeflater, whose files come out about as
  /// large as libdeflate's level 1, in a third of the time) or 2 to 12 (libdeflate's levels; 12
  /// its smallest).
  static Result<ExrZipChunkEncoder> create(int level);

  /// The payload of the chunk of lines [y0, y1) of `channels` (each width·height floats, row 0 =
  /// top, in the file's channel order) into `out` (resized to the payload). Returns true when the
  /// payload is a zlib stream, false when it is the unpacked bytes. A chunk in which every channel
  /// holds a single value (bit for bit) and whose shape and values match the last such chunk this
  /// encoder deflated gets that chunk's payload again, not a second deflate: the same bytes.
  bool encode(std::span<const float* const> channels, uint32_t width, uint32_t y0, uint32_t y1,
              std::vector<uint8_t>& out);

 private:
  ExrZipChunkEncoder() = default;
  // Whether the chunk is uniform; if so key_ = {width, lines, channel count, each channel's bits}.
  bool uniformKey(std::span<const float* const> channels, uint32_t width, uint32_t y0, uint32_t y1);
  bool encodePacked(std::span<const float* const> channels, uint32_t width, uint32_t y0, uint32_t y1,
                    std::vector<uint8_t>& out);
  struct FreeCompressor {
    void operator()(libdeflate_compressor* c) const noexcept;
  };
  std::unique_ptr<libdeflate_compressor, FreeCompressor> compressor_;  // null at level 1
  std::vector<uint8_t> packed_, split_, predicted_;
  RunDeflater runs_;  // level 1
  std::vector<uint32_t> row_, key_;  // scratch of uniformKey()
  std::vector<uint32_t> uniformKeyOfPayload_;  // the last uniform chunk deflated, and its payload
  std::vector<uint8_t> uniformPayload_;
  bool uniformIsStream_ = false;
};

} // namespace ar::detail
