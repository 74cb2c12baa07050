#pragma once
/// @file multiscale_normals.hpp
/// Multi-scale normals for exaggerated shading (Rusinkiewicz, Burns, DeCarlo 2006), as
/// SPEC.md sections 1 and 10 define them.
///
/// Level 0 is the mesh's own vertex normal n_0 (`Mesh::normals`). Level i ≥ 1 smooths n_0 with
/// width s_i, s_1 = 0.4 × featureSize, s_{i+1} = √2 · s_i (each level from n_0, not from the
/// previous level):
///   n_i(p) = normalize( Σ_q w(p, q) n_0(q) ),
///   w(p, q) = (1 − 0.16 |p − q|² / s_i²)² × (n_0(p) · n_0(q)) × area(q),
/// over the welded vertices q reached from p by a breadth-first walk over mesh edges that
/// only enters vertices with |p − q| < 2.5 s_i (where the first factor reaches 0), q = p
/// included; neighbours facing away (n_0(p)·n_0(q) ≤ 0) are dropped; area(q) is the Meyer
/// mixed Voronoi area of q. The walk is bounded by distance, so the cost is linear in the
/// vertex count times the neighbourhood size, never quadratic. Computed on the welded
/// topology with the welded normals and copied to every split vertex, so seams agree.

#include "engine/core/result.hpp"
#include "engine/mesh/mesh.hpp"

namespace ar {

/// Fills `mesh.normalLevels` (levels + 1 entries, [0] = the vertex normals) and
/// `mesh.normalLevelWidths` ([0] = 0, then s_1 .. s_N). Needs `featureSize`, so it runs after
/// computeCurvatures() (it computes it if still 0). `levels` in [1, 16], else InvalidArgument.
/// Bit-identical for every `threads` (0 = the hardware concurrency).
Result<void> computeMultiScaleNormals(Mesh& mesh, int levels = 4, unsigned threads = 0);

} // namespace ar
