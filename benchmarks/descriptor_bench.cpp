// Descriptor chain (SPEC.md sections 3-8) on the benchmark device: per-pass GPU times from the
// render graph's timestamps, at 1280x720 and 1920x1080, σ = 1, 2, 4, 8 and the LOD blend with
// 4 scales (1, 2, 4, 8; uniform σ(p) = 3). Only S is exported, as a host would use it, so the
// graph culls the export-only passes.
//
//   ar-bench --benchmark_filter=Descriptor --benchmark_counters_tabular=true
//
// Counters: total_ms (sum of the passes), then one per pass kind (summed over the scales).
// The context is standalone and without validation; the first recordings are discarded
// because lavapipe compiles each kernel at its first dispatch.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/graph/compiled_graph.hpp"
#include "engine/vk/transfer.hpp"
#include "passes/descriptor_chain.hpp"

namespace {

using namespace ar;

VulkanContext* benchContext() {
  static std::unique_ptr<VulkanContext> ctx = [] {
    StandaloneOptions o;
    o.validation = false;
    auto c = VulkanContext::createStandalone(o);
    if (!c) {
      std::fprintf(stderr, "descriptor_bench: %s\n", c.error().describe().c_str());
      return std::unique_ptr<VulkanContext>();
    }
    return std::move(*c);
  }();
  return ctx.get();
}

// A random-looking G-buffer: smooth normals and curvatures from a few waves, a mask with holes
// (a thresholded wave field plus random specks), background exactly 0 (the G-buffer contract).
struct HostGBuffer {
  std::vector<float> normal, curvature;  // RGBA each
};
HostGBuffer randomGBuffer(uint32_t w, uint32_t h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  float f[6][3];
  for (auto& wave : f) wave[0] = 0.02f + 0.1f * u(rng), wave[1] = 0.02f + 0.1f * u(rng), wave[2] = 6.283f * u(rng);
  HostGBuffer g{std::vector<float>(size_t{w} * h * 4, 0.0f), std::vector<float>(size_t{w} * h * 4, 0.0f)};
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      auto wave = [&](int i) { return std::sin(f[i][0] * x + f[i][1] * y + f[i][2]); };
      const bool covered = wave(0) + 0.5f * wave(1) > -0.6f && u(rng) > 0.002f;
      if (!covered) continue;
      const float nx = 0.6f * wave(2), ny = 0.6f * wave(3), nz = std::sqrt(1.0f - nx * nx - ny * ny);
      const float ka = 3.0f * wave(4) + 0.2f * (u(rng) - 0.5f), kb = 3.0f * wave(5);
      const size_t i = (size_t{y} * w + x) * 4;
      g.normal[i] = nx, g.normal[i + 1] = ny, g.normal[i + 2] = nz, g.normal[i + 3] = 1.0f;
      g.curvature[i] = std::max(ka, kb), g.curvature[i + 1] = std::min(ka, kb);
      g.curvature[i + 2] = 5.0f + 3.0f * u(rng), g.curvature[i + 3] = 1.0f;
    }
  return g;
}

Result<DeviceImage> upload(const VulkanContext& ctx, uint32_t w, uint32_t h, const std::vector<float>& texels) {
  auto img = DeviceImage::create(ctx, {VK_FORMAT_R32G32B32A32_SFLOAT, w, h, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
  if (!img) return img.error();
  AR_TRY(uploadImage(ctx, img->handle(), VK_FORMAT_R32G32B32A32_SFLOAT, w, h, texels.data(), texels.size() * 4,
                     externalStateOf(Access::StorageReadCompute)));
  return img;
}

// "CurvatureSmoothH[2]" → "CurvatureSmoothH": one counter per pass kind, summed over scales.
std::string passKind(const std::string& name) { return name.substr(0, name.find('[')); }

void BM_Descriptor(benchmark::State& state) {
  VulkanContext* ctx = benchContext();
  if (!ctx) {
    state.SkipWithError("no Vulkan device");
    return;
  }
  const uint32_t w = static_cast<uint32_t>(state.range(0)), h = static_cast<uint32_t>(state.range(1));
  DescriptorParams p;
  p.alphaMode = AlphaMode::Fixed;
  p.alpha = 2.0f;
  if (state.range(2) == 0) {
    p.lod = LodMode::Uniform;
    p.sigma = 3.0f;
  } else {
    p.sigma = static_cast<float>(state.range(2));
  }
  const HostGBuffer host = randomGBuffer(w, h, 1234u);
  auto normal = upload(*ctx, w, h, host.normal);
  auto curvature = upload(*ctx, w, h, host.curvature);
  auto chain = DescriptorChain::create(*ctx, p);
  if (!normal || !curvature || !chain) {
    state.SkipWithError("setup failed");
    return;
  }
  RenderGraph g(w, h);
  const ExternalState ready = externalStateOf(Access::StorageReadCompute);
  auto import = [&](const char* name, const DeviceImage& img) {
    return g.importImage(name, {img.handle(), img.view(), img.format(), w, h, img.info().usage, ready, ready});
  };
  GBufferImages gb;
  gb.normal = import("gbuffer.normal", *normal);
  gb.curvature = import("gbuffer.curvature", *curvature);
  auto images = (*chain)->addTo(g, gb);
  if (!images) {
    state.SkipWithError(images.error().describe().c_str());
    return;
  }
  g.markOutput(images->S);
  auto cg = CompiledGraph::compile(*ctx, std::move(g));
  if (!cg) {
    state.SkipWithError(cg.error().describe().c_str());
    return;
  }
  auto run = [&] { return ctx->submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }); };
  for (int i = 0; i < 2; ++i)  // warm-up: first dispatches compile the kernels
    if (!run()) {
      state.SkipWithError("recording failed");
      return;
    }
  std::map<std::string, double> perPass;
  double total = 0.0;
  for (auto _ : state) {
    if (!run()) {
      state.SkipWithError("recording failed");
      return;
    }
    auto t = (*cg)->timings();
    if (!t) {
      state.SkipWithError("no timings");
      return;
    }
    double sum = 0.0;
    for (const PassTiming& pt : *t) {
      perPass[passKind(pt.name)] += pt.milliseconds;
      sum += pt.milliseconds;
    }
    total += sum;
    state.SetIterationTime(sum / 1000.0);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["total_ms"] = total / n;
  for (const auto& [name, ms] : perPass) state.counters[name] = ms / n;
}

void descriptorArgs(benchmark::internal::Benchmark* b) {
  for (auto [w, h] : {std::pair{1280, 720}, std::pair{1920, 1080}})
    for (int sigma : {1, 2, 4, 8, 0}) b->Args({w, h, sigma});  // 0: LOD, 4 scales
  b->ArgNames({"w", "h", "sigma(0=LOD)"});
}

BENCHMARK(BM_Descriptor)->Apply(descriptorArgs)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);

} // namespace
