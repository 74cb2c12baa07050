#include "passes/lod_blend_pass.hpp"

#include "passes/compute_pass.hpp"

#include <algorithm>
#include <cmath>

namespace ar {

namespace {
constexpr uint32_t kMaxLevels = 8;  // validate() bounds params.scales to [2, 8]
constexpr VkDescriptorType S = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
// Bindings 0 and 1 of every kernel: the curvature image (depth) and the σ map (glsl/lod_sigma.glsl).
constexpr VkDescriptorType kSigmaBindings[] = {S, S, S};  // + σ
constexpr VkDescriptorType kTilesBindings[] = {S, S, S};  // + the tile mask
constexpr VkDescriptorType kBlendBindings[] = {S, S, S, S, S, S, S, S, S, S, S, S, S};  // + 8 levels, out, tiles, coverage
constexpr uint32_t kBlendLevelBinding = 2, kBlendOutBinding = 2 + kMaxLevels, kBlendTilesBinding = 3 + kMaxLevels,
                   kBlendCoverageBinding = 4 + kMaxLevels;
}

TexelRect lodLevelRegion(const DescriptorParams& p, int level, uint32_t width, uint32_t height) {
  const TexelRect all{0, 0, width, height}, none{0, 0, 0, 0};
  if (p.lod != LodMode::Focus && p.lod != LodMode::Uniform) return all;
  const std::vector<float> scales = lodScales(p);
  const int m = static_cast<int>(scales.size());
  if (level < 0 || level >= m) return none;
  constexpr double kMargin = 1e-4;
  // The blend reads level j where σ(p), clamped to the scales, lies in [σ_{j−1}, σ_{j+1}]
  // (no lower bound for the first level, no upper one for the last).
  const double below = level > 0 ? double(scales[size_t(level - 1)]) * (1.0 - kMargin) : -HUGE_VAL;
  const double above = level + 1 < m ? double(scales[size_t(level + 1)]) * (1.0 + kMargin) : HUGE_VAL;
  if (p.lod == LodMode::Uniform) {
    const double s = std::clamp(double(p.sigma), double(scales.front()), double(scales.back()));
    return s >= below && s <= above ? all : none;
  }
  // Focus: σ = a + (b − a)·smoothstep(0, r, d) grows with the distance d to the focus point,
  // so the level is read only inside the disk where σ ≤ `above`. The level below the last
  // (σ_{M−1} = b) is read only where σ < b: the device takes σ = b exactly where the smoothstep
  // saturates, at d ≥ r, and reads the last level alone there (glsl/lod_sigma.glsl).
  const double a = p.sigmaMin, b = p.sigmaMax, r = p.focusRadius;
  double d = r + 2.0;
  if (above < b) {
    const double target = (above - a) / (b - a);
    if (target < 0.0) return none;
    double lo = 0.0, hi = 1.0;  // smoothstep(x) = target, x in [0, 1]: bisection
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (mid * mid * (3.0 - 2.0 * mid) < target ? lo : hi) = mid;
    }
    d = hi * r + 2.0;
  } else if (level + 2 != m) {
    return all;
  }
  auto span = [d](double c, uint32_t n, uint32_t& from, uint32_t& to) {
    from = static_cast<uint32_t>(std::clamp(std::floor(c - d), 0.0, double(n)));
    to = static_cast<uint32_t>(std::clamp(std::ceil(c + d) + 1.0, 0.0, double(n)));
  };
  TexelRect out;
  span(p.focusX, width, out.x0, out.x1);
  span(p.focusY, height, out.y0, out.y1);
  if (out.x0 >= out.x1 || out.y0 >= out.y1) return none;
  return out;
}

