#pragma once
/// @file mesh.hpp
/// The object-space data of one mesh, as the GPU stage consumes it (SPEC.md section 1).
/// Produced by the importers (mesh_io.hpp) and completed by the curvature and multi-scale
/// normal estimators; every float in it is finite once `ar::prepareMesh` has succeeded.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ar {

/// A perspective camera read from the input file (glTF's first camera reached from the
/// scene), so that a renderer can show the mesh as its author framed it.
struct MeshCamera {
  std::string name;
  glm::mat4 view{1.0f};   ///< world -> camera (the inverse of the camera node's world matrix)
  float yfov = 0.0f;      ///< vertical field of view, radians
  float znear = 0.0f;     ///< near plane distance (> 0)
  float zfar = 0.0f;      ///< far plane distance; 0 = infinite (glTF's convention)
  float aspect = 0.0f;    ///< width / height; 0 = not given (use the viewport's)
};

/// What an importer or the curvature stage repaired, dropped or warned about.
struct MeshReport {
  uint32_t weldedVertices = 0;        ///< split vertices merged into a welded vertex for curvature
  uint32_t droppedDegenerateFaces = 0;///< zero-area faces skipped
  uint32_t droppedDuplicateFaces = 0; ///< faces with the same three vertices as another
  uint32_t droppedInvalidFaces = 0;   ///< faces with out-of-range indices or NaN/Inf corners
  uint32_t unreferencedVertices = 0;  ///< vertices no face uses (given zero curvature)
  uint32_t nonManifoldEdges = 0;      ///< edges shared by more than two faces
  uint32_t boundaryEdges = 0;         ///< edges with one face (open boundary)
  uint32_t skippedPrimitives = 0;     ///< glTF primitives that are not triangles
  uint32_t computedNormals = 0;       ///< 1 when normals were computed rather than read
  uint32_t nonManifoldVertices = 0;   ///< vertices whose faces form more than one fan
  uint32_t nonFiniteVertices = 0;     ///< vertices with NaN/Inf coordinates (moved, unreferenced)
  uint32_t repairedNormals = 0;       ///< supplied normals that were zero/NaN and got recomputed
  std::vector<std::string> warnings;  ///< one human-readable line per issue found
};

/// A triangle mesh with per-vertex attributes. Vertices may be split (UV seams, hard edges);
/// `weldedIndex` maps each vertex to its position-welded representative, on which curvature
/// is computed, so that a seam carries identical curvature on both sides.
struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;   ///< object space (transforms baked)
  std::vector<glm::vec3> normals;     ///< unit vertex normals, same count as positions
  std::vector<uint32_t> indices;      ///< triangle list, counter-clockwise front faces
  std::vector<uint32_t> weldedIndex;  ///< per vertex: index of its welded representative

  // Filled by computeCurvatures():
  std::vector<float> k1, k2;          ///< principal curvatures, k1 >= k2, convex positive
  std::vector<glm::vec3> d1, d2;      ///< principal directions (unit, tangent, orthogonal)

  // Filled by computeMultiScaleNormals(): levels[0] = vertex normals, levels[N] = base coat.
  std::vector<std::vector<glm::vec3>> normalLevels;
  std::vector<float> normalLevelWidths; ///< s_i in mesh units (0 for level 0)

  float featureSize = 0.0f;           ///< median edge length (SPEC.md section 10)
  float autoAlpha = 0.0f;             ///< 90th percentile of max(|k1|,|k2|) (SPEC.md section 3)
  glm::vec3 boundsMin{0.0f}, boundsMax{0.0f};

  std::optional<MeshCamera> camera;   ///< the file's first camera, when it has one (glTF)

  MeshReport report;

  size_t vertexCount() const { return positions.size(); }
  size_t triangleCount() const { return indices.size() / 3; }
};

} // namespace ar
