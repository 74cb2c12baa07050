#pragma once
/// @file subdivide.hpp
/// Midpoint (1-to-4) subdivision, used to make large meshes for tests and benchmarks.

#include "engine/mesh/mesh.hpp"

namespace ar {

/// Splits every triangle into four at its edge midpoints, `levels` times (vertex count about
/// ×4 per level). Positions of new vertices are edge midpoints (the surface stays the same
/// piecewise-flat shape); normals, when present, are the normalized average of the edge's
/// endpoint normals. Edges are shared through the index topology, so the result has no
/// cracks wherever the input had none. Curvature results and levels are not carried over.
Mesh subdivideMidpoint(const Mesh& mesh, int levels);

} // namespace ar
