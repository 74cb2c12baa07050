#pragma once
/// @file coverage_tiles_pass.hpp
/// "CoverageTiles": which tiles of kLodTile × kLodTile G-buffer pixels hold a covered pixel
/// (m > 0.5, read from the curvature image: the G-buffer contract of gbuffer_layout.hpp puts the
/// same m in both images), R32F 1.0 or 0.0, ⌈width/kLodTile⌉ ×
/// ⌈height/kLodTile⌉ texels. Made once per frame, before the descriptor, and read by its
/// filter kernels (DescriptorH/V, PyramidReduce, PyramidH/V, PyramidExpand): a kernel whose
/// input window meets no covered tile skips its samples, which are all exactly zero there, and
/// writes what the full loop would (glsl/ar_coverage.glsl). An object on an empty background then costs the
/// descriptor about its own pixels and their halo; a fully covered frame pays the tile pass
/// (a load per pixel) and a few tile loads per invocation.

#include <memory>

#include "engine/graph/render_graph.hpp"
#include "engine/vk/pipeline.hpp"

namespace ar {

class CoverageTilesPass {
public:
  static Result<std::unique_ptr<CoverageTilesPass>> create(const VulkanContext& ctx);

  /// Declares the pass on the G-buffer's curvature image (the graph's size) and returns the
  /// tile image. This object must outlive the compiled graph.
  ImageHandle addTo(RenderGraph& graph, ImageHandle curvature);

private:
  CoverageTilesPass() = default;
  ComputeKernel kernel_;
};

} // namespace ar
