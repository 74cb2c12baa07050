#include "passes/descriptor_chain.hpp"

#include <algorithm>

#include "passes/pyramid_taps.hpp"

static_assert(ar::kLodTile == ar::kFilterBlock && ar::kLodTile == 8,
              "a block of outputs of the descriptor kernels must lie in one LOD tile (glsl/ar_lod_tiles.glsl)");

namespace ar {

Result<std::unique_ptr<DescriptorChain>> DescriptorChain::create(const VulkanContext& ctx, const DescriptorParams& params) {
  AR_TRY(validate(params));
  std::unique_ptr<DescriptorChain> chain(new DescriptorChain());
  chain->params_ = params;
  const std::vector<float> sigmas = pipelineScales(params);
  int deepest = 0;
  for (float s : sigmas) {
    Level lv;
    lv.sigma = s;
    const int level = params.filter == FilterMode::Pyramid ? pyramidLevel(s, params.pyramidMinSigma) : 0;
    if (level > 0) {
      auto pass = PyramidDescriptorPass::create(ctx, s, level, params);
      if (!pass) return pass.error();
      lv.pyramid = std::move(*pass);
      deepest = std::max(deepest, level);
    } else {
      auto taps = GaussianTaps::create(ctx, s);
      if (!taps) return taps.error();
      lv.taps = *taps;
      auto pass = ScaleDescriptorPass::create(ctx, lv.taps, params);
      if (!pass) return pass.error();
      lv.pass = std::move(*pass);
    }
    chain->levels_.push_back(std::move(lv));
  }
  chain->pyramidLevels_ = deepest;
  if (deepest > 0) {
    auto reduce = PyramidReducePass::create(ctx, params);
    if (!reduce) return reduce.error();
    chain->reduce_ = std::move(*reduce);
  }
  auto coverage = CoverageTilesPass::create(ctx);
  if (!coverage) return coverage.error();
  chain->coverage_ = std::move(*coverage);
  auto lod = LodBlendPass::create(ctx, params);
  if (!lod) return lod.error();
  chain->lod_ = std::move(*lod);
  return chain;
}

std::vector<float> DescriptorChain::scales() const {
  std::vector<float> s;
  for (const Level& lv : levels_) s.push_back(lv.sigma);
  return s;
}

Result<DescriptorImages> DescriptorChain::addTo(RenderGraph& graph, const GBufferImages& gbuffer, ImageHandle sigmaMap,
                                                ImageHandle coverageOverride) {
  if (!gbuffer.normal.valid() || !gbuffer.curvature.valid())
    return makeError(ErrorCode::InvalidArgument, "DescriptorChain::addTo needs the G-buffer's normal and curvature images");
  DescriptorImages out;
  // The coverage tiles first: every descriptor kernel reads them (glsl/ar_coverage.glsl).
  const ImageHandle coverage = coverageOverride.valid() ? coverageOverride : coverage_->addTo(graph, gbuffer.curvature);
  // σ(p) and, with the blend on, its tile mask: every exact scale's kernels read it.
  const LodBlendPass::SigmaInputs sigmaInputs{gbuffer.curvature, sigmaMap, coverage};
  auto target = lod_->addTargetSigma(graph, sigmaInputs);
  if (!target) return target.error();
  out.sigma = *target;
  if (params_.lod != LodMode::Off) {
    auto t = lod_->addScaleTiles(graph, sigmaInputs);
    if (!t) return t.error();
    out.lodTiles = *t;
  }
  std::vector<PyramidLevelImages> pyramid;
  if (reduce_) {
    std::vector<int> need(static_cast<size_t>(pyramidLevels_), 0);
    for (const Level& lv : levels_)
      if (lv.pyramid) {
        int& n = need[static_cast<size_t>(lv.pyramid->level() - 1)];
        n = std::max(n, lv.pyramid->margin());
      }
    pyramid = reduce_->addTo(graph, gbuffer.curvature, gbuffer.normal, requiredPyramidPads(need), coverage);
  }
  for (size_t j = 0; j < levels_.size(); ++j) {
    Level& lv = levels_[j];
    DescriptorLevelImages li;
    li.sigma = lv.sigma;
    ScaleChannelImages c;
    if (lv.pyramid) {
      auto o = lv.pyramid->addTo(graph, {gbuffer.curvature, pyramid[static_cast<size_t>(lv.pyramid->level() - 1)],
                                         out.lodTiles, static_cast<int>(j), coverage});
      if (!o) return o.error();
      c = o->channels;
    } else {
      auto o = lv.pass->addTo(graph, {gbuffer.curvature, gbuffer.normal, out.lodTiles, static_cast<int>(j), coverage});
      if (!o) return o.error();
      c = o->channels;
    }
    li.smoothedCurvature = c.smoothed;
    li.lambda = c.lambda;
    li.L = c.L;
    li.S = c.S;
    out.levels.push_back(li);
  }
  if (params_.lod == LodMode::Off) {
    const DescriptorLevelImages& only = out.levels.front();
    out.smoothedCurvature = only.smoothedCurvature;
    out.lambda = only.lambda;
    out.L = only.L;
    out.S = only.S;
    return out;
  }
  std::vector<ImageHandle> S, k, lambda, L;
  for (const DescriptorLevelImages& li : out.levels) {
    S.push_back(li.S);
    k.push_back(li.smoothedCurvature);
    lambda.push_back(li.lambda);
    L.push_back(li.L);
  }
  // S in place: the last level's S becomes the blend (DescriptorImages documents it).
  auto bS = lod_->addBlendInPlace(graph, "S", sigmaInputs, out.lodTiles, S);
  if (!bS) return bS.error();
  auto bk = lod_->addBlend(graph, "k1s,k2s", sigmaInputs, out.lodTiles, k, VK_FORMAT_R32G32_SFLOAT);
  if (!bk) return bk.error();
  auto bl = lod_->addBlend(graph, "lambda", sigmaInputs, out.lodTiles, lambda, VK_FORMAT_R32_SFLOAT);
  if (!bl) return bl.error();
  auto bL = lod_->addBlend(graph, "L", sigmaInputs, out.lodTiles, L, VK_FORMAT_R32_SFLOAT);
  if (!bL) return bL.error();
  out.S = *bS;
  out.smoothedCurvature = *bk;
  out.lambda = *bl;
  out.L = *bL;
  return out;
}

Result<void> DescriptorChain::setParams(const DescriptorParams& p) {
  AR_TRY(validate(p));
  if (p.lod == LodMode::Off && params_.lod == LodMode::Off && p.sigma != params_.sigma)
    return makeError(ErrorCode::InvalidArgument, "sigma = " + sigmaLabel(p.sigma) + ": without LOD the Gaussian scale (" +
                                                     sigmaLabel(params_.sigma) + ") is fixed by the graph; create a new chain");
  if (p.filter != params_.filter || p.pyramidMinSigma != params_.pyramidMinSigma)
    return makeError(ErrorCode::InvalidArgument, std::string("filter = ") + filterModeName(p.filter) +
                                                     ", pyramidMinSigma = " + sigmaLabel(p.pyramidMinSigma) +
                                                     ": the filtering is fixed by the graph (" +
                                                     filterModeName(params_.filter) + ", " +
                                                     sigmaLabel(params_.pyramidMinSigma) + "); create a new chain");
  // Every check first, so that a refusal changes nothing; the passes' own checks cannot fail
  // after these (same validation, and the LOD checks are the LodBlendPass's).
  AR_TRY(lod_->setParams(p));
  if (reduce_) AR_TRY(reduce_->setParams(p));
  for (Level& lv : levels_) {
    if (lv.pass) AR_TRY(lv.pass->setParams(p));
    if (lv.pyramid) AR_TRY(lv.pyramid->setParams(p));
  }
  params_ = p;
  return {};
}

} // namespace ar
