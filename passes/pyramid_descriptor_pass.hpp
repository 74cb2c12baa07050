#pragma once
/// @file pyramid_descriptor_pass.hpp
/// The descriptor of one scale σ in the pyramid fast mode (FilterMode::Pyramid), filtered at
/// pyramid level l ≥ 1 (passes/pyramid_taps.hpp, PyramidReducePass) in three graph passes:
///   "PyramidH[σ]" filters the level's inputs along x with the designed coarse kernels:
///     RGBA32F (Σ m·k̂1·g, Σ m·k̂2·g, Σ m·g, 0) and RGBA32F (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g);
///   "PyramidV[σ]" along y: the linear fields RGBA32F (g ⊗ m·k̂1, g ⊗ m·k̂2, g ⊗ m, 0) and
///     RGBA32F (∂x a1, ∂y a1, ∂x a2, ∂y a2) at the level's size;
///   "PyramidExpand[σ]" reads both at every full-resolution pixel p (quintic interpolation at
///     p/2^l over coarse offsets −2 .. 3, pyramidInterpolationWeights()) and
///     writes, as ScaleDescriptorPass does, k̂* (RG32F), λ (R32F), L (R32F) and S (RG32F), with
///     the same per-pixel helpers (m(p) from the G-buffer).
/// σ and l are fixed at creation; α is the reduction's, γ, αL, β and ε are record-time
/// parameters here.

#include <cstdint>
#include <memory>

#include "engine/descriptor/params.hpp"
#include "engine/graph/render_graph.hpp"
#include "passes/gaussian_taps.hpp"
#include "passes/pyramid_reduce_pass.hpp"
#include "passes/scale_descriptor_pass.hpp"

namespace ar {

class PyramidDescriptorPass {
public:
  struct Inputs {
    ImageHandle curvature;      ///< RGBA32F (k1, k2, depth, m), G-buffer (for m(p))
    PyramidLevelImages level;   ///< the pyramid level this scale is filtered at
    ImageHandle lodTiles;       ///< the LOD blend's tile mask; required with the blend on, ignored otherwise
    int lodLevel = 0;           ///< this scale's index j among the blend's levels
    ImageHandle coverage;       ///< CoverageTilesPass's tiles of the G-buffer; required
  };
  struct Outputs {
    ImageHandle smoothH, gradientH;  ///< RGBA32F, the horizontal halves (level size)
    ImageHandle fields;              ///< RGBA32F, the smoothed inputs (level size)
    ImageHandle gradients;           ///< RGBA32F (∂x a1, ∂y a1, ∂x a2, ∂y a2) (level size)
    ScaleChannelImages channels;     ///< k̂*, λ, L, S at full size
  };

  /// Designs the coarse kernels of `sigma` at `level` (1..kPyramidMaxLevel), uploads them and
  /// creates the three kernels; InvalidArgument for a bad σ, level or params.
  static Result<std::unique_ptr<PyramidDescriptorPass>> create(const VulkanContext& ctx, float sigma, int level,
                                                               const DescriptorParams& params);

  /// Declares the three passes; this object must outlive the compiled graph. With the LOD
  /// blend on (params.lod at creation), PyramidExpand skips the tiles without bit
  /// `inputs.lodLevel` of `inputs.lodTiles` and dispatches only the workgroups of
  /// lodLevelRegion() (recomputed by setParams), as ScaleDescriptorPass does, and PyramidH/V
  /// only the level pixels that region's expansion reads; those pixels of the level's images
  /// stay unwritten. InvalidArgument without a tile mask then.
  /// PyramidH and V skip the samples of a window made from no covered G-buffer pixel, and the
  /// lean PyramidExpand (S alone) the blocks of uncovered tiles (glsl/ar_coverage.glsl); the
  /// outputs are the same to the bit.
  Result<Outputs> addTo(RenderGraph& graph, const Inputs& inputs);

  /// Takes γ, αL, β and ε for the next recordings (validated first; nothing changes on failure).
  Result<void> setParams(const DescriptorParams& params);

  float sigma() const { return sigma_; }
  int level() const { return level_; }
  /// How far beyond the image (in level pixels) this scale reads its level: the coarse
  /// kernels' radius plus the interpolation's three.
  int margin() const { return taps_->radius() + 3; }

private:
  struct ExpandPush {
    float lambdaScale;  // σ^(2γ)·K/αL
    float expBeta;      // exp(β)
    float epsilon;      // ε
    int32_t pad;        // the level's margin
    int32_t level;      // the LOD level j (tile mask bit)
  };
  struct FilterPush {
    int32_t level;  // the pyramid level l
    int32_t pad;    // its margin
  };
  PyramidDescriptorPass() = default;

  float sigma_ = 0.0f;
  int level_ = 0;
  std::shared_ptr<GaussianTaps> taps_;
  ComputeKernel horizontal_, vertical_, expand_;
  ComputeKernel expandLean_;  // stores S only, run when nothing consumes k̂*, λ and L
  ExpandPush push_{};
  FilterPush filterPush_{};
  void updateRegions();

  bool lodTiles_ = false;
  DescriptorParams params_{};
  uint32_t width_ = 0, height_ = 0, levelWidth_ = 0, levelHeight_ = 0;
  TexelRect region_{};            // full resolution: PyramidExpand
  TexelRect hRegion_{}, vRegion_{};  // the level's stored pixels: PyramidH, PyramidV
};

} // namespace ar
