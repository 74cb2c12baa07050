#include "engine/image/exr_zip_chunk.hpp"

#include <cstring>

#include <libdeflate.h>

namespace ar::detail {

Result<ExrZipChunkEncoder> ExrZipChunkEncoder::create(int level) {
  if (level < 1 || level > 12)
    return makeError(ErrorCode::InvalidArgument, "EXR deflate level " + std::to_string(level) + " is outside 1..12");
  ExrZipChunkEncoder e;
  if (level == 1) return e;  // the module's RunDeflater
  e.compressor_.reset(libdeflate_alloc_compressor(level));
  if (!e.compressor_) return makeError(ErrorCode::OutOfMemory, "no memory for an EXR chunk compressor");
  return e;
}

void ExrZipChunkEncoder::FreeCompressor::operator()(libdeflate_compressor* c) const noexcept {
  libdeflate_free_compressor(c);
}

namespace {

// Out of line with restrict-qualified parameters so that GCC vectorizes both loops (with the
// buffers as members it cannot rule out aliasing).
[[gnu::noinline]] void splitBytes(const uint8_t* __restrict in, size_t n, uint8_t* __restrict even,
                                  uint8_t* __restrict odd) {
  for (size_t i = 0; i < n / 2; ++i) {
    even[i] = in[2 * i];
    odd[i] = in[2 * i + 1];
  }
  if (n & 1) even[n / 2] = in[n - 1];
}

[[gnu::noinline]] void predictBytes(const uint8_t* __restrict in, size_t n, uint8_t* __restrict out) {
  out[0] = in[0];
  for (size_t i = 1; i < n; ++i) out[i] = uint8_t(in[i] - in[i - 1] + 128);
}

} // namespace

bool ExrZipChunkEncoder::uniformKey(std::span<const float* const> channels, uint32_t width, uint32_t y0, uint32_t y1) {
  key_.assign({width, y1 - y0, uint32_t(channels.size())});
  row_.resize(width);
  const size_t rowBytes = size_t(width) * sizeof(float);
  for (const float* c : channels) {
    uint32_t bits;  // compared as bits: −0 and +0 or two NaNs pack to different bytes
    std::memcpy(&bits, c + size_t(y0) * width, sizeof bits);
    std::fill(row_.begin(), row_.end(), bits);
    for (uint32_t y = y0; y < y1; ++y)
      if (std::memcmp(c + size_t(y) * width, row_.data(), rowBytes) != 0) return false;
    key_.push_back(bits);
  }
  return true;
}

bool ExrZipChunkEncoder::encode(std::span<const float* const> channels, uint32_t width, uint32_t y0, uint32_t y1,
                                std::vector<uint8_t>& out) {
  const size_t rowBytes = size_t(width) * sizeof(float);
  const size_t n = size_t(y1 - y0) * channels.size() * rowBytes;
  if (n == 0) {
    out.clear();
    return false;
  }
  // A chunk in which each channel holds one value (a band of background above or below the
  // object) packs to the same bytes as the last such chunk with the same values and shape, and
  // libdeflate takes as long over it as over the object's chunks: its payload is copied.
  const bool uniform = uniformKey(channels, width, y0, y1);
  if (uniform && key_ == uniformKeyOfPayload_) {
    out = uniformPayload_;
    return uniformIsStream_;
  }
  const bool stream = encodePacked(channels, width, y0, y1, out);
  if (uniform) {
    uniformKeyOfPayload_.swap(key_);
    uniformPayload_ = out;
    uniformIsStream_ = stream;
  }
  return stream;
}

bool ExrZipChunkEncoder::encodePacked(std::span<const float* const> channels, uint32_t width, uint32_t y0,
                                      uint32_t y1, std::vector<uint8_t>& out) {
  const size_t rowBytes = size_t(width) * sizeof(float);
  const size_t n = size_t(y1 - y0) * channels.size() * rowBytes;
  packed_.resize(n);
  uint8_t* p = packed_.data();
  for (uint32_t y = y0; y < y1; ++y)
    for (const float* c : channels) {
      std::memcpy(p, c + size_t(y) * width, rowBytes);
      p += rowBytes;
    }
  split_.resize(n);
  predicted_.resize(n);
  splitBytes(packed_.data(), n, split_.data(), split_.data() + (n + 1) / 2);
  predictBytes(split_.data(), n, predicted_.data());
  // Deflated into split_ (free again by then), at most n − 1 bytes: a stream as large as the
  // chunk loses to the unpacked bytes. `out` gets the payload's exact size, no scratch capacity.
  // Level 1: distance 2·width is the same line of the channel before, in either half (gray
  // styles' R, G and B lines match there).
  const size_t z = compressor_ ? libdeflate_zlib_compress(compressor_.get(), predicted_.data(), n, split_.data(), n - 1)
                               : runs_.zlibCompress(predicted_.data(), n, split_.data(), n - 1, 2 * size_t(width));
  if (z == 0) {
    out.assign(packed_.begin(), packed_.end());
    return false;
  }
  out.assign(split_.begin(), split_.begin() + std::ptrdiff_t(z));
  return true;
}

} // namespace ar::detail
