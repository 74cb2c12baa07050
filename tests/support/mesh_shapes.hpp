#pragma once
/// @file mesh_shapes.hpp
/// Analytic test meshes with closed-form principal curvatures (SPEC.md section 0 sign
/// convention: convex positive with outward normals, k1 ≥ k2), for the object-space tests.
/// Every vertex lies exactly on the surface (jitter moves vertices in the parameter domain
/// and re-evaluates the surface there), faces are counter-clockwise seen from outside.

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/mesh/mesh.hpp"

namespace ar::test {

/// How a shape is sampled.
struct ShapeOptions {
  double jitter = 0.0;          ///< vertex offset in the parameter domain, as a fraction of a cell (0..0.5)
  bool randomDiagonals = false; ///< split each grid quad along a random diagonal
  bool analyticNormals = false; ///< supply exact normals (else leave them for repairMesh to compute)
  uint32_t seed = 1;            ///< for jitter and diagonals
  /// Torus only: mixed density around the z axis, φ = 2π(u + warp·sin(2πu)/(2π)), so cells
  /// are (1 + warp)/(1 − warp) times longer on one side than on the other (0 ≤ warp < 1).
  double warp = 0.0;
};

/// Exact principal curvatures at a surface point.
struct Principal {
  double k1 = 0.0, k2 = 0.0;
};

/// Sphere of radius r from a subdivided icosahedron (10·4^s + 2 vertices).
Mesh icosphere(double r, int subdivisions, const ShapeOptions& o = {});
/// Latitude/longitude sphere: `rings` latitude bands (rings − 1 vertex rings plus 2 poles).
Mesh uvSphere(double r, int rings, int segments, const ShapeOptions& o = {});
/// Open cylinder around z, radius r, z ∈ [0, height], `rows` + 1 vertex rings (two boundaries).
Mesh openCylinder(double r, double height, int segments, int rows, const ShapeOptions& o = {});
/// Torus around z with major radius R and minor radius r (R > r).
Mesh torus(double R, double r, int segmentsU, int segmentsV, const ShapeOptions& o = {});
/// Ellipsoid x²/a² + y²/b² + z²/c² = 1: an icosphere mapped by diag(a, b, c).
Mesh ellipsoid(double a, double b, double c, int subdivisions, const ShapeOptions& o = {});
/// Saddle patch z = (x² − y²)/2 over [−h, h]², n × n quads, normals up (+z side).
Mesh saddlePatch(double h, int n, const ShapeOptions& o = {});
/// Flat grid in z = 0 over [−h, h]², n × n quads, normals +z.
Mesh planeGrid(double h, int n, const ShapeOptions& o = {});
/// 1-to-4 midpoint subdivision, `levels` times (for the ≥ 1M-vertex benchmark meshes).
Mesh subdividedMesh(const Mesh& m, int levels);

/// A binary little-endian PLY as saveCurvaturePly writes it, read back independently of the
/// writer (float vertex properties, `list uchar int` faces) for the exchange-format tests.
struct PlyFile {
  std::vector<std::string> vertexProperties;  ///< names, in file order
  std::vector<std::vector<float>> vertices;   ///< per vertex, one value per property
  std::vector<uint32_t> indices;              ///< triangles
};
/// @return false with `error` set when the file is not such a PLY or is truncated.
bool readCurvaturePly(const std::string& path, PlyFile& out, std::string& error);

Principal sphereCurvature(double r);
Principal cylinderCurvature(double r);
Principal torusCurvature(double R, double r, const glm::dvec3& p);
Principal ellipsoidCurvature(double a, double b, double c, const glm::dvec3& p);
Principal saddleCurvature(const glm::dvec3& p);

} // namespace ar::test
