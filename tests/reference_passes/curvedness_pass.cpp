#include "tests/reference_passes/curvedness_pass.hpp"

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
  // The set belongs to the graph being declared: its closures own it, so a rebuilt graph
  // (resize) leaves nothing behind in the pass object.
  auto set = std::make_shared<VkDescriptorSet>(VK_NULL_HANDLE);
  const ImageHandle src = in.gradients, lambda = out.lambda, L = out.L;
  graph.addPass(scaledName("Curvedness", s), PassType::Compute)
      .read(src, Access::StorageReadCompute)
      .write(lambda, Access::StorageWriteCompute)
      .write(L, Access::StorageWriteCompute)
      .onSetup([this, set, src, lambda, L](PassResources& res) -> Result<void> {
        auto s = kernel_.allocateSet(res.descriptors());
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
  // The set belongs to the graph being declared: its closures own it, so a rebuilt graph
  // (resize) leaves nothing behind in the pass object.
  auto set = std::make_shared<VkDescriptorSet>(VK_NULL_HANDLE);
  const ImageHandle mid = in.horizontal, k = in.smoothed, lambda = out.lambda, L = out.L, S = out.S;
  graph.addPass(scaledName("NormalGradientV+Curvedness+Combine", s), PassType::Compute)
      .read(mid, Access::StorageReadCompute)
      .read(k, Access::StorageReadCompute)
      .write(lambda, Access::StorageWriteCompute)
      .write(L, Access::StorageWriteCompute)
      .write(S, Access::StorageWriteCompute)
      .onSetup([this, set, mid, k, lambda, L, S](PassResources& res) -> Result<void> {
        auto ds = kernel_.allocateSet(res.descriptors());
        if (!ds) return ds.error();
        *set = *ds;
        kernel_.writeImage(*set, 0, res.view(mid));
        kernel_.writeImage(*set, 1, res.view(k));
        kernel_.writeBuffer(*set, 2, taps_->buffer());
        kernel_.writeImage(*set, 3, res.view(lambda));
        kernel_.writeImage(*set, 4, res.view(L));
        kernel_.writeImage(*set, 5, res.view(S));
        return {};
      })
      .onRecord([this, set, S](PassRecordContext& rc) {
        const VkExtent2D e = rc.extent(S);
        kernel_.dispatch(rc.cmd(), *set, &push_, sizeof(Push), groupCount(e.width, kWorkgroupEdge), verticalGroupsY(e.height));
      });
  return out;
}

} // namespace ar
