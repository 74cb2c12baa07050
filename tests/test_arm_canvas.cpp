// The viewer's CPU ARM canvas (tools/viewer/arm_canvas.hpp): brush footprint and falloff,
// stroke-wise undo/redo, the SPEC section 9 relief lookup against a double reference, and the
// 16-bit PNG save read back by ar::loadArm and by ar-dump.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "engine/image/image_io.hpp"
#include "engine/styles/textures.hpp"
#include "tools/viewer/arm_canvas.hpp"

namespace fs = std::filesystem;
using arview::ArmCanvas;
using arview::Brush;

namespace {

std::string tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("ar-arm-canvas-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

ArmCanvas blank(uint32_t w, uint32_t h, uint32_t c, float fill) {
  auto r = ArmCanvas::blank(w, h, c, fill);
  EXPECT_TRUE(r.ok());
  return std::move(*r);
}

double smoothstepRef(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Distance of texel (i, j)'s centre from a point in texel space.
double texelDistance(uint32_t i, uint32_t j, double cx, double cy) { return std::hypot(i + 0.5 - cx, j + 0.5 - cy); }

// Distance of a point from segment a-b.
double segmentDistance(double px, double py, double ax, double ay, double bx, double by) {
  const double vx = bx - ax, vy = by - ay;
  const double t = std::clamp(((px - ax) * vx + (py - ay) * vy) / (vx * vx + vy * vy), 0.0, 1.0);
  return std::hypot(px - (ax + t * vx), py - (ay + t * vy));
}

} // namespace

TEST(ArmCanvas, StrokeChangesTexelsWithinRadiusOnly) {
  const uint32_t W = 64, H = 48;
  ArmCanvas c = blank(W, H, 2, 0.25f);
  const Brush b{0.75f, 0.1f, 0.5f};  // radius 6.4 texels
  const double r = 0.1 * W, inner = 0.5 * r;
  // A segment from (0.2, 0.3) to (0.8, 0.6).
  const double ax = 0.2 * W, ay = 0.3 * H, bx = 0.8 * W, by = 0.6 * H;
  c.beginStroke();
  c.strokeTo(0.2, 0.3, b);
  c.strokeTo(0.8, 0.6, b);
  c.endStroke();
  size_t changed = 0, full = 0;
  for (uint32_t j = 0; j < H; ++j)
    for (uint32_t i = 0; i < W; ++i) {
      const double d = segmentDistance(i + 0.5, j + 0.5, ax, ay, bx, by);
      for (uint32_t ch = 0; ch < 2; ++ch) {
        const float v = c.pixels()[(j * W + i) * 2 + ch];
        if (d >= r) {
          ASSERT_EQ(v, 0.25f) << "texel (" << i << ", " << j << ") at " << d << " from the stroke, radius " << r;
        } else {
          ASSERT_GE(v, 0.25f);
          ASSERT_LE(v, 0.75f);
          // Stamps are at most r/4 apart: a texel within inner − r/8 of the segment is within
          // inner of a stamp, so it takes the full value.
          if (d <= inner - r / 8.0) {
            ASSERT_EQ(v, 0.75f) << "texel (" << i << ", " << j << ") inside the hard core";
            full += ch == 0;
          }
        }
        changed += ch == 0 && v != 0.25f;
      }
    }
  EXPECT_GT(full, 50u);
  EXPECT_GT(changed, full);
  EXPECT_TRUE(c.canUndo());
}

TEST(ArmCanvas, HardnessSetsTheCoreAndTheEdge) {
  const uint32_t W = 64, H = 64;
  // Centre on a texel centre: (32.5, 32.5).
  const double u = 32.5 / W, v = 32.5 / H;
  for (float hardness : {0.0f, 0.5f, 1.0f}) {
    SCOPED_TRACE(hardness);
    ArmCanvas c = blank(W, H, 1, 0.0f);
    const Brush b{1.0f, 0.125f, hardness};  // radius 8 texels
    const double r = 8.0, inner = hardness * r;
    c.beginStroke();
    c.strokeTo(u, v, b);
    c.endStroke();
    EXPECT_EQ(c.pixels()[32 * W + 32], 1.0f) << "the centre takes the brush value";
    for (uint32_t j = 0; j < H; ++j)
      for (uint32_t i = 0; i < W; ++i) {
        const double d = texelDistance(i, j, 32.5, 32.5);
        const double w = d >= r ? 0.0 : d <= inner ? 1.0 : 1.0 - smoothstepRef(inner, r, d);
        ASSERT_NEAR(c.pixels()[j * W + i], w, 1e-6) << "texel (" << i << ", " << j << "), d = " << d;
        if (hardness == 1.0f) {
          ASSERT_EQ(c.pixels()[j * W + i], d < r ? 1.0f : 0.0f) << "hard edge at d = " << d;
        }
      }
    // Soft: just inside the edge the weight is small but positive; hard: full up to the edge.
    const float nearEdge = c.pixels()[32 * W + 32 + 7];  // d = 7 of radius 8
    if (hardness == 0.0f) {
      EXPECT_LT(nearEdge, 0.05f);
    }
    if (hardness == 1.0f) {
      EXPECT_EQ(nearEdge, 1.0f);
    }
  }
}

TEST(ArmCanvas, StampsInOneStrokeTakeTheMaximumWeightNotTheirSum) {
  const uint32_t W = 32, H = 32;
  ArmCanvas c = blank(W, H, 1, 0.0f);
  const Brush b{0.5f, 0.25f, 0.0f};
  c.beginStroke();
  for (int k = 0; k < 20; ++k) c.strokeTo(16.5 / W, 16.5 / H, b);  // the same point over and over
  c.endStroke();
  const double r = 0.25 * W;
  for (uint32_t j = 0; j < H; ++j)
    for (uint32_t i = 0; i < W; ++i) {
      const double d = texelDistance(i, j, 16.5, 16.5);
      const double w = d >= r ? 0.0 : 1.0 - smoothstepRef(0.0, r, d);
      ASSERT_NEAR(c.pixels()[j * W + i], 0.5 * w, 1e-6);
    }
  // A second stroke starts from the first one's result: it may go further towards the value.
  c.beginStroke();
  c.strokeTo(16.5 / W, 16.5 / H, b);
  c.endStroke();
  const double d = texelDistance(20, 16, 16.5, 16.5), w = 1.0 - smoothstepRef(0.0, r, d);
  EXPECT_NEAR(c.pixels()[16 * W + 20], 0.5 * w + w * (0.5 - 0.5 * w), 1e-6);
}

TEST(ArmCanvas, UndoRedoRestoreExactPixels) {
  auto loaded = ArmCanvas::load("nonplanar");
  ASSERT_TRUE(loaded.ok()) << loaded.error().describe();
  ArmCanvas c = std::move(*loaded);
  EXPECT_EQ(c.width(), ar::kBuiltinArmSize);
  EXPECT_EQ(c.channels(), 1u);
  EXPECT_FALSE(c.canUndo());
  EXPECT_FALSE(c.canRedo());
  const std::vector<float> p0 = c.pixels();
  uint64_t rev = c.revision();
  auto stroke = [&](double u0, double v0, double u1, double v1, float value) {
    c.beginStroke();
    c.strokeTo(u0, v0, {value, 0.05f, 0.3f});
    c.strokeTo(u1, v1, {value, 0.05f, 0.3f});
    c.endStroke();
  };
  stroke(0.6, 0.6, 0.9, 0.8, 0.0f);
  EXPECT_NE(c.revision(), rev);
  rev = c.revision();
  const std::vector<float> p1 = c.pixels();
  ASSERT_NE(p1, p0);
  stroke(0.7, 0.5, 0.75, 0.9, 1.0f);  // overlaps the first
  const std::vector<float> p2 = c.pixels();
  ASSERT_NE(p2, p1);

  ASSERT_TRUE(c.undo());
  EXPECT_EQ(c.pixels(), p1);
  EXPECT_NE(c.revision(), rev);
  ASSERT_TRUE(c.undo());
  EXPECT_EQ(c.pixels(), p0);
  EXPECT_FALSE(c.canUndo());
  EXPECT_FALSE(c.undo());
  ASSERT_TRUE(c.redo());
  EXPECT_EQ(c.pixels(), p1);
  ASSERT_TRUE(c.redo());
  EXPECT_EQ(c.pixels(), p2);
  EXPECT_FALSE(c.redo());
  // A new stroke after an undo drops the redo step.
  ASSERT_TRUE(c.undo());
  stroke(0.1, 0.9, 0.3, 0.95, 0.5f);
  EXPECT_FALSE(c.canRedo());
  ASSERT_TRUE(c.undo());
  EXPECT_EQ(c.pixels(), p1);

  // At least 64 strokes deep.
  ArmCanvas d = blank(64, 64, 3, 0.5f);
  std::vector<std::vector<float>> states{d.pixels()};
  for (int k = 0; k < 70; ++k) {
    d.beginStroke();
    d.strokeTo((k % 10) / 10.0 + 0.05, (k / 10) / 7.0 + 0.05, {(k % 2) ? 0.0f : 1.0f, 0.08f, 0.5f});
    d.endStroke();
    states.push_back(d.pixels());
  }
  for (int k = 70; k > 6; --k) {
    ASSERT_TRUE(d.undo()) << "undo step " << 70 - k + 1;
    ASSERT_EQ(d.pixels(), states[k - 1]);
  }
  for (int k = 6; k < 70; ++k) {
    ASSERT_TRUE(d.redo());
    ASSERT_EQ(d.pixels(), states[k + 1]);
  }
}

TEST(ArmCanvas, ReliefIsBilinearClampToEdgeOnTexelCentres) {
  auto loaded = ArmCanvas::load("three-tone");
  ASSERT_TRUE(loaded.ok());
  ArmCanvas c = std::move(*loaded);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0.0, 1.0);
  for (int k = 0; k < 8; ++k) {  // break the built-in's symmetry
    c.beginStroke();
    c.strokeTo(pos(rng), pos(rng), {static_cast<float>(pos(rng)), 0.1f, 0.2f});
    c.strokeTo(pos(rng), pos(rng), {static_cast<float>(pos(rng)), 0.1f, 0.2f});
    c.endStroke();
  }
  const uint32_t W = c.width(), H = c.height(), C = c.channels();
  auto texel = [&](long i, long j) -> double {
    i = std::clamp<long>(i, 0, W - 1);
    j = std::clamp<long>(j, 0, H - 1);
    return c.pixels()[(static_cast<size_t>(j) * W + i) * C];
  };
  auto reference = [&](double u, double v) {
    const double x = u * W - 0.5, y = v * H - 0.5;
    const long i = static_cast<long>(std::floor(x)), j = static_cast<long>(std::floor(y));
    const double a = x - i, b = y - j;
    return (1 - a) * (1 - b) * texel(i, j) + a * (1 - b) * texel(i + 1, j) + (1 - a) * b * texel(i, j + 1) +
           a * b * texel(i + 1, j + 1);
  };
  std::uniform_real_distribution<double> wide(-0.1, 1.1);
  for (int k = 0; k < 20000; ++k) {
    const double u = wide(rng), v = wide(rng);
    ASSERT_NEAR(c.relief(u, v), reference(u, v), 1e-6) << "at (" << u << ", " << v << ")";
  }
  // On a texel centre the lookup is that texel.
  EXPECT_EQ(c.relief((10 + 0.5) / W, (20 + 0.5) / H), c.pixels()[(20 * W + 10) * C]);

  double u = 0, v = 0;
  ArmCanvas::descriptorToUv(1.0f, 1.0f, u, v);
  EXPECT_EQ(u, 1.0);
  EXPECT_EQ(v, 0.0);
  ArmCanvas::descriptorToUv(-1.0f, -1.0f, u, v);
  EXPECT_EQ(u, 0.0);
  EXPECT_EQ(v, 1.0);
  ArmCanvas::descriptorToUv(0.5f, -0.25f, u, v);
  EXPECT_EQ(u, 0.75);
  EXPECT_EQ(v, 0.625);
}

TEST(ArmCanvas, SavePng16RoundTripsThroughLoadArm) {
  const std::string dir = tempDir("roundtrip");
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  for (uint32_t channels : {1u, 2u, 3u, 4u}) {
    SCOPED_TRACE(channels);
    // A colour ARM from a file (loadArm reads a gray RGB picture as gray), else a blank one.
    ArmCanvas c = blank(40, 30, channels, 0.123456f);
    if (channels >= 3) {
      ar::Image img = ar::Image::filled(40, 30, channels);
      for (float& x : img.pixels) x = uni(rng);
      const std::string src = dir + "/src" + std::to_string(channels) + ".png";
      ASSERT_TRUE(ar::writePng16(src, img, false).ok());
      auto l = ArmCanvas::load(src);
      ASSERT_TRUE(l.ok()) << l.error().describe();
      c = std::move(*l);
      fs::remove(src);
    }
    ASSERT_EQ(c.channels(), channels);
    c.beginStroke();
    c.strokeTo(0.1, 0.2, {0.987654f, 0.2f, 0.3f});
    c.strokeTo(0.9, 0.7, {0.987654f, 0.2f, 0.3f});
    c.endStroke();
    const std::string path = dir + "/arm" + std::to_string(channels) + ".png";
    auto s = c.savePng16(path);
    ASSERT_TRUE(s.ok()) << s.error().describe();
    auto back = ar::loadArm(path);
    ASSERT_TRUE(back.ok()) << back.error().describe();
    ASSERT_EQ(back->width, c.width());
    ASSERT_EQ(back->height, c.height());
    ASSERT_EQ(back->channels, c.channels());
    double maxErr = 0.0;
    for (size_t i = 0; i < c.pixels().size(); ++i)
      maxErr = std::max(maxErr, std::abs(static_cast<double>(back->pixels[i]) - c.pixels()[i]));
    EXPECT_LE(maxErr, 0.5 / 65535.0 + 1e-7);
  }
  {
    // A gray canvas of three channels: loadArm gives the gray ARM (its first channel).
    ArmCanvas c = blank(8, 8, 3, 0.3f);
    ASSERT_TRUE(c.savePng16(dir + "/gray3.png").ok());
    auto back = ar::loadArm(dir + "/gray3.png");
    ASSERT_TRUE(back.ok());
    ASSERT_EQ(back->channels, 1u);
    for (size_t i = 0; i < back->pixels.size(); ++i) EXPECT_NEAR(back->pixels[i], c.pixels()[3 * i], 0.5 / 65535.0 + 1e-7);
  }
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "a temporary was left: " << e.path();
  }
  EXPECT_EQ(files, 5u);
  // A folder that does not exist: an error, no file.
  ArmCanvas c = blank(4, 4, 1, 0.0f);
  EXPECT_FALSE(c.savePng16(dir + "/missing/arm.png").ok());
  fs::remove_all(dir);
}

