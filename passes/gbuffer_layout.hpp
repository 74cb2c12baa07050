#pragma once
/// @file gbuffer_layout.hpp
/// The G-buffer contract between the raster pass (or a host's own G-buffer) and the compute
/// passes (SPEC.md section 2). Channels are packed so that each compute pass reads one image
/// (on lavapipe a four-channel load costs about 2.3 single-channel loads, not 4).
///
///  - `normal`    RGBA32F: (n.x, n.y, n.z, m), camera-space unit normal, back-face flipped;
///  - `curvature` RGBA32F: (k1, k2, depth, m), raw curvatures (back-face rule applied) and
///                linear depth −z_camera;
///  - background pixels (m = 0) hold exactly 0 in every channel.
/// An optional multi-scale normal image per level is added for exaggerated shading.

#include <vector>

#include "engine/graph/render_graph.hpp"

namespace ar {

inline constexpr VkFormat kGBufferNormalFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
inline constexpr VkFormat kGBufferCurvatureFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
inline constexpr VkFormat kGBufferDepthFormat = VK_FORMAT_D32_SFLOAT;

/// Handles of the G-buffer images in a render graph.
struct GBufferImages {
  ImageHandle normal;     ///< RGBA32F (n.x, n.y, n.z, m)
  ImageHandle curvature;  ///< RGBA32F (k1, k2, depth, m)
  std::vector<ImageHandle> normalLevels;  ///< RGBA32F (n_i.xyz, m) for i = 0..N, exaggerated shading only
};

} // namespace ar
