// ar-dump on animated glTF (issue 10): frame ranges equal the full run byte for byte,
// --resume completes an interrupted run without rewriting finished frames, the EXR header
// carries ar.time and ar.frame, GPU and CPU per-frame curvature agree, a static scene gives
// ΔS = 0 exactly, and bad sequence options are refused before any file is written.
#include <gtest/gtest.h>

#include "support/dir_files.hpp"
#include "support/sanitizer_check.hpp"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "engine/image/exr_writer.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kTube = std::string(AR_SHARED_DATA_DIR) + "/gltf/bending_tube_skin.glb";
const std::string kBulge = std::string(AR_SHARED_DATA_DIR) + "/gltf/bulge_morph.glb";

struct DumpRun {
  int exitCode = -1;
  std::string out, err;
};

std::string tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("ar-dump-anim-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

DumpRun dump(const std::string& args) {
  const std::string base = tempDir("capture");
  fs::create_directories(base);
  const std::string cmd = AR_TOOLS_DIR "/ar-dump " + args + " >" + base + "/o 2>" + base + "/e </dev/null";
  const int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  DumpRun r{WIFEXITED(status) ? WEXITSTATUS(status) : 128, slurp(base + "/o"), slurp(base + "/e")};
  fs::remove_all(base);
  expectNoSanitizerReport(r.err, r.exitCode);
  return r;
}

// Small frames, two styles, a few channels: fast, and every byte still compared.
const std::string kCommon = " --width 64 --height 48 --style cel,descriptor --channels S.X,S.Y,mask,k1,lambda --fps 8 --frames 4 ";

struct Cleanup {
  std::vector<std::string> dirs;
  ~Cleanup() {
    for (const auto& d : dirs) fs::remove_all(d);
  }
};

} // namespace

TEST(ArDumpAnimation, FrameRangesEqualTheFullRun) {
  Cleanup c;
  const std::string full = tempDir("full"), parts = tempDir("parts");
  c.dirs = {full, parts};
  DumpRun r = dump(kTube + kCommon + "-o " + full + " --validation");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("[vulkan]"), std::string::npos) << r.err;
  for (const char* range : {"2-3", "0-1"}) {  // the later range first: nothing may depend on order
    r = dump(kTube + kCommon + "--frame-range " + range + " -o " + parts);
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  const auto a = filesOf(full), b = filesOf(parts);
  ASSERT_EQ(a.size(), 12u);  // 4 frames × (EXR + 2 PNGs)
  ASSERT_EQ(b.size(), a.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between the full run and the ranges";
  }
  // The header names the frame and its time (frame i at i / fps).
  auto f3 = ar::readExrFrame(full + "/frame_0003.exr");
  ASSERT_TRUE(f3.ok()) << f3.error().describe();
  const auto* frame = f3->attribute("ar.frame");
  const auto* time = f3->attribute("ar.time");
  ASSERT_TRUE(frame && time);
  EXPECT_EQ(std::get<int>(frame->value), 3);
  EXPECT_FLOAT_EQ(std::get<float>(time->value), 3.0f / 8.0f);
  // The frames differ: the tube bends.
  EXPECT_FALSE(a.at("frame_0000_cel.png") == a.at("frame_0003_cel.png"));
}

