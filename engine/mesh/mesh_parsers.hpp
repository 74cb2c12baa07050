#pragma once
/// @file mesh_parsers.hpp
/// Hardened readers of the polygon formats (OBJ, PLY, OFF, STL) that loadMesh() uses.
///
/// They read from memory (the whole file), never allocate more than a bounded multiple of
/// the file's size (every count a header declares is checked against the bytes that remain
/// before anything is reserved), never recurse, and never read outside the buffer: any input
/// gives a polygon soup or a ParseError that names the file and what is wrong.
///
/// - OBJ: `v` (x y z, extra w or colour values ignored), `vn`, `vt` (skipped), `f` with every
///   index form (v, v/vt, v//vn, v/vt/vn), negative (relative) indices; other statements
///   ignored. A corner that cannot be parsed or resolved makes its face invalid (counted); a
///   `v` line whose coordinates cannot be parsed gives a NaN vertex (counted as malformed) so
///   that later indices keep their meaning. Vertex normals come from the faces' vn indices
///   (the last corner naming a vertex wins); a vn index that does not exist is ignored.
/// - PLY: ascii, binary_little_endian, binary_big_endian; vertex x y z of any numeric type
///   plus nx ny nz when all three are present; faces as a `vertex_indices` or `vertex_index`
///   list with any count and index types; `tristrips` (`-1` restarts the strip, winding
///   alternates, the degenerate stitching triangles are skipped); extra elements and
///   properties (lists included) skipped. The header must be printable text of at most 1 MiB
///   with every property inside an element and every element with a count.
/// - OFF: [ST][C][N][4][n]OFF, ASCII (`#` comments, colours and texture coordinates after
///   the values read are skipped to the end of the line) and `OFF BINARY`.
/// - STL: ASCII (`solid`) and binary (the triangle count must match the file's size);
///   corners with bit-identical positions are merged into one vertex in first-seen order.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "engine/core/result.hpp"

namespace ar::meshparse {

/// Invalid corner marker in PolygonSoup::corners.
inline constexpr uint32_t kBadIndex = UINT32_MAX;

/// What a reader found, before any repair: polygons as runs of corners (kBadIndex where a
/// corner could not be read or is negative; out-of-range indices are kept for the caller).
struct PolygonSoup {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;     ///< empty, or one per position
  std::vector<uint32_t> corners;      ///< every polygon's corners, in order
  std::vector<uint32_t> faceStart;    ///< polygon f spans corners [faceStart[f], faceStart[f+1])
  uint32_t malformedVertices = 0;     ///< vertices whose coordinates could not be parsed (NaN here)
  uint32_t declaredVertices = 0;      ///< vertices the file declares (= positions.size())
  std::vector<std::string> warnings;

  size_t faceCount() const { return faceStart.empty() ? 0 : faceStart.size() - 1; }
  void beginFace() {
    if (faceStart.empty()) faceStart.push_back(0);
  }
  void endFace() { faceStart.push_back(uint32_t(corners.size())); }
};

/// Readers; `path` is used in messages only.
Result<PolygonSoup> parseObj(std::string_view data, const std::string& path);
Result<PolygonSoup> parsePly(std::string_view data, const std::string& path);
Result<PolygonSoup> parseOff(std::string_view data, const std::string& path);
Result<PolygonSoup> parseStl(std::string_view data, const std::string& path);

/// Structural check of a GLB container (12-byte header: magic "glTF", version 2, total
/// length within the file; a JSON chunk first; every chunk header and body inside the
/// declared length and 4-byte aligned; at most one BIN chunk, right after the JSON one).
/// @return ParseError naming `path` and the fault.
Result<void> checkGlb(std::string_view data, const std::string& path);

} // namespace ar::meshparse
