// ar-dump end to end: good runs write predictable, complete files; every kind of bad input
// gets one clear line on stderr, a non-zero exit and no output file.
#include <gtest/gtest.h>

#include "support/sanitizer_check.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/image/exr_writer.hpp"
#include "engine/image/image_io.hpp"

namespace fs = std::filesystem;

namespace {

struct ToolRun {
  int exitCode = -1;
  std::string err, out;
};

std::string tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("ar-dump-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

ToolRun runDump(const std::string& args, const std::string& env = "") {
  const std::string base = tempDir("capture");
  fs::create_directories(base);
  const std::string outFile = base + "/stdout", errFile = base + "/stderr";
  const std::string cmd = env + " " AR_TOOLS_DIR "/ar-dump " + args + " >" + outFile + " 2>" + errFile + " </dev/null";
  const int status = std::system(cmd.c_str());
  ToolRun r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  r.out = slurp(outFile);
  r.err = slurp(errFile);
  fs::remove_all(base);
  expectNoSanitizerReport(r.err, r.exitCode);
  return r;
}

size_t filesIn(const std::string& dir) {
  if (!fs::exists(dir)) return 0;
  size_t n = 0;
  for (auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

TEST(ArDump, DefaultSceneWritesEveryChannelAndStyle) {
  const std::string dir = tempDir("default");
  const ToolRun r = runDump("-o " + dir + " --width 96 --height 64 --validation");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("[vulkan]"), std::string::npos) << "validation message: " << r.err;
  auto frame = ar::readExrFrame(dir + "/frame_0000.exr");
  ASSERT_TRUE(frame.ok()) << frame.error().describe();
  EXPECT_EQ(frame->width, 96u);
  EXPECT_EQ(frame->height, 64u);
  for (const char* c : {"N.X", "N.Y", "N.Z", "mask", "depth", "k1", "k2", "k1s", "k2s", "lambda", "L", "S.X", "S.Y",
                        "sigma", "relief", "cel.R", "cartoon.G", "minimal.B", "exaggerated.R", "descriptor.B"})
    EXPECT_NE(frame->channel(c), nullptr) << c;
  for (const char* a : {"ar.sigma", "ar.alpha", "ar.alphaL", "ar.gamma", "ar.beta", "ar.epsilon", "ar.B", "ar.lod",
                        "ar.sigmaMin", "ar.sigmaMax", "ar.scales", "ar.arm", "ar.light", "ar.view", "ar.projection",
                        "ar.version"})
    EXPECT_NE(frame->attribute(a), nullptr) << a;
  // The scene covers part of the image, and S stays inside the unit disc.
  const auto* mask = frame->channel("mask");
  const auto* sx = frame->channel("S.X");
  const auto* sy = frame->channel("S.Y");
  ASSERT_TRUE(mask && sx && sy);
  size_t covered = 0;
  for (size_t i = 0; i < mask->data.size(); ++i) {
    covered += mask->data[i] > 0.5f;
    EXPECT_LE(sx->data[i] * sx->data[i] + sy->data[i] * sy->data[i], 1.0f + 1e-5f);
  }
  EXPECT_GT(covered, mask->data.size() / 10);
  EXPECT_LT(covered, mask->data.size());
  for (const char* s : {"cel", "cartoon", "minimal", "exaggerated", "descriptor"}) {
    auto png = ar::loadImage(dir + "/frame_0000_" + s + ".png");
    ASSERT_TRUE(png.ok()) << s << ": " << png.error().describe();
    EXPECT_EQ(png->width, 96u);
  }
  EXPECT_EQ(filesIn(dir), 6u) << "one EXR and five PNGs, no temporary files";
  EXPECT_NE(r.out.find("1 frame"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(ArDump, TurntableChannelsAndStylesSelectWhatIsWritten) {
  const std::string dir = tempDir("turntable");
  const ToolRun r = runDump("-o " + dir + " --width 48 --height 32 --frames 3 --turntable 90 --style cel,minimal "
                        "--channels S.X,S.Y,mask --sigma 1.5 --lod focus --focus 10,10 --focus-radius 20");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (int f = 0; f < 3; ++f) {
    char name[64];
    std::snprintf(name, sizeof(name), "%s/frame_%04d.exr", dir.c_str(), f);
    auto frame = ar::readExrFrame(name);
    ASSERT_TRUE(frame.ok()) << name;
    EXPECT_EQ(frame->channels.size(), 3u);
    EXPECT_NE(frame->channel("S.X"), nullptr);
    EXPECT_EQ(frame->channel("k1"), nullptr);
    const auto* lod = frame->attribute("ar.lod");
    ASSERT_NE(lod, nullptr);
    EXPECT_EQ(std::get<std::string>(lod->value), "focus");
    std::snprintf(name, sizeof(name), "%s/frame_%04d_minimal.png", dir.c_str(), f);
    EXPECT_TRUE(fs::exists(name));
  }
  EXPECT_EQ(filesIn(dir), 9u);
  // Not a terminal: one plain progress line per frame.
  size_t lines = 0;
  for (size_t p = r.err.find("frame "); p != std::string::npos; p = r.err.find("frame ", p + 1)) ++lines;
  EXPECT_EQ(lines, 3u) << r.err;
  fs::remove_all(dir);
}

// The writers' speed options change how the files are compressed, never what they hold, and
// the run reports where a frame's time went.
TEST(ArDump, CompressionChoicesKeepTheDataAndTheStageBreakdownIsPrinted) {
  std::vector<ar::ExrFrame> frames;
  std::vector<std::string> pngs;
  for (const char* opts : {"--exr-compression zip --exr-zip-level 9 --png-compression 9 --threads 0",
                           "--exr-compression piz --png-compression 0 --threads 2",
                           "--exr-compression none --png-compression 1"}) {
    const std::string dir = tempDir("compression");
    const ToolRun r = runDump("-o " + dir + " --width 40 --height 24 --style cel " + opts);
    ASSERT_EQ(r.exitCode, 0) << opts << ": " << r.err;
    EXPECT_NE(r.out.find("ar-dump: per frame: render "), std::string::npos) << r.out;
    for (const char* stage : {"readback ", "waiting for the writer ", "PNG ", "EXR "}) EXPECT_NE(r.out.find(stage), std::string::npos) << r.out;
    auto f = ar::readExrFrame(dir + "/frame_0000.exr");
    ASSERT_TRUE(f) << f.error().describe();
    frames.push_back(std::move(*f));
    auto png = ar::loadImage(dir + "/frame_0000_cel.png");
    ASSERT_TRUE(png) << png.error().describe();
    pngs.emplace_back(reinterpret_cast<const char*>(png->pixels.data()), png->pixels.size() * sizeof(float));
    fs::remove_all(dir);
  }
  EXPECT_EQ(frames[0].compression, ar::ExrCompression::Zip);
  EXPECT_EQ(frames[1].compression, ar::ExrCompression::Piz);
  EXPECT_EQ(frames[2].compression, ar::ExrCompression::None);
  for (size_t k = 1; k < frames.size(); ++k) {
    ASSERT_EQ(frames[k].channels.size(), frames[0].channels.size());
    for (size_t c = 0; c < frames[0].channels.size(); ++c) {
      EXPECT_EQ(frames[k].channels[c].name, frames[0].channels[c].name);
      EXPECT_EQ(frames[k].channels[c].data, frames[0].channels[c].data) << frames[0].channels[c].name << ": lossless";
    }
    EXPECT_EQ(pngs[k], pngs[0]) << "PNG " << k << ": same pixels at every zlib level";
  }
}

// The pyramid fast mode on real meshes, through the tool: the EXR says which filtering made
// it, and S stays within the mode's budget (max |ΔS| ≤ 0.01) of the exact frame.
TEST(ArDump, PyramidFilterStaysWithinItsBudgetOnRealMeshes) {
  for (const char* mesh : {"meshes/stanford-bunny.obj", "meshes/fandisk.obj", "gltf/suzanne.gltf"}) {
    for (const char* sigma : {"4", "8", "16"}) {
      std::vector<ar::ExrFrame> frames;
      for (const char* filter : {"exact", "pyramid"}) {
        const std::string dir = tempDir("pyramid");
        const ToolRun r = runDump(std::string(AR_SHARED_DATA_DIR) + "/" + mesh + " -o " + dir +
                                  " --width 200 --height 150 --style cel --channels S.X,S.Y,mask --sigma " + sigma +
                                  " --filter " + filter);
        ASSERT_EQ(r.exitCode, 0) << mesh << " " << filter << ": " << r.err;
        auto f = ar::readExrFrame(dir + "/frame_0000.exr");
        ASSERT_TRUE(f) << f.error().describe();
        const ar::ExrAttribute* a = f->attribute("ar.filter");
        ASSERT_NE(a, nullptr);
        EXPECT_EQ(std::get<std::string>(a->value), filter);
        const ar::ExrAttribute* m = f->attribute("ar.pyramidMinSigma");
        ASSERT_NE(m, nullptr);
        EXPECT_EQ(std::get<float>(m->value), 2.0f);
        frames.push_back(std::move(*f));
        fs::remove_all(dir);
      }
      double worst = 0.0, covered = 0.0;
      for (const char* c : {"S.X", "S.Y"}) {
        const ar::ExrChannel *e = frames[0].channel(c), *p = frames[1].channel(c);
        ASSERT_TRUE(e && p);
        for (size_t i = 0; i < e->data.size(); ++i) {
          ASSERT_TRUE(std::isfinite(p->data[i])) << c << " " << i;
          worst = std::max(worst, double(std::abs(e->data[i] - p->data[i])));
        }
      }
      for (float m : frames[0].channel("mask")->data) covered += m;
      std::printf("%s sigma %s: pyramid vs exact max |dS| %.4f (%g covered pixels)\n", mesh, sigma, worst, covered);
      EXPECT_GT(covered, 1000.0) << mesh;
      EXPECT_LE(worst, 0.01) << mesh << " sigma " << sigma;
    }
  }
  // A filter name that does not exist is refused before anything is rendered.
  const std::string dir = tempDir("pyramid-bad");
  const ToolRun bad = runDump("-o " + dir + " --width 40 --height 24 --filter fast");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("filter"), std::string::npos) << bad.err;
  EXPECT_EQ(filesIn(dir), 0u);
  const ToolRun low = runDump("-o " + dir + " --width 40 --height 24 --filter pyramid --pyramid-min-sigma 1");
  EXPECT_EQ(low.exitCode, 2);
  EXPECT_NE(low.err.find("pyramidMinSigma"), std::string::npos) << low.err;
  EXPECT_EQ(filesIn(dir), 0u);
}

TEST(ArDump, ExportsBuiltinTextures) {
  const std::string dir = tempDir("textures");
  const ToolRun r = runDump("--export-textures -o " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* n : {"arm-nonplanar.png", "arm-convex.png", "arm-convex-concave.png", "arm-three-tone.png",
                        "arm-no-planes-no-saddles.png"})
    EXPECT_TRUE(fs::exists(dir + "/" + n)) << n;
  fs::remove_all(dir);
}

std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= bytes[i + 2];
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

// A tetrahedron and a camera node 5 units up +Z looking down -Z: ar-dump must use the file's
// camera, so the EXR's view matrix is the inverse of the camera node's transform.
TEST(ArDump, UsesTheGltfCamera) {
  const float pos[] = {0, 0, 1, 1, 0, -1, -1, 1, -1, -1, -1, -1};
  const uint16_t idx[] = {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2};
  std::vector<uint8_t> buf(sizeof(pos) + sizeof(idx));
  std::memcpy(buf.data(), pos, sizeof(pos));
  std::memcpy(buf.data() + sizeof(pos), idx, sizeof(idx));
  const std::string gltf = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
    "nodes":[{"mesh":0},{"camera":0,"translation":[0,0,5]}],
    "cameras":[{"type":"perspective","perspective":{"yfov":0.8,"znear":0.1,"zfar":50}}],
    "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
    "buffers":[{"byteLength":72,"uri":"data:application/octet-stream;base64,)" + base64(buf) + R"("}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":24}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,-1],"max":[1,1,1]},
                 {"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}]})";
  const std::string file = (fs::temp_directory_path() / ("ar-dump-camera-" + std::to_string(::getpid()) + ".gltf")).string();
  std::ofstream(file) << gltf;
  const std::string dir = tempDir("gltf-camera");
  const ToolRun r = runDump(file + " -o " + dir + " --width 32 --height 32 --style cel --channels mask");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto frame = ar::readExrFrame(dir + "/frame_0000.exr");
  ASSERT_TRUE(frame.ok());
  const auto* view = frame->attribute("ar.view");
  ASSERT_NE(view, nullptr);
  const glm::mat4 v = std::get<glm::mat4>(view->value);
  EXPECT_NEAR(v[3][2], -5.0f, 1e-5f) << "translation of the inverse camera transform";
  EXPECT_NEAR(v[0][0], 1.0f, 1e-5f);
  // The tetrahedron sits in front of that camera: some pixels are covered.
  const auto* mask = frame->channel("mask");
  ASSERT_NE(mask, nullptr);
  EXPECT_GT(*std::max_element(mask->data.begin(), mask->data.end()), 0.5f);
  fs::remove_all(dir);
  fs::remove(file);
}

struct BadCase {
  const char* name;
  std::string args;
  std::string env;
  const char* expect;  // a fragment of the one-line message
};

class ArDumpBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ArDumpBadInput, FailsCleanlyWithNoOutput) {
  const BadCase& c = GetParam();
  const std::string dir = tempDir(std::string("bad-") + c.name);
  std::string args = c.args;
  for (size_t p; (p = args.find("$OUT")) != std::string::npos;) args.replace(p, 4, dir);
  for (size_t p; (p = args.find("$TMP")) != std::string::npos;) args.replace(p, 4, fs::temp_directory_path().string());
  const ToolRun r = runDump(args, c.env);
  EXPECT_NE(r.exitCode, 0) << c.name;
  EXPECT_LT(r.exitCode, 128) << c.name << ": crashed";
  EXPECT_NE(r.err.find("ar-dump: error: "), std::string::npos) << c.name << ": " << r.err;
  EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": expected '" << c.expect << "' in: " << r.err;
  size_t errorLines = 0;
  for (size_t p = r.err.find("error:"); p != std::string::npos; p = r.err.find("error:", p + 1)) ++errorLines;
  EXPECT_EQ(errorLines, 1u) << r.err;
  EXPECT_EQ(filesIn(dir), 0u) << c.name << ": left files behind";
  fs::remove_all(dir);
}

// The bad inputs are written when the test cases are instantiated, that is in every process of
// the suite (ctest runs each test in its own): into one fixed folder, under fixed names, each
// replaced atomically, so that runs neither race nor leave a file per process behind.
std::string writeFile(const std::string& name, const std::string& content) {
  const fs::path dir = fs::temp_directory_path() / "ar-dump-test-inputs";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path p = dir / name;
  const fs::path tmp = dir / (name + ".tmp-" + std::to_string(::getpid()));
  std::ofstream(tmp) << content;
  fs::rename(tmp, p, ec);
  return p.string();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ArDumpBadInput,
    ::testing::Values(
        BadCase{"missing_mesh", "/nonexistent/mesh.obj -o $OUT", "", "nonexistent"},
        BadCase{"malformed_mesh", writeFile("bad.obj", "v 1 2\nf 1 2 x\nthis is not obj\n") + " -o $OUT", "", "bad.obj"},
        BadCase{"empty_mesh", writeFile("empty.obj", "# nothing\n") + " -o $OUT", "", "empty.obj"},
        BadCase{"degenerate_mesh", writeFile("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n") + " -o $OUT", "", "flat.obj"},
        BadCase{"unknown_style", "-o $OUT --style watercolor", "", "watercolor"},
        BadCase{"unknown_arm", "-o $OUT --arm no-such-arm", "", "no-such-arm"},
        // A 261 KB PNG of 16384x16384: refused from its header, not decoded (5.3 GB) and uploaded.
        BadCase{"oversized_arm", std::string("-o $OUT --arm ") + AR_TEST_DATA_DIR + "/fuzz/png/16384x16384-gray.png", "", "4096x4096"},
        BadCase{"sigma_out_of_range", "-o $OUT --sigma 100", "", "sigma"},
        BadCase{"lossy_exr_compression", "-o $OUT --exr-compression dwaa", "", "none, rle, zips, zip, piz"},
        BadCase{"exr_zip_level", "-o $OUT --exr-zip-level 0", "", "--exr-zip-level 0"},
        BadCase{"png_level", "-o $OUT --png-compression 12", "", "--png-compression 12"},
        BadCase{"writer_threads", "-o $OUT --threads -3", "", "--threads -3"},
        BadCase{"negative_alpha", "-o $OUT --alpha -1", "", "alpha"},
        BadCase{"alpha_not_a_number", "-o $OUT --alpha lots", "", "alpha"},
        BadCase{"bad_light", "-o $OUT --light 1,2", "", "--light"},
        BadCase{"zero_light", "-o $OUT --light 0,0,0", "", "light"},
        BadCase{"bad_lod", "-o $OUT --lod sometimes", "", "sometimes"},
        BadCase{"map_without_file", "-o $OUT --lod map", "", "--sigma-map"},
        BadCase{"missing_sigma_map", "-o $OUT --lod map --sigma-map /nonexistent.png", "", "nonexistent"},
        BadCase{"tiny_resolution", "-o $OUT --width 0 --height 10", "", "resolution"},
        BadCase{"absurd_resolution", "-o $OUT --width 100000 --height 100000", "", "resolution"},
        BadCase{"beyond_device_memory", "-o $OUT --width 16384 --height 16384", "", "memory"},
        BadCase{"unknown_channel", "-o $OUT --channels S.X,bogus", "", "bogus"},
        BadCase{"unknown_option", "-o $OUT --frobnicate", "", "frobnicate"},
        BadCase{"bad_elevation", "-o $OUT --elevation 95", "", "elevation"},
        BadCase{"gltf_camera_missing", "-o $OUT --camera gltf", "", "no camera"},
        BadCase{"unwritable_output", "-o " + writeFile("plainfile", "x") + "/sub", "", "output folder"},
        BadCase{"no_vulkan_device", "-o $OUT --width 32 --height 32", "VK_ICD_FILENAMES=/nonexistent.json", "Vulkan"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

} // namespace
