#pragma once
/// @file lod_blend_pass.hpp
/// The multi-scale LOD blend (SPEC.md section 8, section 3.3 and Figure 5 of the paper).
///
/// - "LodSigma": the per-pixel target scale σ(p) (R32F) from `uniform` (σ everywhere), `depth`
///   (σ_near at z_near to σ_far at z_far, smoothstep between; depth is the z channel of the
///   G-buffer's curvature image, a non-finite depth reads as far), `focus` (σ_min at the focus
///   point rising to σ_max at distance ≥ r) or `map` (a user R32F image of the graph's size).
///   With LodMode::Off it writes params.sigma everywhere, so that σ is always exportable. It
///   runs only where something reads σ (an export): the other passes compute σ(p) themselves.
/// - The blend's per-pixel choice (j, t): for the scales σ_j (fixed at creation, geometric
///   from σ_min to σ_max), with σ(p) clamped to [σ_0, σ_{M−1}], the largest j ≤ M − 2 with
///   σ_j ≤ σ and t = log(σ/σ_j)/log(σ_{j+1}/σ_j); in uniform mode computed on the host, in the
///   others per pixel where it is used (glsl/lod_sigma.glsl).
/// - "LodScaleTiles": per tile of kLodTile × kLodTile pixels, the bit mask of the levels the
///   blends read there (bit j where t < 1, bit j + 1 where t > 0; in focus mode the levels of
///   the σ interval of the tile, from two evaluations), R32F holding the mask as an exact
///   integer. The descriptor kernels of level j skip the tiles without bit j
///   (ScaleDescriptorPass), so each scale costs about the pixels that use it.
/// - "LodBlend.<name>": (1 − t)·v_j + t·v_{j+1} for levels v_j, RG32F (S, k̂*) or R32F (λ, L).
///   Only the levels with non-zero weight that the tile mask holds are read (the mask and the
///   blend compute σ(p) separately; where their last bits differ across a level's border the
///   level left out has a weight below that difference and the other takes weight 1), so a
///   blend never reads a texel its level's kernels skipped.
///
/// The LOD mode may switch at record time among uniform, depth and focus (and every σ(p)
/// parameter with it); Off, Map and the scales are part of the graph's configuration.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/graph/render_graph.hpp"
#include "passes/compute_pass.hpp"
#include "passes/gaussian_taps.hpp"

namespace ar {

/// Edge of the LOD blend's tiles in pixels: the descriptor kernels' block and workgroup edge.
inline constexpr uint32_t kLodTile = 8;
/// Tiles along an image edge of `pixels` (the tile images of the LOD mask and the coverage).
inline constexpr uint32_t lodTileCount(uint32_t pixels) { return (pixels + kLodTile - 1) / kLodTile; }

/// A rectangle of a width × height image that holds every pixel where a blend of `params`
/// may read level `level` (0-based, scale order), computed on the host from σ(p)'s
/// definition, conservatively (σ compared with a 1e-4 relative margin, distances with 2
/// pixels): in focus mode the bounding box of the disk around the focus point inside which
/// σ(p) stays below σ_{level+1} (for the level below the last, the focus radius: beyond it
/// σ(p) is σ_max exactly and the last level is read alone; the whole image for the last level); in uniform mode the
/// whole image or nothing; the whole image for the depth and map modes, which only the
/// device knows. Empty (x0 = x1 = 0) where the level is read nowhere. The descriptor
/// kernels of a level dispatch only over it (the tile mask then skips what it still holds).
TexelRect lodLevelRegion(const DescriptorParams& params, int level, uint32_t width, uint32_t height);

class LodBlendPass {
public:
  struct SigmaInputs {
    ImageHandle curvature;  ///< RGBA32F (k1, k2, depth, m): depth for LodMode::Depth
    ImageHandle sigmaMap;   ///< R32F σ values, required for LodMode::Map, ignored otherwise
    /// CoverageTilesPass's tiles, required by the blends: the in-place blend of S leaves the
    /// uncovered tiles whose mask holds the last level as they are (every level's S is 0 there).
    ImageHandle coverage;
  };

