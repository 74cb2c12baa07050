// The coverage skip (CoverageTilesPass, glsl/ar_coverage.glsl) changes no output: every path of
// the descriptor chain (exact, pyramid at levels 1–3, the LOD blend with either filter; every
// channel exported, and S alone, which runs the lean kernels) gives the same bits with the
// chain's own coverage tiles as with an all-covered tile image, which makes every kernel run
// every sample. On objects on an empty background, with garbage under mask 0, so that most
// tiles are skipped and the windows that do meet the objects end at every distance from them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "passes/descriptor_chain.hpp"
#include "tests/support/gpu_chain.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/gpu_gbuffer.hpp"
#include "tests/support/random_gbuffer.hpp"
#include "tests/support/reference.hpp"

namespace ar {
namespace {

using test::GpuTest;

// The chain of `p` on `gb`, exporting k̂*, λ, L, S and every level's S (or S alone), with the
// chain's coverage tiles or an all-covered override; the exported images read back.
Result<std::vector<std::vector<float>>> runChain(const VulkanContext& ctx, const ref::GBuffer& gb, const DescriptorParams& p,
                                                 bool onlyS, bool allCovered) {
  auto chain = DescriptorChain::create(ctx, p);
  if (!chain) return chain.error();
  auto up = test::uploadGBuffer(ctx, gb);
  if (!up) return up.error();
  RenderGraph g(static_cast<uint32_t>(gb.w), static_cast<uint32_t>(gb.h));
  const GBufferImages gi = up->import(g);
  test::UploadedImage everything;
  ImageHandle coverage;
  if (allCovered) {
    const int tw = (gb.w + 7) / 8, th = (gb.h + 7) / 8;
    auto u = test::uploadFloatImage(ctx, VK_FORMAT_R32_SFLOAT, tw, th, std::vector<float>(static_cast<size_t>(tw * th), 1.0f));
    if (!u) return u.error();
    everything = std::move(*u);
    coverage = everything.import(g, "allCovered");
  }
  auto images = (*chain)->addTo(g, gi, {}, coverage);
  if (!images) return images.error();
  std::vector<ImageHandle> outs = {images->S};
  if (!onlyS) {
    outs.insert(outs.end(), {images->smoothedCurvature, images->lambda, images->L});
    for (const DescriptorLevelImages& li : images->levels) outs.push_back(li.S);
  }
  for (ImageHandle h : outs) g.markOutput(h);
  auto cg = CompiledGraph::compile(ctx, std::move(g), test::kPoison);
  if (!cg) return cg.error();
  AR_TRY(ctx.submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  std::vector<std::vector<float>> read;
  for (ImageHandle h : outs) {
    auto r = test::readOutput(**cg, h);
    if (!r) return r.error();
    read.push_back(std::move(*r));
  }
  return read;
}

ref::GBuffer objectsOnEmptyBackground(uint32_t seed) {
  test::RandomGBufferOptions o;
  o.garbageBackground = true;
  return test::coveredOnly(test::contractGBuffer(test::randomGBuffer(150, 97, seed, o), true), [](int x, int y) {
    return (x - 50) * (x - 50) + (y - 45) * (y - 45) < 16 * 16  // a disc
           || (x >= 138 && y >= 30 && y < 41)                    // a bar at the right edge
           || (x == 71 && y == 90) || (x == 3 && y == 2) || (x == 149 && y == 96) || (x == 100 && y == 10);  // pixels
  });
}

void expectSameBits(const VulkanContext& ctx, const ref::GBuffer& gb, const DescriptorParams& p) {
  for (bool onlyS : {false, true}) {
    SCOPED_TRACE(onlyS ? "S alone (lean kernels)" : "every channel");
    auto skipped = runChain(ctx, gb, p, onlyS, false);
    AR_ASSERT_OK(skipped);
    auto full = runChain(ctx, gb, p, onlyS, true);
    AR_ASSERT_OK(full);
    ASSERT_EQ(skipped->size(), full->size());
    for (size_t i = 0; i < skipped->size(); ++i) {
      const std::vector<float>&a = (*skipped)[i], &b = (*full)[i];
      ASSERT_EQ(a.size(), b.size());
      size_t differ = 0, nonFinite = 0;
      for (size_t j = 0; j < a.size(); ++j) {
        differ += std::memcmp(&a[j], &b[j], sizeof(float)) != 0;
        nonFinite += !std::isfinite(a[j]);
      }
      EXPECT_EQ(differ, 0u) << "export " << i << ": values that differ in their bits";
      // With LOD a level's own S leaves the tiles no blend reads unwritten, by design.
      const bool levelOfLod = p.lod != LodMode::Off && i >= 4;
      if (!levelOfLod) {
        EXPECT_EQ(nonFinite, 0u) << "export " << i << ": unwritten (poisoned) values";
      }
    }
  }
}

DescriptorParams baseParams() {
  DescriptorParams p;
  p.alphaMode = AlphaMode::Fixed;
  p.alpha = 2.0f;
  return p;
}

TEST_F(GpuTest, CoverageSkipChangesNoBitOfTheExactPath) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const ref::GBuffer gb = objectsOnEmptyBackground(seed);
  for (float sigma : {1.0f, 3.0f}) {
    SCOPED_TRACE("sigma " + std::to_string(sigma));
    DescriptorParams p = baseParams();
    p.sigma = sigma;
    expectSameBits(ctx(), gb, p);
  }
}

TEST_F(GpuTest, CoverageSkipChangesNoBitOfThePyramidPath) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const ref::GBuffer gb = objectsOnEmptyBackground(seed);
  for (float sigma : {4.0f, 8.0f, 16.0f}) {  // levels 1, 2 and 3
    SCOPED_TRACE("sigma " + std::to_string(sigma));
    DescriptorParams p = baseParams();
    p.sigma = sigma;
    p.filter = FilterMode::Pyramid;
    expectSameBits(ctx(), gb, p);
  }
}

TEST_F(GpuTest, CoverageSkipChangesNoBitOfTheLodBlend) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const ref::GBuffer gb = objectsOnEmptyBackground(seed);
  for (FilterMode filter : {FilterMode::Exact, FilterMode::Pyramid}) {
    DescriptorParams p = baseParams();
    p.filter = filter;
    p.lod = LodMode::Focus;
    p.focusX = 60.0f;
    p.focusY = 40.0f;
    p.focusRadius = 50.0f;
    SCOPED_TRACE(std::string("focus, ") + filterModeName(filter));
    expectSameBits(ctx(), gb, p);
    p.lod = LodMode::Uniform;
    p.sigma = 5.0f;
    SCOPED_TRACE("uniform");
    expectSameBits(ctx(), gb, p);
  }
}

} // namespace
} // namespace ar
