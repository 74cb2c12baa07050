// Curvature accuracy on analytic surfaces (SPEC.md section 1): error must fall as triangles
// shrink, signs and ordering must follow SPEC.md section 0, directions must be a tangent
// orthonormal frame.
//
// Error measure: normalized RMS, e = sqrt(Σ_v (Δk1² + Δk2²) / Σ_v (k1² + k2²)), over the
// vertices considered; it is relative to the surface's own curvature scale, so it is
// meaningful where one of the curvatures is 0 (cylinder) or changes sign (saddle, torus).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "engine/mesh/curvature.hpp"
#include "engine/mesh/prepare.hpp"
#include "tests/support/mesh_shapes.hpp"

using namespace ar;
using namespace ar::test;

namespace {

using Exact = std::function<Principal(const glm::dvec3&)>;
using Filter = std::function<bool(const glm::dvec3&)>;

double relativeRms(const Mesh& m, const Exact& exact, const Filter& include = {}) {
  double num = 0, den = 0;
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    glm::dvec3 p(m.positions[v]);
    if (include && !include(p)) continue;
    Principal k = exact(p);
    num += (m.k1[v] - k.k1) * (m.k1[v] - k.k1) + (m.k2[v] - k.k2) * (m.k2[v] - k.k2);
    den += k.k1 * k.k1 + k.k2 * k.k2;
  }
  return std::sqrt(num / den);
}

Mesh withCurvatures(Mesh m) {
  auto r = computeCurvatures(m);
  EXPECT_TRUE(r) << r.error().describe();
  return m;
}

// The invariants every result must have, whatever the surface.
void expectWellFormed(const Mesh& m) {
  ASSERT_EQ(m.k1.size(), m.vertexCount());
  auto ok = validateMesh(m);
  ASSERT_TRUE(ok) << ok.error().describe();
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    ASSERT_GE(m.k1[v], m.k2[v]) << "vertex " << v;
    // Directions are unit, orthogonal and tangent to the normal the fit used; 1e-5 is a few
    // float roundings of unit vectors.
    ASSERT_NEAR(glm::dot(m.d1[v], m.d2[v]), 0.0f, 1e-5f) << "vertex " << v;
    ASSERT_NEAR(glm::dot(m.d1[v], m.normals[v]), 0.0f, 1e-5f) << "vertex " << v;
    ASSERT_NEAR(glm::dot(m.d2[v], m.normals[v]), 0.0f, 1e-5f) << "vertex " << v;
  }
}

void report(const char* what, double coarse, double fine) {
  std::printf("[ measure  ] %-40s coarse %.5f  fine %.5f\n", what, coarse, fine);
}

} // namespace

TEST(CurvatureAnalytic, IcosphereConvergesAndIsPositive) {
  const double R = 2.0;
  Exact exact = [&](const glm::dvec3&) { return sphereCurvature(R); };
  Mesh coarse = withCurvatures(icosphere(R, 3));  // 642 vertices
  Mesh fine = withCurvatures(icosphere(R, 5));    // 10242 vertices
  expectWellFormed(fine);
  double ec = relativeRms(coarse, exact), ef = relativeRms(fine, exact);
  report("icosphere", ec, ef);
  EXPECT_LT(ef, ec);
  EXPECT_LT(ef, 0.01);
  for (size_t v = 0; v < fine.vertexCount(); ++v) ASSERT_GT(fine.k2[v], 0.0f) << "sphere must be convex";
  EXPECT_NEAR(fine.autoAlpha, 1.0 / R, 0.02 / R);
}

TEST(CurvatureAnalytic, UvSphereConverges) {
  const double R = 1.0;
  Exact exact = [&](const glm::dvec3&) { return sphereCurvature(R); };
  Mesh coarse = withCurvatures(uvSphere(R, 24, 48));
  Mesh fine = withCurvatures(uvSphere(R, 64, 128));
  expectWellFormed(fine);
  double ec = relativeRms(coarse, exact), ef = relativeRms(fine, exact);
  report("uv sphere", ec, ef);
  EXPECT_LT(ef, ec);
  EXPECT_LT(ef, 0.01);
}

