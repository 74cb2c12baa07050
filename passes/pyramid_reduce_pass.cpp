#include "passes/pyramid_reduce_pass.hpp"

#include <algorithm>

#include "passes/compute_pass.hpp"
#include "passes/gaussian_taps.hpp"
#include "passes/pyramid_taps.hpp"

namespace ar {

Result<std::unique_ptr<PyramidReducePass>> PyramidReducePass::create(const VulkanContext& ctx,
                                                                     const DescriptorParams& params) {
  std::unique_ptr<PyramidReducePass> pass(new PyramidReducePass());
  AR_TRY(pass->setParams(params));
  constexpr VkDescriptorType I = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  constexpr VkDescriptorType bindings[] = {I, I, I, I, I};
  auto g = ComputeKernel::create(ctx, "pyramid_reduce_gbuffer.comp", bindings, sizeof(GBufferPush));
  if (!g) return g.error();
  auto l = ComputeKernel::create(ctx, "pyramid_reduce_level.comp", bindings, sizeof(LevelPush));
  if (!l) return l.error();
  pass->fromGBuffer_ = std::move(*g);
  pass->fromLevel_ = std::move(*l);
  return pass;
}

Result<void> PyramidReducePass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  push_.kOverAlpha = scalingOverAlpha(params);
  return {};
}

std::vector<PyramidLevelImages> PyramidReducePass::addTo(RenderGraph& graph, ImageHandle curvature, ImageHandle normal,
                                                         const std::vector<int>& pads, ImageHandle coverage) {
  std::vector<PyramidLevelImages> out;
  const int levels = std::min(static_cast<int>(pads.size()), kPyramidMaxLevel);
  for (int l = 1; l <= levels; ++l) {
    PyramidLevelImages li;
    li.level = l;
    li.pad = pads[static_cast<size_t>(l - 1)];
    const uint32_t margin = 2 * static_cast<uint32_t>(li.pad);
    li.width = pyramidLevelSize(graph.width(), l) + margin;
    li.height = pyramidLevelSize(graph.height(), l) + margin;
    const float tag = static_cast<float>(l);  // "…[l]", as scales are named
    li.inputs = graph.createImage(scaledName("PyramidInputs", tag), {VK_FORMAT_R32G32B32A32_SFLOAT, li.width, li.height});
    li.normalY = graph.createImage(scaledName("PyramidNormalY", tag), {VK_FORMAT_R32_SFLOAT, li.width, li.height});
    const bool first = l == 1;
    const ImageHandle a = first ? curvature : out.back().inputs, b = first ? normal : out.back().normalY;
    const std::vector<KernelBinding> bindings = {KernelBinding::reads(0, a), KernelBinding::reads(1, b),
                                                 KernelBinding::writes(2, li.inputs), KernelBinding::writes(3, li.normalY),
                                                 KernelBinding::reads(4, coverage)};
    if (first) {
      push_.padOut = li.pad;
      addComputePass(graph, scaledName("PyramidReduce", tag), fromGBuffer_, bindings, {li.inputs, kPyramidReduceBlock, kPyramidReduceBlock}, &push_, sizeof(GBufferPush));
    } else {
      LevelPush& lp = levelPush_[static_cast<size_t>(l - 1)];
      lp = {out.back().pad, li.pad, l};
      addComputePass(graph, scaledName("PyramidReduce", tag), fromLevel_, bindings, {li.inputs, kPyramidReduceBlock, kPyramidReduceBlock}, &lp, sizeof(LevelPush));
    }
    out.push_back(li);
  }
  return out;
}

std::vector<int> requiredPyramidPads(const std::vector<int>& need) {
  std::vector<int> pads(need);
  for (size_t i = pads.size(); i-- > 1;) pads[i - 1] = std::max(pads[i - 1], 2 * pads[i] + 2);
  return pads;
}

} // namespace ar
