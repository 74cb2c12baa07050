#pragma once
/// @file pyramid_reduce_pass.hpp
/// The levels of the pyramid fast mode (FilterMode::Pyramid, passes/pyramid_taps.hpp):
///   "PyramidReduce[1]" reads the G-buffer's curvature (k1, k2, depth, m) and normal
///     (n.x, n.y, n.z, m) images and writes level 1 of the filter inputs of SPEC sections
///     5–6: RGBA32F (m·S_α(k1), m·S_α(k2), m, m·n.x) and R32F m·n.y, ceil(w/2) × ceil(h/2);
///   "PyramidReduce[l]" makes level l from level l − 1 the same way.
/// Each reduction is the binomial [1 4 6 4 1]/16 along x and y, clamp-to-edge, at the even
/// pixels. An invocation makes a block of kPyramidReduceBlock² coarse pixels from the finer
/// samples they share (glsl/pyramid_reduce.glsl). Every scale filtered at level l reads the same images (one reduction per level
/// and frame). α is a record-time parameter, like the exact path's.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/render_graph.hpp"
#include "engine/vk/pipeline.hpp"
#include "passes/pyramid_taps.hpp"

namespace ar {

/// Coarse pixels per invocation along x and y: AR_REDUCE_BLOCK of glsl/pyramid_reduce.glsl.
inline constexpr uint32_t kPyramidReduceBlock = 3;

/// One level of the pyramid: ceil(w/2^l) × ceil(h/2^l) pixels plus a margin of `pad` on each
/// side (coarse pixel i, from −pad, stored at i + pad), the margin filled from the G-buffer
/// extended by clamp-to-edge, as SPEC's filters see it.
struct PyramidLevelImages {
  int level = 0;
  int pad = 0;
  uint32_t width = 0, height = 0;  ///< the images' size, margins included
  ImageHandle inputs;   ///< RGBA32F (m·k̂1, m·k̂2, m, m·n.x)
  ImageHandle normalY;  ///< R32F m·n.y
};

class PyramidReducePass {
public:
  /// Creates both kernels; params validated (InvalidArgument otherwise).
  static Result<std::unique_ptr<PyramidReducePass>> create(const VulkanContext& ctx, const DescriptorParams& params);

  /// Declares levels 1..pads.size() of a graph whose G-buffer images are `curvature` and
  /// `normal` (the graph's size), level i + 1 with margin pads[i]; element i of the result is
  /// level i + 1. Each margin must be at least 2·(the next one) + 2, so that the next level's
  /// margin is made from stored pixels (requiredPyramidPads()). This object must outlive the
  /// compiled graph (its push constants are read at every recording); once per graph.
  /// `coverage` is CoverageTilesPass's tiles of the G-buffer: a block made from no covered
  /// pixel is written as zeros without reading its samples (they are all zero).
  std::vector<PyramidLevelImages> addTo(RenderGraph& graph, ImageHandle curvature, ImageHandle normal,
                                        const std::vector<int>& pads, ImageHandle coverage);

  /// Takes α and B for the next recordings (validated first; nothing changes on failure).
  Result<void> setParams(const DescriptorParams& params);

private:
  struct GBufferPush {
    float kOverAlpha;  // K/α
    int32_t padOut;    // level 1's margin
  };
  struct LevelPush {
    int32_t padIn, padOut;
    int32_t level;  // this level's number
  };
  PyramidReducePass() = default;

  ComputeKernel fromGBuffer_, fromLevel_;
  GBufferPush push_{};
  std::array<LevelPush, kPyramidMaxLevel> levelPush_{};
};

/// The margins of levels 1..deepest: `need[l − 1]` is what the scales filtered at level l read
/// beyond the image (0 if none), each level also at least 2·(the next margin) + 2.
std::vector<int> requiredPyramidPads(const std::vector<int>& need);

} // namespace ar
