#include "engine/mesh/prepare.hpp"

#include <cmath>

#include "engine/mesh/curvature.hpp"
#include "engine/mesh/multiscale_normals.hpp"

namespace ar {

namespace {

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool unit(const glm::vec3& v) { return finite(v) && std::abs(glm::length(v) - 1.0f) < 1e-3f; }

Error bad(const std::string& what, size_t v) {
  return makeError(ErrorCode::InvalidMesh, "validateMesh: " + what + " at vertex " + std::to_string(v));
}

} // namespace

Result<Mesh> prepareMesh(const std::string& path, const PrepareOptions& options) {
  auto mesh = loadMesh(path, options.load);
  if (!mesh) return mesh.error();
  AR_TRY(prepareMesh(*mesh, options));
  return mesh;
}

Result<void> prepareMesh(Mesh& mesh, const PrepareOptions& options) {
  CurvatureOptions co;
  co.threads = options.threads;
  co.repair = options.load.repair;
  co.estimator = options.estimator;
  AR_TRY(computeCurvatures(mesh, co));
  if (options.multiScaleLevels > 0) AR_TRY(computeMultiScaleNormals(mesh, options.multiScaleLevels, options.threads));
  return validateMesh(mesh);
}

Result<void> validateMesh(const Mesh& mesh) {
  const size_t n = mesh.positions.size();
  if (n == 0 || mesh.indices.empty() || mesh.indices.size() % 3 != 0)
    return makeError(ErrorCode::InvalidMesh, "validateMesh: no triangles, or an index count not a multiple of 3");
  for (uint32_t i : mesh.indices)
    if (i >= n) return makeError(ErrorCode::InvalidMesh, "validateMesh: index " + std::to_string(i) + " out of range");
  auto sized = [n](size_t s) { return s == n; };
  if (!sized(mesh.normals.size()) || !sized(mesh.weldedIndex.size()) || !sized(mesh.k1.size()) ||
      !sized(mesh.k2.size()) || !sized(mesh.d1.size()) || !sized(mesh.d2.size()))
    return makeError(ErrorCode::InvalidMesh, "validateMesh: a per-vertex array does not match the vertex count");
  for (size_t v = 0; v < n; ++v) {
    if (!finite(mesh.positions[v])) return bad("non-finite position", v);
    if (!unit(mesh.normals[v])) return bad("non-unit or non-finite normal", v);
    if (mesh.weldedIndex[v] >= n) return bad("weldedIndex out of range", v);
    if (!std::isfinite(mesh.k1[v]) || !std::isfinite(mesh.k2[v])) return bad("non-finite curvature", v);
    if (mesh.k1[v] < mesh.k2[v]) return bad("k1 < k2", v);
    if (!unit(mesh.d1[v]) || !unit(mesh.d2[v])) return bad("non-unit or non-finite principal direction", v);
  }
  if (mesh.normalLevelWidths.size() != mesh.normalLevels.size())
    return makeError(ErrorCode::InvalidMesh, "validateMesh: normalLevels and normalLevelWidths differ in size");
  for (size_t l = 0; l < mesh.normalLevels.size(); ++l) {
    if (mesh.normalLevels[l].size() != n)
      return makeError(ErrorCode::InvalidMesh, "validateMesh: normal level " + std::to_string(l) + " has the wrong size");
    if (!std::isfinite(mesh.normalLevelWidths[l]))
      return makeError(ErrorCode::InvalidMesh, "validateMesh: non-finite normal level width");
    for (size_t v = 0; v < n; ++v)
      if (!unit(mesh.normalLevels[l][v])) return bad("non-unit normal in level " + std::to_string(l), v);
  }
  if (!(mesh.featureSize > 0.0f) || !std::isfinite(mesh.featureSize))
    return makeError(ErrorCode::InvalidMesh, "validateMesh: featureSize must be finite and > 0");
  if (!(mesh.autoAlpha > 0.0f) || !std::isfinite(mesh.autoAlpha))
    return makeError(ErrorCode::InvalidMesh, "validateMesh: autoAlpha must be finite and > 0");
  if (!finite(mesh.boundsMin) || !finite(mesh.boundsMax))
    return makeError(ErrorCode::InvalidMesh, "validateMesh: non-finite bounds");
  return {};
}

} // namespace ar
