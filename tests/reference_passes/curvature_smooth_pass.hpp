#pragma once
/// @file curvature_smooth_pass.hpp
/// Convexity: the scaled, mask-normalized smoothing of the principal curvatures (SPEC.md
/// sections 3 and 5, section 3.1 of the paper):
///   k̂i = S_α(ki) = tanh(ki·K/α),
///   k̂i*(p) = [g ⊗ (m·k̂i)](p) / [g ⊗ m](p) where m(p) = 1 and the denominator > 1e−6, else 0.
/// Two graph passes: "CurvatureSmoothH[σ]" reads the G-buffer's curvature image and filters
/// (m·k̂1, m·k̂2, m) along x into an RGBA32F intermediate (its w carries m(p)); then
/// "CurvatureSmoothV[σ]" filters along y and normalizes into RG32F (k̂1*, k̂2*).
///
/// σ (the Gaussian) is fixed at creation; α and B (K) are record-time parameters.

#include <memory>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/graph/render_graph.hpp"
#include "passes/gaussian_taps.hpp"

namespace ar {

class CurvatureSmoothPass {
public:
  struct Inputs {
    ImageHandle curvature;  ///< RGBA32F (k1, k2, depth, m), passes/gbuffer_layout.hpp
  };
  struct Outputs {
    ImageHandle horizontal;  ///< RGBA32F (Σ m·k̂1·g, Σ m·k̂2·g, Σ m·g, m) along x, intermediate
    ImageHandle smoothed;    ///< RG32F (k̂1*, k̂2*)
  };

  /// Creates the kernels for scale `taps->sigma()` and takes the record-time parameters from
  /// `params` (validated; InvalidArgument otherwise).
  static Result<std::unique_ptr<CurvatureSmoothPass>> create(const VulkanContext& ctx,
                                                             std::shared_ptr<const GaussianTaps> taps,
                                                             const DescriptorParams& params);

  /// Declares the two passes and their images in `graph`. The callbacks capture `this`: the
  /// pass object must outlive every graph compiled from the declaration; its descriptor
  /// sets belong to the latest compiled graph, so only that one may be recorded.
  Outputs addTo(RenderGraph& graph, const Inputs& inputs);

  /// Takes α and B from `params` for the next recordings (validated first; on failure nothing
  /// changes).
  Result<void> setParams(const DescriptorParams& params);

  float sigma() const { return taps_->sigma(); }

private:
  struct Push {
    float kOverAlpha;
  };
  CurvatureSmoothPass() = default;

  std::shared_ptr<const GaussianTaps> taps_;
  ComputeKernel horizontal_, vertical_;
  Push push_{};
};

} // namespace ar
