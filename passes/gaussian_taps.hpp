#pragma once
/// @file gaussian_taps.hpp
/// The weight table of the blocked separable Gaussian filters (glsl/ar_gaussian.glsl) and the
/// filter-pass helper the descriptor passes share.
///
/// A filter invocation computes kFilterBlock consecutive outputs along the filter direction
/// from the 2R + kFilterBlock samples they share. The table has one row per sample i and, per
/// row, the weight of that sample for each of the block's outputs, for the smoothing kernel g
/// and the derivative kernel g' of SPEC section 4 (zero where the tap falls outside −R..R), so
/// the shader's inner loop is branch-free and reads four vec4 per sample:
///   row i = { g[o = 0..3], g[o = 4..7], g'[o = 0..3], g'[o = 4..7] },
///   weight(i, o) = h[o + 2R − i] for 0 ≤ o + 2R − i ≤ 2R, else 0 (h stored at index t + R).
/// The table is sized for the largest radius (R = 192, σ = 64: 25 KiB; 50 KiB for a block of
/// 16, row = { g[o = 0..15], g'[o = 0..15] }), so one uniform-block
/// declaration serves every σ; R itself is the kernels' specialization constant 0.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/graph/render_graph.hpp"
#include "engine/vk/pipeline.hpp"
#include "engine/vk/resources.hpp"

namespace ar {

/// Outputs per invocation along the filter direction (AR_BLOCK in glsl/ar_gaussian.glsl).
inline constexpr int kFilterBlock = 8;
/// Another block the table supports (ar_gaussian.glsl takes any multiple of 4 as AR_BLOCK);
/// 16 (and 4, and 1) measured slower than 8 on lavapipe: register spills (docs/PERFORMANCE.md).
inline constexpr int kWideFilterBlock = 16;
/// Largest kernel radius, ceil(3 · 64) (AR_MAX_RADIUS in glsl/ar_gaussian.glsl).
inline constexpr int kFilterMaxRadius = 192;

/// The expanded table as floats ((block / 2) · (2·192 + block) vec4), for σ in [0.5, 64] and a
/// block of kFilterBlock or kWideFilterBlock outputs. Exposed for tests.
std::vector<float> gaussianTapTable(float sigma, int block = kFilterBlock);
/// The same table for any pair of kernels (smoothing g, derivative d, both of odd length
/// 2R + 1 with R ≤ 192, entry t + R), e.g. the designed coarse kernels of pyramid_taps.hpp.
std::vector<float> expandTapTable(const std::vector<float>& g, const std::vector<float>& d, int block = kFilterBlock);

/// The table of one σ in a uniform buffer, shared by the filter passes of that scale.
class GaussianTaps {
public:
  /// Builds and uploads the table; InvalidArgument when σ is outside [0.5, 64].
  static Result<std::shared_ptr<GaussianTaps>> create(const VulkanContext& ctx, float sigma);
  /// The table of kernels `g` and `d` (expandTapTable()) standing for scale `sigma` (its
  /// name); InvalidArgument for mismatched or too long kernels.
  static Result<std::shared_ptr<GaussianTaps>> createFromKernels(const VulkanContext& ctx, float sigma,
                                                                 const std::vector<float>& g,
                                                                 const std::vector<float>& d);

  float sigma() const { return sigma_; }
  int radius() const { return radius_; }
  VkBuffer buffer() const { return buffer_.handle(); }
  /// The specialization constant (id 0 = R) of the filter kernels.
  SpecConstant radiusConstant() const { return SpecConstant{0, static_cast<uint32_t>(radius_)}; }

private:
  float sigma_ = 0.0f;
  int radius_ = 0;
  Buffer buffer_;
};

/// "2", "0.5", "1.41421": σ as it appears in pass and image names.
/// Which half of a separable filter a pass computes.
enum class FilterAxis { Horizontal, Vertical };

/// Declares one half of a separable Gaussian filter: a compute pass reading `src` and
/// writing `dst` with `kernel`, whose bindings are (src storage image, dst storage image,
/// the tap table as a uniform buffer); each invocation computes kFilterBlock outputs along
/// `axis`. Its descriptor set comes from the compiled graph and is owned by the pass closures;
/// `push` (may be null) is read at every recording.
void addFilterPass(RenderGraph& graph, const std::string& name, ComputeKernel& kernel, const GaussianTaps& taps,
                   FilterAxis axis, ImageHandle src, ImageHandle dst, const void* push,
                   uint32_t pushBytes);

std::string sigmaLabel(float sigma);
/// "base[σ]": the name of a pass or image of one scale.
std::string scaledName(const char* base, float sigma);

} // namespace ar
