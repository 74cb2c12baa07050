#pragma once
/// @file descriptor_chain.hpp
/// The whole Apparent Relief descriptor on the GPU (SPEC.md sections 3-8): for each scale
/// (one at params.sigma with LodMode::Off, else the M geometric scales σ_j)
///   CoverageTiles (once) → which 8×8 tiles hold covered pixels, read by every kernel below
///     to skip windows made from no covered pixel (the same outputs to the bit),
///   DescriptorH → both horizontal filter halves from one read of the G-buffer,
///   DescriptorV → k̂*, λ, L, S_j from registers (ScaleDescriptorPass: two passes per scale),
/// then, with LOD, LodSigma → σ(p) and LodBlend.S → S. With FilterMode::Pyramid a scale of
/// pyramid level l ≥ 1 (pyramid_taps.hpp) runs PyramidH, PyramidV and PyramidExpand instead
/// (PyramidDescriptorPass), on the levels PyramidReduce makes once per frame.
///
/// Typical use:
///   auto chain = DescriptorChain::create(ctx, params);            // validates, builds kernels
///   RenderGraph g(w, h);  GBufferImages gb = ...;                   // imported or rasterized
///   auto images = (*chain)->addTo(g, gb);                           // declares the passes
///   g.markOutput(images->S);                                        // and whatever else to export
///   auto cg = CompiledGraph::compile(ctx, std::move(g));
///   (*chain)->setParams(newParams);                                 // between recordings
///   cg->record(cmd);
/// Only what contributes to a marked output (or an imported image) runs: intermediates and
/// exports nobody asks for are culled by the graph and cost nothing.
///
/// Exported channels with LOD **(choice)**: `smoothedCurvature`, `lambda` and `L` are blended
/// across the scales with the same weights as S (a "LodBlend.<name>" pass each, culled unless
/// exported), so that every exported channel describes the same σ(p). Without LOD they are the
/// single pipeline's own images.

#include <memory>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/render_graph.hpp"
#include "engine/vk/context.hpp"
#include "passes/coverage_tiles_pass.hpp"
#include "passes/gbuffer_layout.hpp"
#include "passes/lod_blend_pass.hpp"
#include "passes/pyramid_descriptor_pass.hpp"
#include "passes/pyramid_reduce_pass.hpp"
#include "passes/scale_descriptor_pass.hpp"

namespace ar {

/// The images of one scale's pipeline.
struct DescriptorLevelImages {
  float sigma = 0.0f;
  ImageHandle smoothedCurvature;  ///< RG32F (k̂1*, k̂2*)
  /// RGBA32F (∂x a1, ∂y a1, ∂x a2, ∂y a2): not produced by the chain (invalid handle), whose
  /// vertical pass keeps the gradients in registers; NormalGradientPass (tests) gives them.
  ImageHandle gradients;
  ImageHandle lambda;             ///< R32F λ
  ImageHandle L;                  ///< R32F L
  ImageHandle S;                  ///< RG32F S_j
};

/// Handles of the descriptor's channels (SPEC section 11 names in brackets).
struct DescriptorImages {
  ImageHandle smoothedCurvature;  ///< RG32F (k1s, k2s)
  ImageHandle lambda;             ///< R32F [lambda], before normalization
  ImageHandle L;                  ///< R32F [L]
  ImageHandle S;                  ///< RG32F (S.X, S.Y), after the LOD blend when one is used
  ImageHandle sigma;              ///< R32F [sigma] σ(p) (params.sigma everywhere without LOD)
  /// One per scale. With the LOD blend on, a scale's images are written only in the 8×8
  /// tiles where a blend reads that scale (LodScaleTiles): elsewhere they keep whatever the
  /// memory held; and S is blended in place into the last scale's S image, so that
  /// `levels.back().S` is `S` (the blend, not the scale). Export the blended channels above,
  /// not these.
  std::vector<DescriptorLevelImages> levels;
  ImageHandle lodTiles;  ///< R32F tile mask of the blend (invalid without LOD)
};

class DescriptorChain {
public:
  /// Validates `params` (InvalidArgument naming the field otherwise) and creates one set of
  /// passes per scale. α must be resolved (params.alpha is used as given).
  static Result<std::unique_ptr<DescriptorChain>> create(const VulkanContext& ctx, const DescriptorParams& params);

  /// Declares every pass in `graph` reading the G-buffer's normal and curvature images (both of
  /// the graph's size). `sigmaMap` (R32F, graph size) is required with LodMode::Map. The
  /// callbacks capture the pass objects: the chain must outlive the compiled graph.
  /// `coverageOverride`, when given, replaces the chain's own CoverageTiles pass (an R32F
  /// image of ⌈w/8⌉ × ⌈h/8⌉ tiles, non-zero where a tile may hold a covered pixel): the tests
  /// pass an all-covered one to run every kernel without skipping and compare to the bit.
  Result<DescriptorImages> addTo(RenderGraph& graph, const GBufferImages& gbuffer, ImageHandle sigmaMap = {},
                                 ImageHandle coverageOverride = {});

  /// Record-time parameters for the next recordings: α, B, γ, αL, β, ε, and σ(p)'s (uniform σ
  /// with LOD, depth range, focus point and radius, uniform/depth/focus switch). Validates
  /// first; refuses, with a message naming the field and changing nothing, what needs a new
  /// graph: sigma without LOD, lod on/off, to/from map, scales, sigmaMin, sigmaMax with LOD,
  /// filter, pyramidMinSigma.
  Result<void> setParams(const DescriptorParams& params);

  const DescriptorParams& params() const { return params_; }
  /// σ of each pipeline (one without LOD).
  std::vector<float> scales() const;

private:
  // One scale: exact (taps, pass) or, in the pyramid fast mode above its level 0, pyramid.
  struct Level {
    float sigma = 0.0f;
    std::shared_ptr<GaussianTaps> taps;
    std::unique_ptr<ScaleDescriptorPass> pass;
    std::unique_ptr<PyramidDescriptorPass> pyramid;
  };
  DescriptorChain() = default;

  DescriptorParams params_{};
  std::vector<Level> levels_;
  std::unique_ptr<LodBlendPass> lod_;
  std::unique_ptr<CoverageTilesPass> coverage_;  // the tiles every filter kernel reads
  std::unique_ptr<PyramidReducePass> reduce_;  ///< with a pyramid scale only
  int pyramidLevels_ = 0;                      ///< the deepest level a scale uses
};

} // namespace ar
