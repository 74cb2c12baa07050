#include "passes/coverage_tiles_pass.hpp"

#include "passes/compute_pass.hpp"
#include "passes/lod_blend_pass.hpp"

namespace ar {

Result<std::unique_ptr<CoverageTilesPass>> CoverageTilesPass::create(const VulkanContext& ctx) {
  std::unique_ptr<CoverageTilesPass> pass(new CoverageTilesPass());
  constexpr VkDescriptorType I = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  constexpr VkDescriptorType bindings[] = {I, I};
  auto k = ComputeKernel::create(ctx, "coverage_tiles.comp", bindings, 0, {});
  if (!k) return k.error();
  pass->kernel_ = std::move(*k);
  return pass;
}

ImageHandle CoverageTilesPass::addTo(RenderGraph& graph, ImageHandle curvature) {
  const ImageHandle tiles =
      graph.createImage("coverageTiles", {VK_FORMAT_R32_SFLOAT, lodTileCount(graph.width()), lodTileCount(graph.height())});
  addComputePass(graph, "CoverageTiles", kernel_,
                 {KernelBinding::reads(0, curvature), KernelBinding::writes(1, tiles)},
                 {tiles});
  return tiles;
}

} // namespace ar
