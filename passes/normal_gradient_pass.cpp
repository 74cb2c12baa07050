#include "passes/normal_gradient_pass.hpp"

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
  auto h = ComputeKernel::create(ctx, "normal_gradient_h.comp", kFilterBindings, 0, kMaxGraphsPerPass, spec);
  if (!h) return h.error();
  auto v = ComputeKernel::create(ctx, "normal_gradient_v.comp", kFilterBindings, 0, kMaxGraphsPerPass, spec);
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
  sets_.push_back(std::make_unique<Sets>());
  Sets* sets = sets_.back().get();
  const ImageHandle src = in.normal, mid = out.horizontal, dst = out.gradients;

  graph.addPass(scaledName("NormalGradientH", s), PassType::Compute)
      .read(src, Access::StorageReadCompute)
      .write(mid, Access::StorageWriteCompute)
      .onSetup([this, sets, src, mid](PassResources& res) -> Result<void> {
        auto set = horizontal_.allocateSet();
        if (!set) return set.error();
        sets->horizontal = *set;
        horizontal_.writeImage(*set, 0, res.view(src));
        horizontal_.writeImage(*set, 1, res.view(mid));
        horizontal_.writeBuffer(*set, 2, taps_->buffer());
        return {};
      })
      .onRecord([this, sets, mid](PassRecordContext& rc) {
        const VkExtent2D e = rc.extent(mid);
        horizontal_.dispatch(rc.cmd(), sets->horizontal, nullptr, 0, horizontalGroupsX(e.width),
                             groupCount(e.height, kWorkgroupEdge));
      });

  graph.addPass(scaledName("NormalGradientV", s), PassType::Compute)
      .read(mid, Access::StorageReadCompute)
      .write(dst, Access::StorageWriteCompute)
      .onSetup([this, sets, mid, dst](PassResources& res) -> Result<void> {
        auto set = vertical_.allocateSet();
        if (!set) return set.error();
        sets->vertical = *set;
        vertical_.writeImage(*set, 0, res.view(mid));
        vertical_.writeImage(*set, 1, res.view(dst));
        vertical_.writeBuffer(*set, 2, taps_->buffer());
        return {};
      })
      .onRecord([this, sets, dst](PassRecordContext& rc) {
        const VkExtent2D e = rc.extent(dst);
        vertical_.dispatch(rc.cmd(), sets->vertical, nullptr, 0, groupCount(e.width, kWorkgroupEdge),
                           verticalGroupsY(e.height));
      });
  return out;
}

} // namespace ar
