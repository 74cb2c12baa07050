#pragma once
/// @file curvedness_pass.hpp
/// Curvedness (SPEC.md section 6, section 3.2 of the paper), per pixel, from the normal
/// gradients of NormalGradientPass:
///   Di Zenzo tensor N11 = ∂x·∂x, N12 = ∂x·∂y, N22 = ∂y·∂y with ∂x = (∂x a1, ∂x a2), ∂y = (∂y a1, ∂y a2);
///   λ = (N11 + N22)/2 + hypot((N11 − N22)/2, N12) (largest eigenvalue, stable form);
///   λ_n = σ^(2γ)·λ, L0 = S_αL(λ_n), L = E_β(L0).
/// One graph pass "Curvedness[σ]" writing λ (R32F, before normalization) and L (R32F).
/// σ is fixed at creation; γ, αL, β and B are record-time parameters.

#include <memory>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/graph/render_graph.hpp"
#include "passes/gaussian_taps.hpp"

namespace ar {

class CurvednessPass {
public:
  struct Inputs {
    ImageHandle gradients;  ///< RGBA32F (∂x a1, ∂y a1, ∂x a2, ∂y a2)
  };
  struct Outputs {
    ImageHandle lambda;  ///< R32F λ
    ImageHandle L;       ///< R32F L
  };

  /// `sigma` is the scale of the gradients (for σ^(2γ)); params validated.
  static Result<std::unique_ptr<CurvednessPass>> create(const VulkanContext& ctx, float sigma,
                                                        const DescriptorParams& params);

  /// Declares the pass; the callbacks capture `this` (see CurvatureSmoothPass::addTo).
  Outputs addTo(RenderGraph& graph, const Inputs& inputs);

  /// Takes γ, αL, β and B for the next recordings (validated first; on failure nothing changes).
  Result<void> setParams(const DescriptorParams& params);

  float sigma() const { return sigma_; }

private:
  struct Push {
    float lambdaScale;  // σ^(2γ)·K/αL
    float expBeta;      // exp(β)
  };
  CurvednessPass() = default;

  float sigma_ = 0.0f;
  ComputeKernel kernel_;
  Push push_{};
};

/// The chain's fused path: the vertical half of the normal gradients (NormalGradientPass),
/// the curvedness (CurvednessPass) and the combining (DescriptorCombinePass) in one graph pass
/// "NormalGradientV+Curvedness+Combine[σ]". Each invocation filters 8 outputs along y, keeps
/// their four derivatives in registers and writes λ (R32F), L (R32F) and S (RG32F) from them
/// and k̂* at the same pixel, with the same formulas (glsl/ar_common.glsl) as the three separate
/// kernels: the RGBA32F gradients image, its store and reload, the reload of L and two
/// dispatches are saved. σ is fixed at creation; γ, αL, β, B and ε are record-time parameters.
class FusedCurvednessPass {
public:
  struct Inputs {
    ImageHandle horizontal;  ///< RGBA32F (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g), NormalGradientPass::addHorizontalTo
    ImageHandle smoothed;    ///< RG32F (k̂1*, k̂2*), CurvatureSmoothPass
  };
  struct Outputs {
    ImageHandle lambda;  ///< R32F λ
    ImageHandle L;       ///< R32F L
    ImageHandle S;       ///< RG32F S
  };

  /// Creates the kernel for scale `taps->sigma()`; params validated (InvalidArgument otherwise).
  static Result<std::unique_ptr<FusedCurvednessPass>> create(const VulkanContext& ctx,
                                                             std::shared_ptr<const GaussianTaps> taps,
                                                             const DescriptorParams& params);

  /// Declares the pass; the callbacks capture `this` (see CurvatureSmoothPass::addTo).
  Outputs addTo(RenderGraph& graph, const Inputs& inputs);

  /// Takes γ, αL, β, B and ε for the next recordings (validated first; on failure nothing changes).
  Result<void> setParams(const DescriptorParams& params);

  float sigma() const { return taps_->sigma(); }

private:
  struct Push {
    float lambdaScale;  // σ^(2γ)·K/αL
    float expBeta;      // exp(β)
    float epsilon;      // ε
  };
  FusedCurvednessPass() = default;

  std::shared_ptr<const GaussianTaps> taps_;
  ComputeKernel kernel_;
  Push push_{};
};

} // namespace ar
