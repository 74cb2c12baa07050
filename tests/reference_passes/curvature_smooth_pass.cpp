#include "tests/reference_passes/curvature_smooth_pass.hpp"

#include "tests/support/gpu_fixture.hpp"

namespace ar {

namespace {
constexpr VkDescriptorType kFilterBindings[] = {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                                VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER};
}

Result<std::unique_ptr<CurvatureSmoothPass>> CurvatureSmoothPass::create(const VulkanContext& ctx,
                                                                         std::shared_ptr<const GaussianTaps> taps,
                                                                         const DescriptorParams& params) {
  if (!taps) return makeError(ErrorCode::InvalidArgument, "CurvatureSmoothPass needs a Gaussian tap table");
  std::unique_ptr<CurvatureSmoothPass> pass(new CurvatureSmoothPass());
  pass->taps_ = std::move(taps);
  AR_TRY(pass->setParams(params));
  const SpecConstant spec[] = {pass->taps_->radiusConstant()};
  auto h = ComputeKernel::createFromCode(ctx, test::testShader("curvature_smooth_h.comp"), "curvature_smooth_h.comp",
                                        kFilterBindings, sizeof(Push), spec);
  if (!h) return h.error();
  auto v = ComputeKernel::createFromCode(ctx, test::testShader("curvature_smooth_v.comp"), "curvature_smooth_v.comp",
                                        kFilterBindings, 0, spec);
  if (!v) return v.error();
  pass->horizontal_ = std::move(*h);
  pass->vertical_ = std::move(*v);
  return pass;
}

Result<void> CurvatureSmoothPass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  push_.kOverAlpha = scalingOverAlpha(params);
  return {};
}

CurvatureSmoothPass::Outputs CurvatureSmoothPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma();
  Outputs out;
  out.horizontal = graph.createImage(scaledName("CurvatureSmoothH", s), {VK_FORMAT_R32G32B32A32_SFLOAT});
  out.smoothed = graph.createImage(scaledName("k1s,k2s", s), {VK_FORMAT_R32G32_SFLOAT});
  const ImageHandle src = in.curvature, mid = out.horizontal, dst = out.smoothed;

  addFilterPass(graph, scaledName("CurvatureSmoothH", s), horizontal_, *taps_, FilterAxis::Horizontal, src, mid,
                &push_, sizeof(Push));
  addFilterPass(graph, scaledName("CurvatureSmoothV", s), vertical_, *taps_, FilterAxis::Vertical, mid, dst, nullptr, 0);
  return out;
}

} // namespace ar
