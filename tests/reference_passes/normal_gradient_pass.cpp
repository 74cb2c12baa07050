#include "tests/reference_passes/normal_gradient_pass.hpp"

#include "tests/support/gpu_fixture.hpp"

namespace ar {

namespace {
constexpr VkDescriptorType kFilterBindings[] = {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                                VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER};
}

Result<std::unique_ptr<NormalGradientPass>> NormalGradientPass::create(const VulkanContext& ctx,
                                                                       std::shared_ptr<const GaussianTaps> taps) {
  if (!taps) return makeError(ErrorCode::InvalidArgument, "NormalGradientPass needs a Gaussian tap table");
  std::unique_ptr<NormalGradientPass> pass(new NormalGradientPass());
  pass->taps_ = std::move(taps);
  const SpecConstant spec[] = {pass->taps_->radiusConstant()};
  auto h = ComputeKernel::createFromCode(ctx, test::testShader("normal_gradient_h.comp"), "normal_gradient_h.comp",
                                        kFilterBindings, 0, spec);
  if (!h) return h.error();
  auto v = ComputeKernel::createFromCode(ctx, test::testShader("normal_gradient_v.comp"), "normal_gradient_v.comp",
                                        kFilterBindings, 0, spec);
  if (!v) return v.error();
  pass->horizontal_ = std::move(*h);
  pass->vertical_ = std::move(*v);
  return pass;
}

NormalGradientPass::Outputs NormalGradientPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma();
  Outputs out;
  out.horizontal = graph.createImage(scaledName("NormalGradientH", s), {VK_FORMAT_R32G32B32A32_SFLOAT});
  out.gradients = graph.createImage(scaledName("gradients", s), {VK_FORMAT_R32G32B32A32_SFLOAT});
  const ImageHandle src = in.normal, mid = out.horizontal, dst = out.gradients;

  addFilterPass(graph, scaledName("NormalGradientH", s), horizontal_, *taps_, FilterAxis::Horizontal, src, mid,
                nullptr, 0);
  addFilterPass(graph, scaledName("NormalGradientV", s), vertical_, *taps_, FilterAxis::Vertical, mid, dst, nullptr, 0);
  return out;
}

ImageHandle NormalGradientPass::addHorizontalTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma();
  const ImageHandle mid = graph.createImage(scaledName("NormalGradientH", s), {VK_FORMAT_R32G32B32A32_SFLOAT});
  addFilterPass(graph, scaledName("NormalGradientH", s), horizontal_, *taps_, FilterAxis::Horizontal, in.normal, mid, nullptr, 0);
  return mid;
}

} // namespace ar
