#include "passes/pyramid_descriptor_pass.hpp"

#include "passes/compute_pass.hpp"
#include "passes/lod_blend_pass.hpp"
#include "passes/pyramid_taps.hpp"

namespace ar {

Result<std::unique_ptr<PyramidDescriptorPass>> PyramidDescriptorPass::create(const VulkanContext& ctx, float sigma,
                                                                             int level, const DescriptorParams& params) {
  if (!(sigma >= kSigmaLowest && sigma <= kSigmaHighest))
    return makeError(ErrorCode::InvalidArgument, "Gaussian scale sigma = " + sigmaLabel(sigma) + " is outside [0.5, 64]");
  if (level < 1 || level > kPyramidMaxLevel)
    return makeError(ErrorCode::InvalidArgument, "pyramid level " + std::to_string(level) + " is outside [1, 4]");
  std::unique_ptr<PyramidDescriptorPass> pass(new PyramidDescriptorPass());
  pass->sigma_ = sigma;
  pass->level_ = level;
  pass->lodTiles_ = params.lod != LodMode::Off;
  AR_TRY(pass->setParams(params));
  const PyramidKernels k = designPyramidKernels(sigma, level);
  const std::vector<float> g(k.smoothing.begin(), k.smoothing.end()), d(k.derivative.begin(), k.derivative.end());
  auto taps = GaussianTaps::createFromKernels(ctx, sigma, g, d);
  if (!taps) return taps.error();
  pass->taps_ = std::move(*taps);
  constexpr VkDescriptorType I = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, U = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  constexpr VkDescriptorType filterBindings[] = {I, I, U, I, I, I};
  constexpr VkDescriptorType expandBindings[] = {I, I, I, I, I, I, I, I, I};
  const std::span<const VkDescriptorType> eb(expandBindings, pass->lodTiles_ ? 9 : 8);
  const char* expandName = pass->lodTiles_ ? "pyramid_expand_tiles.comp" : "pyramid_expand.comp";
  const SpecConstant radius[] = {pass->taps_->radiusConstant()};
  const SpecConstant lvl[] = {SpecConstant{1, static_cast<uint32_t>(level)}};
  auto h = ComputeKernel::create(ctx, "pyramid_filter_h.comp", filterBindings, sizeof(FilterPush), radius);
  if (!h) return h.error();
  auto v = ComputeKernel::create(ctx, "pyramid_filter_v.comp", filterBindings, sizeof(FilterPush), radius);
  if (!v) return v.error();
  auto e = ComputeKernel::create(ctx, expandName, eb, sizeof(ExpandPush), lvl);
  if (!e) return e.error();
  const SpecConstant leanSpec[] = {SpecConstant{1, static_cast<uint32_t>(level)}, SpecConstant{2, 0}};  // S only
  auto lean = ComputeKernel::create(ctx, expandName, eb, sizeof(ExpandPush), leanSpec);
  if (!lean) return lean.error();
  pass->expandLean_ = std::move(*lean);
  pass->horizontal_ = std::move(*h);
  pass->vertical_ = std::move(*v);
  pass->expand_ = std::move(*e);
  return pass;
}

Result<void> PyramidDescriptorPass::setParams(const DescriptorParams& params) {
  AR_TRY(validate(params));
  push_.lambdaScale = curvednessScale(sigma_, params);
  push_.expBeta = emphasisExp(params);
  push_.epsilon = params.epsilon;
  params_ = params;
  updateRegions();
  return {};
}

void PyramidDescriptorPass::updateRegions() {
  if (!lodTiles_ || width_ == 0) return;  // full dispatches
  region_ = lodLevelRegion(params_, push_.level, width_, height_);
  if (!(region_.x0 < region_.x1 && region_.y0 < region_.y1)) {
    vRegion_ = hRegion_ = TexelRect{0, 0, 0, 0};
    return;
  }
  // The expansion computes whole tiles (its 4×4 blocks, and a kept tile may reach past the
  // region), each fine pixel reading coarse pixels cell − 2 .. cell + 3, stored at + pad.
  const uint32_t t = kLodTile, l = static_cast<uint32_t>(level_), pad = static_cast<uint32_t>(push_.pad);
  const uint32_t fx0 = region_.x0 / t * t, fy0 = region_.y0 / t * t;
  const uint32_t fx1 = std::min(width_, (region_.x1 + t - 1) / t * t), fy1 = std::min(height_, (region_.y1 + t - 1) / t * t);
  auto coarse = [&](uint32_t f0, uint32_t f1, uint32_t size, uint32_t& c0, uint32_t& c1) {
    c0 = (f0 >> l) + pad >= 2 ? (f0 >> l) + pad - 2 : 0;
    c1 = std::min(size, ((f1 - 1) >> l) + pad + 4);
  };
  coarse(fx0, fx1, levelWidth_, vRegion_.x0, vRegion_.x1);
  coarse(fy0, fy1, levelHeight_, vRegion_.y0, vRegion_.y1);
  hRegion_ = verticalBlocksInputRegion(vRegion_, levelWidth_, levelHeight_, static_cast<uint32_t>(taps_->radius()));
}

Result<PyramidDescriptorPass::Outputs> PyramidDescriptorPass::addTo(RenderGraph& graph, const Inputs& in) {
  const float s = sigma_;
  if (!in.coverage.valid())
    return makeError(ErrorCode::InvalidArgument, scaledName("PyramidH", s) + ": no coverage tiles were given");
  if (lodTiles_ && !in.lodTiles.valid())
    return makeError(ErrorCode::InvalidArgument, scaledName("PyramidExpand", s) + ": the LOD blend is on but no tile mask was given");
  push_.pad = in.level.pad;
  filterPush_ = {level_, in.level.pad};
  push_.level = in.lodLevel;
  width_ = graph.width();
  height_ = graph.height();
  levelWidth_ = in.level.width;
  levelHeight_ = in.level.height;
  updateRegions();
  const uint32_t w = in.level.width, h = in.level.height;
  Outputs out;
  out.smoothH = graph.createImage(scaledName("PyramidSmoothH", s), {VK_FORMAT_R32G32B32A32_SFLOAT, w, h});
  out.gradientH = graph.createImage(scaledName("PyramidGradientH", s), {VK_FORMAT_R32G32B32A32_SFLOAT, w, h});
  out.fields = graph.createImage(scaledName("PyramidFields", s), {VK_FORMAT_R32G32B32A32_SFLOAT, w, h});
  out.gradients = graph.createImage(scaledName("PyramidGradients", s), {VK_FORMAT_R32G32B32A32_SFLOAT, w, h});
  out.channels = createScaleChannelImages(graph, s);
  const ScaleChannelImages& c = out.channels;
  const VkBuffer taps = taps_->buffer();
  constexpr uint32_t block = kFilterBlock;
  addComputePass(graph, scaledName("PyramidH", s), horizontal_,
                 {KernelBinding::reads(0, in.level.inputs), KernelBinding::reads(1, in.level.normalY),
                  KernelBinding::uniform(2, taps), KernelBinding::writes(3, out.smoothH),
                  KernelBinding::writes(4, out.gradientH), KernelBinding::reads(5, in.coverage)},
                 {out.smoothH, block, 1, lodTiles_ ? &hRegion_ : nullptr}, &filterPush_, sizeof(FilterPush));
  addComputePass(graph, scaledName("PyramidV", s), vertical_,
                 {KernelBinding::reads(0, out.smoothH), KernelBinding::reads(1, out.gradientH),
                  KernelBinding::uniform(2, taps), KernelBinding::writes(3, out.fields),
                  KernelBinding::writes(4, out.gradients), KernelBinding::reads(5, in.coverage)},
                 {out.fields, 1, block, lodTiles_ ? &vRegion_ : nullptr}, &filterPush_, sizeof(FilterPush));
  std::vector<KernelBinding> eb = {KernelBinding::reads(0, out.fields),  KernelBinding::reads(1, out.gradients),
                                   KernelBinding::reads(2, in.curvature), KernelBinding::writes(3, c.smoothed),
                                   KernelBinding::writes(4, c.lambda),    KernelBinding::writes(5, c.L),
                                   KernelBinding::writes(6, c.S),         KernelBinding::reads(7, in.coverage)};
  if (lodTiles_) eb.push_back(KernelBinding::reads(8, in.lodTiles));
  addComputePass(graph, scaledName("PyramidExpand", s), expand_, std::move(eb), {c.S, 4, 4, lodTiles_ ? &region_ : nullptr},
                 &push_, sizeof(ExpandPush), {&expandLean_, {c.smoothed, c.lambda, c.L}});
  return out;
}

} // namespace ar
