#include "passes/scale_descriptor_pass.hpp"

#include "passes/compute_pass.hpp"
#include "passes/lod_blend_pass.hpp"

#include <algorithm>
#include <span>
#include <vector>

namespace ar {

ScaleChannelImages createScaleChannelImages(RenderGraph& graph, float sigma) {
  return {graph.createImage(scaledName("k1s,k2s", sigma), {VK_FORMAT_R32G32_SFLOAT}),
          graph.createImage(scaledName("lambda", sigma), {VK_FORMAT_R32_SFLOAT}),
          graph.createImage(scaledName("L", sigma), {VK_FORMAT_R32_SFLOAT}),
          graph.createImage(scaledName("S", sigma), {VK_FORMAT_R32G32_SFLOAT})};
}

Result<std::unique_ptr<ScaleDescriptorPass>> ScaleDescriptorPass::create(const VulkanContext& ctx,
                                                                         std::shared_ptr<const GaussianTaps> taps,
                                                                         const DescriptorParams& params) {
  if (!taps) return makeError(ErrorCode::InvalidArgument, "ScaleDescriptorPass needs a Gaussian tap table");
  std::unique_ptr<ScaleDescriptorPass> pass(new ScaleDescriptorPass());
  pass->taps_ = std::move(taps);
  pass->lodTiles_ = params.lod != LodMode::Off;
  AR_TRY(pass->setParams(params));
  constexpr VkDescriptorType I = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, U = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  // Binding 2 is the tap table in every filter kernel (AR_TAPS_BINDING), then the outputs,
  // the coverage tiles, and last the LOD tile mask, declared by the _tiles variants only.
  constexpr VkDescriptorType hBindings[] = {I, I, U, I, I, I, I};
  constexpr VkDescriptorType vBindings[] = {I, I, U, I, I, I, I, I, I};
  const std::span<const VkDescriptorType> hb(hBindings, pass->lodTiles_ ? 7 : 6);
  const std::span<const VkDescriptorType> vb(vBindings, pass->lodTiles_ ? 9 : 8);
  const SpecConstant spec[] = {pass->taps_->radiusConstant()};
  auto h = ComputeKernel::create(ctx, pass->lodTiles_ ? "descriptor_horizontal_tiles.comp" : "descriptor_horizontal.comp",
                                 hb, sizeof(HorizontalPush), spec);
  if (!h) return h.error();
  const char* vName = pass->lodTiles_ ? "descriptor_vertical_tiles.comp" : "descriptor_vertical.comp";
  auto v = ComputeKernel::create(ctx, vName, vb, sizeof(VerticalPush), spec);
  if (!v) return v.error();
  const SpecConstant leanSpec[] = {pass->taps_->radiusConstant(), SpecConstant{2, 0}};  // AR_ALL_CHANNELS = false
  auto lean = ComputeKernel::create(ctx, vName, vb, sizeof(VerticalPush), leanSpec);
  if (!lean) return lean.error();
  pass->verticalLean_ = std::move(*lean);
  pass->horizontal_ = std::move(*h);
  pass->vertical_ = std::move(*v);
  return pass;
}

Result<void> ScaleDescriptorPass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  hpush_.kOverAlpha = scalingOverAlpha(params);
  vpush_.lambdaScale = curvednessScale(sigma(), params);
  vpush_.expBeta = emphasisExp(params);
  vpush_.epsilon = params.epsilon;
  params_ = params;
  updateRegions();
  return {};
}

TexelRect verticalBlocksInputRegion(const TexelRect& v, uint32_t width, uint32_t height, uint32_t radius) {
  if (!(v.x0 < v.x1 && v.y0 < v.y1)) return v;
  const uint32_t b = static_cast<uint32_t>(kFilterBlock);
  const uint32_t y0 = v.y0 / b * b, y1 = std::min(height, (v.y1 + b - 1) / b * b);
  TexelRect h;
  h.x0 = v.x0 / b * b;
  h.x1 = std::min(width, (v.x1 + b - 1) / b * b);
  h.y0 = y0 > radius ? y0 - radius : 0;
  h.y1 = std::min(height, y1 + radius);
  return h;
}

void ScaleDescriptorPass::updateRegions() {
  if (!lodTiles_ || width_ == 0) return;  // full dispatches
  vRegion_ = lodLevelRegion(params_, hpush_.level, width_, height_);
  hRegion_ = verticalBlocksInputRegion(vRegion_, width_, height_, static_cast<uint32_t>(taps_->radius()));
}

Result<ScaleDescriptorPass::Outputs> ScaleDescriptorPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma();
  if (!in.coverage.valid())
    return makeError(ErrorCode::InvalidArgument, scaledName("DescriptorH", s) + ": no coverage tiles were given");
  if (lodTiles_ && !in.lodTiles.valid())
    return makeError(ErrorCode::InvalidArgument, scaledName("DescriptorH", s) + ": the LOD blend is on but no tile mask was given");
  hpush_.level = in.lodLevel;
  vpush_.level = in.lodLevel;
  width_ = graph.width();
  height_ = graph.height();
  updateRegions();
  Outputs out;
  out.smoothH = graph.createImage(scaledName("CurvatureSmoothH", s), {VK_FORMAT_R32G32B32A32_SFLOAT});
  out.gradientH = graph.createImage(scaledName("NormalGradientH", s), {VK_FORMAT_R32G32B32A32_SFLOAT});
  out.channels = createScaleChannelImages(graph, s);
  const ScaleChannelImages& c = out.channels;
  const VkBuffer taps = taps_->buffer();
  constexpr uint32_t block = kFilterBlock;
  std::vector<KernelBinding> hb = {KernelBinding::reads(0, in.curvature), KernelBinding::reads(1, in.normal),
                                   KernelBinding::uniform(2, taps), KernelBinding::writes(3, out.smoothH),
                                   KernelBinding::writes(4, out.gradientH), KernelBinding::reads(5, in.coverage)};
  std::vector<KernelBinding> vb = {KernelBinding::reads(0, out.smoothH), KernelBinding::reads(1, out.gradientH),
                                   KernelBinding::uniform(2, taps),       KernelBinding::writes(3, c.smoothed),
                                   KernelBinding::writes(4, c.lambda),    KernelBinding::writes(5, c.L),
                                   KernelBinding::writes(6, c.S),         KernelBinding::reads(7, in.coverage)};
  if (lodTiles_) {
    hb.push_back(KernelBinding::reads(6, in.lodTiles));
    vb.push_back(KernelBinding::reads(8, in.lodTiles));
  }
  addComputePass(graph, scaledName("DescriptorH", s), horizontal_, std::move(hb), {out.smoothH, block, 1, lodTiles_ ? &hRegion_ : nullptr}, &hpush_,
                 sizeof(HorizontalPush));
  addComputePass(graph, scaledName("DescriptorV", s), vertical_, std::move(vb), {c.S, 1, block, lodTiles_ ? &vRegion_ : nullptr}, &vpush_,
                 sizeof(VerticalPush), {&verticalLean_, {c.smoothed, c.lambda, c.L}});
  return out;
}

} // namespace ar
