// The automatic αL of SPEC section 6 (`--alpha-l auto`): the stated percentile of
// λ_n = σ^(2γ)·λ over the covered pixels of the first frame, held for the whole sequence.
#include <gtest/gtest.h>

#include <fstream>

#include "support/sanitizer_check.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/image/exr_writer.hpp"
#include "engine/vk/transfer.hpp"
#include "passes/descriptor_chain.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/gpu_gbuffer.hpp"
#include "tests/support/random_gbuffer.hpp"
#include "tests/support/reference.hpp"

namespace fs = std::filesystem;

namespace ar {
namespace {

// An independent percentile (nearest order statistics by nth_element, then the linear
// interpolation between them that autoAlphaL documents).
double percentileOf(std::vector<double> v, double p) {
  const double pos = p / 100.0 * double(v.size() - 1);
  const size_t lo = size_t(std::floor(pos));
  std::nth_element(v.begin(), v.begin() + lo, v.end());
  const double a = v[lo];
  if (lo + 1 >= v.size()) return a;
  const double b = *std::min_element(v.begin() + lo + 1, v.end());
  return a + (pos - double(lo)) * (b - a);
}

TEST(AutoAlphaL, IsTheStatedPercentileOfKnownLambdaOverCoveredPixels) {
  // 1000 covered pixels with λ = 1..1000 (shuffled), 500 background pixels with huge λ that
  // must not count. λ_n = σ^(2γ)·λ with σ = 2, γ = 1: a factor 4.
  std::vector<float> lambda, mask;
  for (int i = 1; i <= 1000; ++i) {
    lambda.push_back(float(i));
    mask.push_back(1.0f);
  }
  for (int i = 0; i < 500; ++i) {
    lambda.push_back(1e5f);
    mask.push_back(0.0f);
  }
  std::mt19937 rng(3);
  std::vector<size_t> order(lambda.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<float> l2(lambda.size()), m2(mask.size());
  for (size_t i = 0; i < order.size(); ++i) {
    l2[i] = lambda[order[i]];
    m2[i] = mask[order[i]];
  }
  // Position p/100·(n − 1) in the sorted values 1..1000: value 1 + p/100·999.
  for (float p : {50.0f, 85.0f, 90.0f, 100.0f}) {
    auto a = autoAlphaL(l2, m2, 2.0f, 1.0f, p);
    ASSERT_TRUE(a) << a.error().describe();
    EXPECT_NEAR(*a, 4.0 * (1.0 + p / 100.0 * 999.0), 1e-3) << "percentile " << p;
  }
  // γ = 0: no normalization; γ = 0.5: a factor σ.
  EXPECT_NEAR(*autoAlphaL(l2, m2, 2.0f, 0.0f, 50.0f), 500.5, 1e-3);
  EXPECT_NEAR(*autoAlphaL(l2, m2, 2.0f, 0.5f, 50.0f), 1001.0, 1e-3);
  // Bad input: sizes, percentile, nothing covered, a frame whose normals do not vary.
  EXPECT_FALSE(autoAlphaL(l2, std::vector<float>(3, 1.0f), 2.0f, 1.0f, 50.0f));
  EXPECT_FALSE(autoAlphaL(l2, m2, 2.0f, 1.0f, 0.0f));
  EXPECT_FALSE(autoAlphaL(l2, m2, 2.0f, 1.0f, 101.0f));
  EXPECT_FALSE(autoAlphaL(l2, std::vector<float>(l2.size(), 0.0f), 2.0f, 1.0f, 50.0f));
  EXPECT_FALSE(autoAlphaL(std::vector<float>(10, 0.0f), std::vector<float>(10, 1.0f), 2.0f, 1.0f, 50.0f));
}

TEST(AutoAlphaL, ParamsDefaultAndValidation) {
  DescriptorParams p;
  EXPECT_EQ(p.alphaLMode, AlphaMode::Auto);
  EXPECT_EQ(p.alphaLPercentile, 85.0f);
  EXPECT_TRUE(validate(p));
  p.alphaLPercentile = 0.0f;
  auto r = validate(p);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("alphaLPercentile"), std::string::npos) << r.error().message;
  p.alphaLPercentile = 85.0f;
  p.alphaLMode = static_cast<AlphaMode>(5);
  EXPECT_FALSE(validate(p));
}

class AutoAlphaLGpu : public test::GpuTest {};

// On a synthetic G-buffer the λ the GPU chain computes gives, through autoAlphaL, the stated
// percentile of the double-precision reference λ_n.
TEST_F(AutoAlphaLGpu, GpuLambdaGivesThePercentileOfTheReferenceLambda) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 64, H = 48;
  const ref::GBuffer gb = test::contractGBuffer(test::randomGBuffer(W, H, seed));
  DescriptorParams p;
  p.alphaMode = AlphaMode::Fixed;
  p.alpha = 2.0f;
  p.sigma = 2.0f;
  auto chain = DescriptorChain::create(ctx(), p);
  AR_ASSERT_OK(chain);
  auto up = test::uploadGBuffer(ctx(), gb);
  AR_ASSERT_OK(up);
  RenderGraph g(W, H);
  auto images = (*chain)->addTo(g, up->import(g), ImageHandle{});
  AR_ASSERT_OK(images);
  g.markOutput(images->lambda);
  auto cg = CompiledGraph::compile(ctx(), std::move(g));
  AR_ASSERT_OK(cg);
  AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  const VkExtent2D e = (*cg)->extent(images->lambda);
  auto lambda = readbackImageFloat(ctx(), (*cg)->image(images->lambda), (*cg)->format(images->lambda), e.width,
                                   e.height, externalStateOf(Access::TransferRead));
  AR_ASSERT_OK(lambda);
  std::vector<float> mask(size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) mask[size_t(y) * W + x] = float(gb.mask.at(x, y));

