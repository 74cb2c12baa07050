#include "engine/mesh/subdivide.hpp"

#include <algorithm>
#include <unordered_map>

namespace ar {

Mesh subdivideMidpoint(const Mesh& input, int levels) {
  Mesh mesh;
  mesh.name = input.name;
  mesh.positions = input.positions;
  mesh.normals = input.normals;
  mesh.indices = input.indices;
  const bool withNormals = mesh.normals.size() == mesh.positions.size();
  for (int l = 0; l < levels; ++l) {
    std::unordered_map<uint64_t, uint32_t> midpoint;
    midpoint.reserve(mesh.indices.size());
    std::vector<uint32_t> next;
    next.reserve(mesh.indices.size() * 4);
    auto mid = [&](uint32_t a, uint32_t b) {
      uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      auto [it, inserted] = midpoint.emplace(key, uint32_t(mesh.positions.size()));
      if (inserted) {
        mesh.positions.push_back(0.5f * (mesh.positions[a] + mesh.positions[b]));
        if (withNormals) {
          glm::vec3 n = mesh.normals[a] + mesh.normals[b];
          float len = glm::length(n);
          mesh.normals.push_back(len > 0.0f ? n / len : mesh.normals[a]);
        }
      }
      return it->second;
    };
    for (size_t f = 0; f + 2 < mesh.indices.size(); f += 3) {
      uint32_t a = mesh.indices[f], b = mesh.indices[f + 1], c = mesh.indices[f + 2];
      uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.insert(next.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
    mesh.indices.swap(next);
  }
  return mesh;
}

} // namespace ar
