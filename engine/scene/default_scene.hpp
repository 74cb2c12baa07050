#pragma once
/// @file default_scene.hpp
/// The built-in procedural scene that `ar-dump` renders when given no mesh: one mesh that
/// shows every kind of shape cue of the descriptor's domain (SPEC.md section 9):
///  - a terrain tile (a height field over a square) with a round hill (cap), a round pit
///    (cup), a long ridge (convex ridge), a long groove (concave valley), a saddle between two
///    humps, and flat ground (planes);
///  - a sphere resting on the tile (caps and a silhouette all around);
///  - a torus standing upright (ridges outside, saddles on the inner side, silhouettes).
/// World +Y is up; the tile spans x, z ∈ [−2, 2].

#include "engine/mesh/mesh.hpp"

namespace ar {

/// Geometry only (positions, indices, normals left for the curvature stage to compute).
/// `detail` scales the tessellation: 1 gives about 60k triangles.
Mesh defaultSceneGeometry(float detail = 1.0f);

} // namespace ar