  const ref::ScaleChannels want = ref::descriptorAtScale(gb, p, p.sigma);
  std::vector<double> wantN;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (gb.mask.at(x, y) > 0.5) wantN.push_back(double(p.sigma) * p.sigma * want.lambda.at(x, y));
  ASSERT_GT(wantN.size(), size_t(W * H / 4));
  for (float pct : {50.0f, 85.0f, 99.0f}) {
    auto a = autoAlphaL(*lambda, mask, p.sigma, p.gamma, pct);
    AR_ASSERT_OK(a);
    const double expected = percentileOf(wantN, pct);
    EXPECT_NEAR(*a, expected, 1e-4 * expected) << "percentile " << pct;
  }
}

// --- ar-dump: one value for the whole sequence -----------------------------------------

int runDump(const std::string& args, std::string* err = nullptr) {
  const std::string log = (fs::temp_directory_path() / ("ar-alphaL-" + std::to_string(::getpid()) + ".log")).string();
  const int status = std::system((AR_TOOLS_DIR "/ar-dump " + args + " >/dev/null 2>" + log + " </dev/null").c_str());
  std::ifstream f(log);
  const std::string text((std::istreambuf_iterator<char>(f)), {});
  if (err) *err = text;
  fs::remove(log);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  expectNoSanitizerReport(text, code);
  return code;
}

float floatAttr(const ExrFrame& f, const char* name) {
  const ExrAttribute* a = f.attribute(name);
  return a && std::holds_alternative<float>(a->value) ? std::get<float>(a->value) : std::nanf("");
}

TEST(AutoAlphaLDump, OneValueOverA36FrameTurntableIsTheFirstFramesPercentile) {
  const std::string mesh = std::string(AR_SHARED_DATA_DIR) + "/meshes/cow.obj";
  ASSERT_TRUE(fs::exists(mesh)) << "test data missing: " << mesh;
  const fs::path dir = fs::temp_directory_path() / ("ar-alphaL-turntable-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::string err;
  ASSERT_EQ(runDump(mesh + " -o " + dir.string() +
                        " --frames 36 --width 48 --height 40 --style descriptor --channels lambda,mask --elevation 40",
                    &err),
            0)
      << err;
  std::vector<float> values, ownPercentile;
  for (int f = 0; f < 36; ++f) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%04d.exr", f);
    auto frame = readExrFrame((dir / name).string());
    ASSERT_TRUE(frame.ok()) << name << ": " << frame.error().describe();
    const ExrAttribute* mode = frame->attribute("ar.alphaLMode");
    ASSERT_TRUE(mode && std::holds_alternative<std::string>(mode->value));
    EXPECT_EQ(std::get<std::string>(mode->value), "auto");
    EXPECT_EQ(floatAttr(*frame, "ar.alphaLPercentile"), 85.0f);
    values.push_back(floatAttr(*frame, "ar.alphaL"));
    const ExrChannel *lam = frame->channel("lambda"), *mask = frame->channel("mask");
    ASSERT_TRUE(lam && mask);
    auto own = autoAlphaL(lam->data, mask->data, floatAttr(*frame, "ar.sigma"), floatAttr(*frame, "ar.gamma"), 85.0f);
    AR_ASSERT_OK(own);
    ownPercentile.push_back(*own);
  }
  for (float v : values) EXPECT_EQ(v, values.front()) << "alphaL changed during the sequence";
  EXPECT_GT(values.front(), 0.0f);
  // It is the first frame's percentile (the probe render and frame 0 are the same math)...
  EXPECT_NEAR(values.front(), ownPercentile.front(), 1e-5 * ownPercentile.front());
  // ...and held: the turntable's own per-frame percentiles do vary, so a per-frame value
  // would have shown up above.
  const auto [lo, hi] = std::minmax_element(ownPercentile.begin(), ownPercentile.end());
  EXPECT_GT(*hi / *lo, 1.05) << "the turntable does not change the lambda distribution; the test proves nothing";
  fs::remove_all(dir);

  // A fixed value is written as given; a bad one is one clear error and no file.
  const fs::path fixedDir = dir.string() + "-fixed";
  ASSERT_EQ(runDump(mesh + " -o " + fixedDir.string() + " --width 32 --height 32 --style descriptor --alpha-l 0.25"), 0);
  auto fixed = readExrFrame((fixedDir / "frame_0000.exr").string());
  ASSERT_TRUE(fixed.ok());
  EXPECT_EQ(floatAttr(*fixed, "ar.alphaL"), 0.25f);
  fs::remove_all(fixedDir);
  const fs::path badDir = dir.string() + "-bad";
  err.clear();
  EXPECT_EQ(runDump(mesh + " -o " + badDir.string() + " --alpha-l often", &err), 2);
  EXPECT_NE(err.find("--alpha-l"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(badDir));
  err.clear();
  EXPECT_EQ(runDump(mesh + " -o " + badDir.string() + " --alpha-l-percentile 0", &err), 2);
  EXPECT_NE(err.find("alphaLPercentile"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(badDir));
}

} // namespace
} // namespace ar