TEST(ArDumpAnimation, ResumeCompletesAnInterruptedRunWithoutRewritingFinishedFrames) {
  Cleanup c;
  const std::string full = tempDir("ref"), dir = tempDir("resume");
  c.dirs = {full, dir};
  ASSERT_EQ(dump(kBulge + kCommon + "-o " + full).exitCode, 0);
  // An interrupted run: frames 0-1 complete, frame 2 half written, a stale temporary.
  DumpRun r = dump(kBulge + kCommon + "--frame-range 0-2 -o " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  fs::remove(dir + "/frame_0002_descriptor.png");
  std::ofstream(dir + "/frame_0002.exr.tmp-Ab12Cd") << "partial";
  struct stat before0{}, before1{};
  ASSERT_EQ(::stat((dir + "/frame_0000.exr").c_str(), &before0), 0);
  ASSERT_EQ(::stat((dir + "/frame_0001_cel.png").c_str(), &before1), 0);
  ::usleep(20000);
  r = dump(kBulge + kCommon + "--resume -o " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("2 complete frames skipped"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("removed 1 stale temporary"), std::string::npos) << r.err;
  struct stat after0{}, after1{};
  ASSERT_EQ(::stat((dir + "/frame_0000.exr").c_str(), &after0), 0);
  ASSERT_EQ(::stat((dir + "/frame_0001_cel.png").c_str(), &after1), 0);
  EXPECT_EQ(before0.st_ino, after0.st_ino) << "a finished frame was rewritten";
  EXPECT_EQ(before0.st_mtim.tv_nsec, after0.st_mtim.tv_nsec);
  EXPECT_EQ(before1.st_ino, after1.st_ino);
  EXPECT_FALSE(fs::exists(dir + "/frame_0002.exr.tmp-Ab12Cd"));
  const auto a = filesOf(full), b = filesOf(dir);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) EXPECT_TRUE(b.count(name) && bytes == b.at(name)) << name;
}

TEST(ArDumpAnimation, GpuAndCpuCurvatureAgree) {
  Cleanup c;
  const std::string gpu = tempDir("gpu"), cpu = tempDir("cpu");
  c.dirs = {gpu, cpu};
  const std::string args = kTube + " --width 96 --height 72 --style descriptor --channels k1,k2,mask,S.X,S.Y --fps 8 --frames 3 ";
  ASSERT_EQ(dump(args + "-o " + gpu).exitCode, 0);
  ASSERT_EQ(dump(args + "--curvature-device cpu -o " + cpu).exitCode, 0);
  for (int f = 0; f < 3; ++f) {
    const std::string name = "/frame_000" + std::to_string(f) + ".exr";
    auto g = ar::readExrFrame(gpu + name), h = ar::readExrFrame(cpu + name);
    ASSERT_TRUE(g.ok() && h.ok());
    const auto &gm = g->channel("mask")->data, &hm = h->channel("mask")->data;
    ASSERT_EQ(gm, hm) << "the same silhouette";
    double maxK = 0.0, worst = 0.0;
    std::vector<double> dk;
    for (const char* ch : {"k1", "k2"}) {
      const auto &a = g->channel(ch)->data, &b = h->channel(ch)->data;
      for (size_t i = 0; i < a.size(); ++i) {
        if (gm[i] < 0.5f) continue;
        maxK = std::max(maxK, std::abs(double(b[i])));
        dk.push_back(std::abs(double(a[i]) - double(b[i])));
        worst = std::max(worst, dk.back());
      }
    }
    ASSERT_GT(dk.size(), 500u);
    std::sort(dk.begin(), dk.end());
    // Per vertex the paths agree within 1e-4 of max|k| (test_gpu_curvature.cpp). Per pixel,
    // the raster interpolates those values at barycentrics of positions that agree only to
    // float rounding (GPU and CPU skinning), which moves a pixel's value by up to its gradient
    // times that shift: 99% of the pixels stay within 1e-3 of max|k|. A needle face whose fit
    // sits at the singularity threshold may be left out by one path only: a handful of pixels,
    // bounded by 1e-2 of max|k|.
    const double p99 = dk[dk.size() * 99 / 100];
    std::printf("[gpu-cpu] frame %d: max|k| %.4g, p50 %.3g, p99 %.3g, max %.3g\n", f, maxK, dk[dk.size() / 2], p99, worst);
    EXPECT_LE(p99, 1e-3 * maxK) << "frame " << f;
    EXPECT_LE(worst, 1e-2 * maxK) << "frame " << f;
  }
}

TEST(ArDumpAnimation, StaticSceneHasExactlyZeroChange) {
  Cleanup c;
  const std::string dir = tempDir("static");
  c.dirs = {dir};
  const std::string csv = dir + "/coherence.csv";
  fs::create_directories(dir);
  DumpRun r = dump(std::string(AR_SHARED_DATA_DIR) + "/meshes/spot.obj --width 64 --height 48 --style cel --frames 3 --turntable 0 "
               "--channels S.X,S.Y,mask --coherence " + csv + " -o " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "frame,pixels,mean_dS,max_dS,mean_motion,max_motion");
  int rows = 0;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell[6];
    for (auto& x : cell) std::getline(ss, x, ',');
    EXPECT_GT(std::stoul(cell[1]), 100u) << line;
    EXPECT_EQ(std::stod(cell[2]), 0.0) << line;
    EXPECT_EQ(std::stod(cell[3]), 0.0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 2);
  // An animated sequence changes: the same measure is not blind.
  r = dump(kTube + kCommon + "-o " + dir + "/anim");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("coherence over 3 frame pairs"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("max |dS| 0,"), std::string::npos);
}

TEST(ArDumpAnimation, BadSequenceOptionsAreRefusedBeforeAnyFile) {
  Cleanup c;
  const std::string dir = tempDir("bad");
  c.dirs = {dir};
  for (const std::string& bad : {std::string("--frames 4 --frame-range 3-1"), std::string("--frames 4 --frame-range 0-4"),
                                 std::string("--frames 4 --frame-range x"), std::string("--frames 4 --fps 0"),
                                 std::string("--frames 4 --animation walk"), std::string("--frames 4 --curvature-device tpu")}) {
    const DumpRun r = dump(kTube + " --width 32 --height 32 " + bad + " -o " + dir);
    EXPECT_NE(r.exitCode, 0) << bad;
    EXPECT_FALSE(r.err.empty()) << bad;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/frame_0000.exr")) << bad;
  }
}
