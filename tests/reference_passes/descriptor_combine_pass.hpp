#pragma once
/// @file descriptor_combine_pass.hpp
/// The Apparent Relief descriptor at one scale (SPEC.md section 7, section 3.3 of the paper):
///   D = K*/κ, κ = |K*|;  L' = mix(κ, L, smoothstep(0, ε, κ));  S = D·L' (0 where κ = 0).
/// K* = (k̂1*, k̂2*) is already 0 on the background (section 5), so "0 where m = 0" holds
/// without reading the mask. One graph pass "DescriptorCombine[σ]" writing S as RG32F.
/// ε is a record-time parameter.

#include <memory>
#include <string>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/graph/render_graph.hpp"
#include "passes/gaussian_taps.hpp"

namespace ar {

class DescriptorCombinePass {
public:
  struct Inputs {
    ImageHandle smoothed;  ///< RG32F (k̂1*, k̂2*)
    ImageHandle L;         ///< R32F L
  };
  struct Outputs {
    ImageHandle S;  ///< RG32F S
  };

  /// `sigma` only names the pass and its image; params validated.
  static Result<std::unique_ptr<DescriptorCombinePass>> create(const VulkanContext& ctx, float sigma,
                                                               const DescriptorParams& params);

  /// Declares the pass; the callbacks capture `this` (see CurvatureSmoothPass::addTo).
  Outputs addTo(RenderGraph& graph, const Inputs& inputs);

  /// Takes ε for the next recordings (validated first; on failure nothing changes).
  Result<void> setParams(const DescriptorParams& params);

private:
  struct Push {
    float epsilon;
  };
  DescriptorCombinePass() = default;

  float sigma_ = 0.0f;
  ComputeKernel kernel_;
  Push push_{};
};

} // namespace ar
