#pragma once
// GPU test helper: uploads a ref::GBuffer (or any float image) into device images that a
// render graph imports, in the layout of passes/gbuffer_layout.hpp.

#include <vector>

#include "engine/graph/render_graph.hpp"
#include "engine/vk/resources.hpp"
#include "passes/gbuffer_layout.hpp"
#include "tests/support/reference.hpp"

namespace ar::test {

/// A host-owned device image holding uploaded texels, ready to be imported by a graph.
struct UploadedImage {
  DeviceImage image;
  /// Imported as: initial = after the upload copy (GENERAL), final = ready for compute reads.
  ImportedImageDesc importDesc() const;
  /// Imports it into `graph` under `name`.
  ImageHandle import(RenderGraph& graph, const char* name) const;
};

/// Uploads `texels` (tightly packed, channels interleaved, float32) as a storage image of
/// `format` (R32F, RG32F or RGBA32F).
Result<UploadedImage> uploadFloatImage(const VulkanContext& ctx, VkFormat format, int width, int height,
                                       const std::vector<float>& texels);

/// Interleaves one-channel reference images (all the same size) into float texels of
/// `channels` components (missing ones 0): e.g. {&k1s, &k2s} → RG32F texels.
std::vector<float> interleave(const std::vector<const ref::ImageD*>& planes, int channels);

/// The G-buffer as the contract of passes/gbuffer_layout.hpp wants it: every channel rounded
/// to float and, unless `keepBackground`, exactly 0 on the background (a cleared render
/// target). The reference should run on this exact G-buffer.
ref::GBuffer contractGBuffer(const ref::GBuffer& gb, bool keepBackground = false);

/// The two G-buffer images of a ref::GBuffer: normal RGBA32F (n.x, n.y, n.z, m) and curvature
/// RGBA32F (k1, k2, depth, m), values rounded to float (background uploaded as it is).
struct GpuGBuffer {
  UploadedImage normal, curvature;
  /// Imports both into `graph`.
  GBufferImages import(RenderGraph& graph) const;
};
Result<GpuGBuffer> uploadGBuffer(const VulkanContext& ctx, const ref::GBuffer& gb);

} // namespace ar::test
