#include "passes/curvature_smooth_pass.hpp"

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
  auto h = ComputeKernel::create(ctx, "curvature_smooth_h.comp", kFilterBindings, sizeof(Push), kMaxGraphsPerPass, spec);
  if (!h) return h.error();
  auto v = ComputeKernel::create(ctx, "curvature_smooth_v.comp", kFilterBindings, 0, kMaxGraphsPerPass, spec);
  if (!v) return v.error();
  pass->horizontal_ = std::move(*h);
  pass->vertical_ = std::move(*v);
  return pass;
}

Result<void> CurvatureSmoothPass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  push_.kOverAlpha = static_cast<float>(scalingK(params.bits) / static_cast<double>(params.alpha));
  return {};
}

CurvatureSmoothPass::Outputs CurvatureSmoothPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma();
  Outputs out;
  out.horizontal = graph.createImage(scaledName("CurvatureSmoothH", s), {VK_FORMAT_R32G32B32A32_SFLOAT});
  out.smoothed = graph.createImage(scaledName("k1s,k2s", s), {VK_FORMAT_R32G32_SFLOAT});
  sets_.push_back(std::make_unique<Sets>());
  Sets* sets = sets_.back().get();
  const ImageHandle src = in.curvature, mid = out.horizontal, dst = out.smoothed;

  graph.addPass(scaledName("CurvatureSmoothH", s), PassType::Compute)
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
        horizontal_.dispatch(rc.cmd(), sets->horizontal, &push_, sizeof(Push), horizontalGroupsX(e.width),
                             groupCount(e.height, kWorkgroupEdge));
      });

  graph.addPass(scaledName("CurvatureSmoothV", s), PassType::Compute)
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
