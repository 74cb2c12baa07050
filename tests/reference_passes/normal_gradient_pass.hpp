#pragma once
/// @file normal_gradient_pass.hpp
/// Image-space gradients of the normal field (SPEC.md section 6, section 3.2 of the paper):
/// a_c = m·n_c for c ∈ {1, 2} (background zeroed, so silhouettes respond), and
/// ∇a_c = (a_c ⊗ g_x, a_c ⊗ g_y) with g_x = g'(x)g(y), g_y = g(x)g'(y) and
/// (f ⊗ h)(x) = Σ_t f(x − t)h(t), g'(t) = −t·e(t)/Σu²e(u): the ramp f = x gives +1.
/// Two graph passes: "NormalGradientH[σ]" reads the G-buffer's normal image and writes RGBA32F
/// (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g) along x; "NormalGradientV[σ]" filters along y into RGBA32F
/// (∂x a1, ∂y a1, ∂x a2, ∂y a2). No record-time parameters. DescriptorChain uses only the
/// horizontal half (addHorizontalTo) and fuses the vertical one with the curvedness and the
/// combining (FusedCurvednessPass).

#include <memory>
#include <vector>

#include "engine/graph/compiled_graph.hpp"
#include "engine/graph/render_graph.hpp"
#include "passes/gaussian_taps.hpp"

namespace ar {

class NormalGradientPass {
public:
  struct Inputs {
    ImageHandle normal;  ///< RGBA32F (n.x, n.y, n.z, m), passes/gbuffer_layout.hpp
  };
  struct Outputs {
    ImageHandle horizontal;  ///< RGBA32F (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g) along x, intermediate
    ImageHandle gradients;   ///< RGBA32F (∂x a1, ∂y a1, ∂x a2, ∂y a2)
  };

  /// Creates the kernels for scale `taps->sigma()`.
  static Result<std::unique_ptr<NormalGradientPass>> create(const VulkanContext& ctx,
                                                            std::shared_ptr<const GaussianTaps> taps);

  /// Declares the two passes and their images. The callbacks capture `this`: the pass object
  /// must outlive every graph compiled from the declaration; only the latest compiled graph
  /// may be recorded (the sets are the pass object's).
  Outputs addTo(RenderGraph& graph, const Inputs& inputs);

  /// Declares only "NormalGradientH[σ]" and returns its RGBA32F intermediate, for
  /// FusedCurvednessPass (passes/curvedness_pass.hpp), which does the vertical half itself.
  /// Same lifetime rules as addTo.
  ImageHandle addHorizontalTo(RenderGraph& graph, const Inputs& inputs);

  float sigma() const { return taps_->sigma(); }

private:
  NormalGradientPass() = default;

  std::shared_ptr<const GaussianTaps> taps_;
  ComputeKernel horizontal_, vertical_;
};

} // namespace ar