Result<std::unique_ptr<LodBlendPass>> LodBlendPass::create(const VulkanContext& ctx, const DescriptorParams& params) {
  AR_TRY(validate(params));
  std::unique_ptr<LodBlendPass> pass(new LodBlendPass());
  pass->params_ = params;
  if (params.lod != LodMode::Off) pass->scales_ = lodScales(params);
  for (uint32_t j = 0; j < kMaxLevels; ++j) {
    const size_t k = std::min<size_t>(j, pass->scales_.empty() ? 0 : pass->scales_.size() - 1);
    pass->sigmaPush_.logScale[j] = pass->scales_.empty() ? 0.0f : std::log(pass->scales_[k]);
  }
  pass->sigmaPush_.firstScale = pass->scales_.empty() ? 0.0f : pass->scales_.front();
  pass->sigmaPush_.lastScale = pass->scales_.empty() ? 0.0f : pass->scales_.back();
  AR_TRY(pass->setParams(params));
  // The map variants are the only ones with a map binding (glsl/lod_sigma.glsl).
  const bool map = params.lod == LodMode::Map;
  const SpecConstant levels[] = {{0, static_cast<uint32_t>(std::max<size_t>(pass->scales_.size(), 2))}};
  auto sk = ComputeKernel::create(ctx, map ? "lod_sigma_map.comp" : "lod_sigma.comp", kSigmaBindings, sizeof(SigmaPush),
                                  levels);
  if (!sk) return sk.error();
  pass->sigmaKernel_ = std::move(*sk);
  if (!pass->scales_.empty()) {
    auto tk = ComputeKernel::create(ctx, map ? "lod_scale_tiles_map.comp" : "lod_scale_tiles.comp", kTilesBindings,
                                    sizeof(SigmaPush), levels);
    if (!tk) return tk.error();
    pass->tilesKernel_ = std::move(*tk);
    // Four blends per graph (S, k̂*, λ, L), shared between the two kernels.
    auto rg = ComputeKernel::create(ctx, map ? "lod_blend_rg_map.comp" : "lod_blend_rg.comp", kBlendBindings,
                                    sizeof(SigmaPush), levels);
    if (!rg) return rg.error();
    auto r = ComputeKernel::create(ctx, map ? "lod_blend_r_map.comp" : "lod_blend_r.comp", kBlendBindings,
                                   sizeof(SigmaPush), levels);
    if (!r) return r.error();
    auto ip = ComputeKernel::create(ctx, map ? "lod_blend_inplace_rg_map.comp" : "lod_blend_inplace_rg.comp",
                                    kBlendBindings, sizeof(SigmaPush), levels);
    if (!ip) return ip.error();
    pass->blendRG_ = std::move(*rg);
    pass->blendR_ = std::move(*r);
    pass->blendInPlace_ = std::move(*ip);
  }
  return pass;
}

Result<void> LodBlendPass::setParams(const DescriptorParams& p) {
  AR_TRY(validate(p));
  const DescriptorParams& old = params_;
  if ((p.lod == LodMode::Off) != (old.lod == LodMode::Off))
    return makeError(ErrorCode::InvalidArgument, std::string("lod = ") + lodModeName(p.lod) +
                                                     ": switching the LOD blend on or off (was " + lodModeName(old.lod) +
                                                     ") needs a new graph");
  if ((p.lod == LodMode::Map) != (old.lod == LodMode::Map))
    return makeError(ErrorCode::InvalidArgument, std::string("lod = ") + lodModeName(p.lod) +
                                                     ": switching to or from the sigma map (was " + lodModeName(old.lod) +
                                                     ") needs a new graph");
  if (p.lod != LodMode::Off &&
      (p.scales != old.scales || p.sigmaMin != old.sigmaMin || p.sigmaMax != old.sigmaMax))
    return makeError(ErrorCode::InvalidArgument,
                     "scales, sigmaMin and sigmaMax fix the LOD pipelines: changing them needs a new graph");
  params_ = p;
  SigmaPush& s = sigmaPush_;
  s.mode = p.lod == LodMode::Off ? static_cast<int32_t>(LodMode::Uniform) : static_cast<int32_t>(p.lod);
  s.sigma = p.sigma;
  s.depthNear = p.depthNear;
  s.depthFar = p.depthFar;
  s.sigmaNear = p.sigmaNear;
  s.sigmaFar = p.sigmaFar;
  s.focusX = p.focusX;
  s.focusY = p.focusY;
  s.focusRadius = p.focusRadius;
  s.sigmaMin = p.sigmaMin;
  s.sigmaMax = p.sigmaMax;
  // Uniform mode: the choice is the host's, so that the tile mask and the blends read the same
  // value (glsl/lod_sigma.glsl); the other modes compute it per pixel on the device.
  s.uniformJ = 0.0f;
  s.uniformT = 0.0f;
  if (scales_.size() >= 2) {
    const size_t m = scales_.size();
    const double ls = std::clamp(std::log(double(p.sigma)), std::log(double(scales_.front())), std::log(double(scales_.back())));
    size_t j = 0;
    for (size_t k = 1; k + 1 < m; ++k)
      if (std::log(double(scales_[k])) <= ls) j = k;
    const double lj = std::log(double(scales_[j])), lj1 = std::log(double(scales_[j + 1]));
    s.uniformJ = static_cast<float>(j);
    s.uniformT = static_cast<float>(std::clamp((ls - lj) / (lj1 - lj), 0.0, 1.0));
  }
  updateInPlaceRegion();
  return {};
}

Result<std::vector<KernelBinding>> LodBlendPass::sigmaBindings(const SigmaInputs& in) const {
  if (params_.lod == LodMode::Map && !in.sigmaMap.valid())
    return makeError(ErrorCode::InvalidArgument, "lod = map needs a sigma map image");
  std::vector<KernelBinding> b = {KernelBinding::reads(0, in.curvature)};
  if (params_.lod == LodMode::Map) b.push_back(KernelBinding::reads(1, in.sigmaMap));
  return b;
}