TEST(CurvatureAnalytic, OpenCylinderWithBoundaryRows) {
  const double r = 0.5, h = 2.0;
  Exact exact = [&](const glm::dvec3&) { return cylinderCurvature(r); };
  auto boundary = [&](const glm::dvec3& p) { return p.z < 1e-4 || p.z > h - 1e-4; };
  {
    // Regular grid: by symmetry the angle-weighted normals are exactly radial, even on the
    // boundary rows, so the fit is exact up to float rounding (1e-4 is ~100 roundings).
    for (int n : {32, 128}) {
      Mesh m = withCurvatures(openCylinder(r, h, n, n / 2));
      expectWellFormed(m);
      EXPECT_EQ(m.report.boundaryEdges, 2u * unsigned(n));
      EXPECT_LT(relativeRms(m, exact), 1e-4) << n << " segments";
      EXPECT_LT(relativeRms(m, exact, boundary), 1e-4) << n << " segments, boundary rows";
    }
  }
  // Quads of a cylinder grid are planar, so diagonals alone change nothing; jitter breaks
  // the symmetry. On irregular sampling Rusinkiewicz's estimator is known not to converge
  // (its error stays at a few percent whatever the size, measured 2.5% at both sizes here),
  // so this is a bound with ~40% margin, not a convergence test.
  ShapeOptions diagonals;
  diagonals.randomDiagonals = true;
  diagonals.jitter = 0.3;
  Mesh coarse = withCurvatures(openCylinder(r, h, 32, 16, diagonals));
  Mesh fine = withCurvatures(openCylinder(r, h, 128, 64, diagonals));
  expectWellFormed(fine);
  double ec = relativeRms(coarse, exact), ef = relativeRms(fine, exact);
  double ecb = relativeRms(coarse, exact, boundary), efb = relativeRms(fine, exact, boundary);
  report("cylinder, jittered (all)", ec, ef);
  report("cylinder, jittered (boundary)", ecb, efb);
  EXPECT_LT(ec, 0.035);
  EXPECT_LT(ef, 0.035);
  EXPECT_LT(efb, 0.035);
  // d1 goes around the axis (k1 = 1/r), d2 along it (k2 = 0).
  for (size_t v = 0; v < fine.vertexCount(); ++v) {
    if (boundary(glm::dvec3(fine.positions[v]))) continue;
    ASSERT_LT(std::abs(fine.d1[v].z), 0.1f) << "vertex " << v;
    ASSERT_GT(std::abs(fine.d2[v].z), 0.99f) << "vertex " << v;
  }
}

TEST(CurvatureAnalytic, ThinAndFatTori) {
  struct Case { double R, r; const char* name; };
  for (Case c : {Case{1.0, 0.3, "torus R=1 r=0.3"}, Case{1.0, 0.8, "fat torus R=1 r=0.8"}}) {
    Exact exact = [&](const glm::dvec3& p) { return torusCurvature(c.R, c.r, p); };
    Mesh coarse = withCurvatures(torus(c.R, c.r, 48, 24));
    Mesh fine = withCurvatures(torus(c.R, c.r, 192, 96));
    expectWellFormed(fine);
    double ec = relativeRms(coarse, exact), ef = relativeRms(fine, exact);
    report(c.name, ec, ef);
    EXPECT_LT(ef, ec) << c.name;
    EXPECT_LT(ef, 0.01) << c.name;
    // Sign: k2 < 0 on the inside (hyperbolic) half, k2 > 0 on the outside, k1 = 1/r > 0.
    for (size_t v = 0; v < fine.vertexCount(); ++v) {
      glm::dvec3 p(fine.positions[v]);
      double rho = std::hypot(p.x, p.y);
      ASSERT_GT(fine.k1[v], 0.0f);
      if (rho < c.R - 0.2 * c.r) {
        ASSERT_LT(fine.k2[v], 0.0f) << c.name << " inside, vertex " << v;
      }
      if (rho > c.R + 0.2 * c.r) {
        ASSERT_GT(fine.k2[v], 0.0f) << c.name << " outside, vertex " << v;
      }
    }
  }
}

TEST(CurvatureAnalytic, EllipsoidConverges) {
  const double a = 1.5, b = 1.0, c = 0.6;
  Exact exact = [&](const glm::dvec3& p) { return ellipsoidCurvature(a, b, c, p); };
  Mesh coarse = withCurvatures(ellipsoid(a, b, c, 3));
  Mesh fine = withCurvatures(ellipsoid(a, b, c, 5));
  expectWellFormed(fine);
  double ec = relativeRms(coarse, exact), ef = relativeRms(fine, exact);
  report("ellipsoid", ec, ef);
  EXPECT_LT(ef, ec);
  EXPECT_LT(ef, 0.01);
}

