#include "tests/support/gpu_chain.hpp"

#include "engine/vk/transfer.hpp"

namespace ar::test {

const CompileOptions kPoison = [] {
  CompileOptions o;
  o.poisonImages = true;
  return o;
}();

Result<std::vector<float>> readOutput(const CompiledGraph& cg, ImageHandle h) {
  const VkExtent2D e = cg.extent(h);
  return readbackImageFloat(cg.context(), cg.image(h), cg.format(h), e.width, e.height,
                            externalStateOf(Access::TransferRead));
}

Result<ChainRun> buildChain(const VulkanContext& ctx, const ref::GBuffer& gb, const DescriptorParams& p,
                            const ref::ImageD* sigmaMap, bool exportLevels) {
  ChainRun run;
  auto chain = DescriptorChain::create(ctx, p);
  if (!chain) return chain.error();
  run.chain = std::move(*chain);
  auto up = uploadGBuffer(ctx, gb);
  if (!up) return up.error();
  run.upload = std::move(*up);
  RenderGraph g(static_cast<uint32_t>(gb.w), static_cast<uint32_t>(gb.h));
  const GBufferImages gi = run.upload.import(g);
  ImageHandle map;
  if (sigmaMap) {
    auto m = uploadFloatImage(ctx, VK_FORMAT_R32_SFLOAT, gb.w, gb.h, interleave({sigmaMap}, 1));
    if (!m) return m.error();
    run.sigmaMap = std::move(*m);
    map = run.sigmaMap.import(g, "sigmaMap");
  }
  auto images = run.chain->addTo(g, gi, map);
  if (!images) return images.error();
  run.images = *images;
  for (ImageHandle h : {images->smoothedCurvature, images->lambda, images->L, images->S, images->sigma}) g.markOutput(h);
  if (exportLevels) {
    for (const DescriptorLevelImages& li : images->levels) g.markOutput(li.S);
    if (images->lodTiles.valid()) g.markOutput(images->lodTiles);
  }
  auto cg = CompiledGraph::compile(ctx, std::move(g), kPoison);
  if (!cg) return cg.error();
  run.graph = std::move(*cg);
  return run;
}

Result<ChainOutputs> recordAndRead(const VulkanContext& ctx, ChainRun& run) {
  AR_TRY(ctx.submitAndWait([&](VkCommandBuffer cmd) { run.graph->record(cmd); }));
  ChainOutputs o;
  const DescriptorImages& im = run.images;
  std::vector<float>* dst[] = {&o.k, &o.lambda, &o.L, &o.S, &o.sigma};
  const ImageHandle src[] = {im.smoothedCurvature, im.lambda, im.L, im.S, im.sigma};
  for (int i = 0; i < 5; ++i) {
    auto r = readOutput(*run.graph, src[i]);
    if (!r) return r.error();
    *dst[i] = std::move(*r);
  }
  return o;
}

} // namespace ar::test
