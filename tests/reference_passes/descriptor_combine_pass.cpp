#include "tests/reference_passes/descriptor_combine_pass.hpp"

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
  // The set belongs to the graph being declared: its closures own it, so a rebuilt graph
  // (resize) leaves nothing behind in the pass object.
  auto set = std::make_shared<VkDescriptorSet>(VK_NULL_HANDLE);
  const ImageHandle k = in.smoothed, L = in.L, S = out.S;
  graph.addPass(scaledName("DescriptorCombine", s), PassType::Compute)
      .read(k, Access::StorageReadCompute)
      .read(L, Access::StorageReadCompute)
      .write(S, Access::StorageWriteCompute)
      .onSetup([this, set, k, L, S](PassResources& res) -> Result<void> {
        auto s = kernel_.allocateSet(res.descriptors());
        if (!s) return s.error();
        *set = *s;
        kernel_.writeImage(*set, 0, res.view(k));
        kernel_.writeImage(*set, 1, res.view(L));
        kernel_.writeImage(*set, 2, res.view(S));
        return {};
      })
      .onRecord([this, set, S](PassRecordContext& rc) {
        const VkExtent2D e = rc.extent(S);
        kernel_.dispatch(rc.cmd(), *set, &push_, sizeof(Push), groupCount(e.width, kWorkgroupEdge),
                         groupCount(e.height, kWorkgroupEdge));
      });
  return out;
}

} // namespace ar
