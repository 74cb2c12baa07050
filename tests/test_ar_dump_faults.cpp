// ar-dump under faults (issue 12): a file-size limit standing in for a full disk, an
// unwritable output folder, and SIGKILL at many points of a run. After each: a clear message
// and a non-zero exit, no partial file under a final name, a frame's files all there or none
// (the EXR, committed last, marks a complete frame), and `--resume` completes the job with
// the same bytes as an uninterrupted run.
#include <gtest/gtest.h>

#include "support/dir_files.hpp"
#include "support/sanitizer_check.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>

#include "engine/image/exr_writer.hpp"
#include "engine/image/image_io.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kBulge = std::string(AR_SHARED_DATA_DIR) + "/gltf/bulge_morph.glb";
const std::string kCommon = " --width 64 --height 48 --style cel,minimal --channels S.X,S.Y,mask,k1 --fps 8 --frames 10 ";

struct ToolResult {
  int exitCode = -1;
  std::string err;
};

std::string dirFor(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("ar-dump-faults-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

ToolResult shell(const std::string& cmdline) {
  const std::string errFile = dirFor("stderr");
  const int status = std::system((cmdline + " >/dev/null 2>" + errFile + " </dev/null").c_str());
  std::ifstream f(errFile);
  ToolResult r{WIFEXITED(status) ? WEXITSTATUS(status) : 128, std::string(std::istreambuf_iterator<char>(f), {})};
  fs::remove(errFile);
  expectNoSanitizerReport(r.err, r.exitCode);
  return r;
}

// Every file under a final name loads; every frame with an EXR has both PNGs.
void expectOnlyCompleteFrames(const std::string& dir, const std::string& when) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.ends_with(".png")) {
      auto img = ar::loadImage(e.path().string());
      EXPECT_TRUE(img) << when << ": " << n << " is not a complete image: " << (img ? "" : img.error().message);
    }
    if (n.ends_with(".exr")) {
      auto frame = ar::readExrFrame(e.path().string());
      EXPECT_TRUE(frame) << when << ": " << n << " is not a complete EXR: " << (frame ? "" : frame.error().message);
    }
    if (n.ends_with(".exr")) {
      const std::string stem = e.path().stem().string();
      for (const char* style : {"_cel.png", "_minimal.png"})
        EXPECT_TRUE(fs::exists(fs::path(dir) / (stem + style))) << when << ": " << stem << " has its EXR but not " << style;
    }
  }
}

}  // namespace

TEST(ArDumpFaults, AFileSizeLimitFailsTheWriteCleanly) {
  const std::string dir = dirFor("limit");
  // 16 KiB per file: the PNGs of a 128×96 frame fit, its EXR does not (as on a full disk,
  // the write fails with an errno; SIGXFSZ is ignored so it is reported, not fatal).
  const ToolResult r = shell("bash -c 'ulimit -f 16; exec " AR_TOOLS_DIR "/ar-dump --width 128 --height 96 -o " + dir + "'");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.exitCode, 128) << "killed by a signal";
  EXPECT_NE(r.err.find("ar-dump:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame_0000.exr"), std::string::npos) << r.err;
  // Nothing under a final name, no temporaries.
  for (const auto& [name, bytes] : filesOf(dir)) ADD_FAILURE() << "left behind: " << name << " (" << bytes.size() << " bytes)";
  fs::remove_all(dir);
}

TEST(ArDumpFaults, APngThatCannotBeWrittenBesideTheLastFramesExrLeavesNothing) {
  // 5 KiB per file: of a 128×96 frame's PNGs the descriptor's (≈ 7.7 KB) fails after the
  // other styles' (1.3–4 KB) were written, and the EXR fails too. The run's last frame writes
  // its PNGs on a thread of their own beside its EXR (1 frame); the others first (3 frames):
  // either way the written parts are discarded, both threads joined, and the PNG named.
  for (const char* frames : {"1", "3"}) {
    const std::string dir = dirFor(std::string("png-limit-") + frames);
    const ToolResult r = shell("bash -c 'ulimit -f 5; exec " AR_TOOLS_DIR "/ar-dump --width 128 --height 96 --frames " +
                               std::string(frames) + " -o " + dir + "'");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.exitCode, 128) << "killed by a signal";
    EXPECT_NE(r.err.find("_descriptor.png"), std::string::npos) << r.err;
    for (const auto& [name, bytes] : filesOf(dir)) ADD_FAILURE() << frames << " frames: left behind: " << name;
    fs::remove_all(dir);
  }
}

TEST(ArDumpFaults, AnUnwritableFolderIsRefusedBeforeRendering) {
  const ToolResult r = shell(AR_TOOLS_DIR "/ar-dump --width 32 --height 24 -o /proc/self/ar-dump-out");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("/proc/self/ar-dump-out"), std::string::npos) << r.err;
}

TEST(ArDumpFaults, SigkillAtAnyPointLeavesCompleteFramesAndResumeFinishesTheJob) {
  const std::string ref = dirFor("ref"), dir = dirFor("killed");
  ASSERT_EQ(shell(AR_TOOLS_DIR "/ar-dump " + kBulge + kCommon + "-o " + ref).exitCode, 0);
  const auto expected = filesOf(ref);
  ASSERT_EQ(expected.size(), 30u);

  // Kill runs at moments spread over a run: once during set-up, then each run just after it
  // completes one more frame, plus a delay that varies (inside the next frame's rendering or
  // its writing). Driven by progress, not by wall time, so a faster machine kills as often.
  auto exrCount = [&] {
    size_t n = 0;
    if (fs::exists(dir))
      for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".exr";
    return n;
  };
  const int extraMs[] = {0, 3, 10, 25, 1, 40, 6, 15, 0, 60};
  int killed = 0;
  for (int round = 0; round < 10 && exrCount() < 10; ++round) {
    const size_t before = exrCount();
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd = "exec " AR_TOOLS_DIR "/ar-dump " + kBulge + kCommon + "--resume -o " + dir +
                              " >/dev/null 2>/dev/null </dev/null";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    bool exited = false;
    if (round == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // during set-up
    } else {
      while (!(exited = ::waitpid(pid, &status, WNOHANG) == pid) && exrCount() == before)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::this_thread::sleep_for(std::chrono::milliseconds(extraMs[round]));
    }
    if (!exited && ::waitpid(pid, &status, WNOHANG) == 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ++killed;
    }
    if (fs::exists(dir)) expectOnlyCompleteFrames(dir, "after kill round " + std::to_string(round));
  }
  EXPECT_GT(killed, 2) << "the runs finished before being killed: the test did not interrupt anything";

  const ToolResult r = shell(AR_TOOLS_DIR "/ar-dump " + kBulge + kCommon + "--resume -o " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto got = filesOf(dir);
  for (const auto& [name, bytes] : got) EXPECT_TRUE(expected.count(name)) << "unexpected file " << name;
  for (const auto& [name, bytes] : expected) {
    ASSERT_TRUE(got.count(name)) << "missing " << name;
    EXPECT_TRUE(got.at(name) == bytes) << name << " differs from the uninterrupted run";
  }
  fs::remove_all(ref);
  fs::remove_all(dir);
}
