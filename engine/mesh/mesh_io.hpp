#pragma once
/// @file mesh_io.hpp
/// Mesh import (glTF 2.0, OBJ, PLY, OFF, STL) and the per-vertex curvature exchange file
/// (SPEC.md section 11).
///
/// glTF (.gltf with external or embedded buffers, .glb), through tinygltf: the default
/// scene (scene 0 when none is marked; every root node when the file has no scene) is walked
/// from its roots, node TRS or matrix transforms are baked into the positions, normals are
/// transformed by the inverse transpose and renormalized, and the winding is swapped under
/// mirroring transforms so front faces stay counter-clockwise. Every primitive in triangle,
/// triangle-strip or triangle-fan mode becomes a triangle list (indexed or not; 8, 16 or
/// 32-bit indices); other modes (points, lines) are skipped with a warning. Morph targets
/// and skins are ignored: the bind pose is imported. Normals are used when every primitive
/// has them, otherwise computed for the whole mesh. The first perspective camera the scene
/// walk meets is returned in `Mesh::camera`.
///
/// OBJ, PLY (ASCII and both binary byte orders, faces or tristrips), OFF and STL (ASCII and
/// binary), through the hardened readers of mesh_parsers.hpp (every count a header declares is
/// bounded by the file's size before anything is allocated); polygons are fan-triangulated.
/// Supplied vertex normals are used (OBJ `vn`, PLY nx ny nz, NOFF). A .glb container is
/// checked (meshparse::checkGlb) before tinygltf reads it, and every accessor against its
/// buffer view and buffer (gltf_access.hpp); a scene that instances more than 2^18 nodes,
/// 2^16 primitives or 2^26 vertices is refused (ParseError).
///
/// Faces that use vertices with NaN/Inf positions are dropped in every format alike, with a
/// warning that says how many of the file's vertices are non-finite and how many faces went.
///
/// After reading, repairMesh() (mesh_repair.hpp) welds positions, drops broken faces and
/// fills the report and the bounds.

#include <string>

#include "engine/core/result.hpp"
#include "engine/mesh/mesh.hpp"
#include "engine/mesh/mesh_repair.hpp"

namespace ar {

/// Options of loadMesh().
struct LoadOptions {
  RepairOptions repair{};      ///< welding tolerance etc.
  bool useFileNormals = true;  ///< false: ignore supplied normals, compute them
};

/// Loads a mesh, choosing the reader from the file extension (case-insensitive):
/// .gltf .glb .obj .ply .off .stl.
/// @return FileNotFound when the file does not exist or cannot be opened; ParseError when it
/// is malformed or truncated (or the extension is unknown: InvalidArgument); InvalidMesh when
/// it holds no usable triangle.
Result<Mesh> loadMesh(const std::string& path, const LoadOptions& options = {});

/// Writes the per-vertex curvature file of SPEC.md section 11: binary little-endian PLY with
/// float32 vertex properties x y z nx ny nz k1 k2 (then d1x d1y d1z d2x d2y d2z when
/// `directions`) and faces as `list uchar int vertex_indices`. The file is written under a
/// temporary name in the same folder and renamed over `path` only once complete, so a failure
/// never leaves a partial file.
/// @return InvalidArgument when the mesh has no curvatures; IoError when writing fails.
Result<void> saveCurvaturePly(const Mesh& mesh, const std::string& path, bool directions);

} // namespace ar