Result<std::vector<KernelBinding>> LodBlendPass::blendBindings(const std::string& name, const SigmaInputs& in,
                                                               ImageHandle tiles, size_t levels) const {
  if (scales_.empty()) return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": the LOD blend is off");
  if (levels != scales_.size())
    return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": " + std::to_string(levels) + " levels for " +
                                                     std::to_string(scales_.size()) + " scales");
  if (!tiles.valid()) return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": needs the tile mask");
  if (!in.coverage.valid()) return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": needs the coverage tiles");
  auto b = sigmaBindings(in);
  if (b) {
    b->push_back(KernelBinding::reads(kBlendTilesBinding, tiles));
    b->push_back(KernelBinding::reads(kBlendCoverageBinding, in.coverage));
  }
  return b;
}

Result<ImageHandle> LodBlendPass::addTargetSigma(RenderGraph& graph, const SigmaInputs& in) {
  auto bindings = sigmaBindings(in);
  if (!bindings) return bindings.error();
  const ImageHandle sigma = graph.createImage("sigma", {VK_FORMAT_R32_SFLOAT});
  bindings->push_back(KernelBinding::writes(2, sigma));
  addComputePass(graph, "LodSigma", sigmaKernel_, std::move(*bindings), {sigma}, &sigmaPush_, sizeof(SigmaPush));
  return sigma;
}

Result<ImageHandle> LodBlendPass::addScaleTiles(RenderGraph& graph, const SigmaInputs& in) {
  if (scales_.empty()) return makeError(ErrorCode::InvalidArgument, "LodScaleTiles: the LOD blend is off");
  auto bindings = sigmaBindings(in);
  if (!bindings) return bindings.error();
  const ImageHandle tiles =
      graph.createImage("lodTiles", {VK_FORMAT_R32_SFLOAT, lodTileCount(graph.width()), lodTileCount(graph.height())});
  bindings->push_back(KernelBinding::writes(2, tiles));
  addComputePass(graph, "LodScaleTiles", tilesKernel_, std::move(*bindings), {tiles}, &sigmaPush_, sizeof(SigmaPush));
  return tiles;
}

void LodBlendPass::updateInPlaceRegion() {
  if (width_ == 0 || scales_.size() < 2) return;
  // Every pixel where a level below the last is read (elsewhere the last level's S is the
  // blend already): the union of their regions.
  TexelRect u{0, 0, 0, 0};
  for (int j = 0; j + 1 < static_cast<int>(scales_.size()); ++j) {
    const TexelRect r = lodLevelRegion(params_, j, width_, height_);
    if (!(r.x0 < r.x1 && r.y0 < r.y1)) continue;
    if (!(u.x0 < u.x1)) {
      u = r;
      continue;
    }
    u.x0 = std::min(u.x0, r.x0);
    u.y0 = std::min(u.y0, r.y0);
    u.x1 = std::max(u.x1, r.x1);
    u.y1 = std::max(u.y1, r.y1);
  }
  inPlaceRegion_ = u;
}

Result<ImageHandle> LodBlendPass::addBlendInPlace(RenderGraph& graph, const std::string& name, const SigmaInputs& in,
                                                  ImageHandle tiles, std::span<const ImageHandle> levels) {
  auto bindings = blendBindings(name, in, tiles, levels.size());
  if (!bindings) return bindings.error();
  const ImageHandle out = levels.back();
  bindings->push_back(KernelBinding::readsWrites(kBlendOutBinding, out));
  for (uint32_t j = 0; j < kMaxLevels; ++j)  // the last level is the output; unused bindings repeat the one below it
    bindings->push_back(KernelBinding::reads(kBlendLevelBinding + j, levels[std::min<size_t>(j, levels.size() - 2)]));
  width_ = graph.width();
  height_ = graph.height();
  updateInPlaceRegion();
  addComputePass(graph, "LodBlend." + name, blendInPlace_, std::move(*bindings), {out, kLodTile, 1, &inPlaceRegion_}, &sigmaPush_,
                 sizeof(SigmaPush));
  return out;
}

Result<ImageHandle> LodBlendPass::addBlend(RenderGraph& graph, const std::string& name, const SigmaInputs& in,
                                           ImageHandle tiles, std::span<const ImageHandle> levels, VkFormat format) {
  auto bindings = blendBindings(name, in, tiles, levels.size());
  if (!bindings) return bindings.error();
  if (format != VK_FORMAT_R32G32_SFLOAT && format != VK_FORMAT_R32_SFLOAT)
    return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": levels must be RG32F or R32F");
  ComputeKernel* kernel = format == VK_FORMAT_R32G32_SFLOAT ? &blendRG_ : &blendR_;
  const ImageHandle out = graph.createImage(name, {format});
  bindings->push_back(KernelBinding::writes(kBlendOutBinding, out));
  for (uint32_t j = 0; j < kMaxLevels; ++j)  // unused bindings repeat the last level
    bindings->push_back(KernelBinding::reads(kBlendLevelBinding + j, levels[std::min<size_t>(j, levels.size() - 1)]));
  addComputePass(graph, "LodBlend." + name, *kernel, std::move(*bindings), {out, kLodTile, 1}, &sigmaPush_, sizeof(SigmaPush));
  return out;
}

} // namespace ar