  /// Validates `params` and fixes the scales (lodScales(params) unless params.lod is Off).
  static Result<std::unique_ptr<LodBlendPass>> create(const VulkanContext& ctx, const DescriptorParams& params);

  /// Declares "LodSigma" writing σ(p) (R32F). For LodMode::Map (here and below),
  /// `inputs.sigmaMap` must be valid (InvalidArgument otherwise).
  Result<ImageHandle> addTargetSigma(RenderGraph& graph, const SigmaInputs& inputs);

  /// Declares "LodScaleTiles" returning the tile mask, R32F of ⌈width/kLodTile⌉ ×
  /// ⌈height/kLodTile⌉. Refused with LodMode::Off.
  Result<ImageHandle> addScaleTiles(RenderGraph& graph, const SigmaInputs& inputs);

  /// Declares "LodBlend.<name>" blending `levels` (one per scale, in scale order, all of
  /// `format`, VK_FORMAT_R32G32_SFLOAT or VK_FORMAT_R32_SFLOAT) with the per-pixel choice,
  /// reading only the levels that `tiles` (addScaleTiles()) holds. Refused with LodMode::Off,
  /// for a level count other than scales().size(), another format or no tile mask.
  Result<ImageHandle> addBlend(RenderGraph& graph, const std::string& name, const SigmaInputs& inputs,
                               ImageHandle tiles, std::span<const ImageHandle> levels, VkFormat format);

  /// The same blend of RG32F levels written in place into the last level's image (returned):
  /// it runs only on the pixels of the levels below the last (the union of their
  /// lodLevelRegion()s, recomputed by setParams) and leaves the tiles whose mask holds the last
  /// level alone, whose blend that image already is. The last level's image then holds the
  /// blend, not the level. For S, which every consumer reads blended.
  Result<ImageHandle> addBlendInPlace(RenderGraph& graph, const std::string& name, const SigmaInputs& inputs,
                                      ImageHandle tiles, std::span<const ImageHandle> levels);

  /// Takes the σ(p) parameters (and the uniform/depth/focus choice) for the next recordings.
  /// Refuses (InvalidArgument, nothing changed) invalid params and changes that need a new
  /// graph: Off ↔ on, Map ↔ not Map, and with LOD on, scales, sigmaMin or sigmaMax.
  Result<void> setParams(const DescriptorParams& params);

  /// σ_j (empty with LodMode::Off).
  const std::vector<float>& scales() const { return scales_; }

private:
  struct SigmaPush {
    int32_t mode;
    float sigma;
    float depthNear, depthFar, sigmaNear, sigmaFar;
    float focusX, focusY, focusRadius;
    float sigmaMin, sigmaMax;
    float uniformJ, uniformT;     // the choice in uniform mode
    float firstScale, lastScale;  // σ_0, σ_{M−1}
    float logScale[8];            // log σ_j, the last repeated up to 8
  };
  // Bindings 0 and 1 of every kernel (InvalidArgument: map mode without a map).
  Result<std::vector<KernelBinding>> sigmaBindings(const SigmaInputs& inputs) const;
  // Those and the tile mask of a blend of `levels` levels, checked (InvalidArgument otherwise).
  Result<std::vector<KernelBinding>> blendBindings(const std::string& name, const SigmaInputs& inputs, ImageHandle tiles,
                                                   size_t levels) const;
  void updateInPlaceRegion();
  LodBlendPass() = default;

  DescriptorParams params_{};
  std::vector<float> scales_;
  ComputeKernel sigmaKernel_, tilesKernel_, blendRG_, blendR_, blendInPlace_;
  uint32_t width_ = 0, height_ = 0;
  TexelRect inPlaceRegion_{};
  SigmaPush sigmaPush_{};
};

} // namespace ar
