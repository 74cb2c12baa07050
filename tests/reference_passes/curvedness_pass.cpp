#include "tests/reference_passes/curvedness_pass.hpp"

#include "passes/compute_pass.hpp"
#include "tests/support/gpu_fixture.hpp"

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
  auto k = ComputeKernel::createFromCode(ctx, test::testShader("curvedness.comp"), "curvedness.comp",
                                        bindings, sizeof(Push));
  if (!k) return k.error();
  pass->kernel_ = std::move(*k);
  return pass;
}

Result<void> CurvednessPass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  push_.lambdaScale = curvednessScale(sigma_, params);
  push_.expBeta = emphasisExp(params);
  return {};
}

CurvednessPass::Outputs CurvednessPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma_;
  Outputs out;
  out.lambda = graph.createImage(scaledName("lambda", s), {VK_FORMAT_R32_SFLOAT});
  out.L = graph.createImage(scaledName("L", s), {VK_FORMAT_R32_SFLOAT});
  addComputePass(graph, scaledName("Curvedness", s), kernel_,
                 {KernelBinding::reads(0, in.gradients), KernelBinding::writes(1, out.lambda), KernelBinding::writes(2, out.L)},
                 {out.L}, &push_, sizeof(Push));
  return out;
}

Result<std::unique_ptr<FusedCurvednessPass>> FusedCurvednessPass::create(const VulkanContext& ctx,
                                                                         std::shared_ptr<const GaussianTaps> taps,
                                                                         const DescriptorParams& params) {
  if (!taps) return makeError(ErrorCode::InvalidArgument, "FusedCurvednessPass needs a Gaussian tap table");
  std::unique_ptr<FusedCurvednessPass> pass(new FusedCurvednessPass());
  pass->taps_ = std::move(taps);
  AR_TRY(pass->setParams(params));
  // Binding 2 is the tap table, as in every filter kernel (AR_TAPS_BINDING).
  constexpr VkDescriptorType bindings[] = {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                           VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                           VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE};
  const SpecConstant spec[] = {pass->taps_->radiusConstant()};
  auto k = ComputeKernel::createFromCode(ctx, test::testShader("normal_gradient_v_fused.comp"), "normal_gradient_v_fused.comp",
                                        bindings, sizeof(Push), spec);
  if (!k) return k.error();
  pass->kernel_ = std::move(*k);
  return pass;
}

Result<void> FusedCurvednessPass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  push_.lambdaScale = curvednessScale(sigma(), params);
  push_.expBeta = emphasisExp(params);
  push_.epsilon = params.epsilon;
  return {};
}

FusedCurvednessPass::Outputs FusedCurvednessPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma();
  Outputs out;
  out.lambda = graph.createImage(scaledName("lambda", s), {VK_FORMAT_R32_SFLOAT});
  out.L = graph.createImage(scaledName("L", s), {VK_FORMAT_R32_SFLOAT});
  out.S = graph.createImage(scaledName("S", s), {VK_FORMAT_R32G32_SFLOAT});
  addComputePass(graph, scaledName("NormalGradientV+Curvedness+Combine", s), kernel_,
                 {KernelBinding::reads(0, in.horizontal), KernelBinding::reads(1, in.smoothed),
                  KernelBinding::uniform(2, taps_->buffer()), KernelBinding::writes(3, out.lambda),
                  KernelBinding::writes(4, out.L), KernelBinding::writes(5, out.S)},
                 {out.S, 1, uint32_t(kFilterBlock)}, &push_, sizeof(Push));
  return out;
}

} // namespace ar
