// ar-view end to end under Xvfb, on lavapipe, with validation on (--validate: exit 4 on any
// validation message, and stderr is checked for "[vulkan]" lines too). Each test drives the
// viewer with a script of timed input events and checks its screenshots.
//
// The viewer's clock steps 1/30 s per drawn frame and holds while a mesh loads or a view
// compiles, so a script replays identically however slow the machine is.
#include <gtest/gtest.h>

#include "support/sanitizer_check.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/image/image_io.hpp"
#include "engine/styles/textures.hpp"

namespace fs = std::filesystem;

namespace {

struct ViewerRun {
  int exitCode = -1;
  std::string out, err;
};

[[maybe_unused]] bool haveXvfb() { return std::system("command -v xvfb-run >/dev/null 2>&1") == 0; }

class ViewerTest : public ::testing::Test {
protected:
  void SetUp() override {
#ifndef AR_VIEWER
    GTEST_SKIP() << "ar-view is not built (needs libglfw3-dev and libimgui-dev: scripts/install-deps.sh installs them)";
#else
    if (!haveXvfb()) GTEST_SKIP() << "xvfb-run is not installed (package xvfb; scripts/install-deps.sh installs it)";
#endif
    dir_ = fs::temp_directory_path() /
           ("ar-view-test-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Runs ar-view under its own Xvfb server with `script` (the text of a script file).
  ViewerRun run(const std::string& args, const std::string& script, bool underX = true) {
    const std::string scriptPath = path("input.txt");
    if (!script.empty()) std::ofstream(scriptPath) << script;
    const std::string outFile = path("stdout"), errFile = path("stderr");
    std::string cmd;
#ifdef AR_VIEWER
    const std::string viewer = AR_VIEWER;
#else
    const std::string viewer = "false";
#endif
    const std::string viewerArgs = viewer + " --validate --width 640 --height 480 " + args +
                                   (script.empty() ? "" : " --script " + scriptPath);
    auto slurp = [](const std::string& p) {
      std::ifstream f(p);
      return std::string(std::istreambuf_iterator<char>(f), {});
    };
    ViewerRun r;
    for (int attempt = 0; attempt < 4; ++attempt) {
      // A server number per process and run: parallel tests must not race for one; a number
      // another server still holds makes xvfb-run fail at once, and the next one is tried.
      static int counter = 0;
      const int server = 100 + int((unsigned(::getpid()) * 13u + unsigned(counter++) * 7u) % 3000u);
      if (underX)
        cmd = "timeout -k 5 300 xvfb-run -n " + std::to_string(server) + " -s '-screen 0 1280x1024x24' " + viewerArgs;
      else
        cmd = "timeout -k 5 300 env -u DISPLAY -u WAYLAND_DISPLAY " + viewerArgs;
      cmd += " >" + outFile + " 2>" + errFile + " </dev/null";
      const int status = std::system(cmd.c_str());
      r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      r.out = slurp(outFile);
      r.err = slurp(errFile);
      // xvfb-run's own failures (its server did not start, or it could not remove its
      // temporary directory afterwards, which replaces the viewer's exit status by its own)
      // say nothing about the viewer: run it again.
      if (r.err.find("Xvfb failed to start") == std::string::npos &&
          r.err.find("xvfb-run: error: problem while cleaning up temporary directory") == std::string::npos)
        break;
    }
    expectNoSanitizerReport(r.err, r.exitCode);
    return r;
  }

  ar::Image shot(const std::string& name) {
    auto img = ar::loadImage(path(name));
    EXPECT_TRUE(img) << name << ": " << (img ? "" : img.error().message);
    return img ? *img : ar::Image{};
  }

  fs::path dir_;
};

std::string shared(const std::string& rel) { return std::string(AR_SHARED_DATA_DIR) + "/" + rel; }

// Pixels that differ from the background colour (the top-left corner, which the framed
// model never reaches).
struct Coverage {
  size_t count = 0;
  double cx = 0, cy = 0;
  uint32_t minX = ~0u, minY = ~0u, maxX = 0, maxY = 0;
};
Coverage coverage(const ar::Image& img) {
  Coverage c;
  const float* bg = &img.pixels[0];
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x) {
      const float* p = &img.pixels[(size_t(y) * img.width + x) * img.channels];
      bool differs = false;
      for (int k = 0; k < 3; ++k) differs = differs || std::fabs(p[k] - bg[k]) > 2.5f / 255.0f;
      if (!differs) continue;
      ++c.count;
      c.cx += x, c.cy += y;
      c.minX = std::min(c.minX, x), c.maxX = std::max(c.maxX, x);
      c.minY = std::min(c.minY, y), c.maxY = std::max(c.maxY, y);
    }
  if (c.count) c.cx /= double(c.count), c.cy /= double(c.count);
  return c;
}

double fractionDiffering(const ar::Image& a, const ar::Image& b, float tol = 4.0f / 255.0f) {
  if (a.width != b.width || a.height != b.height) return 1.0;
  size_t n = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) n += std::fabs(a.pixels[i] - b.pixels[i]) > tol;
  return double(n) / double(a.pixels.size());
}

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// SPEC 9 lookup of an ARM's first channel: u = (S.x + 1)/2, v = (1 − S.y)/2, bilinear,
// clamp-to-edge, texel centres at (i + 0.5)/W.
double armAt(const ar::Image& arm, double sx, double sy) {
  const double u = (sx + 1.0) / 2.0, v = (1.0 - sy) / 2.0;
  const double fx = std::clamp(u * arm.width - 0.5, 0.0, double(arm.width - 1));
  const double fy = std::clamp(v * arm.height - 0.5, 0.0, double(arm.height - 1));
  const uint32_t x0 = uint32_t(fx), y0 = uint32_t(fy);
  const uint32_t x1 = std::min(x0 + 1, arm.width - 1), y1 = std::min(y0 + 1, arm.height - 1);
  const double ax = fx - x0, ay = fy - y0;
  auto at = [&](uint32_t x, uint32_t y) { return double(arm.pixels[(size_t(y) * arm.width + x) * arm.channels]); };
  return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x1, y0)) + ay * ((1 - ax) * at(x0, y1) + ax * at(x1, y1));
}