TEST(CurvatureAnalytic, SaddleWithBoundary) {
  const double h = 1.0;
  Exact exact = [](const glm::dvec3& p) { return saddleCurvature(p); };
  Mesh coarse = withCurvatures(saddlePatch(h, 24));
  Mesh fine = withCurvatures(saddlePatch(h, 96));
  expectWellFormed(fine);
  // Boundary vertices get one-sided normals whose O(h) tilt turns into an O(1) curvature
  // error in the adjacent ring (the fit divides the normal error by the edge length), so
  // convergence is measured three cells away from the boundary, and the whole patch is
  // only bounded.
  auto interiorOf = [&](int n) {
    double margin = 3.0 * 2.0 * h / n + 1e-6;
    return [=](const glm::dvec3& p) { return std::abs(p.x) < h - margin && std::abs(p.y) < h - margin; };
  };
  auto interior = interiorOf(96);
  double ec = relativeRms(coarse, exact, interiorOf(24)), ef = relativeRms(fine, exact, interior);
  double ea = relativeRms(fine, exact);
  report("saddle (interior)", ec, ef);
  report("saddle (fine, with boundary)", ea, ea);
  EXPECT_LT(ef, ec);
  EXPECT_LT(ef, 0.01);
  EXPECT_LT(ea, 0.06);
  for (size_t v = 0; v < fine.vertexCount(); ++v)
    if (interior(glm::dvec3(fine.positions[v]))) {
      ASSERT_GT(fine.k1[v], 0.0f);
      ASSERT_LT(fine.k2[v], 0.0f);
    }
}

// Jittered vertices (30% of a cell) and random diagonals: no convergence is expected (see
// the cylinder test), measured 2.5–3% at ~10k vertices; bounded at 5%.
TEST(CurvatureAnalytic, IrregularSamplings) {
  ShapeOptions irregular;
  irregular.jitter = 0.3;
  irregular.randomDiagonals = true;
  irregular.seed = 7;
  {
    const double R = 1.0;
    Exact exact = [&](const glm::dvec3&) { return sphereCurvature(R); };
    Mesh coarse = withCurvatures(icosphere(R, 3, irregular));
    Mesh fine = withCurvatures(icosphere(R, 5, irregular));
    expectWellFormed(fine);
    double ec = relativeRms(coarse, exact), ef = relativeRms(fine, exact);
    report("jittered icosphere", ec, ef);
    EXPECT_LT(ef, 0.05);
  }
  {
    const double R = 1.0, r = 0.4;
    Exact exact = [&](const glm::dvec3& p) { return torusCurvature(R, r, p); };
    Mesh coarse = withCurvatures(torus(R, r, 48, 24, irregular));
    Mesh fine = withCurvatures(torus(R, r, 192, 96, irregular));
    expectWellFormed(fine);
    double ec = relativeRms(coarse, exact), ef = relativeRms(fine, exact);
    report("jittered torus, random diagonals", ec, ef);
    EXPECT_LT(ef, 0.05);
  }
  {
    Exact exact = [](const glm::dvec3& p) { return saddleCurvature(p); };
    Mesh fine = withCurvatures(saddlePatch(1.0, 96, irregular));
    expectWellFormed(fine);
    auto interior = [](const glm::dvec3& p) { return std::abs(p.x) < 1 - 0.07 && std::abs(p.y) < 1 - 0.07; };
    double ef = relativeRms(fine, exact, interior);
    report("jittered saddle (interior)", ef, ef);
    EXPECT_LT(ef, 0.05);
  }
}

TEST(CurvatureAnalytic, AnalyticNormalsAreUsedWhenSupplied) {
  ShapeOptions exactNormals;
  exactNormals.analyticNormals = true;
  const double R = 1.0, r = 0.4;
  Exact exact = [&](const glm::dvec3& p) { return torusCurvature(R, r, p); };
  Mesh m = withCurvatures(torus(R, r, 96, 48, exactNormals));
  EXPECT_EQ(m.report.computedNormals, 0u);
  double e = relativeRms(m, exact);
  report("torus with exact normals", e, e);
  EXPECT_LT(e, 0.01);
}

TEST(CurvatureAnalytic, PlaneIsFlat) {
  ShapeOptions irregular;
  irregular.jitter = 0.4;
  irregular.randomDiagonals = true;
  Mesh m = withCurvatures(planeGrid(1.0, 40, irregular));
  expectWellFormed(m);
  // A plane's normals are exactly constant, so every normal difference is 0 up to float
  // rounding of the computed normals: curvatures below 1e-4 of the grid's 1/edge ≈ 20.
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    ASSERT_NEAR(m.k1[v], 0.0f, 1e-3f);
    ASSERT_NEAR(m.k2[v], 0.0f, 1e-3f);
  }
  EXPECT_GT(m.autoAlpha, 0.0f);
  EXPECT_NEAR(m.featureSize, 2.0 / 40, 0.02);
}
