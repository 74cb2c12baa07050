#pragma once
/// @file prepare.hpp
/// The whole object-space stage in one call: load, repair, curvatures and (optionally)
/// multi-scale normals, plus the final check that nothing non-finite leaves the stage.

#include <string>

#include "engine/core/result.hpp"
#include "engine/mesh/curvature.hpp"
#include "engine/mesh/mesh.hpp"
#include "engine/mesh/mesh_io.hpp"

namespace ar {

/// Options of prepareMesh().
struct PrepareOptions {
  LoadOptions load{};
  unsigned threads = 0;          ///< 0 = the hardware concurrency
  int multiScaleLevels = 0;      ///< N of SPEC.md section 10; 0 = no multi-scale normals
  /// Curvature estimator (curvature.hpp): Rusinkiewicz 2004, the paper's and the GPU passes'
  /// estimator, by default; Quadric for the jet fit, more accurate on irregular meshes.
  CurvatureEstimator estimator = CurvatureEstimator::Rusinkiewicz;
};

/// loadMesh() + computeCurvatures() (+ computeMultiScaleNormals() when levels > 0), then
/// validateMesh(). Errors are those of the steps, unchanged.
Result<Mesh> prepareMesh(const std::string& path, const PrepareOptions& options = {});

/// The same steps after loading, for a mesh built in memory (the default scene, a host's
/// geometry): computeCurvatures() (+ computeMultiScaleNormals()), then validateMesh().
/// `options.load` is not used.
Result<void> prepareMesh(Mesh& mesh, const PrepareOptions& options = {});

/// Checks the invariants the GPU stage relies on: at least one triangle, every index in
/// range, every per-vertex array (normals, weldedIndex, k1, k2, d1, d2, each normal level)
/// of the vertex count, every float finite (positions, normals, curvatures, directions,
/// levels, featureSize, autoAlpha, bounds), unit normals and directions, k1 ≥ k2,
/// featureSize > 0 and autoAlpha > 0. @return InvalidMesh naming the first violation.
Result<void> validateMesh(const Mesh& mesh);

} // namespace ar
