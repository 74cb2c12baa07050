#include "engine/image/image_io.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <vector>

#include <libdeflate.h>
#include <png.h>
#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>

#include "engine/image/atomic_write.hpp"
#include "engine/image/deflate_runs.hpp"

namespace ar {

namespace {

constexpr std::size_t kMaxSamples = std::size_t{1} << 28;

// libpng reports errors through longjmp. Everything the read/write touches after setjmp lives
// in one of these structs (memory reached through a reference), never in a non-volatile local
// of the function that called setjmp, so its values stay defined after the jump.
struct PngState {
  png_structp png = nullptr;
  png_infop info = nullptr;
  FILE* file = nullptr;
  std::string message;
  // read side
  uint32_t width = 0, height = 0, channels = 0, bitDepth = 0;
  std::vector<png_byte> data;
  std::vector<png_bytep> rows;
  uint32_t maxSide = 0;
  bool tooLarge = false;
};

void pngError(png_structp png, png_const_charp msg) {
  auto* st = static_cast<PngState*>(png_get_error_ptr(png));
  if (st) st->message = msg ? msg : "libpng error";
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {} // warnings (e.g. bad CRC in ancillary chunks) are not failures

bool readPngCore(PngState& st) {
  if (setjmp(png_jmpbuf(st.png))) return false;
  png_init_io(st.png, st.file);
  png_read_info(st.png, st.info);
  const png_uint_32 w = png_get_image_width(st.png, st.info);
  const png_uint_32 h = png_get_image_height(st.png, st.info);
  if (st.maxSide && (w > st.maxSide || h > st.maxSide)) {
    st.width = w;
    st.height = h;
    st.tooLarge = true;
    return false;
  }
  const int colorType = png_get_color_type(st.png, st.info);
  const int depth = png_get_bit_depth(st.png, st.info);
  if (colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(st.png);
  if (colorType == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(st.png);
  if (png_get_valid(st.png, st.info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(st.png);
  png_set_interlace_handling(st.png);
  png_read_update_info(st.png, st.info);
  st.width = w;
  st.height = h;
  st.channels = png_get_channels(st.png, st.info);
  st.bitDepth = png_get_bit_depth(st.png, st.info);
  if (static_cast<std::size_t>(w) * h * st.channels > kMaxSamples) {
    st.message = "image too large";
    return false;
  }
  const std::size_t rowBytes = png_get_rowbytes(st.png, st.info);
  st.data.resize(rowBytes * h);
  st.rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) st.rows[y] = st.data.data() + y * rowBytes;
  png_read_image(st.png, st.rows.data());
  png_read_end(st.png, nullptr);
  return true;
}

Error tooLargeError(const std::string& kind, const std::string& path, uint64_t w, uint64_t h, const ImageLimits& limits) {
  return makeError(ErrorCode::InvalidArgument, std::string(limits.what) + " '" + path + "' is a " + kind + " of " +
                                                   std::to_string(w) + "x" + std::to_string(h) + ", larger than the " +
                                                   std::to_string(limits.maxSide) + "x" + std::to_string(limits.maxSide) +
                                                   " allowed for it (refused before decoding)");
}

Result<Image> loadPng(const std::string& path, const ImageLimits& limits) {
  PngState st;
  st.maxSide = limits.maxSide;
  st.file = std::fopen(path.c_str(), "rb");
  if (!st.file) return makeError(ErrorCode::FileNotFound, "cannot open '" + path + "'");
  st.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &st, pngError, pngWarning);
  if (st.png) st.info = png_create_info_struct(st.png);
  if (!st.png || !st.info) {
    png_destroy_read_struct(st.png ? &st.png : nullptr, nullptr, nullptr);
    std::fclose(st.file);
    return makeError(ErrorCode::OutOfMemory, "libpng could not allocate its reader");
  }
  const bool ok = readPngCore(st);
  png_destroy_read_struct(&st.png, &st.info, nullptr);
  std::fclose(st.file);
  if (!ok && st.tooLarge) return tooLargeError("PNG", path, st.width, st.height, limits);
  if (!ok) {
    if (st.message == "image too large")
      return makeError(ErrorCode::OutOfMemory, "PNG '" + path + "' is larger than 2^28 samples");
    return makeError(ErrorCode::ParseError, "PNG '" + path + "' is truncated or corrupt: " + st.message);
  }
  if (st.channels < 1 || st.channels > 4 || (st.bitDepth != 8 && st.bitDepth != 16))
    return makeError(ErrorCode::ParseError, "PNG '" + path + "': unsupported layout after expansion");

  Image img = Image::filled(st.width, st.height, st.channels);
  const std::size_t n = img.sampleCount();
  if (st.bitDepth == 8) {
    for (std::size_t i = 0; i < n; ++i) img.pixels[i] = st.data[i] / 255.0f;
  } else {
    // PNG stores 16-bit samples big-endian; decode explicitly instead of png_set_swap.
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned v = (unsigned(st.data[2 * i]) << 8) | st.data[2 * i + 1];
      img.pixels[i] = static_cast<float>(v / 65535.0);
    }
  }
  return img;
}

// What exrHeaderCheck reads of an EXR file before OpenEXR sees it.
struct ExrLayout {
  int64_t width = 0, height = 0;  // of the data window
  int64_t fileSize = 0;
  bool tiled = false;
  unsigned compression = 0;
  int64_t tableStart = 0;  // first byte after the header
};

// Walks an EXR file's (single-part, scan-line or tiled) header without OpenEXR, whose
// InputFile allocates what an attribute's size field claims (a 935-byte file claiming a
// 1.8 GB string took 2 GB and 10 s) and tables sized by the data window as soon as it opens
// the file. Every attribute must fit in the file.
Result<ExrLayout> exrHeaderCheck(const std::string& path) {
  ExrLayout info;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return makeError(ErrorCode::FileNotFound, "cannot open '" + path + "'");
  const std::streamoff fileSize = in.tellg();
  info.fileSize = int64_t(fileSize);
  in.seekg(0);
  // A header of a lookup texture is a few hundred bytes; 16 MiB bounds the read.
  std::string head(size_t(std::min<std::streamoff>(fileSize, std::streamoff(16) << 20)), '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  auto bad = [&](const std::string& why) { return makeError(ErrorCode::ParseError, "EXR '" + path + "': " + why); };
  if (head.size() < 8 || head.compare(0, 4, "\x76\x2f\x31\x01") != 0) return bad("not an OpenEXR file (bad magic number)");
  uint32_t version;
  std::memcpy(&version, head.data() + 4, 4);
  if (version & 0x1800u) return bad("multi-part and deep files are not supported");
  size_t p = 8;
  bool haveWindow = false;
  unsigned compression = 0;
  for (int attrs = 0;; ++attrs) {
    if (p >= head.size()) return bad("the header does not end within the file");
    if (head[p] == '\0') break;  // end of the header
    if (attrs >= 4096) return bad("more than 4096 header attributes");
    const size_t nameEnd = head.find('\0', p);
    if (nameEnd == std::string::npos || nameEnd - p > 255) return bad("an attribute name is not terminated");
    const size_t typeEnd = head.find('\0', nameEnd + 1);
    if (typeEnd == std::string::npos || typeEnd - nameEnd > 256 || head.size() - typeEnd - 1 < 4)
      return bad("an attribute type is not terminated");
    int32_t size;
    std::memcpy(&size, head.data() + typeEnd + 1, 4);
    const size_t value = typeEnd + 5;
    const std::string name = head.substr(p, nameEnd - p);
    if (size < 0 || size_t(size) > head.size() - value)
      return bad("attribute '" + name + "' claims " + std::to_string(size) + " bytes, beyond the file's " +
                 std::to_string(fileSize));
    if (name == "dataWindow" && size == 16) {
      int32_t b[4];
      std::memcpy(b, head.data() + value, 16);
      info.width = int64_t(b[2]) - b[0] + 1;
      info.height = int64_t(b[3]) - b[1] + 1;
      haveWindow = true;
    }
    if (name == "compression" && size == 1) compression = static_cast<unsigned char>(head[value]);
    p = value + size_t(size);
  }
  if (!haveWindow) return bad("the header has no dataWindow");
  info.tiled = (version & 0x200u) != 0;
  info.compression = compression;
  info.tableStart = int64_t(p) + 1;
  return info;
}

// Scan-line file: the chunk offset table follows the header, one uint64 per chunk of
// linesPerChunk lines, and every chunk (int32 y, int32 size, data) must lie in the file.
// OpenEXR allocates a chunk's claimed size before reading it: a 400-byte file claiming a
// 1.8 GB chunk took hundreds of MB and a second (fuzzing). Tiled files: OpenEXR's own checks.
Result<void> exrChunkCheck(const std::string& path, const ExrLayout& info) {
  const int64_t h = info.height, fileSize = info.fileSize;
  if (info.tiled || h <= 0) return {};
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::FileNotFound, "cannot open '" + path + "'");
  auto bad = [&](const std::string& why) { return makeError(ErrorCode::ParseError, "EXR '" + path + "': " + why); };
  static constexpr int kLinesPerChunk[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
  const unsigned compression = info.compression;
  if (compression >= std::size(kLinesPerChunk)) return bad("unknown compression " + std::to_string(compression));
  const int64_t chunks = (h + kLinesPerChunk[compression] - 1) / kLinesPerChunk[compression];
  const int64_t tableStart = info.tableStart;
  if (chunks > (int64_t(1) << 22) || tableStart + chunks * 8 > int64_t(fileSize))
    return bad("the chunk offset table (" + std::to_string(chunks) + " chunks) does not fit in the file");
  std::vector<uint64_t> offsets(static_cast<size_t>(chunks));
  in.seekg(tableStart);
  in.read(reinterpret_cast<char*>(offsets.data()), std::streamsize(chunks * 8));
  if (!in) return bad("the chunk offset table cannot be read");
  const uint64_t end = uint64_t(fileSize), dataStart = uint64_t(tableStart + chunks * 8);
  for (int64_t c = 0; c < chunks; ++c) {
    const uint64_t at = offsets[size_t(c)];
    int32_t chunkHead[2] = {0, 0};
    if (at < dataStart || at > end - 8) return bad("chunk " + std::to_string(c) + " lies outside the file (incomplete file?)");
    in.seekg(std::streamoff(at));
    in.read(reinterpret_cast<char*>(chunkHead), 8);
    if (!in || chunkHead[1] < 0 || uint64_t(chunkHead[1]) > end - at - 8)
      return bad("chunk " + std::to_string(c) + " claims " + std::to_string(chunkHead[1]) + " bytes, beyond the file's " +
                 std::to_string(fileSize));
  }
  return {};
}

Result<Image> loadExr(const std::string& path, const ImageLimits& limits) {
  {
    auto layout = exrHeaderCheck(path);
    if (!layout) return layout.error();
    const int64_t hw = layout->width, hh = layout->height, fileSize = layout->fileSize;
    if (hw <= 0 || hh <= 0) return makeError(ErrorCode::ParseError, "EXR '" + path + "' has an empty data window");
    if (limits.maxSide && (hw > int64_t(limits.maxSide) || hh > int64_t(limits.maxSide)))
      return tooLargeError("EXR", path, uint64_t(hw), uint64_t(hh), limits);
    // A compressed file can hold far more pixels than bytes, but not without bound for a
    // texture: zlib's deflate tops out near 1032:1, and a lookup texture is never a constant
    // image. A few hundred bytes claiming 4096² pixels made OpenEXR allocate 800 MB (fuzzing,
    // docs/RELIABILITY.md): for a texture (limits.maxSide set), at least 2 bytes per pixel (one
    // half channel) must fit in 1024 × the file's size, or in 4 MiB. (PIZ's run codes can beat
    // 1024:1 on a constant frame, so other images are not bounded this way.)
    const uint64_t minBytes = uint64_t(hw) * uint64_t(hh) * 2;
    const uint64_t allowed = std::max<uint64_t>(uint64_t(4) << 20, uint64_t(fileSize) * 1024);
    if (limits.maxSide && minBytes > allowed)
      return makeError(ErrorCode::ParseError, "EXR '" + path + "': the data window (" + std::to_string(hw) + "x" +
                                                  std::to_string(hh) + ") holds more pixels than a " +
                                                  std::to_string(fileSize) + "-byte file can encode");
    if (auto r = exrChunkCheck(path, *layout); !r) return r.error();
    if (uint64_t(hw) * uint64_t(hh) > kMaxSamples)
      return makeError(ErrorCode::OutOfMemory, "EXR '" + path + "' is larger than 2^28 samples");
  }
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const long w = long(dw.max.x) - dw.min.x + 1;
    const long h = long(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0) return makeError(ErrorCode::ParseError, "EXR '" + path + "' has an empty data window");
    if (limits.maxSide && (w > long(limits.maxSide) || h > long(limits.maxSide)))
      return tooLargeError("EXR", path, uint64_t(w), uint64_t(h), limits);
    const Imf::ChannelList& list = header.channels();
    auto has = [&](const char* name) { return list.findChannel(name) != nullptr; };
    std::vector<std::string> names;
    if (has("G") || has("B")) names = {"R", "G", "B"};
    else if (has("R")) names = {"R"};
    else if (has("Y")) names = {"Y"};
    else
      return makeError(ErrorCode::ParseError,
                       "EXR '" + path + "' has none of the channels R, G, B, Y (channel count/names unsupported)");
    if (has("A")) names.push_back("A");
    const uint32_t c = static_cast<uint32_t>(names.size());
    if (static_cast<std::size_t>(w) * h * c > kMaxSamples)
      return makeError(ErrorCode::OutOfMemory, "EXR '" + path + "' is larger than 2^28 samples");
    Image img = Image::filled(uint32_t(w), uint32_t(h), c);
    Imf::FrameBuffer fb;
    const std::size_t xs = sizeof(float) * c, ys = xs * std::size_t(w);
    // Base pointer shifted so that data-window pixel (min.x, min.y) lands on pixels[0]; the
    // arithmetic is done on integers because the intermediate pointer is outside the array.
    const intptr_t base = reinterpret_cast<intptr_t>(img.pixels.data()) -
                          intptr_t(dw.min.x) * intptr_t(xs) - intptr_t(dw.min.y) * intptr_t(ys);
    for (uint32_t k = 0; k < c; ++k) {
      // Missing members of R, G, B are filled with 0 by OpenEXR (fillValue).
      fb.insert(names[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(base + intptr_t(k * sizeof(float))), xs, ys,
                                     1, 1, 0.0));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return img;
  } catch (const std::exception& e) {
    return makeError(ErrorCode::ParseError, "EXR '" + path + "' cannot be read: " + e.what());
  }
}

uint16_t quantize(float v, double maxCode) {
  const double c = std::clamp(static_cast<double>(std::isnan(v) ? 0.0f : v), 0.0, 1.0);
  return static_cast<uint16_t>(std::lround(c * maxCode));
}

// quantize(srgbEncode(v), 255) without a pow per sample (it was most of a 1080p PNG's time):
// both steps are monotone in v, so the code is a step function of v whose 255 steps are found
// once, by bisection over the ordered bit patterns of the floats in (0, 1) with the exact
// function itself; the result is the same code for every float. The code of v is the number
// of steps ≤ v: counted from the count at the start of v's bucket of 2^16 float bit patterns
// (a 16 K-entry table), which holds at most a step or two, instead of a binary search.
struct SrgbSteps {
  std::array<float, 255> steps{};      // steps[c − 1]: the smallest float whose code is >= c
  std::vector<uint8_t> bucketBase;     // steps ≤ the first float of bucket bits >> 16
};

const SrgbSteps& srgbSteps() {
  static const SrgbSteps table = [] {
    SrgbSteps t;
    auto code = [](float x) { return quantize(srgbEncode(x), 255.0); };
    for (int c = 1; c <= 255; ++c) {
      uint32_t lo = 0, hi = 0x3f800000u;  // bit patterns of 0 and 1; code(1) = 255 >= c
      while (lo + 1 < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        float x;
        std::memcpy(&x, &mid, 4);
        if (code(x) >= c) hi = mid;
        else lo = mid;
      }
      std::memcpy(&t.steps[size_t(c - 1)], &hi, 4);
    }
    t.bucketBase.resize((0x3f800000u >> 16) + 1);
    for (uint32_t b = 0; b < t.bucketBase.size(); ++b) {
      float first;
      const uint32_t bits = b << 16;
      std::memcpy(&first, &bits, 4);
      t.bucketBase[b] = uint8_t(std::upper_bound(t.steps.begin(), t.steps.end(), first) - t.steps.begin());
    }
    return t;
  }();
  return table;
}

png_byte srgbCode8(const SrgbSteps& t, float v) {
  if (!(v > 0.0f)) return 0;  // 0, negative or NaN
  if (v >= 1.0f) return 255;
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  unsigned c = t.bucketBase[bits >> 16];
  while (c < 255 && t.steps[c] <= v) ++c;
  return png_byte(c);
}

// PNG colour type of an image of 1–4 channels (both writers).
constexpr uint8_t kPngColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                      PNG_COLOR_TYPE_RGB_ALPHA};

bool writePngCore(PngState& st, const Image& img, int bitDepth, int zlibLevel) {
  if (setjmp(png_jmpbuf(st.png))) return false;
  if (zlibLevel >= 0) png_set_compression_level(st.png, zlibLevel);
  // libpng's adaptive choice tries all five filters on every row; at the fast levels the Sub
  // filter alone is most of the gain at a fraction of the time.
  if (zlibLevel >= 0 && zlibLevel <= 3) png_set_filter(st.png, 0, PNG_FILTER_SUB);
  png_init_io(st.png, st.file);
  png_set_IHDR(st.png, st.info, img.width, img.height, bitDepth, kPngColorTypes[img.channels - 1], PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(st.png, st.info);
  png_write_image(st.png, st.rows.data());
  png_write_end(st.png, nullptr);
  return true;
}

// Level 1: the file is written here (signature, IHDR, IDAT chunks, IEND, as libpng writes it
// with no optional chunk) from rows under PNG's Sub filter, deflated by RunDeflater with the row
// above as its far distance: on ar-dump's pictures about a third of zlib level 1's time, and the
// files no larger (docs/PERFORMANCE.md). The other levels go through libpng.
bool writePngChunk(int fd, const char* type, const uint8_t* data, size_t n) {
  uint8_t head[8] = {uint8_t(n >> 24), uint8_t(n >> 16), uint8_t(n >> 8), uint8_t(n)};
  std::memcpy(head + 4, type, 4);
  uint32_t crc = libdeflate_crc32(0, head + 4, 4);
  if (n) crc = libdeflate_crc32(crc, data, n);
  const uint8_t tail[4] = {uint8_t(crc >> 24), uint8_t(crc >> 16), uint8_t(crc >> 8), uint8_t(crc)};
  return writeAllBytes(fd, head, 8) && (n == 0 || writeAllBytes(fd, data, n)) && writeAllBytes(fd, tail, 4);
}

// Frees `rows` once filtered, so that the peak is two copies of the picture (filtered, deflated).
Result<void> writePngLevel1(int fd, const std::string& path, std::vector<png_byte>& rows, const Image& img,
                            int bitDepth, size_t rowBytes) {
  const size_t bpp = size_t(img.channels) * size_t(bitDepth / 8), stride = rowBytes + 1;
  std::vector<uint8_t> filtered(stride * img.height);
  for (size_t y = 0; y < img.height; ++y) {
    const uint8_t* r = rows.data() + y * rowBytes;
    uint8_t* o = filtered.data() + y * stride;
    o[0] = 1;  // Sub: each byte minus the byte one pixel to its left
    std::memcpy(o + 1, r, std::min(bpp, rowBytes));
    for (size_t i = bpp; i < rowBytes; ++i) o[1 + i] = uint8_t(r[i] - r[i - bpp]);
  }
  std::vector<png_byte>().swap(rows);
  // Room for the stored form (under 6 bytes per piece of 65535, and a piece more per block of 4),
  // which RunDeflater falls back to.
  std::vector<uint8_t> z(filtered.size() + 8 * (filtered.size() / 65535 + 2) + 64);
  detail::RunDeflater deflater;
  z.resize(deflater.zlibCompress(filtered.data(), filtered.size(), z.data(), z.size(), stride));
  if (z.empty()) return makeError(ErrorCode::Internal, "writing PNG '" + path + "': the deflate stream did not fit");
  std::vector<uint8_t>().swap(filtered);
  static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const uint8_t ihdr[13] = {uint8_t(img.width >> 24), uint8_t(img.width >> 16), uint8_t(img.width >> 8), uint8_t(img.width),
                            uint8_t(img.height >> 24), uint8_t(img.height >> 16), uint8_t(img.height >> 8), uint8_t(img.height),
                            uint8_t(bitDepth), kPngColorTypes[img.channels - 1], 0, 0, 0};
  bool ok = writeAllBytes(fd, kSignature, sizeof kSignature) && writePngChunk(fd, "IHDR", ihdr, sizeof ihdr);
  constexpr size_t kIdat = size_t{1} << 20;  // bytes per IDAT chunk
  for (size_t at = 0; ok && at < z.size(); at += kIdat) ok = writePngChunk(fd, "IDAT", z.data() + at, std::min(kIdat, z.size() - at));
  ok = ok && writePngChunk(fd, "IEND", nullptr, 0);
  if (!ok) return makeError(ErrorCode::IoError, "writing PNG '" + path + "' failed: " + std::strerror(errno));
  return {};
}

Result<void> writePng(const std::string& path, const Image& img, bool encode, int bitDepth, int zlibLevel) {
  if (zlibLevel < -1 || zlibLevel > 9) return makeError(ErrorCode::InvalidArgument, "PNG zlib level must be -1..9");
  if (!img.valid() || img.channels > 4)
    return makeError(ErrorCode::InvalidArgument, "cannot write '" + path + "': image must be non-empty with 1-4 channels");
  if (img.width > 0x7fffffffu || img.height > 0x7fffffffu)
    return makeError(ErrorCode::InvalidArgument, "cannot write '" + path + "': image too large for PNG");

  // Prepare the encoded rows before libpng runs, so the setjmp section only writes.
  PngState st;
  const uint32_t colorChannels = (img.channels == 2 || img.channels == 4) ? img.channels - 1 : img.channels;
  const std::size_t bytesPerSample = bitDepth == 16 ? 2 : 1;
  const std::size_t rowBytes = std::size_t(img.width) * img.channels * bytesPerSample;
  const double maxCode = bitDepth == 16 ? 65535.0 : 255.0;
  st.data.resize(rowBytes * img.height);
  const bool fast8 = encode && bitDepth == 8;
  const SrgbSteps* steps = fast8 ? &srgbSteps() : nullptr;
  const std::size_t pixels = std::size_t(img.width) * img.height;
  for (std::size_t p = 0, i = 0; p < pixels; ++p)
    for (uint32_t c = 0; c < img.channels; ++c, ++i) {
      float v = img.pixels[i];
      const bool colour = c < colorChannels;
      if (fast8 && colour) {
        st.data[i] = srgbCode8(*steps, v);
        continue;
      }
      if (encode && colour) v = srgbEncode(v);
      const uint16_t q = quantize(v, maxCode);
      if (bitDepth == 16) {
        st.data[2 * i] = png_byte(q >> 8);
        st.data[2 * i + 1] = png_byte(q & 0xff);
      } else {
        st.data[i] = png_byte(q);
      }
    }
  st.rows.resize(img.height);
  for (uint32_t y = 0; y < img.height; ++y) st.rows[y] = st.data.data() + y * rowBytes;

  auto temp = createTempSibling(path);
  if (!temp) return temp.error();
  TempFile tf = *temp;
  if (zlibLevel == 1) {
    Result<void> r;
    try {
      r = writePngLevel1(tf.fd, path, st.data, img, bitDepth, rowBytes);
    } catch (const std::bad_alloc&) {
      r = makeError(ErrorCode::OutOfMemory, "writing PNG '" + path + "': out of memory");
    }
    const int closed = ::close(tf.fd), closeErrno = errno;
    tf.fd = -1;
    if (r && closed != 0) r = makeError(ErrorCode::IoError, "writing PNG '" + path + "' failed: " + std::strerror(closeErrno));
    if (!r) {
      discardTempFile(tf);
      return r.error();
    }
    return commitTempFile(tf, path);
  }
  st.file = ::fdopen(tf.fd, "wb");
  if (!st.file) {
    discardTempFile(tf);
    return makeError(ErrorCode::IoError, "cannot open a stream on '" + tf.path + "'");
  }
  tf.fd = -1; // owned by the FILE now
  st.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &st, pngError, pngWarning);
  if (st.png) st.info = png_create_info_struct(st.png);
  bool ok = st.png && st.info && writePngCore(st, img, bitDepth, zlibLevel);
  if (st.png) png_destroy_write_struct(&st.png, st.info ? &st.info : nullptr);
  ok = (std::fflush(st.file) == 0) && ok;
  ok = (std::fclose(st.file) == 0) && ok;
  if (!ok) {
    discardTempFile(tf);
    return makeError(ErrorCode::IoError,
                     "writing PNG '" + path + "' failed" + (st.message.empty() ? std::string() : ": " + st.message));
  }
  return commitTempFile(tf, path);
}

} // namespace

float srgbEncode(float linear) {
  const double x = std::clamp(static_cast<double>(linear), 0.0, 1.0);
  if (!(x == x)) return 0.0f;
  return static_cast<float>(x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
}

float srgbDecode(float encoded) {
  const double x = std::clamp(static_cast<double>(encoded), 0.0, 1.0);
  if (!(x == x)) return 0.0f;
  return static_cast<float>(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

Result<Image> loadImage(const std::string& path) { return loadImage(path, ImageLimits{}); }

Result<Image> loadImage(const std::string& path, const ImageLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return makeError(ErrorCode::FileNotFound, "image file '" + path + "' does not exist");
  if (std::filesystem::is_directory(path, ec))
    return makeError(ErrorCode::FileNotFound, "'" + path + "' is a directory, not an image file");
  std::array<unsigned char, 8> sig{};
  std::size_t got = 0;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(ErrorCode::FileNotFound, "cannot open image file '" + path + "'");
    in.read(reinterpret_cast<char*>(sig.data()), sig.size());
    got = static_cast<std::size_t>(in.gcount());
  }
  if (got == 0) return makeError(ErrorCode::ParseError, "image file '" + path + "' is empty");
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static constexpr unsigned char kExr[4] = {0x76, 0x2f, 0x31, 0x01};
  if (got == 8 && std::memcmp(sig.data(), kPng, 8) == 0) return loadPng(path, limits);
  if (got >= 4 && std::memcmp(sig.data(), kExr, 4) == 0) return loadExr(path, limits);
  return makeError(ErrorCode::ParseError, "'" + path + "' is neither a PNG nor an OpenEXR image (or is truncated)");
}

Result<void> writePng16(const std::string& path, const Image& image, bool encode, int zlibLevel) {
  return writePng(path, image, encode, 16, zlibLevel);
}

Result<void> writePng8(const std::string& path, const Image& image, bool encode, int zlibLevel) {
  return writePng(path, image, encode, 8, zlibLevel);
}

} // namespace ar
