#pragma once
/// @file mesh_repair.hpp
/// Cleaning of raw triangle soups before any estimation (SPEC.md section 1, "meshes that
/// need care"), position welding, and the welded topology that the curvature and
/// multi-scale normal estimators work on.
///
/// Behaviour per kind of damage (also in docs/OBJECT_SPACE.md):
/// - index count not a multiple of 3, no vertices, no faces: refused (InvalidMesh).
/// - NaN/Inf vertex coordinates: the vertex is moved to a finite point (the lower corner of
///   the finite bounding box), every face using it is dropped (droppedInvalidFaces), and it
///   ends up unreferenced (zero curvature). All vertices non-finite: refused.
/// - out-of-range indices: the face is dropped (droppedInvalidFaces).
/// - zero-area faces, including faces that collapse once positions are welded: dropped
///   (droppedDegenerateFaces).
/// - duplicate faces (same three welded vertices, either orientation): all but the first
///   dropped (droppedDuplicateFaces).
/// - nothing left after the above: refused (InvalidMesh).
/// - open boundaries, non-manifold edges and vertices: kept and counted, with a warning;
///   the per-face curvature fit needs no manifold structure (boundary vertices get a
///   one-sided estimate).
/// - unreferenced vertices (including isolated ones): kept, counted, zero curvature; a
///   vertex no face uses but that lies on a used one (within the weld tolerance) is a split
///   copy of it and takes its values.
/// - missing normals: computed (angle-weighted, see below); supplied normals that are
///   zero or non-finite: recomputed for that vertex (repairedNormals).
/// Dropped faces are removed from `Mesh::indices` itself, so the GPU stage never sees them.

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "engine/core/result.hpp"
#include "engine/mesh/mesh.hpp"
#include "engine/mesh/parallel.hpp"

namespace ar {

/// Options of repairMesh().
struct RepairOptions {
  /// Welding tolerance relative to the bounding-box diagonal: two vertices closer than
  /// weldTolerance × diagonal become one welded vertex. 1e-6 merges split copies written
  /// with float precision and never merges distinct samples of a real scan.
  double weldTolerance = 1e-6;
  /// Worker threads for the welding, sorting and normals; 0 = the hardware concurrency.
  /// Results do not depend on it (bit for bit).
  unsigned threads = 0;
};

/// Cleans `mesh` in place as listed in the file comment, fills `weldedIndex`, `normals`
/// (when missing), the bounds and `report` (topology counters are assigned, repair counters
/// accumulated, warnings deduplicated), so that it is idempotent.
/// @return InvalidMesh when the mesh is unusable, with a message that says why.
Result<void> repairMesh(Mesh& mesh, const RepairOptions& options = {});

/// Welds positions closer than `tolerance` (absolute), looking partners up in a uniform grid
/// of cells four tolerances wide (the vertices sorted by cell: O(n log n), in parallel). Only vertices with `eligible[v] != 0` take part (all when `eligible` is
/// empty); the others map to themselves. Each vertex maps to the lowest-index eligible
/// vertex within tolerance of it that was not itself merged into another.
/// The result does not depend on `threads` (0 = the hardware concurrency).
std::vector<uint32_t> weldPositions(const std::vector<glm::vec3>& positions, double tolerance,
                                    const std::vector<uint8_t>& eligible = {}, unsigned threads = 0);

/// Angle-weighted vertex normals (Thürmer and Wüthrich 1998: the unit face normals weighted
/// by the face's corner angle at the vertex) of a triangle list, accumulated in double in
/// face order. Chosen over area weighting because it does not depend on how a surface is
/// split into triangles: measured on icosphere and jittered meshes it gives 2–3× smaller
/// curvature errors (docs/OBJECT_SPACE.md). A vertex without faces, or whose sum vanishes,
/// gets (0, 0, 1) and `valid[v] = 0`.
detail::ScratchVector<glm::dvec3> angleWeightedNormals(std::span<const glm::dvec3> positions,
                                                      std::span<const uint32_t> triangles,
                                                      std::vector<uint8_t>* valid = nullptr, unsigned threads = 0);

/// The position-welded topology of a repaired mesh: what the estimators work on.
struct WeldedMesh {  // ScratchVector: filled by parallel loops, never zeroed first
  detail::ScratchVector<uint32_t> vertexOf;        ///< per split vertex: its welded vertex id
  detail::ScratchVector<uint32_t> representative;  ///< per welded vertex: the split vertex it stands for
  detail::ScratchVector<glm::dvec3> positions;     ///< per welded vertex
  detail::ScratchVector<glm::dvec3> normals;       ///< per welded vertex, unit (see buildWeldedMesh)
  detail::ScratchVector<uint32_t> triangles;       ///< faces in welded ids (3 per face)
  detail::ScratchVector<uint32_t> cornerOffsets;   ///< CSR: corners of vertex w are
  detail::ScratchVector<uint32_t> corners;         ///<   corners[cornerOffsets[w] .. cornerOffsets[w+1]), face*3+corner, ascending
  detail::ScratchVector<uint32_t> neighbourOffsets;///< CSR: edge-adjacent welded vertices of w are
  detail::ScratchVector<uint32_t> neighbours;      ///<   neighbours[neighbourOffsets[w] .. neighbourOffsets[w+1]), ascending

  size_t vertexCount() const { return positions.size(); }
  size_t triangleCount() const { return triangles.size() / 3; }
  bool referenced(uint32_t w) const { return cornerOffsets[w + 1] > cornerOffsets[w]; }
};

/// Builds the welded topology of a mesh that repairMesh() accepted. The welded normal is
/// the normalized sum of the normals of the split vertices it stands for (so a seam whose
/// copies carry the same normal keeps it; a hard edge gets the average of both sides).
Result<WeldedMesh> buildWeldedMesh(const Mesh& mesh, unsigned threads = 0);

/// Median length of the welded mesh's unique edges (the lower median; 0 without edges): the
/// feature size of SPEC.md section 10, shared by the CPU stage and the GPU curvature pass.
double medianWeldedEdgeLength(const WeldedMesh& welded, unsigned threads = 0);

/// Appends `line` to `report.warnings` unless the same line is already there.
void addWarning(MeshReport& report, const std::string& line);

} // namespace ar
