#include "engine/scene/gpu_mesh.hpp"

#include <cmath>
#include <vector>

#include "engine/vk/transfer.hpp"

namespace ar {

Result<GpuMesh> GpuMesh::upload(const VulkanContext& ctx, const Mesh& mesh) {
  const size_t n = mesh.positions.size();
  if (n == 0 || mesh.indices.empty()) return makeError(ErrorCode::InvalidMesh, "mesh '" + mesh.name + "' has no triangles");
  if (mesh.normals.size() != n || mesh.k1.size() != n || mesh.k2.size() != n)
    return makeError(ErrorCode::InvalidMesh, "mesh '" + mesh.name + "' lacks normals or curvatures (run prepareMesh)");
  std::vector<GBufferVertex> verts(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::vec3 &p = mesh.positions[i], &q = mesh.normals[i];
    verts[i] = {{p.x, p.y, p.z}, {q.x, q.y, q.z}, mesh.k1[i], mesh.k2[i]};
    for (float v : {p.x, p.y, p.z, q.x, q.y, q.z, mesh.k1[i], mesh.k2[i]})
      if (!std::isfinite(v)) return makeError(ErrorCode::InvalidMesh, "mesh '" + mesh.name + "' has a non-finite vertex attribute");
  }
  for (uint32_t idx : mesh.indices)
    if (idx >= n) return makeError(ErrorCode::InvalidMesh, "mesh '" + mesh.name + "' has an out-of-range index");
  GpuMesh g;
  auto vb = createBufferWithData(ctx, verts.data(), verts.size() * sizeof(GBufferVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  if (!vb) return vb.error();
  g.vertices_ = std::move(*vb);
  auto ib = createBufferWithData(ctx, mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  if (!ib) return ib.error();
  g.indices_ = std::move(*ib);
  g.indexCount_ = static_cast<uint32_t>(mesh.indices.size());
  if (!mesh.normalLevels.empty()) {
    const size_t levels = mesh.normalLevels.size();
    std::vector<float> data(n * levels * 3);
    for (size_t l = 0; l < levels; ++l) {
      if (mesh.normalLevels[l].size() != n) return makeError(ErrorCode::InvalidMesh, "normal level size mismatch");
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) data[(i * levels + l) * 3 + c] = mesh.normalLevels[l][i][c];
    }
    auto lb = createBufferWithData(ctx, data.data(), data.size() * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    if (!lb) return lb.error();
    g.levels_ = std::move(*lb);
    g.levelCount_ = static_cast<uint32_t>(levels);
  }
  return g;
}

} // namespace ar
