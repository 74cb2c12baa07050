#include "passes/curvedness_pass.hpp"

#include <cmath>

namespace ar {

Result<std::unique_ptr<CurvednessPass>> CurvednessPass::create(const VulkanContext& ctx, float sigma,
                                                               const DescriptorParams& params) {
  if (!(sigma >= kSigmaLowest && sigma <= kSigmaHighest))
    return makeError(ErrorCode::InvalidArgument, "CurvednessPass: sigma = " + sigmaLabel(sigma) + " is outside [0.5, 64]");
  std::unique_ptr<CurvednessPass> pass(new CurvednessPass());
  pass->sigma_ = sigma;
  AR_TRY(pass->setParams(params));
  constexpr VkDescriptorType bindings[] = {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                           VK_DESCRIPTOR_TYPE_STORAGE_IMAGE};
  auto k = ComputeKernel::create(ctx, "curvedness.comp", bindings, sizeof(Push), kMaxGraphsPerPass);
  if (!k) return k.error();
  pass->kernel_ = std::move(*k);
  return pass;
}

Result<void> CurvednessPass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  // Folded in double: one float rounding instead of three.
  const double norm = std::pow(static_cast<double>(sigma_), 2.0 * params.gamma);
  push_.lambdaScale = static_cast<float>(norm * scalingK(params.bits) / params.alphaL);
  push_.expBeta = static_cast<float>(std::exp(static_cast<double>(params.beta)));
  return {};
}

CurvednessPass::Outputs CurvednessPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma_;
  Outputs out;
  out.lambda = graph.createImage(scaledName("lambda", s), {VK_FORMAT_R32_SFLOAT});
  out.L = graph.createImage(scaledName("L", s), {VK_FORMAT_R32_SFLOAT});
  sets_.push_back(std::make_unique<VkDescriptorSet>(VK_NULL_HANDLE));
  VkDescriptorSet* set = sets_.back().get();
  const ImageHandle src = in.gradients, lambda = out.lambda, L = out.L;
  graph.addPass(scaledName("Curvedness", s), PassType::Compute)
      .read(src, Access::StorageReadCompute)
      .write(lambda, Access::StorageWriteCompute)
      .write(L, Access::StorageWriteCompute)
      .onSetup([this, set, src, lambda, L](PassResources& res) -> Result<void> {
        auto s = kernel_.allocateSet();
        if (!s) return s.error();
        *set = *s;
        kernel_.writeImage(*set, 0, res.view(src));
        kernel_.writeImage(*set, 1, res.view(lambda));
        kernel_.writeImage(*set, 2, res.view(L));
        return {};
      })
      .onRecord([this, set, L](PassRecordContext& rc) {
        const VkExtent2D e = rc.extent(L);
        kernel_.dispatch(rc.cmd(), *set, &push_, sizeof(Push), groupCount(e.width, kWorkgroupEdge),
                         groupCount(e.height, kWorkgroupEdge));
      });
  return out;
}

} // namespace ar
