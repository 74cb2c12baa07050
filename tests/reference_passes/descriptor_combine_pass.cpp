#include "tests/reference_passes/descriptor_combine_pass.hpp"

#include "passes/compute_pass.hpp"
#include "tests/support/gpu_fixture.hpp"

namespace ar {

Result<std::unique_ptr<DescriptorCombinePass>> DescriptorCombinePass::create(const VulkanContext& ctx, float sigma,
                                                                             const DescriptorParams& params) {
  std::unique_ptr<DescriptorCombinePass> pass(new DescriptorCombinePass());
  pass->sigma_ = sigma;
  AR_TRY(pass->setParams(params));
  constexpr VkDescriptorType bindings[] = {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                           VK_DESCRIPTOR_TYPE_STORAGE_IMAGE};
  auto k = ComputeKernel::createFromCode(ctx, test::testShader("descriptor_combine.comp"), "descriptor_combine.comp",
                                        bindings, sizeof(Push));
  if (!k) return k.error();
  pass->kernel_ = std::move(*k);
  return pass;
}

Result<void> DescriptorCombinePass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  push_.epsilon = params.epsilon;
  return {};
}

DescriptorCombinePass::Outputs DescriptorCombinePass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma_;
  Outputs out;
  out.S = graph.createImage(scaledName("S", s), {VK_FORMAT_R32G32_SFLOAT});
  addComputePass(graph, scaledName("DescriptorCombine", s), kernel_,
                 {KernelBinding::reads(0, in.smoothed), KernelBinding::reads(1, in.L), KernelBinding::writes(2, out.S)},
                 {out.S}, &push_, sizeof(Push));
  return out;
}

} // namespace ar
