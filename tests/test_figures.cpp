// The figure presets of ar-dump (docs/FIGURES.md): each renders under validation and its
// image statistics are pinned loosely, so that a change that breaks the paper's look fails
// (cel contour renderings light with dark cues, Figure 6(d)'s three tones, minimal's black
// and white, exaggerated's contrast, the descriptor's colour over the body...).
#include <gtest/gtest.h>

#include "support/sanitizer_check.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "engine/image/exr_writer.hpp"
#include "engine/image/image_io.hpp"
#include "tools/dump_presets.hpp"

namespace fs = std::filesystem;

namespace ar {
namespace {

constexpr uint32_t kSize = 160;  // small: the whole gallery renders in seconds

struct PresetRun {
  int exitCode = -1;
  std::string err;
  fs::path dir;
};

PresetRun renderPreset(const std::string& name, const std::string& extra = "") {
  PresetRun r;
  r.dir = fs::temp_directory_path() / ("ar-figure-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(r.dir);
  const std::string log = r.dir.string() + ".log";
  const std::string cmd = AR_TOOLS_DIR "/ar-dump --preset " + name + " --data " AR_SHARED_DATA_DIR " --width " +
                          std::to_string(kSize) + " --height " + std::to_string(kSize) + " --validation -o " +
                          r.dir.string() + " " + extra + " >/dev/null 2>" + log + " </dev/null";
  const int status = std::system(cmd.c_str());
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::ifstream f(log);
  r.err.assign(std::istreambuf_iterator<char>(f), {});
  fs::remove(log);
  expectNoSanitizerReport(r.err, r.exitCode);
  return r;
}

// Covered-pixel statistics of one channel of a frame.
struct Stats {
  std::vector<float> covered;
  std::vector<float> background;
  double fraction(const std::function<bool(float)>& pred) const {
    size_t n = 0;
    for (float v : covered) n += pred(v);
    return covered.empty() ? 0.0 : double(n) / double(covered.size());
  }
  double mean() const {
    double s = 0.0;
    for (float v : covered) s += v;
    return covered.empty() ? 0.0 : s / double(covered.size());
  }
  double sd() const {
    const double m = mean();
    double s = 0.0;
    for (float v : covered) s += (v - m) * (v - m);
    return covered.empty() ? 0.0 : std::sqrt(s / double(covered.size()));
  }
  double percentile(double p) const {
    std::vector<float> v = covered;
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[size_t(p / 100.0 * double(v.size() - 1))];
  }
};

Stats statsOf(const ExrFrame& f, const std::string& channel) {
  Stats s;
  const ExrChannel* mask = f.channel("mask");
  const ExrChannel* c = f.channel(channel);
  EXPECT_TRUE(mask && c) << channel;
  if (!mask || !c) return s;
  for (size_t i = 0; i < mask->data.size(); ++i) (mask->data[i] > 0.5f ? s.covered : s.background).push_back(c->data[i]);
  return s;
}

Stats magnitudeOfS(const ExrFrame& f) {
  Stats s = statsOf(f, "S.X");
  const Stats y = statsOf(f, "S.Y");
  for (size_t i = 0; i < s.covered.size() && i < y.covered.size(); ++i) s.covered[i] = std::hypot(s.covered[i], y.covered[i]);
  return s;
}

// Mean ink (1 − value) of a view PNG over the covered pixels of the frame.
double meanInk(const fs::path& png, const ExrFrame& f) {
  auto img = loadImage(png.string());
  EXPECT_TRUE(img.ok()) << png;
  if (!img.ok()) return 0.0;
  const ExrChannel* mask = f.channel("mask");
  double s = 0.0;
  size_t n = 0;
  for (uint32_t y = 0; y < img->height; ++y)
    for (uint32_t x = 0; x < img->width; ++x)
      if (mask->data[size_t(y) * img->width + x] > 0.5f) {
        s += 1.0 - img->at(x, y, 0);
        ++n;
      }
  return n ? s / double(n) : 0.0;
}

// Cel as a contour rendering: white background, the majority of covered pixels light, and
// dark cues present.
void expectContourRendering(const ExrFrame& f) {
  const Stats cel = statsOf(f, "cel.R");
  for (float v : cel.background) ASSERT_EQ(v, 1.0f) << "background is white paper";
  EXPECT_GT(cel.fraction([](float v) { return v > 0.5f; }), 0.5) << "most covered pixels are light";
  EXPECT_GT(cel.fraction([](float v) { return v < 0.2f; }), 0.03) << "dark cues are present";
}

// The descriptor reads like the paper's: colour over the body, silhouettes strongest.
void expectDescriptorColour(const ExrFrame& f) {
  const Stats S = magnitudeOfS(f);
  const double median = S.percentile(50);
  EXPECT_GT(median, 0.12) << "the body is nearly white";
  EXPECT_LT(median, 0.9) << "the body is saturated: silhouettes no longer stand out";
  EXPECT_GT(S.fraction([](float v) { return v > 0.95f; }), 0.03) << "silhouettes and creases saturate";
}

void expectBlackAndWhite(const ExrFrame& f) {
  const Stats m = statsOf(f, "minimal.R");
  EXPECT_GT(m.fraction([](float v) { return v < 0.5f; }), 0.05) << "black present";
  EXPECT_GT(m.fraction([](float v) { return v > 0.5f; }), 0.05) << "white present";
  EXPECT_EQ(m.fraction([](float v) { return v > 0.01f && v < 0.99f; }), 0.0) << "hard threshold";
}

void expectExaggeratedContrast(const ExrFrame& f) {
  const Stats e = statsOf(f, "exaggerated.R");
  EXPECT_GT(e.mean(), 0.3);
  EXPECT_LT(e.mean(), 0.75) << "pale";
  EXPECT_GT(e.sd(), 0.08) << "low contrast";
  EXPECT_LT(e.percentile(5), 0.35) << "no dark tones";
}

void expectCartoon(const ExrFrame& f) {
  const Stats c = statsOf(f, "cartoon.R");
  EXPECT_GT(c.sd(), 0.03) << "flat cartoon";
  EXPECT_GT(c.percentile(95) - c.percentile(5), 0.1);
}

using Check = std::function<void(const ExrFrame&, const fs::path&)>;

const std::map<std::string, Check>& checks() {
  static const std::map<std::string, Check> kChecks = {
      {"fig3",
       [](const ExrFrame& f, const fs::path& dir) {
         expectDescriptorColour(f);
         EXPECT_TRUE(fs::exists(dir / "frame_0000_convexity.png"));
         const double ink = meanInk(dir / "frame_0000_curvedness.png", f);
         EXPECT_GT(ink, 0.1);
         EXPECT_LT(ink, 0.9);
       }},
      {"fig3-far", [](const ExrFrame& f, const fs::path& dir) {
         // Farther away the same σ in pixels covers more of the surface: coarser cues, and
         // the mesh covers less of the image.
         const Stats m = statsOf(f, "mask");
         EXPECT_LT(double(m.covered.size()) / double(kSize * kSize), 0.2);
         EXPECT_GT(m.covered.size(), 100u);
         EXPECT_TRUE(fs::exists(dir / "frame_0000_curvedness.png"));
       }},
      {"fig4",
       [](const ExrFrame& f, const fs::path& dir) {
         // Figure 4: the slant gradient misses features that the Di Zenzo curvedness shows.
         const double slant = meanInk(dir / "frame_0000_slant.png", f);
         const double curvedness = meanInk(dir / "frame_0000_curvedness.png", f);
         EXPECT_LT(slant, 0.8 * curvedness) << "slant " << slant << ", curvedness " << curvedness;
         EXPECT_GT(curvedness, 0.05);
       }},
      {"fig5",
       [](const ExrFrame& f, const fs::path&) {
         // Away from the focus the coarse scales merge cues into broad ink: only the paper
         // and the presence of cues are pinned here.
         const Stats cel = statsOf(f, "cel.R");
         for (float v : cel.background) ASSERT_EQ(v, 1.0f);
         EXPECT_GT(cel.fraction([](float v) { return v > 0.5f; }), 0.25);
         EXPECT_GT(cel.fraction([](float v) { return v < 0.2f; }), 0.03);
         const Stats s = statsOf(f, "sigma");
         EXPECT_LT(s.percentile(0), 1.5) << "fine at the focus";
         EXPECT_GT(s.percentile(100), 4.0) << "coarse away from it";
       }},
      {"fig6a", [](const ExrFrame& f, const fs::path&) { expectContourRendering(f); }},
      {"fig6b", [](const ExrFrame& f, const fs::path&) { expectContourRendering(f); }},
      {"fig6c",
       [](const ExrFrame& f, const fs::path&) {
         expectContourRendering(f);
         EXPECT_GT(statsOf(f, "cel.R").fraction([](float v) { return v > 0.7f && v < 0.9f; }), 0.01)
             << "concave cues in light gray";
       }},
      {"fig6d",
       [](const ExrFrame& f, const fs::path&) {
         const Stats cel = statsOf(f, "cel.R");
         for (float v : cel.background) ASSERT_EQ(v, 1.0f);
         EXPECT_GT(cel.fraction([](float v) { return v < 0.1f; }), 0.03) << "convex black";
         EXPECT_GT(cel.fraction([](float v) { return v > 0.4f && v < 0.6f; }), 0.1) << "planes gray";
         EXPECT_GT(cel.fraction([](float v) { return v > 0.9f; }), 0.03) << "concave white";
       }},
      {"fig7b",
       [](const ExrFrame& f, const fs::path&) {
         expectCartoon(f);
         expectDescriptorColour(f);
       }},
      {"fig7c", [](const ExrFrame& f, const fs::path&) { expectCartoon(f); }},
      {"fig7d",
       [](const ExrFrame& f, const fs::path&) {
         expectCartoon(f);
         // Alpha trims strong relief to the flat base colour (0.9).
         EXPECT_GT(statsOf(f, "cartoon.R").fraction([](float v) { return std::abs(v - 0.9f) < 0.01f; }), 0.02);
       }},
      {"fig8",
       [](const ExrFrame& f, const fs::path&) {
         expectBlackAndWhite(f);
         expectDescriptorColour(f);
       }},
      {"fig8-dark", [](const ExrFrame& f, const fs::path&) { expectBlackAndWhite(f); }},
      {"fig8-light", [](const ExrFrame& f, const fs::path&) { expectBlackAndWhite(f); }},
      {"fig9",
       [](const ExrFrame& f, const fs::path&) {
         expectExaggeratedContrast(f);
         expectDescriptorColour(f);
       }},
      {"fig9-convex", [](const ExrFrame& f, const fs::path&) { expectExaggeratedContrast(f); }},
      {"fig9-beta0", [](const ExrFrame& f, const fs::path&) { expectExaggeratedContrast(f); }},
      {"fig9-beta8", [](const ExrFrame& f, const fs::path&) { expectExaggeratedContrast(f); }},
      {"fig10",
       [](const ExrFrame& f, const fs::path& dir) {
         expectCartoon(f);
         // Four frames of the bending tube: the last differs from the first.
         for (int i = 0; i < 4; ++i)
           EXPECT_TRUE(fs::exists(dir / ("frame_000" + std::to_string(i) + "_cartoon.png"))) << i;
         std::ifstream a(dir / "frame_0000_cartoon.png", std::ios::binary), b(dir / "frame_0003_cartoon.png", std::ios::binary);
         const std::string first(std::istreambuf_iterator<char>(a), {}), last(std::istreambuf_iterator<char>(b), {});
         EXPECT_NE(first, last) << "the animation moves";
       }},
  };
  return kChecks;
}

class FigurePreset : public ::testing::TestWithParam<std::string> {};

TEST_P(FigurePreset, RendersValidationCleanWithThePapersLook) {
  const std::string name = GetParam();
  ASSERT_TRUE(fs::exists(AR_SHARED_DATA_DIR)) << "test data missing: " << AR_SHARED_DATA_DIR;
  // Figure 5's focus point is in pixels of the 512 px gallery image: scale it.
  const PresetRun r = renderPreset(name, name == "fig5" ? "--focus 47,53 --focus-radius 62" : "");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("[vulkan]"), std::string::npos) << "validation message: " << r.err;
  if (name == "fig2a") {
    // The shape domain: S = 0 (planes) white, the cap direction (k1 = k2 > 0) yellow.
    auto img = loadImage((r.dir / "domain_descriptor.png").string());
    ASSERT_TRUE(img.ok()) << img.error().describe();
    EXPECT_EQ(img->width, kSize);
    const uint32_t c = kSize / 2;
    EXPECT_GT(img->at(c, c, 2), 0.95f) << "planes white";
    const uint32_t cap = uint32_t(kSize * 0.8);   // k1 = k2 ≈ 0.6: right and up
    const uint32_t capRow = kSize - 1 - cap;
    EXPECT_GT(img->at(cap, capRow, 0), 0.8f);
    EXPECT_GT(img->at(cap, capRow, 0) - img->at(cap, capRow, 2), 0.4f) << "cap yellow";
    EXPECT_TRUE(fs::exists(r.dir / "domain_cel.png"));
    fs::remove_all(r.dir);
    return;
  }
  auto frame = readExrFrame((r.dir / "frame_0000.exr").string());
  ASSERT_TRUE(frame.ok()) << frame.error().describe();
  auto it = checks().find(name);
  ASSERT_NE(it, checks().end()) << "preset " << name << " has no pinned image statistics";
  it->second(*frame, r.dir);
  fs::remove_all(r.dir);
}

std::vector<std::string> presetNames() {
  std::vector<std::string> n;
  for (const auto& p : dump::presets()) n.emplace_back(p.name);
  return n;
}

INSTANTIATE_TEST_SUITE_P(Gallery, FigurePreset, ::testing::ValuesIn(presetNames()),
                         [](const auto& info) {
                           std::string s = info.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

TEST(FigurePresets, UnknownPresetIsOneClearErrorAndNoFile) {
  const PresetRun r = renderPreset("fig42");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown preset 'fig42'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fig6d"), std::string::npos) << "the message lists the presets: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(r.dir));
  // A preset whose mesh is not in the data folder: one line, no file.
  const fs::path dir = fs::temp_directory_path() / ("ar-figure-nodata-" + std::to_string(::getpid()));
  const std::string log = dir.string() + ".log";
  const int status = std::system((AR_TOOLS_DIR "/ar-dump --preset fig6a --data /nonexistent -o " + dir.string() +
                                  " >/dev/null 2>" + log)
                                     .c_str());
  std::ifstream f(log);
  const std::string err((std::istreambuf_iterator<char>(f)), {});
  fs::remove(log);
  expectNoSanitizerReport(err, WIFEXITED(status) ? WEXITSTATUS(status) : 128);
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : 128, 2);
  EXPECT_NE(err.find("/nonexistent"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir));
  // An option given after the preset overrides it (the preset is only options).
  const PresetRun o = renderPreset("fig6b", "--style descriptor --channels mask");
  ASSERT_EQ(o.exitCode, 0) << o.err;
  EXPECT_TRUE(fs::exists(o.dir / "frame_0000_descriptor.png"));
  EXPECT_FALSE(fs::exists(o.dir / "frame_0000_cel.png"));
  fs::remove_all(o.dir);
}

} // namespace
} // namespace ar