TEST(ArmCanvas, ArDumpAcceptsTheSavedArm) {
  const std::string dir = tempDir("dump");
  auto loaded = ArmCanvas::load("convex");
  ASSERT_TRUE(loaded.ok());
  ArmCanvas c = std::move(*loaded);
  c.beginStroke();
  c.strokeTo(0.2, 0.8, {1.0f, 0.1f, 0.5f});
  c.endStroke();
  const std::string arm = dir + "/painted.png";
  ASSERT_TRUE(c.savePng16(arm).ok());
  const std::string out = dir + "/out";
  const std::string cmd = AR_TOOLS_DIR "/ar-dump --arm " + arm + " -o " + out +
                          " --width 32 --height 32 --style cel --validation >" + dir + "/stdout 2>" + dir +
                          "/stderr </dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream errFile(dir + "/stderr");
  const std::string err((std::istreambuf_iterator<char>(errFile)), {});
  ASSERT_TRUE(WIFEXITED(status)) << err;
  ASSERT_EQ(WEXITSTATUS(status), 0) << err;
  EXPECT_EQ(err.find("[vulkan]"), std::string::npos) << "validation message: " << err;
  EXPECT_TRUE(fs::exists(out + "/frame_0000.exr"));
  fs::remove_all(dir);
}
