// Image I/O: PNG decoding of every colour type against files written by libpng directly,
// the 8/16-bit writers, the multi-channel EXR frame writer/reader, error reporting and the
// atomic-write guarantee.

#include <gtest/gtest.h>

#include <algorithm>

#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "engine/image/exr_writer.hpp"
#include "engine/image/exr_zip_chunk.hpp"
#include "engine/image/image_io.hpp"
#include "tests/support/random_gbuffer.hpp"

namespace fs = std::filesystem;
using namespace ar;

namespace {

// A fresh folder per test, removed afterwards.
class ImageIo : public ::testing::Test {
protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("ar_image_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Files in the folder (to catch leftover temporaries).
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

// Writes a PNG with plain libpng calls, independent of the code under test. `samples` are
// code values (0..2^depth−1), interleaved; for palette images they are palette indices.
void writeRawPng(const std::string& path, int w, int h, int colorType, int depth, const std::vector<unsigned>& samples,
                 const std::vector<png_color>& palette = {}) {
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    FAIL() << "libpng failed writing the test file";
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, depth, colorType, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (!palette.empty()) png_set_PLTE(png, info, palette.data(), int(palette.size()));
  png_write_info(png, info);
  const int channels = samples.size() / (w * h);
  std::vector<png_byte> row(w * channels * 2);
  for (int y = 0; y < h; ++y) {
    for (int i = 0; i < w * channels; ++i) {
      const unsigned v = samples[y * w * channels + i];
      if (depth == 16) {
        row[2 * i] = png_byte(v >> 8);
        row[2 * i + 1] = png_byte(v & 0xff);
      } else {
        row[i] = png_byte(v);
      }
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

// Every sample of a PNG as stored (big-endian for 16 bits), read with plain libpng; empty when
// libpng refuses the file.
std::vector<unsigned> storedSamples(const std::string& path, uint32_t& w, uint32_t& h, int& colorType, int& depth) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return {};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  // Touched after setjmp, so reached through a pointer (a local's value is unspecified after
  // the longjmp of a libpng error).
  struct Buffers {
    std::vector<unsigned> out;
    std::vector<png_byte> row;
  };
  const auto buffers = std::make_unique<Buffers>();
  std::vector<unsigned>& out = buffers->out;
  std::vector<png_byte>& row = buffers->row;
  if (!setjmp(png_jmpbuf(png))) {
    png_init_io(png, f);
    png_read_info(png, info);
    w = png_get_image_width(png, info);
    h = png_get_image_height(png, info);
    colorType = png_get_color_type(png, info);
    depth = png_get_bit_depth(png, info);
    row.resize(png_get_rowbytes(png, info));
    for (uint32_t y = 0; y < h; ++y) {
      png_read_row(png, row.data(), nullptr);
      if (depth == 16)
        for (size_t i = 0; i + 1 < row.size(); i += 2) out.push_back(unsigned(row[i]) << 8 | row[i + 1]);
      else
        out.insert(out.end(), row.begin(), row.end());
    }
    png_read_end(png, nullptr);
  } else {
    out.clear();
  }
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return std::move(out);
}

// Bit depth of a PNG as stored, read with plain libpng (−1 when it cannot be read).
int storedBitDepth(const std::string& path) {
  uint32_t w = 0, h = 0;
  int colorType = -1, depth = -1;
  storedSamples(path, w, h, colorType, depth);
  return depth;
}

std::vector<unsigned> randomCodes(std::size_t n, unsigned maxCode, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<unsigned> dist(0, maxCode);
  std::vector<unsigned> v(n);
  for (auto& x : v) x = dist(rng);
  v[0] = 0; // make sure both ends of the range are exercised
  v[n - 1] = maxCode;
  return v;
}

Image randomImage(uint32_t w, uint32_t h, uint32_t c, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(0.0f, 1.0f);
  Image img = Image::filled(w, h, c);
  for (auto& v : img.pixels) v = dist(rng);
  return img;
}

struct PngCase {
  int colorType;
  int depth;
  uint32_t channels;
};

} // namespace

TEST_F(ImageIo, LoadsEveryPngColorTypeAndDepthAsStoredValues) {
  const PngCase cases[] = {{PNG_COLOR_TYPE_GRAY, 8, 1},       {PNG_COLOR_TYPE_GRAY, 16, 1},
                           {PNG_COLOR_TYPE_GRAY_ALPHA, 8, 2}, {PNG_COLOR_TYPE_GRAY_ALPHA, 16, 2},
                           {PNG_COLOR_TYPE_RGB, 8, 3},        {PNG_COLOR_TYPE_RGB, 16, 3},
                           {PNG_COLOR_TYPE_RGB_ALPHA, 8, 4},  {PNG_COLOR_TYPE_RGB_ALPHA, 16, 4}};
  const int w = 7, h = 5; // odd sizes catch row-stride mistakes
  for (const auto& pc : cases) {
    SCOPED_TRACE("color type " + std::to_string(pc.colorType) + ", depth " + std::to_string(pc.depth));
    const unsigned maxCode = (1u << pc.depth) - 1;
    const auto codes = randomCodes(std::size_t(w) * h * pc.channels, maxCode, 17 + pc.colorType * 3 + pc.depth);
    const std::string p = path("in.png");
    writeRawPng(p, w, h, pc.colorType, pc.depth, codes);
    auto img = loadImage(p);
    ASSERT_TRUE(img) << img.error().describe();
    ASSERT_EQ(img->width, uint32_t(w));
    ASSERT_EQ(img->height, uint32_t(h));
    ASSERT_EQ(img->channels, pc.channels);
    // code/maxCode computed in float by the loader: exact up to float rounding (≤ 1 ulp of 1).
    for (std::size_t i = 0; i < codes.size(); ++i)
      ASSERT_NEAR(img->pixels[i], double(codes[i]) / maxCode, 1e-7) << "sample " << i;
  }
}

TEST_F(ImageIo, ExpandsPalettePngToRgb) {
  const std::vector<png_color> palette = {{0, 0, 0}, {255, 0, 0}, {10, 200, 30}, {255, 255, 255}};
  const std::vector<unsigned> indices = {0, 1, 2, 3, 3, 2};
  writeRawPng(path("pal.png"), 3, 2, PNG_COLOR_TYPE_PALETTE, 8, indices, palette);
  auto img = loadImage(path("pal.png"));
  ASSERT_TRUE(img) << img.error().describe();
  ASSERT_EQ(img->channels, 3u);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const png_color c = palette[indices[i]];
    EXPECT_NEAR(img->pixels[3 * i + 0], c.red / 255.0, 1e-7);
    EXPECT_NEAR(img->pixels[3 * i + 1], c.green / 255.0, 1e-7);
    EXPECT_NEAR(img->pixels[3 * i + 2], c.blue / 255.0, 1e-7);
  }
}

TEST_F(ImageIo, Png16RoundTripWithinHalfCode) {
  for (uint32_t c = 1; c <= 4; ++c) {
    const Image img = randomImage(9, 4, c, 100 + c);
    ASSERT_TRUE(writePng16(path("o.png"), img, false));
    EXPECT_EQ(storedBitDepth(path("o.png")), 16);
    auto back = loadImage(path("o.png"));
    ASSERT_TRUE(back) << back.error().describe();
    ASSERT_EQ(back->channels, c);
    // Round-to-nearest quantization: at most half a code step, plus float rounding.
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
      ASSERT_NEAR(back->pixels[i], img.pixels[i], 0.5 / 65535 + 1e-7) << "channels " << c << " sample " << i;
  }
}

TEST_F(ImageIo, Png8RoundTripWithinHalfCode) {
  for (uint32_t c = 1; c <= 4; ++c) {
    const Image img = randomImage(6, 3, c, 200 + c);
    ASSERT_TRUE(writePng8(path("o8.png"), img, false));
    EXPECT_EQ(storedBitDepth(path("o8.png")), 8);
    auto back = loadImage(path("o8.png"));
    ASSERT_TRUE(back) << back.error().describe();
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
      ASSERT_NEAR(back->pixels[i], img.pixels[i], 0.5 / 255 + 1e-7);
  }
}

// Level 1 is the module's own PNG writer (Sub filter, RunDeflater): for every colour type and
// both depths it must store the samples libpng's writer stores at level 6, as read back by plain
// libpng (which checks every chunk's CRC and the zlib stream), for odd shapes, a flat picture and
// noise whose stream spans several IDAT chunks of 1 MiB.
TEST_F(ImageIo, PngLevel1StoresWhatLibpngStores) {
  struct Case {
    uint32_t w, h, channels;
    bool flat;
  };
  for (const Case c : {Case{7, 5, 1, false}, Case{9, 4, 2, false}, Case{1, 1, 3, false}, Case{13, 6, 4, false},
                       Case{300, 200, 3, true}, Case{700, 500, 4, false}})
    for (int depth : {8, 16}) {
      SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + "x" + std::to_string(c.channels) + ", depth " +
                   std::to_string(depth));
      Image img = randomImage(c.w, c.h, c.channels, 7 * c.w + c.channels);
      if (c.flat)
        for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = (i / (3 * 40)) % 2 ? 0.25f : 0.75f;
      const auto write = depth == 8 ? writePng8 : writePng16;
      ASSERT_TRUE(write(path("l1.png"), img, true, 1));
      ASSERT_TRUE(write(path("l6.png"), img, true, 6));
      uint32_t w1 = 0, h1 = 0, w6 = 0, h6 = 0;
      int t1 = -1, d1 = -1, t6 = -2, d6 = -2;
      const std::vector<unsigned> s1 = storedSamples(path("l1.png"), w1, h1, t1, d1);
      const std::vector<unsigned> s6 = storedSamples(path("l6.png"), w6, h6, t6, d6);
      ASSERT_FALSE(s6.empty());
      EXPECT_EQ(w1, w6);
      EXPECT_EQ(h1, h6);
      EXPECT_EQ(t1, t6);
      EXPECT_EQ(d1, d6);
      EXPECT_TRUE(s1 == s6) << "the level-1 file stores other samples (or libpng refused it)";
      if (c.w == 700 && depth == 16) {
        EXPECT_GT(fs::file_size(path("l1.png")), size_t{2} << 20) << "spans IDAT chunks";
      }
      if (c.flat) {  // runs of zeros after the Sub filter: under a twentieth of the samples' bytes
        EXPECT_LT(fs::file_size(path("l1.png")), size_t(c.w) * c.h * c.channels * size_t(depth / 8) / 20);
      }
    }
  EXPECT_EQ(listing(), (std::vector<std::string>{"l1.png", "l6.png"}));
}

// The 8-bit sRGB path looks the code up in a step table instead of a pow per sample; it must
// give, for every float, the code of the formula: quantize(srgbEncode(v)) rounded to nearest.
// Checked on random values, on the floats next to every step (where a table can be off by
// one) and on out-of-range and NaN samples.
TEST_F(ImageIo, Png8SrgbCodesEqualTheFormulaForEveryFloat) {
  std::vector<float> values = {0.0f, -0.0f, -1.0f, 1.0f, 2.0f, 1e-30f, std::nanf(""), INFINITY, -INFINITY, 0.0031308f};
  std::mt19937 rng(test::freshSeed());
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 20000; ++i) values.push_back(u(rng));
  auto formula = [](float v) {
    const double e = srgbEncode(v);
    return int(std::lround(std::clamp(std::isnan(e) ? 0.0 : e, 0.0, 1.0) * 255.0));
  };
  // Every step of the formula: the floats on both sides of each code change, found by bisection.
  for (int c = 1; c <= 255; ++c) {
    float lo = 0.0f, hi = 1.0f;
    for (int k = 0; k < 64; ++k) {
      const float mid = lo + (hi - lo) / 2;
      if (mid == lo || mid == hi) break;
      (formula(mid) >= c ? hi : lo) = mid;
    }
    for (float v : {lo, hi, std::nextafter(lo, 0.0f), std::nextafter(hi, 1.0f)}) values.push_back(v);
  }
  Image img = Image::filled(uint32_t(values.size()), 1, 3);
  for (size_t i = 0; i < values.size(); ++i)
    for (int c = 0; c < 3; ++c) img.pixels[i * 3 + size_t(c)] = values[i];
  ASSERT_TRUE(writePng8(path("codes.png"), img, true));
  auto back = loadImage(path("codes.png"));
  ASSERT_TRUE(back) << back.error().describe();
  for (size_t i = 0; i < values.size(); ++i)
    ASSERT_EQ(int(std::lround(back->pixels[i * 3] * 255.0f)), formula(values[i])) << "value " << values[i] << " (#" << i << ")";
}

TEST_F(ImageIo, SrgbEncodingFollowsIec61966AndSparesAlpha) {
  // Reference points of the standard's piecewise curve, and its continuity at the knee.
  EXPECT_FLOAT_EQ(srgbEncode(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(srgbEncode(1.0f), 1.0f);
  EXPECT_NEAR(srgbEncode(0.5f), 1.055 * std::pow(0.5, 1 / 2.4) - 0.055, 1e-6);
  EXPECT_NEAR(srgbEncode(0.001f), 0.01292, 1e-6);
  EXPECT_NEAR(srgbEncode(0.0031308f), 0.04045, 1e-4); // both branches meet here
  for (float x = 0.0f; x <= 1.0f; x += 0.01f) EXPECT_NEAR(srgbDecode(srgbEncode(x)), x, 1e-5);

  Image img = Image::filled(1, 1, 4);
  img.pixels = {0.25f, 0.5f, 0.75f, 0.25f};
  ASSERT_TRUE(writePng16(path("s.png"), img, true));
  auto back = loadImage(path("s.png"));
  ASSERT_TRUE(back);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(back->pixels[c], srgbEncode(img.pixels[c]), 0.5 / 65535 + 1e-7);
  EXPECT_NEAR(back->pixels[3], 0.25, 0.5 / 65535 + 1e-7) << "alpha must not be encoded";
}

TEST_F(ImageIo, ExrFrameRoundTripKeepsChannelsAndAttributes) {
  ExrFrame f;
  f.width = 5;
  f.height = 3;
  std::mt19937 rng(7);
  std::normal_distribution<float> dist(0.0f, 10.0f);
  for (const char* name : {"N.X", "N.Y", "S.Y", "cel.R", "mask"}) {
    ExrChannel c{name, std::vector<float>(15)};
    for (auto& v : c.data) v = dist(rng);
    f.channels.push_back(c);
  }
  glm::mat4 view(1.0f);
  view[3] = glm::vec4(1.5f, -2.0f, 3.25f, 1.0f);
  view[0][1] = 0.125f;
  f.attributes = {{"ar.sigma", 2.5f},
                  {"ar.scales", 4},
                  {"ar.arm", std::string("convex")},
                  {"ar.light", glm::vec3(-0.4f, 0.6f, 1.0f)},
                  {"ar.view", view}};
  ASSERT_TRUE(writeExrFrame(path("f.exr"), f));
  EXPECT_EQ(listing(), std::vector<std::string>{"f.exr"}) << "a temporary was left behind";
  auto back = readExrFrame(path("f.exr"));
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_EQ(back->width, 5u);
  EXPECT_EQ(back->height, 3u);
  ASSERT_EQ(back->channels.size(), f.channels.size());
  for (const auto& c : f.channels) {
    const ExrChannel* b = back->channel(c.name);
    ASSERT_NE(b, nullptr) << c.name;
    EXPECT_EQ(b->data, c.data) << "float32 + ZIP is lossless: channel " << c.name;
  }
  auto attr = [&](const char* n) -> const ExrAttributeValue& {
    const ExrAttribute* a = back->attribute(n);
    EXPECT_NE(a, nullptr) << n;
    static const ExrAttributeValue kNone = 0;
    return a ? a->value : kNone;
  };
  EXPECT_EQ(std::get<float>(attr("ar.sigma")), 2.5f);
  EXPECT_EQ(std::get<int>(attr("ar.scales")), 4);
  EXPECT_EQ(std::get<std::string>(attr("ar.arm")), "convex");
  EXPECT_EQ(std::get<glm::vec3>(attr("ar.light")), glm::vec3(-0.4f, 0.6f, 1.0f));
  EXPECT_EQ(std::get<glm::mat4>(attr("ar.view")), view);
}

namespace {

std::vector<char> fileBytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// n floats of uniformly random bit patterns (NaNs, infinities and subnormals among them).
std::vector<float> randomBits(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<uint32_t> bits;
  std::vector<float> v(n);
  for (auto& x : v) {
    const uint32_t u = bits(rng);
    std::memcpy(&x, &u, 4);
  }
  return v;
}

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

} // namespace

// ZIP and ZIPS chunks are encoded by the module (level 1: RunDeflater; others: libdeflate)
// inside OpenEXR's container; the file must decode, through OpenEXR's own reader (zlib), to the
// same bits for any writer thread count,
// with channels given out of name order, a height that is no multiple of ZIP's 16 lines, a
// channel name too long for OpenEXR 1.x files, and bit patterns of every kind (NaN, ±inf,
// subnormals, −0) in one channel. The chunks are encoded independently, so the file itself must
// not depend on the thread count.
TEST_F(ImageIo, ExrZipFramesDecodeExactlyForAnyThreadCount) {
  ExrFrame f;
  f.width = 37;
  f.height = 45;
  const size_t n = size_t(f.width) * f.height;
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  ExrChannel smooth{"b.ramp", std::vector<float>(n)}, raw{"A.bits", randomBits(n, 11)},
      zeros{"a.a_channel_name_longer_than_thirty_one_bytes", std::vector<float>(n, 0.0f)},
      noisy{"S.Y", std::vector<float>(n)};
  for (size_t i = 0; i < n; ++i) {
    smooth.data[i] = float(i % f.width) * 0.25f + float(i / f.width);
    noisy.data[i] = noise(rng);
  }
  const uint32_t specials[] = {0x7fc00000u, 0x7f800001u, 0xff800000u, 0x7f800000u, 0x00000001u, 0x80000000u};
  for (size_t k = 0; k < std::size(specials); ++k) std::memcpy(&raw.data[k * 97 % n], &specials[k], 4);
  f.channels = {smooth, raw, zeros, noisy};
  f.attributes = {{"ar.sigma", 2.0f}};
  for (ExrCompression c : {ExrCompression::Zip, ExrCompression::Zips})
  for (int level : {1, 6}) {  // the module's RunDeflater, libdeflate
    f.compression = c;
    f.zipLevel = level;
    std::vector<char> first;
    for (int threads : {0, 1, 2, 3}) {
      setExrWriterThreads(threads);
      const std::string p = path(std::string(exrCompressionName(c)) + std::to_string(level) + "_" + std::to_string(threads) + ".exr");
      auto written = writeExrFrame(p, f);
      ASSERT_TRUE(written) << exrCompressionName(c) << " threads " << threads << ": " << written.error().describe();
      auto back = readExrFrame(p);
      ASSERT_TRUE(back) << back.error().describe();
      EXPECT_EQ(back->compression, c);
      ASSERT_EQ(back->channels.size(), f.channels.size());
      EXPECT_EQ(back->channels[0].name, "A.bits") << "OpenEXR lists channels in byte order";
      for (const auto& ch : f.channels) {
        const ExrChannel* b = back->channel(ch.name);
        ASSERT_NE(b, nullptr) << ch.name;
        EXPECT_TRUE(sameBits(b->data, ch.data)) << exrCompressionName(c) << " threads " << threads << ": " << ch.name;
      }
      ASSERT_NE(back->attribute("ar.sigma"), nullptr);
      EXPECT_EQ(std::get<float>(back->attribute("ar.sigma")->value), 2.0f);
      EXPECT_EQ(back->attribute("name"), nullptr) << "a single-part file has no part name";
      const std::vector<char> bytes = fileBytes(p);
      if (first.empty()) first = bytes;
      else EXPECT_TRUE(bytes == first) << exrCompressionName(c) << ": the file changed with " << threads << " threads";
    }
  }
  setExrWriterThreads(0);
}

// A chunk in which every channel holds one value is not deflated again when the encoder's last
// such chunk had the same shape and values: its payload is reused. The payload of every chunk
// must still be the one a fresh encoder gives it, whatever came before: a chunk that differs in
// one sample (the last of its last line and channel), in the sign of zero, in a NaN's payload,
// in its line count (a file's last chunk) or its width must be encoded for itself.
TEST(ExrZipChunk, AUniformChunksPayloadIsReusedOnlyForTheSameChunk) {
  using detail::ExrZipChunkEncoder;
  const uint32_t w = 53, h = 16;
  const auto plane = [&](uint32_t bits, uint32_t width) {
    std::vector<float> p(size_t(width) * h);
    for (auto& x : p) std::memcpy(&x, &bits, 4);
    return p;
  };
  const uint32_t one = 0x3f800000u, zero = 0u, minusZero = 0x80000000u, nanA = 0x7fc00000u, nanB = 0x7fc00001u;
  std::vector<float> a = plane(one, w), b = plane(zero, w);
  std::vector<float> bLastDiffers = b;
  bLastDiffers.back() = 1e-30f;
  std::vector<float> bMinus = plane(minusZero, w), nan1 = plane(nanA, w), nan2 = plane(nanB, w);
  std::vector<float> aWide = plane(one, w + 1), bWide = plane(zero, w + 1);
  struct Chunk {
    std::vector<const float*> channels;
    uint32_t width, y1;
  };
  const std::vector<Chunk> sequence = {
      {{a.data(), b.data()}, w, h},          // deflated and kept
      {{a.data(), b.data()}, w, h},          // reused
      {{a.data(), bLastDiffers.data()}, w, h},
      {{a.data(), b.data()}, w, h},
      {{a.data(), bMinus.data()}, w, h},
      {{a.data(), b.data()}, w, h - 8},      // a last chunk of 8 lines
      {{a.data(), b.data()}, w, h},
      {{aWide.data(), bWide.data()}, w + 1, h},
      {{a.data(), nan1.data()}, w, h},
      {{a.data(), nan2.data()}, w, h},
      {{a.data(), b.data(), b.data()}, w, h},
      {{a.data(), b.data()}, w, h},
  };
  auto reusing = ExrZipChunkEncoder::create(1);
  ASSERT_TRUE(reusing) << reusing.error().describe();
  std::vector<uint8_t> got, want;
  for (size_t i = 0; i < sequence.size(); ++i) {
    const Chunk& c = sequence[i];
    auto fresh = ExrZipChunkEncoder::create(1);
    ASSERT_TRUE(fresh);
    const bool wantStream = fresh->encode(c.channels, c.width, 0, c.y1, want);
    const bool gotStream = reusing->encode(c.channels, c.width, 0, c.y1, got);
    EXPECT_EQ(gotStream, wantStream) << "chunk " << i;
    EXPECT_TRUE(got == want) << "chunk " << i << " got another chunk's payload";
  }
}

// A frame with uniform bands (as a frame's background above and below the object) of different
// values decodes to the same bits, for ZIP (16-line chunks) and ZIPS (1 line).
TEST_F(ImageIo, ExrZipFramesWithUniformBandsDecodeExactly) {
  ExrFrame f;
  f.width = 40;
  f.height = 70;
  const size_t n = size_t(f.width) * f.height;
  const uint32_t bands[] = {0u, 0x80000000u, 0x7fc00000u, 0x7fc00001u, 0x3f800000u};
  ExrChannel c{"depth", std::vector<float>(n)}, d{"mask", std::vector<float>(n, 0.0f)};
  for (size_t i = 0; i < n; ++i) {
    const size_t y = i / f.width;
    std::memcpy(&c.data[i], &bands[(y / 13) % std::size(bands)], 4);
  }
  const std::vector<float> noise = randomBits(size_t(f.width) * 5, 5);
  std::copy(noise.begin(), noise.end(), c.data.begin() + 32 * f.width);  // lines 32..36 differ
  f.channels = {c, d};
  for (ExrCompression comp : {ExrCompression::Zip, ExrCompression::Zips}) {
    f.compression = comp;
    const std::string p = path(std::string("bands_") + exrCompressionName(comp) + ".exr");
    ASSERT_TRUE(writeExrFrame(p, f));
    auto back = readExrFrame(p);
    ASSERT_TRUE(back) << back.error().describe();
    for (const auto& ch : f.channels) {
      const ExrChannel* bch = back->channel(ch.name);
      ASSERT_NE(bch, nullptr);
      EXPECT_TRUE(sameBits(bch->data, ch.data)) << exrCompressionName(comp) << ": " << ch.name;
    }
  }
}

// A chunk that deflate cannot shrink is stored unpacked (OpenEXR's readers take a chunk of its
// unpacked size as such): random bits cost their own size and no more, zeros almost nothing.
TEST_F(ImageIo, ExrZipStoresIncompressibleChunksUnpacked) {
  ExrFrame f;
  f.width = 64;
  f.height = 40;
  const size_t n = size_t(f.width) * f.height;
  f.channels = {{"R", randomBits(n, 3)}};
  ASSERT_TRUE(writeExrFrame(path("random.exr"), f));
  const size_t rawBytes = n * sizeof(float);
  const size_t size = fs::file_size(path("random.exr"));
  EXPECT_GE(size, rawBytes);
  EXPECT_LT(size, rawBytes + 1024) << "an incompressible chunk must be stored as it is, not as a larger stream";
  auto back = readExrFrame(path("random.exr"));
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_TRUE(sameBits(back->channels[0].data, f.channels[0].data));

  std::fill(f.channels[0].data.begin(), f.channels[0].data.end(), 0.0f);
  ASSERT_TRUE(writeExrFrame(path("zeros.exr"), f));
  EXPECT_LT(fs::file_size(path("zeros.exr")), rawBytes / 20);
  back = readExrFrame(path("zeros.exr"));
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_TRUE(sameBits(back->channels[0].data, f.channels[0].data));
}

TEST_F(ImageIo, ExrFrameWriterRefusesBadFrames) {
  ExrFrame f;
  f.width = 2;
  f.height = 2;
  EXPECT_EQ(writeExrFrame(path("x.exr"), f).error().code, ErrorCode::InvalidArgument); // no channel
  f.channels = {{"a", std::vector<float>(3)}};
  EXPECT_EQ(writeExrFrame(path("x.exr"), f).error().code, ErrorCode::InvalidArgument); // wrong size
  f.channels = {{"a", std::vector<float>(4)}, {"a", std::vector<float>(4)}};
  EXPECT_EQ(writeExrFrame(path("x.exr"), f).error().code, ErrorCode::InvalidArgument); // duplicate
  f.channels = {{"a", std::vector<float>(4)}};
  f.attributes = {{"compression", 1}};
  EXPECT_EQ(writeExrFrame(path("x.exr"), f).error().code, ErrorCode::InvalidArgument); // reserved
  EXPECT_TRUE(listing().empty());
}

TEST_F(ImageIo, LoadsExrColorAndLuminanceChannels) {
  ExrFrame rgba;
  rgba.width = 3;
  rgba.height = 2;
  for (const char* n : {"R", "G", "B", "A"}) {
    ExrChannel c{n, std::vector<float>(6)};
    for (int i = 0; i < 6; ++i) c.data[i] = float(n[0]) + 0.25f * i; // distinct per channel and pixel
    rgba.channels.push_back(c);
  }
  ASSERT_TRUE(writeExrFrame(path("rgba.exr"), rgba));
  auto img = loadImage(path("rgba.exr"));
  ASSERT_TRUE(img) << img.error().describe();
  ASSERT_EQ(img->channels, 4u);
  for (int i = 0; i < 6; ++i)
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ(img->pixels[4 * i + c], rgba.channel(std::string(1, "RGBA"[c]))->data[i]);

  ExrFrame y;
  y.width = 2;
  y.height = 2;
  y.channels = {{"Y", {0.0f, 0.25f, 0.5f, 2.0f}}};
  ASSERT_TRUE(writeExrFrame(path("y.exr"), y));
  auto gray = loadImage(path("y.exr"));
  ASSERT_TRUE(gray);
  EXPECT_EQ(gray->channels, 1u);
  EXPECT_EQ(gray->pixels, y.channels[0].data);

  ExrFrame none;
  none.width = none.height = 2;
  none.channels = {{"depth", std::vector<float>(4)}};
  ASSERT_TRUE(writeExrFrame(path("none.exr"), none));
  auto bad = loadImage(path("none.exr"));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::ParseError);
  EXPECT_NE(bad.error().message.find("channel"), std::string::npos) << bad.error().message;
}

TEST_F(ImageIo, ReportsMissingTruncatedAndGarbageFiles) {
  auto missing = loadImage(path("nope.png"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::FileNotFound);
  EXPECT_NE(missing.error().message.find("nope.png"), std::string::npos);

  { std::ofstream(path("empty.png")); }
  EXPECT_EQ(loadImage(path("empty.png")).error().code, ErrorCode::ParseError);

  {
    std::ofstream g(path("garbage.png"), std::ios::binary);
    g << "this is not an image at all, just some text";
  }
  EXPECT_EQ(loadImage(path("garbage.png")).error().code, ErrorCode::ParseError);

  // A valid PNG and EXR cut in half.
  ASSERT_TRUE(writePng16(path("full.png"), randomImage(32, 32, 3, 1), false));
  ExrFrame f;
  f.width = f.height = 32;
  f.channels = {{"R", std::vector<float>(1024, 0.5f)}};
  ASSERT_TRUE(writeExrFrame(path("full.exr"), f));
  for (const char* name : {"full.png", "full.exr"}) {
    std::ifstream in(path(name), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string cut = path(std::string("cut_") + name);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    auto r = loadImage(cut);
    ASSERT_FALSE(r) << name;
    EXPECT_EQ(r.error().code, ErrorCode::ParseError) << r.error().describe();
    // Corruption past the signature must also be caught: for PNG inside the CRC-protected
    // chunks (a third into the file), for EXR in the header right after magic and version
    // (OpenEXR does not checksum pixel data, so corrupt ZIP payload may decode silently).
    std::string bad = bytes;
    const bool png = std::string(name) == "full.png";
    const std::size_t from = png ? bytes.size() / 3 : 8;
    for (std::size_t i = from; i < from + 64 && i < bad.size(); ++i) bad[i] = char(~bad[i]);
    const std::string corrupt = path(std::string("bad_") + name);
    std::ofstream(corrupt, std::ios::binary) << bad;
    auto rc = loadImage(corrupt);
    EXPECT_FALSE(rc) << name << " with flipped bytes loaded";
  }
  EXPECT_EQ(readExrFrame(path("nope.exr")).error().code, ErrorCode::FileNotFound);
  EXPECT_EQ(readExrFrame(path("garbage.png")).error().code, ErrorCode::ParseError);
}

TEST_F(ImageIo, WritesAreAtomicAndLeaveNoTemporaries) {
  const Image img = randomImage(4, 4, 1, 3);
  ASSERT_TRUE(writePng16(path("a.png"), img, false));
  ASSERT_TRUE(writePng8(path("b.png"), img, false));
  EXPECT_EQ(listing(), (std::vector<std::string>{"a.png", "b.png"}));

  // Destination folder missing: IoError, nothing created.
  auto r = writePng16(path("missing/c.png"), img, false);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::IoError);
  EXPECT_EQ(listing(), (std::vector<std::string>{"a.png", "b.png"}));

  // The final rename fails (destination is a folder): the temporary must be removed and the
  // folder left as it was.
  fs::create_directory(path("adir"));
  auto r2 = writePng16(path("adir"), img, false);
  ASSERT_FALSE(r2);
  EXPECT_EQ(r2.error().code, ErrorCode::IoError);
  ExrFrame f;
  f.width = f.height = 4;
  f.channels = {{"R", std::vector<float>(16)}};
  EXPECT_FALSE(writeExrFrame(path("adir"), f));
  EXPECT_EQ(listing(), (std::vector<std::string>{"a.png", "adir", "b.png"}));
  EXPECT_TRUE(fs::is_directory(path("adir")));

  // Unwritable folder (only meaningful when not running as root, which ignores permissions).
  if (::geteuid() != 0) {
    fs::create_directory(path("ro"));
    fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec);
    auto r3 = writePng16(path("ro/d.png"), img, false);
    ASSERT_FALSE(r3);
    EXPECT_EQ(r3.error().code, ErrorCode::IoError);
    fs::permissions(path("ro"), fs::perms::owner_all);
    EXPECT_TRUE(fs::is_empty(path("ro")));
  }

  // Overwriting replaces the whole file.
  const Image other = Image::filled(2, 2, 1, 1.0f);
  ASSERT_TRUE(writePng16(path("a.png"), other, false));
  auto back = loadImage(path("a.png"));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->width, 2u);
  EXPECT_EQ(listing(), (std::vector<std::string>{"a.png", "adir", "b.png"}));
}