void expectClean(const ViewerRun& r) {
  EXPECT_EQ(r.err.find("[vulkan]"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("AddressSanitizer"), std::string::npos) << r.err;
}

}  // namespace

TEST_F(ViewerTest, FramesTheMeshOrbitsAndSwitchesStyle) {
  // Cartoon shading colours every covered pixel (cel's ink on paper leaves most of it white).
  const ViewerRun r = run("--hide-ui --style cartoon", R"(
0.0 screenshot framed.png
0.1 move @view 0.5 0.5
0.2 down left
0.3 move @view 0.6 0.5
0.4 move @view 0.75 0.5
0.5 up left
0.7 screenshot orbited.png
0.8 key 5
1.0 screenshot descriptor.png
1.1 quit
)");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  expectClean(r);
  const ar::Image framed = shot("framed.png"), orbited = shot("orbited.png"), descriptor = shot("descriptor.png");
  ASSERT_EQ(framed.width, 640u);
  ASSERT_EQ(framed.height, 480u);
  // Framed on load: the model sits in the middle and fills a good part of the window, whole.
  const Coverage c = coverage(framed);
  EXPECT_GT(double(c.count), 0.10 * 640 * 480);
  EXPECT_LT(double(c.count), 0.95 * 640 * 480);
  EXPECT_NEAR(c.cx, 320.0, 64.0);
  EXPECT_NEAR(c.cy, 240.0, 64.0);
  EXPECT_GT(c.minX, 0u);
  EXPECT_LT(c.maxX, 639u);
  // The drag turned the camera; the key switched the style.
  EXPECT_GT(fractionDiffering(framed, orbited), 0.05);
  EXPECT_GT(fractionDiffering(orbited, descriptor), 0.05);
}

