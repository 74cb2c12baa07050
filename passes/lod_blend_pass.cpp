#include "passes/lod_blend_pass.hpp"

#include "passes/compute_pass.hpp"

#include <algorithm>
#include <cmath>

namespace ar {

namespace {
constexpr uint32_t kMaxLevels = 8;  // validate() bounds params.scales to [2, 8]
constexpr VkDescriptorType S = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
constexpr VkDescriptorType kSigmaBindings[] = {S, S, S, S};  // curvature, map, σ, choice
constexpr VkDescriptorType kTilesBindings[] = {S, S};
constexpr VkDescriptorType kBlendBindings[] = {S, S, S, S, S, S, S, S, S, S};  // the choice, 8 levels, out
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
  // so the level is read only inside the disk where σ ≤ `above`.
  const double a = p.sigmaMin, b = p.sigmaMax, r = p.focusRadius;
  if (!(above < b)) return all;
  const double target = (above - a) / (b - a);
  if (target < 0.0) return none;
  double lo = 0.0, hi = 1.0;  // smoothstep(x) = target, x in [0, 1]: bisection
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mid * mid * (3.0 - 2.0 * mid) < target ? lo : hi) = mid;
  }
  const double d = hi * r + 2.0;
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
  AR_TRY(pass->setParams(params));
  // The map variant is the only one with a map binding, the Off variant the only one without
  // the choice (glsl/lod_sigma.glsl).
  const char* sigmaShader = params.lod == LodMode::Off   ? "lod_sigma.comp"
                            : params.lod == LodMode::Map ? "lod_sigma_map.comp"
                                                         : "lod_sigma_choice.comp";
  const SpecConstant levels[] = {{0, static_cast<uint32_t>(std::max<size_t>(pass->scales_.size(), 2))}};
  auto sk = ComputeKernel::create(ctx, sigmaShader, kSigmaBindings, sizeof(SigmaPush), levels);
  if (!sk) return sk.error();
  pass->sigmaKernel_ = std::move(*sk);
  if (params.lod != LodMode::Off) {  // the choice variants: σ itself stored only if consumed
    const SpecConstant lean[] = {levels[0], SpecConstant{1, 0}};
    auto sl = ComputeKernel::create(ctx, sigmaShader, kSigmaBindings, sizeof(SigmaPush), lean);
    if (!sl) return sl.error();
    pass->sigmaLean_ = std::move(*sl);
  }
  if (!pass->scales_.empty()) {
    auto tk = ComputeKernel::create(ctx, "lod_scale_tiles.comp", kTilesBindings, 0);
    if (!tk) return tk.error();
    pass->tilesKernel_ = std::move(*tk);
    // Four blends per graph (S, k̂*, λ, L), shared between the two kernels.
    auto rg = ComputeKernel::create(ctx, "lod_blend_rg.comp", kBlendBindings, 0);
    if (!rg) return rg.error();
    auto r = ComputeKernel::create(ctx, "lod_blend_r.comp", kBlendBindings, 0);
    if (!r) return r.error();
    pass->blendRG_ = std::move(*rg);
    pass->blendR_ = std::move(*r);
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
  return {};
}

Result<LodBlendPass::TargetSigma> LodBlendPass::addTargetSigma(RenderGraph& graph, const SigmaInputs& in) {
  if (params_.lod == LodMode::Map && !in.sigmaMap.valid())
    return makeError(ErrorCode::InvalidArgument, "lod = map needs a sigma map image");
  TargetSigma out;
  out.sigma = graph.createImage("sigma", {VK_FORMAT_R32_SFLOAT});
  const ImageHandle map = params_.lod == LodMode::Map ? in.sigmaMap : ImageHandle{};
  std::vector<KernelBinding> bindings = {KernelBinding::reads(0, in.curvature), KernelBinding::writes(2, out.sigma)};
  if (map.valid()) bindings.push_back(KernelBinding::reads(1, map));
  if (!scales_.empty()) {
    out.choice = graph.createImage("lodChoice", {VK_FORMAT_R32G32_SFLOAT});
    bindings.push_back(KernelBinding::writes(3, out.choice));
  }
  LeanKernel lean;
  if (out.choice.valid()) lean = {&sigmaLean_, {out.sigma}};
  addComputePass(graph, "LodSigma", sigmaKernel_, std::move(bindings), {out.sigma}, &sigmaPush_, sizeof(SigmaPush),
                 std::move(lean));
  return out;
}

Result<ImageHandle> LodBlendPass::addScaleTiles(RenderGraph& graph, ImageHandle choice) {
  if (scales_.empty() || !choice.valid())
    return makeError(ErrorCode::InvalidArgument, "LodScaleTiles: the LOD blend is off");
  const uint32_t w = (graph.width() + kLodTile - 1) / kLodTile, h = (graph.height() + kLodTile - 1) / kLodTile;
  const ImageHandle tiles = graph.createImage("lodTiles", {VK_FORMAT_R32_SFLOAT, w, h});
  addComputePass(graph, "LodScaleTiles", tilesKernel_, {KernelBinding::reads(0, choice), KernelBinding::writes(1, tiles)},
                 {tiles});
  return tiles;
}

Result<ImageHandle> LodBlendPass::addBlend(RenderGraph& graph, const std::string& name, ImageHandle choice,
                                           std::span<const ImageHandle> levels, VkFormat format) {
  if (scales_.empty()) return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": the LOD blend is off");
  if (levels.size() != scales_.size())
    return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": " + std::to_string(levels.size()) +
                                                     " levels for " + std::to_string(scales_.size()) + " scales");
  if (format != VK_FORMAT_R32G32_SFLOAT && format != VK_FORMAT_R32_SFLOAT)
    return makeError(ErrorCode::InvalidArgument, "LodBlend." + name + ": levels must be RG32F or R32F");
  ComputeKernel* kernel = format == VK_FORMAT_R32G32_SFLOAT ? &blendRG_ : &blendR_;
  const ImageHandle out = graph.createImage(name, {format});
  std::vector<KernelBinding> bindings = {KernelBinding::reads(0, choice), KernelBinding::writes(1 + kMaxLevels, out)};
  for (uint32_t j = 0; j < kMaxLevels; ++j)  // unused bindings repeat the last level
    bindings.push_back(KernelBinding::reads(1 + j, levels[std::min<size_t>(j, levels.size() - 1)]));
  addComputePass(graph, "LodBlend." + name, *kernel, std::move(bindings), {out});
  return out;
}

} // namespace ar
