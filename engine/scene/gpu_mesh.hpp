#pragma once
/// @file gpu_mesh.hpp
/// A mesh's object-space data on the device: the vertex stream the G-buffer pass reads
/// (position, normal, k1, k2) and, when present, the multi-scale normal levels.

#include "engine/mesh/mesh.hpp"
#include "engine/vk/resources.hpp"

namespace ar {

/// Interleaved vertex of the G-buffer stream.
struct GBufferVertex {
  float position[3];
  float normal[3];
  float k1, k2;
};

class GpuMesh {
public:
  /// Uploads a prepared mesh (curvatures computed). Normal levels are uploaded when the mesh
  /// has them (one stream of `levels × vec3` per vertex).
  static Result<GpuMesh> upload(const VulkanContext& ctx, const Mesh& mesh);

  const Buffer& vertices() const { return vertices_; }
  const Buffer& indices() const { return indices_; }
  const Buffer& normalLevels() const { return levels_; }
  uint32_t indexCount() const { return indexCount_; }
  uint32_t levelCount() const { return levelCount_; }

private:
  Buffer vertices_, indices_, levels_;
  uint32_t indexCount_ = 0;
  uint32_t levelCount_ = 0;
};

} // namespace ar