TEST_F(ViewerTest, PaintedArmChangesTheReliefWhereTheArmSays) {
  // Paint relief 1 over the plane region of the ARM (S near 0, the ARM's centre) with a hard
  // brush, through the ARM panel; the default scene's flat ground lands there.
  const ViewerRun r = run("--hide-ui --style minimal", R"(
0.0 set brush.value 1
0.0 set brush.radius 0.06
0.0 set brush.hardness 0.9
0.1 set channel S
0.3 screenshot s.png
0.4 set channel style
0.6 screenshot before.png
0.7 set arm.save )" + path("before-arm.png") + R"(
0.8 key tab
0.9 move @arm 0.47 0.53
1.0 down left
1.1 move @arm 0.50 0.50
1.2 move @arm 0.53 0.47
1.3 up left
1.4 key tab
1.5 set arm.save )" + path("after-arm.png") + R"(
1.7 screenshot after.png
1.8 quit
)");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  expectClean(r);
  const ar::Image s = shot("s.png"), before = shot("before.png"), after = shot("after.png");
  auto armBefore = ar::loadArm(path("before-arm.png"));
  auto armAfter = ar::loadArm(path("after-arm.png"));
  ASSERT_TRUE(armBefore && armAfter);
  ASSERT_EQ(s.width, before.width);
  // The stroke changed the ARM only near its centre.
  double farChange = 0.0, nearChange = 0.0;
  for (uint32_t y = 0; y < armAfter->height; ++y)
    for (uint32_t x = 0; x < armAfter->width; ++x) {
      const size_t i = (size_t(y) * armAfter->width + x) * armAfter->channels;
      const double d = std::fabs(armAfter->pixels[i] - armBefore->pixels[i]);
      const double du = (x + 0.5) / armAfter->width - 0.5, dv = (y + 0.5) / armAfter->height - 0.5;
      double& slot = std::hypot(du, dv) > 0.15 ? farChange : nearChange;
      slot = std::max(slot, d);
    }
  EXPECT_EQ(farChange, 0.0);
  EXPECT_GT(nearChange, 0.3);

  // Per pixel: S from the S screenshot (composite: linear (0.5 + 0.5 S.x, 0.5 + 0.5 S.y),
  // sRGB-encoded 8 bit: about 0.01 in S), the ARM change it predicts, and what the image did.
  const Coverage cov = coverage(before);
  ASSERT_GT(cov.count, 1000u);
  size_t shouldChange = 0, changed = 0, shouldStay = 0, stayed = 0;
  const float* bg = &before.pixels[0];
  for (size_t p = 0; p < size_t(before.width) * before.height; ++p) {
    const float* b = &before.pixels[p * before.channels];
    const float* a = &after.pixels[p * after.channels];
    bool isBackground = true;
    for (int k = 0; k < 3; ++k) isBackground = isBackground && std::fabs(b[k] - bg[k]) <= 2.5f / 255.0f;
    if (isBackground) continue;
    const float* sp = &s.pixels[p * s.channels];
    const double sx = 2.0 * srgbToLinear(sp[0]) - 1.0, sy = 2.0 * srgbToLinear(sp[1]) - 1.0;
    // The predicted change, taken as its smallest over the S uncertainty.
    double lo = 1e9, hi = 0.0;
    for (double ex : {-0.015, 0.0, 0.015})
      for (double ey : {-0.015, 0.0, 0.015}) {
        const double d = std::fabs(armAt(*armAfter, sx + ex, sy + ey) - armAt(*armBefore, sx + ex, sy + ey));
        lo = std::min(lo, d), hi = std::max(hi, d);
      }
    double diff = 0.0;
    for (int k = 0; k < 3; ++k) diff = std::max(diff, double(std::fabs(a[k] - b[k])));
    if (lo > 0.3) {
      ++shouldChange;
      changed += diff > 8.0 / 255.0;
    } else if (hi == 0.0) {
      ++shouldStay;
      stayed += diff <= 3.0 / 255.0;
    }
  }
  ASSERT_GT(shouldChange, 200u) << "the default scene's planes should land in the painted spot";
  ASSERT_GT(shouldStay, 200u);
  EXPECT_GT(double(changed), 0.9 * double(shouldChange)) << changed << " of " << shouldChange;
  EXPECT_GT(double(stayed), 0.99 * double(shouldStay)) << stayed << " of " << shouldStay;

  // The saved ARM is a 16-bit PNG that ar-dump takes as --arm.
  const std::string cmd = std::string(AR_TOOLS_DIR) + "/ar-dump --width 64 --height 48 --style minimal --arm " +
                          path("after-arm.png") + " -o " + path("dump") + " >/dev/null 2>" + path("dump.err");
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

TEST_F(ViewerTest, FocusPointFollowsTheCursorAndMovesTheSharpRegion) {
  const ViewerRun r = run("--hide-ui", R"(
0.0 set lod focus
0.1 set focusRadius 150
0.2 set channel sigma
0.3 move @view 0.3 0.5
0.5 screenshot left.png
0.6 move @view 0.7 0.5
0.8 screenshot right.png
0.9 quit
)");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  expectClean(r);
  // σ(p) shown as gray σ/σmax: the finest scale (darkest) sits around the cursor.
  for (auto [name, fx] : {std::pair<const char*, double>{"left.png", 0.3}, {"right.png", 0.7}}) {
    const ar::Image img = shot(name);
    ASSERT_EQ(img.width, 640u) << name;
    float darkest = 1.0f;
    for (size_t p = 0; p < size_t(img.width) * img.height; ++p) darkest = std::min(darkest, img.pixels[p * img.channels]);
    double cx = 0, cy = 0;
    size_t n = 0;
    for (uint32_t y = 0; y < img.height; ++y)
      for (uint32_t x = 0; x < img.width; ++x)
        if (img.pixels[(size_t(y) * img.width + x) * img.channels] <= darkest + 2.0f / 255.0f) cx += x, cy += y, ++n;
    ASSERT_GT(n, 0u);
    EXPECT_NEAR(cx / double(n), fx * 640.0, 24.0) << name;
    EXPECT_NEAR(cy / double(n), 240.0, 24.0) << name;
  }
  EXPECT_GT(fractionDiffering(shot("left.png"), shot("right.png")), 0.05);
}

TEST_F(ViewerTest, ResizeMinimiseAndZeroSizeSwapchainKeepDrawing) {
  const ViewerRun r = run("", R"(
0.0 screenshot a.png
0.1 resize 500 400
0.5 screenshot b.png
0.6 iconify
0.9 restore
1.0 resize 0 0
1.3 resize 640 480
1.6 screenshot c.png
1.7 quit
)");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  expectClean(r);
  const ar::Image a = shot("a.png"), b = shot("b.png"), c = shot("c.png");
  EXPECT_EQ(a.width, 640u);
  EXPECT_EQ(b.width, 500u);
  EXPECT_EQ(b.height, 400u);
  EXPECT_EQ(c.width, 640u);
  EXPECT_EQ(c.height, 480u);
  EXPECT_GT(coverage(b).count, 5000u);
  EXPECT_GT(coverage(c).count, 5000u);
}

TEST_F(ViewerTest, DeviceLossIsReportedAndTheViewerExitsCleanly) {
  const ViewerRun r = run("", "0.2 lose-device\n");
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("device was lost"), std::string::npos) << r.err;
  expectClean(r);
}

