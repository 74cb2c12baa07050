#pragma once
/// @file curvature.hpp
/// Principal curvatures and directions per vertex (SPEC.md section 1), after
/// S. Rusinkiewicz, "Estimating curvatures and their derivatives on triangle meshes",
/// 3DPVT 2004:
///  1. per face, the second fundamental form II = [[e, f], [f, g]] in the face's own tangent
///     frame is fitted by least squares to II·Δp ≈ Δn over the three edges, where Δp is an
///     edge vector and Δn the difference of the vertex normals at its ends;
///  2. the face's II is rotated into the tangent frame of each of its vertices and
///     accumulated with that vertex's share of the face area (Meyer et al. 2003 mixed
///     Voronoi areas: Voronoi for non-obtuse triangles, A/2 at an obtuse corner, A/4 at the
///     other two);
///  3. at each vertex the averaged 2×2 tensor is diagonalized.
///
/// Sign: with Δn measured in the direction of Δp the fit yields +1/R on a sphere of radius R
/// with outward normals, the convention of SPEC.md section 0 (convex positive). Ordering is
/// by signed value, k1 ≥ k2 (not by magnitude as trimesh2 does).
///
/// Everything runs on the position-welded topology (mesh_repair.hpp) in double precision;
/// split copies of a welded vertex receive its values, so seams carry nothing. Vertex
/// normals for the fit are the mesh's normals averaged over each welded vertex: supplied
/// ones when the input had them, otherwise the angle-weighted normals repairMesh() computed
/// on the welded topology.
///
/// Threads: per-face fits run in parallel into per-face arrays, then each vertex gathers its
/// faces in a fixed (ascending corner) order, so results are bit-identical for every thread
/// count.

#include "engine/core/result.hpp"
#include "engine/mesh/mesh.hpp"
#include "engine/mesh/mesh_repair.hpp"

namespace ar {

/// Which estimator computeCurvatures() runs.
enum class CurvatureEstimator {
  /// Rusinkiewicz 2004 per-face tensors (the paper's default, described above; the GPU
  /// passes of engine/anim/gpu_curvature.hpp compute the same).
  Rusinkiewicz,
  /// Per-vertex jet fit (estimateJetCurvatures()): a cubic height field over an adaptive
  /// neighbourhood (the 2-ring, grown to 3 or 4 rings while it has fewer than 12 vertices),
  /// fitted again in the fitted normal's frame to circle-corrected heights; curvatures from
  /// the fitted Weingarten map. Markedly more
  /// accurate on irregular triangulations (docs/OBJECT_SPACE.md, "Accuracy"); CPU only.
  Quadric,
};

/// Options of computeCurvatures().
struct CurvatureOptions {
  unsigned threads = 0;        ///< worker threads; 0 = the hardware concurrency
  RepairOptions repair{};      ///< passed to repairMesh(), which runs first
  CurvatureEstimator estimator = CurvatureEstimator::Rusinkiewicz;
};

/// Repairs `mesh` (repairMesh()), then fills k1, k2, d1, d2 for every vertex, plus
/// `featureSize` (median length of the welded edges, the lower median for an even count)
/// and `autoAlpha` (nearest-rank 90th percentile of max(|k1|, |k2|) over the welded
/// vertices that faces use; 1/diagonal when that is 0, e.g. for a plane, since α must be
/// positive). Vertices without faces get k1 = k2 = 0 and an arbitrary tangent frame.
/// Guarantees: all outputs finite, k1 ≥ k2, d1 ⟂ d2, both unit and tangent to the welded
/// normal. Faces whose least-squares system is singular (needles) take no part, with a
/// warning in `mesh.report`.
Result<void> computeCurvatures(Mesh& mesh, const CurvatureOptions& options = {});

/// Curvatures of an already built welded topology: per welded vertex k1, k2, d1, d2 and the
/// mixed Voronoi area (the sum of its corner weights). Exposed for the multi-scale normal
/// estimator and for tests; most callers want computeCurvatures().
struct WeldedCurvatures {  // every entry set by the estimator's parallel loop
  detail::ScratchVector<double> k1, k2, area;
  detail::ScratchVector<glm::dvec3> d1, d2;
  uint32_t singularFaces = 0;  ///< faces left out because their fit was singular
};
WeldedCurvatures estimateCurvatures(const WeldedMesh& welded, unsigned threads);

/// The jet-fit estimator (CurvatureEstimator::Quadric) on a welded topology. Per welded
/// vertex: the welded positions of its neighbourhood (breadth-first over edges: 2 rings, then
/// more rings up to 4 while fewer than 12 neighbours) are written as (x, y, z) in a tangent
/// frame and z = c1 x + c2 y + c3 x² + c4 xy + c5 y² + c6 x³ + c7 x²y + c8 xy² + c9 y³
/// (through the vertex) is fitted by least squares, weighted exp(−d²/2σ²) by distance d
/// with σ = h/2, h the neighbourhood's RMS radius; with fewer than 12 neighbours the cubic
/// terms are left out, with fewer than 6 (or a singular system) the vertex keeps its
/// estimateCurvatures() value. Two fits: the first in the welded normal's frame gives the
/// normal (−c1, −c2, 1); the second, in that normal's frame, fits the circle-corrected
/// height z (x² + y²)/(x² + y² + z²) (exact on a sphere; docs/OBJECT_SPACE.md). The
/// Weingarten map W = I⁻¹ II of the second fit's height field at the vertex gives k1 ≥ k2
/// (sign: convex positive, as estimateCurvatures()) and d1, its eigenvector, projected onto
/// the tangent plane of the welded normal; d2 = n × d1. `area` is estimateCurvatures()'s.
WeldedCurvatures estimateJetCurvatures(const WeldedMesh& welded, unsigned threads);

/// The unit normals of the same jet fits (the second fit's, (−c1, −c2, 1) in its frame); a vertex
/// without a fit keeps its welded normal. For experiments (the accuracy table measures
/// Rusinkiewicz's estimator started from them); no option uses them.
detail::ScratchVector<glm::dvec3> estimateJetNormals(const WeldedMesh& welded, unsigned threads);

/// Meyer et al. 2003 mixed Voronoi area of each corner of triangle (a, b, c), in that order.
glm::dvec3 mixedVoronoiAreas(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);

/// A unit tangent frame (u, v) at unit normal n with u × v = n, not continuous in n but a
/// deterministic function of n (Duff et al. 2017).
void tangentFrame(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& v);

} // namespace ar
