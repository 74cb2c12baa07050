#pragma once
/// @file scale_descriptor_pass.hpp
/// The descriptor of one scale σ (SPEC.md sections 3–7) in two graph passes, the chain's path:
///   "DescriptorH[σ]" reads the G-buffer's curvature (k1, k2, depth, m) and normal
///     (n.x, n.y, n.z, m) images once per sample and writes both horizontal intermediates:
///     RGBA32F (Σ m·S_α(k1)·g, Σ m·S_α(k2)·g, Σ m·g, m(p)) and RGBA32F (a1 ⊗ g', a1 ⊗ g,
///     a2 ⊗ g', a2 ⊗ g) with a_c = m·n_c;
///   "DescriptorV[σ]" filters both along y and writes, from registers, k̂* (RG32F), λ (R32F),
///     L = E_β(S_αL(σ^(2γ)·λ)) (R32F) and S = combine(k̂*, L) (RG32F).
/// Each invocation computes kFilterBlock outputs along its filter direction. The sums and
/// helpers are those of the separate reference passes (CurvatureSmoothPass,
/// NormalGradientPass, CurvednessPass, DescriptorCombinePass, tested one by one against the
/// double reference), in the same order, so the outputs are theirs bit for bit; the fusion
/// saves two dispatches and the k̂* store and reload (docs/PERFORMANCE.md has the figures).
/// σ is fixed at creation; α, B, γ, αL, β and ε are record-time parameters.
/// With the LOD blend on (params.lod ≠ Off at creation) both kernels read the blend's tile
/// mask (LodBlendPass::addScaleTiles) and skip what no blend reads at this scale's level:
/// DescriptorV the 8×8 tiles whose bit is clear, DescriptorH the rows no kept vertical output
/// reaches. Those pixels of the four channels stay unwritten, which is what lets 4 LOD scales
/// cost about what the pixels of each scale cost; the blended results are unchanged to the bit.
/// Both read the G-buffer's coverage tiles (CoverageTilesPass) and skip the samples of a window
/// that meets no covered tile, which are all zero there: the outputs are the same to the bit,
/// at the cost of a few tile loads per invocation (glsl/ar_coverage.glsl).
/// DescriptorV stores only S when the compiled graph consumes none of k̂*, λ, L (a second
/// kernel, LeanKernel). Both also dispatch only the workgroups of lodLevelRegion() (recomputed by setParams): on
/// lavapipe a workgroup that returns at once still costs ≈ 10 µs, ≈ 20 ms per pass at 1080p.

#include <cstdint>
#include <memory>

#include "engine/descriptor/params.hpp"
#include "engine/graph/render_graph.hpp"
#include "passes/compute_pass.hpp"
#include "passes/gaussian_taps.hpp"

namespace ar {

/// The region of a horizontal pass (of `width` × `height`) that a vertical pass dispatched over
/// `vertical` reads: the vertical pass computes whole blocks of kFilterBlock rows (and columns
/// in groups of 8), and a block reads `radius` rows beyond both ends, where one non-finite
/// sample, even at a zero weight, spoils every output of the block. So: the vertical blocks the
/// region meets, widened by `radius` rows. Empty for an empty region.
TexelRect verticalBlocksInputRegion(const TexelRect& vertical, uint32_t width, uint32_t height, uint32_t radius);

/// The four per-pixel channels of one scale (SPEC sections 5–7), as every descriptor path
/// (exact: ScaleDescriptorPass; fast: PyramidDescriptorPass) writes them.
struct ScaleChannelImages {
  ImageHandle smoothed;  ///< RG32F (k̂1*, k̂2*)
  ImageHandle lambda;    ///< R32F λ
  ImageHandle L;         ///< R32F L
  ImageHandle S;         ///< RG32F S
};
/// Creates them in `graph` at its size, named "k1s,k2s[σ]", "lambda[σ]", "L[σ]", "S[σ]".
ScaleChannelImages createScaleChannelImages(RenderGraph& graph, float sigma);

class ScaleDescriptorPass {
public:
  struct Inputs {
    ImageHandle curvature;  ///< RGBA32F (k1, k2, depth, m), G-buffer
    ImageHandle normal;     ///< RGBA32F (n.x, n.y, n.z, m), G-buffer
    ImageHandle lodTiles;   ///< the LOD blend's tile mask; required with the blend on, ignored otherwise
    int lodLevel = 0;       ///< this scale's index j among the blend's levels
    ImageHandle coverage;   ///< CoverageTilesPass's tiles of these G-buffer images; required
  };
  struct Outputs {
    ImageHandle smoothH;    ///< RGBA32F, the smoothing's horizontal half
    ImageHandle gradientH;  ///< RGBA32F, the normal gradients' horizontal half
    ScaleChannelImages channels;
  };

  /// Creates both kernels for scale `taps->sigma()`; params validated (InvalidArgument otherwise).
  static Result<std::unique_ptr<ScaleDescriptorPass>> create(const VulkanContext& ctx,
                                                             std::shared_ptr<const GaussianTaps> taps,
                                                             const DescriptorParams& params);

  /// Declares both passes; their callbacks read this object's push constants at every
  /// recording, so it must outlive the compiled graph. InvalidArgument without the tile mask
  /// when the blend is on.
  Result<Outputs> addTo(RenderGraph& graph, const Inputs& inputs);

  /// Takes α, B, γ, αL, β and ε for the next recordings (validated first; nothing changes on failure).
  Result<void> setParams(const DescriptorParams& params);

  float sigma() const { return taps_->sigma(); }

private:
  struct HorizontalPush {
    float kOverAlpha;  // K/α
    int32_t level;     // LOD level j (tile mask bit)
  };
  struct VerticalPush {
    float lambdaScale;  // σ^(2γ)·K/αL
    float expBeta;      // exp(β)
    float epsilon;      // ε
    int32_t level;      // LOD level j (tile mask bit)
  };
  ScaleDescriptorPass() = default;

  std::shared_ptr<const GaussianTaps> taps_;
  ComputeKernel horizontal_, vertical_;
  ComputeKernel verticalLean_;  // stores S only, run when nothing consumes k̂*, λ and L
  void updateRegions();

  bool lodTiles_ = false;
  DescriptorParams params_{};
  uint32_t width_ = 0, height_ = 0;  // the graph's, known from addTo on
  TexelRect hRegion_{}, vRegion_{};
  HorizontalPush hpush_{};
  VerticalPush vpush_{};
};

} // namespace ar