TEST_F(ViewerTest, AnimatedGltfPlaysOnTheTimeline) {
  const std::string glb = shared("gltf/bending_tube_skin.glb");
  ASSERT_TRUE(fs::exists(glb)) << glb;
  const ViewerRun r = run(glb + " --hide-ui --style descriptor", R"(
0.0 set time 0
0.2 screenshot t0.png
0.3 set time 0.9
0.5 screenshot t1.png
0.6 quit
)");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  expectClean(r);
  EXPECT_GT(coverage(shot("t0.png")).count, 2000u);
  EXPECT_GT(fractionDiffering(shot("t0.png"), shot("t1.png")), 0.02);
}

TEST_F(ViewerTest, BadInputsFailWithAClearMessage) {
  ViewerRun r = run(path("no-such-mesh.obj") + " --frames 1", "");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;

  std::ofstream(path("garbage.obj")) << "this is not a mesh\nf 1 2 3\n";
  r = run(path("garbage.obj") + " --frames 1", "");
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("ar-view:"), std::string::npos) << r.err;
  expectClean(r);

  r = run("", "0.0 wiggle 1 2\n");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown event 'wiggle'"), std::string::npos) << r.err;

  r = run("--frames 1", "", /*underX=*/false);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("window"), std::string::npos) << r.err;
}
