// Defined behaviour on damaged meshes (SPEC.md section 1, "meshes that need care"; the
// table in docs/OBJECT_SPACE.md), the no-NaN guarantee, thread-count independence and
// multi-scale normals.

#include <gtest/gtest.h>

#include <algorithm>

#include <random>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <type_traits>

#include "engine/mesh/curvature.hpp"
#include "engine/mesh/mesh_repair.hpp"
#include "engine/mesh/multiscale_normals.hpp"
#include "engine/mesh/prepare.hpp"
#include "tests/support/mesh_shapes.hpp"

using namespace ar;
using namespace ar::test;

namespace {

void expectAllFinite(const Mesh& m) {
  auto ok = validateMesh(m);
  ASSERT_TRUE(ok) << ok.error().describe();
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    ASSERT_TRUE(std::isfinite(m.k1[v]) && std::isfinite(m.k2[v])) << v;
    ASSERT_TRUE(std::isfinite(m.positions[v].x) && std::isfinite(m.positions[v].y) && std::isfinite(m.positions[v].z)) << v;
  }
}

bool hasWarningContaining(const Mesh& m, const std::string& text) {
  for (const auto& w : m.report.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

} // namespace

TEST(CurvatureRobustness, EmptyMeshesAreRefused) {
  Mesh none;
  auto r = computeCurvatures(none);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidMesh);

  Mesh noFaces;
  noFaces.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  r = computeCurvatures(noFaces);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidMesh);

  Mesh partial = noFaces;
  partial.indices = {0, 1};
  r = computeCurvatures(partial);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidMesh);
}

TEST(CurvatureRobustness, AllDegenerateIsRefused) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  m.indices = {0, 1, 2, 3, 3, 3, 0, 0, 1};  // collinear, one-point and two-point faces
  auto r = computeCurvatures(m);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidMesh);
}

TEST(CurvatureRobustness, NanAndInfCoordinatesAreIsolated) {
  Mesh m = icosphere(1.0, 2);
  const size_t faces = m.triangleCount();
  m.positions[5].x = std::numeric_limits<float>::quiet_NaN();
  m.positions[9].z = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(computeCurvatures(m));
  expectAllFinite(m);
  EXPECT_EQ(m.report.nonFiniteVertices, 2u);
  EXPECT_EQ(m.report.droppedInvalidFaces, 10u);  // 5 faces around each (valence-5 and -6 vertices differ)
  EXPECT_LT(m.triangleCount(), faces);
  EXPECT_EQ(m.k1[5], 0.0f);
  EXPECT_EQ(m.k1[9], 0.0f);
  EXPECT_TRUE(hasWarningContaining(m, "NaN"));
  // The hole's rim is now a boundary.
  EXPECT_GT(m.report.boundaryEdges, 0u);

  Mesh allNan;
  allNan.positions.assign(3, glm::vec3(std::numeric_limits<float>::quiet_NaN()));
  allNan.indices = {0, 1, 2};
  auto r = computeCurvatures(allNan);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidMesh);
}

TEST(CurvatureRobustness, OutOfRangeIndicesAreDropped) {
  Mesh m = icosphere(1.0, 2);
  m.indices.insert(m.indices.end(), {0, 1, 100000});
  ASSERT_TRUE(computeCurvatures(m));
  expectAllFinite(m);
  EXPECT_EQ(m.report.droppedInvalidFaces, 1u);
  for (uint32_t i : m.indices) ASSERT_LT(i, m.vertexCount());
}

TEST(CurvatureRobustness, DuplicateFacesAreDroppedAndChangeNothing) {
  Mesh clean = icosphere(1.0, 3);
  Mesh dup = clean;
  // Same faces again, one with the opposite orientation.
  dup.indices.insert(dup.indices.end(), clean.indices.begin(), clean.indices.begin() + 30);
  dup.indices.insert(dup.indices.end(), {clean.indices[2], clean.indices[1], clean.indices[0]});
  ASSERT_TRUE(computeCurvatures(clean));
  ASSERT_TRUE(computeCurvatures(dup));
  EXPECT_EQ(dup.report.droppedDuplicateFaces, 11u);
  EXPECT_EQ(dup.indices, clean.indices);
  EXPECT_EQ(dup.k1, clean.k1);
  EXPECT_EQ(dup.k2, clean.k2);
}

TEST(CurvatureRobustness, ZeroAreaFacesAmongGoodOnesAreDropped) {
  Mesh m = icosphere(1.0, 3);
  Mesh ref = m;
  m.indices.insert(m.indices.end(), {0, 0, 1, 2, 2, 2});
  // A sliver with three distinct but collinear vertices, added as new vertices.
  uint32_t base = uint32_t(m.positions.size());
  m.positions.insert(m.positions.end(), {{5, 5, 5}, {6, 5, 5}, {7, 5, 5}});
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
  ASSERT_TRUE(computeCurvatures(m));
  ASSERT_TRUE(computeCurvatures(ref));
  expectAllFinite(m);
  EXPECT_EQ(m.report.droppedDegenerateFaces, 3u);
  EXPECT_EQ(m.report.unreferencedVertices, 3u);
  for (size_t v = 0; v < ref.vertexCount(); ++v) ASSERT_EQ(m.k1[v], ref.k1[v]);
}

TEST(CurvatureRobustness, NonManifoldFanIsKept) {
  // Three half-discs sharing the edge (0,1) (a "book" of three pages), plus a bow-tie vertex.
  Mesh m;
  m.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0.5f}, {-0.5f, 0.8f, 0.5f}, {-0.5f, -0.8f, 0.5f},
                 {0, 0, 2}, {1, 0, 3}, {-1, 0.2f, 3}};
  m.indices = {0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 6, 5, 1, 7, 5};
  // Vertex 1 joins the book and a separate fan through edge (1,5) only: faces 3 and 4 share
  // edge (1,5), so 1 has two fans -> non-manifold vertex.
  ASSERT_TRUE(computeCurvatures(m));
  expectAllFinite(m);
  EXPECT_EQ(m.report.nonManifoldEdges, 1u);
  EXPECT_GE(m.report.nonManifoldVertices, 1u);
  EXPECT_TRUE(hasWarningContaining(m, "non-manifold"));
  EXPECT_EQ(m.triangleCount(), 5u);
}

TEST(CurvatureRobustness, IsolatedAndUnreferencedVertices) {
  Mesh m = icosphere(1.0, 2);
  const size_t n = m.vertexCount();
  m.positions.push_back({10, 10, 10});    // isolated, far away
  m.positions.push_back(m.positions[0]);  // unreferenced copy of a used vertex: welds to it
  ASSERT_TRUE(computeCurvatures(m));
  expectAllFinite(m);
  EXPECT_EQ(m.report.unreferencedVertices, 1u);
  EXPECT_EQ(m.k1[n], 0.0f);
  EXPECT_EQ(m.k2[n], 0.0f);
  EXPECT_EQ(m.weldedIndex[n + 1], 0u);
  EXPECT_EQ(m.k1[n + 1], m.k1[0]);
  EXPECT_TRUE(hasWarningContaining(m, "used by no face"));
}

TEST(CurvatureRobustness, BrokenSuppliedNormalsAreRecomputed) {
  ShapeOptions exact;
  exact.analyticNormals = true;
  Mesh m = icosphere(1.0, 3, exact);
  m.normals[3] = glm::vec3(0.0f);
  m.normals[4] = glm::vec3(std::numeric_limits<float>::quiet_NaN());
  ASSERT_TRUE(computeCurvatures(m));
  expectAllFinite(m);
  EXPECT_EQ(m.report.repairedNormals, 2u);
  EXPECT_EQ(m.report.computedNormals, 0u);
}

TEST(CurvatureRobustness, NeedleAndNearDegenerateTrianglesStayFinite) {
  // Random-diagonal grid with extreme jitter plus a row of needles on the seam.
  ShapeOptions wild;
  wild.jitter = 0.49;
  wild.randomDiagonals = true;
  Mesh m = torus(1.0, 0.3, 64, 32, wild);
  uint32_t base = uint32_t(m.positions.size());
  for (int i = 0; i < 10; ++i) m.positions.push_back({3.0f + float(i), 0, 1e-6f * float(i % 2)});
  for (uint32_t i = 0; i + 2 < 10; ++i) m.indices.insert(m.indices.end(), {base + i, base + i + 1, base + i + 2});
  ASSERT_TRUE(computeCurvatures(m));
  expectAllFinite(m);
}

TEST(CurvatureRobustness, RepairIsIdempotent) {
  Mesh m = icosphere(1.0, 2);
  m.indices.insert(m.indices.end(), {0, 1, 100000, 0, 0, 1});
  ASSERT_TRUE(repairMesh(m));
  MeshReport first = m.report;
  auto indices = m.indices;
  ASSERT_TRUE(repairMesh(m));
  EXPECT_EQ(m.indices, indices);
  EXPECT_EQ(m.report.warnings, first.warnings);
  EXPECT_EQ(m.report.droppedInvalidFaces, first.droppedInvalidFaces);
}

TEST(CurvatureRobustness, WeldingUsesRelativeTolerance) {
  // Two copies of a vertex 1e-8 apart on a mesh of size 1e6 must weld; 1e-3 apart on a unit
  // mesh must not.
  std::vector<glm::vec3> big = {{0, 0, 0}, {1e6f, 1e6f, 1e6f}, {0.5e6f, 0.5e6f, 0.5e6f}, {0.5e6f, 0.5e6f, 0.5e6f + 0.5f}};
  auto w = weldPositions(big, 1e-6 * std::sqrt(3.0) * 1e6);
  EXPECT_EQ(w[3], 2u);
  std::vector<glm::vec3> small = {{0, 0, 0}, {1, 1, 1}, {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.501f}};
  auto s = weldPositions(small, 1e-6 * std::sqrt(3.0));
  EXPECT_EQ(s[3], 3u);
}

TEST(CurvatureRobustness, ThreadCountDoesNotChangeResults) {
  ShapeOptions irregular;
  irregular.jitter = 0.3;
  irregular.randomDiagonals = true;
  Mesh a = torus(1.0, 0.4, 96, 48, irregular);
  Mesh b = a, c = a;
  CurvatureOptions one, two, three;
  one.threads = 1;
  two.threads = 2;
  three.threads = 3;
  ASSERT_TRUE(computeCurvatures(a, one));
  ASSERT_TRUE(computeCurvatures(b, two));
  ASSERT_TRUE(computeCurvatures(c, three));
  EXPECT_EQ(a.k1, b.k1);
  EXPECT_EQ(a.k2, b.k2);
  EXPECT_EQ(a.d1, b.d1);
  EXPECT_EQ(a.d2, b.d2);
  EXPECT_EQ(a.k1, c.k1);
  EXPECT_EQ(a.autoAlpha, b.autoAlpha);
  EXPECT_EQ(a.featureSize, b.featureSize);
  ASSERT_TRUE(computeMultiScaleNormals(a, 3, 1));
  ASSERT_TRUE(computeMultiScaleNormals(b, 3, 2));
  EXPECT_EQ(a.normalLevels, b.normalLevels);
}

// repairMesh's per-vertex passes run in parallel: the box and the non-finite vertices only from
// 65 536 vertices per thread on (so on a mesh of more than 131 072), the normal checks and the
// count of vertices no face uses from 4096. A torus of 512 × 280 vertices, two of them made
// non-finite and some of their normals zeroed, plus five vertices no face uses, with its normals
// supplied (some repaired) and without (all computed), must give the same bits for 1, 2 and 3
// threads.
TEST(CurvatureRobustness, LargeMeshRepairsTheSameWayForEveryThreadCount) {
  ShapeOptions irregular;
  irregular.jitter = 0.3;
  irregular.randomDiagonals = true;
  irregular.analyticNormals = true;
  Mesh base = torus(1.0, 0.4, 512, 280, irregular);
  const size_t n = base.positions.size();
  ASSERT_GT(n, 131072u);
  base.positions[777].x = std::numeric_limits<float>::quiet_NaN();
  base.positions[100000].y = std::numeric_limits<float>::infinity();
  size_t zeroed = 0;
  for (size_t v = 0; v < n; v += 1009, ++zeroed) base.normals[v] = glm::vec3(0.0f);
  for (int i = 0; i < 5; ++i) {  // used by no face
    base.positions.push_back(glm::vec3(3.0f + float(i), -2.0f, 0.5f * float(i)));
    base.normals.push_back(glm::vec3(0.0f, 0.0f, 1.0f));
  }
  auto bits = [](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    std::vector<uint8_t> b(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
    return b;
  };
  for (bool supplied : {true, false}) {
    SCOPED_TRACE(supplied ? "normals supplied" : "normals computed");
    Mesh ref;
    for (unsigned t : {1u, 2u, 3u}) {
      Mesh m = base;
      if (!supplied) m.normals.clear();
      CurvatureOptions o;
      o.threads = t;
      ASSERT_TRUE(computeCurvatures(m, o)) << t;
      EXPECT_EQ(m.report.nonFiniteVertices, 2u) << t;
      EXPECT_EQ(m.report.unreferencedVertices, 7u) << t;  // the five, and the two whose faces were dropped
      EXPECT_EQ(m.report.repairedNormals, supplied ? uint32_t(zeroed) : 0u) << t;
      EXPECT_EQ(m.report.computedNormals, supplied ? 0u : 1u) << t;
      if (t == 1) {
        ref = std::move(m);
        continue;
      }
      EXPECT_TRUE(bits(m.positions) == bits(ref.positions)) << "positions, " << t << " threads";  // no dump of 10^5 values
      EXPECT_TRUE(bits(m.normals) == bits(ref.normals)) << "normals, " << t << " threads";  // no dump of 10^5 values
      EXPECT_TRUE(bits(m.k1) == bits(ref.k1)) << "k1, " << t << " threads";  // no dump of 10^5 values
      EXPECT_TRUE(bits(m.k2) == bits(ref.k2)) << "k2, " << t << " threads";  // no dump of 10^5 values
      EXPECT_TRUE(bits(m.d1) == bits(ref.d1)) << "d1, " << t << " threads";  // no dump of 10^5 values
      EXPECT_TRUE(bits(m.d2) == bits(ref.d2)) << "d2, " << t << " threads";  // no dump of 10^5 values
      EXPECT_TRUE(m.weldedIndex == ref.weldedIndex) << t;
      EXPECT_EQ(std::memcmp(&m.boundsMin, &ref.boundsMin, sizeof m.boundsMin), 0) << t;
      EXPECT_EQ(std::memcmp(&m.boundsMax, &ref.boundsMax, sizeof m.boundsMax), 0) << t;
      EXPECT_EQ(m.report.droppedInvalidFaces, ref.report.droppedInvalidFaces) << t;
      EXPECT_EQ(m.report.boundaryEdges, ref.report.boundaryEdges) << t;
      EXPECT_EQ(m.featureSize, ref.featureSize) << t;
      EXPECT_EQ(m.autoAlpha, ref.autoAlpha) << t;
    }
  }
}

// The repair report's counts (boundary and non-manifold edges, degenerate and duplicate
// faces) and the corner index behind the normals come from parallel loops over ranges of
// faces and edges; they must not depend on the thread count. An open grid (boundary), 50
// duplicated faces, 30 zero-area faces and 20 fins on interior edges (non-manifold), with
// every count known by construction.
TEST(CurvatureRobustness, RepairReportDoesNotDependOnTheThreadCount) {
  Mesh base = planeGrid(0.01, 120);  // 120 × 120 quads, 28 800 faces
  const size_t faces = base.indices.size() / 3;
  for (size_t f = 0; f < 50; ++f)  // duplicates of faces spread over the grid
    for (int k = 0; k < 3; ++k) base.indices.push_back(base.indices[3 * (f * 311 % faces) + k]);
  for (uint32_t f = 0; f < 30; ++f) {  // a repeated index: zero area
    const uint32_t v = base.indices[3 * (f * 97 % faces)];
    base.indices.insert(base.indices.end(), {v, v, base.indices[3 * (f * 97 % faces) + 1]});
  }
  for (size_t f = 0; f < 20; ++f) {  // a third face on an interior edge, to a new vertex above it
    const size_t g = 120 * 2 * (10 + f * 5) + 2 * (10 + f * 5);  // a face of an interior quad
    const uint32_t a = base.indices[3 * g], b = base.indices[3 * g + 1];
    base.positions.push_back(base.positions[a] + glm::vec3(0.0f, 0.0f, 0.005f));
    base.indices.insert(base.indices.end(), {a, b, uint32_t(base.positions.size() - 1)});
  }
  std::vector<MeshReport> reports;
  std::vector<std::vector<glm::vec3>> normals;
  for (unsigned t : {1u, 2u, 3u, 5u}) {
    Mesh m = base;
    CurvatureOptions o;
    o.threads = t;
    ASSERT_TRUE(computeCurvatures(m, o));
    reports.push_back(m.report);
    normals.push_back(m.normals);
  }
  EXPECT_EQ(reports[0].droppedDuplicateFaces, 50u);
  EXPECT_EQ(reports[0].droppedDegenerateFaces, 30u);
  EXPECT_EQ(reports[0].nonManifoldEdges, 20u);
  EXPECT_EQ(reports[0].boundaryEdges, 4u * 120u + 2u * 20u);  // the grid's rim, two free edges per fin
  for (size_t r = 1; r < reports.size(); ++r) {
    EXPECT_EQ(reports[r].droppedDuplicateFaces, reports[0].droppedDuplicateFaces) << r;
    EXPECT_EQ(reports[r].droppedDegenerateFaces, reports[0].droppedDegenerateFaces) << r;
    EXPECT_EQ(reports[r].boundaryEdges, reports[0].boundaryEdges) << r;
    EXPECT_EQ(reports[r].nonManifoldEdges, reports[0].nonManifoldEdges) << r;
    EXPECT_EQ(reports[r].nonManifoldVertices, reports[0].nonManifoldVertices) << r;
    EXPECT_EQ(normals[r], normals[0]) << r;
  }
}

// The parallel welding (cells sorted, partners looked up per vertex, the rule applied in index
// order) against the sequential rule written out naively: vertex i merges into the lowest
// earlier vertex within tolerance that was not itself merged. Clusters of copies at 0.3 and
// 0.9 tolerances (chains that must not merge transitively), and isolated points; large enough
// that 2 and 3 threads really split the work. Two tolerances: at 1e-3 the cells are 4
// tolerances wide (a quarter of the points' spacing is less than 32), at 1e-5 32 wide, where a
// vertex searches a neighbouring cell only within a tolerance of its cell's faces (a few
// hundred pairs straddle one) and its own cell only when an earlier vertex shares it.
TEST(CurvatureRobustness, ParallelWeldingFollowsTheSequentialRule) {
  for (const double tol : {1e-3, 1e-5}) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f), off(-1.0f, 1.0f);
    std::vector<glm::vec3> pts;
    for (int c = 0; c < 5000; ++c) {
      glm::vec3 base(u(rng), u(rng), u(rng));
      pts.push_back(base);
      const int copies = int(rng() % 4);
      for (int k = 0; k < copies; ++k) {
        const float reach = float(tol) * (k % 2 ? 0.9f : 0.3f) / std::sqrt(3.0f);
        pts.push_back(base + glm::vec3(off(rng), off(rng), off(rng)) * reach);
      }
    }
    std::shuffle(pts.begin(), pts.end(), rng);
    std::vector<uint8_t> eligible(pts.size(), 1);
    for (size_t i = 0; i < pts.size(); i += 97) eligible[i] = 0;
    std::vector<uint32_t> naive(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      naive[i] = uint32_t(i);
      if (!eligible[i]) continue;
      for (size_t j = 0; j < i; ++j) {
        if (!eligible[j] || naive[j] != j) continue;
        glm::dvec3 d = glm::dvec3(pts[j]) - glm::dvec3(pts[i]);
        if (glm::dot(d, d) <= tol * tol) {
          naive[i] = uint32_t(j);
          break;
        }
      }
    }
    size_t merged = 0;
    for (size_t i = 0; i < naive.size(); ++i) merged += naive[i] != i;
    EXPECT_GT(merged, 3000u) << tol;  // the case is not trivial
    for (unsigned t : {1u, 2u, 3u})
      EXPECT_EQ(weldPositions(pts, tol, eligible, t), naive) << t << " threads, tolerance " << tol;
  }
}

// A triangle soup (every face with its own three vertices, 3 × 32k of them) welds back to the
// torus: the same curvatures as the indexed torus, for every thread count (the sorts,
// welding, normals and neighbour lists all run in parallel at this size).
TEST(CurvatureRobustness, TriangleSoupWeldsToTheSameMeshForEveryThreadCount) {
  ShapeOptions irregular;
  irregular.jitter = 0.3;
  irregular.randomDiagonals = true;
  const Mesh indexed = torus(1.0, 0.4, 128, 64, irregular);
  Mesh soup;
  for (uint32_t i : indexed.indices) {
    soup.indices.push_back(uint32_t(soup.positions.size()));
    soup.positions.push_back(indexed.positions[i]);
  }
  Mesh ref = indexed;
  CurvatureOptions one;
  one.threads = 1;
  ASSERT_TRUE(computeCurvatures(ref, one));
  std::vector<Mesh> runs;
  for (unsigned t : {1u, 2u, 3u}) {
    Mesh m = soup;
    CurvatureOptions o;
    o.threads = t;
    ASSERT_TRUE(computeCurvatures(m, o));
    EXPECT_EQ(m.report.weldedVertices, soup.positions.size() - indexed.positions.size());
    runs.push_back(std::move(m));
  }
  for (size_t r = 1; r < runs.size(); ++r) {
    EXPECT_EQ(runs[r].weldedIndex, runs[0].weldedIndex);
    EXPECT_EQ(runs[r].normals, runs[0].normals);
    EXPECT_EQ(runs[r].k1, runs[0].k1);
    EXPECT_EQ(runs[r].k2, runs[0].k2);
    EXPECT_EQ(runs[r].d1, runs[0].d1);
    EXPECT_EQ(runs[r].featureSize, runs[0].featureSize);
    EXPECT_EQ(runs[r].autoAlpha, runs[0].autoAlpha);
  }
  // Same welded surface: each soup corner carries its indexed vertex's values.
  for (size_t c = 0; c < indexed.indices.size(); ++c) {
    ASSERT_EQ(runs[0].k1[c], ref.k1[indexed.indices[c]]) << c;
    ASSERT_EQ(runs[0].k2[c], ref.k2[indexed.indices[c]]) << c;
  }
  EXPECT_EQ(runs[0].featureSize, ref.featureSize);
}

TEST(MultiScaleNormals, LevelsWidthsAndSmoothing) {
  ShapeOptions irregular;
  irregular.jitter = 0.3;
  irregular.randomDiagonals = true;
  Mesh m = torus(1.0, 0.4, 96, 48, irregular);
  ASSERT_TRUE(computeCurvatures(m));
  ASSERT_TRUE(computeMultiScaleNormals(m, 4));
  expectAllFinite(m);
  ASSERT_EQ(m.normalLevels.size(), 5u);
  ASSERT_EQ(m.normalLevelWidths.size(), 5u);
  EXPECT_EQ(m.normalLevels[0], m.normals);
  EXPECT_EQ(m.normalLevelWidths[0], 0.0f);
  EXPECT_FLOAT_EQ(m.normalLevelWidths[1], 0.4f * m.featureSize);
  for (int i = 1; i < 4; ++i) EXPECT_FLOAT_EQ(m.normalLevelWidths[i + 1], std::sqrt(2.0f) * m.normalLevelWidths[i]);
  // All levels stay close to the exact torus normal (the widths, 0.4 to 1.1 edges, are far
  // below the tube radius; an edge subtends ≈ 7.5° of the tube): within 5° on average.
  for (size_t l = 0; l < m.normalLevels.size(); ++l) {
    double sum = 0;
    for (size_t v = 0; v < m.vertexCount(); ++v) {
      glm::dvec3 p(m.positions[v]);
      glm::dvec3 exact = glm::normalize(p - glm::normalize(glm::dvec3(p.x, p.y, 0)));
      sum += std::acos(std::min(1.0, glm::dot(exact, glm::dvec3(m.normalLevels[l][v]))));
    }
    EXPECT_LT(sum / double(m.vertexCount()), 5.0 * 3.14159265 / 180.0) << "level " << l;
  }
  auto bad = computeMultiScaleNormals(m, 0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
}

TEST(MultiScaleNormals, PlaneStaysFlat) {
  Mesh m = planeGrid(1.0, 30);
  ASSERT_TRUE(computeCurvatures(m));
  ASSERT_TRUE(computeMultiScaleNormals(m, 4));
  for (const auto& level : m.normalLevels)
    for (const auto& n : level) ASSERT_NEAR(n.z, 1.0f, 1e-6f);
}

// The definition of SPEC.md section 1, written out independently (std::set adjacency, a plain
// BFS, triangle areas split in thirds are NOT used: the mixed Voronoi area is recomputed
// here from its own formula), against the estimator on a small irregular torus.
TEST(MultiScaleNormals, MatchesReferenceDefinition) {
  ShapeOptions irregular;
  irregular.jitter = 0.3;
  irregular.randomDiagonals = true;
  Mesh m = torus(1.0, 0.4, 32, 16, irregular);
  ASSERT_TRUE(computeCurvatures(m));
  ASSERT_TRUE(computeMultiScaleNormals(m, 3, 1));
  const size_t n = m.vertexCount();
  std::vector<std::set<uint32_t>> adj(n);
  std::vector<double> area(n, 0.0);
  for (size_t f = 0; f < m.triangleCount(); ++f) {
    uint32_t t[3] = {m.indices[3 * f], m.indices[3 * f + 1], m.indices[3 * f + 2]};
    glm::dvec3 p[3] = {glm::dvec3(m.positions[t[0]]), glm::dvec3(m.positions[t[1]]), glm::dvec3(m.positions[t[2]])};
    double A = 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
    for (int k = 0; k < 3; ++k) {
      adj[t[k]].insert(t[(k + 1) % 3]);
      adj[t[k]].insert(t[(k + 2) % 3]);
      glm::dvec3 a = p[k], b = p[(k + 1) % 3], c = p[(k + 2) % 3];
      double angA = std::acos(glm::dot(glm::normalize(b - a), glm::normalize(c - a)));
      double angB = std::acos(glm::dot(glm::normalize(a - b), glm::normalize(c - b)));
      double angC = std::acos(glm::dot(glm::normalize(a - c), glm::normalize(b - c)));
      const double half = 3.14159265358979 / 2;
      if (angA > half) area[t[k]] += A / 2;
      else if (angB > half || angC > half) area[t[k]] += A / 4;
      else area[t[k]] += (glm::dot(c - a, c - a) / std::tan(angB) + glm::dot(b - a, b - a) / std::tan(angC)) / 8;
    }
  }
  for (int level = 1; level <= 3; ++level) {
    const double s = m.normalLevelWidths[size_t(level)];
    ASSERT_NEAR(s, 0.4 * m.featureSize * std::pow(std::sqrt(2.0), level - 1), 1e-6 * s);
    double worst = 0;
    for (uint32_t p = 0; p < n; ++p) {
      glm::dvec3 pp(m.positions[p]), np(m.normals[p]), sum(0.0);
      std::set<uint32_t> seen = {p};
      std::vector<uint32_t> queue = {p};
      for (size_t h = 0; h < queue.size(); ++h) {
        uint32_t q = queue[h];
        glm::dvec3 nq(m.normals[q]);
        double d2 = glm::dot(glm::dvec3(m.positions[q]) - pp, glm::dvec3(m.positions[q]) - pp);
        double w = 1.0 - 0.16 * d2 / (s * s);
        if (glm::dot(np, nq) > 0) sum += w * w * glm::dot(np, nq) * area[q] * nq;
        for (uint32_t r : adj[q]) {
          glm::dvec3 dr = glm::dvec3(m.positions[r]) - pp;
          if (!seen.count(r) && glm::length(dr) < 2.5 * s) {
            seen.insert(r);
            queue.push_back(r);
          }
        }
      }
      glm::dvec3 expected = glm::normalize(sum);
      worst = std::max(worst, glm::length(expected - glm::dvec3(m.normalLevels[size_t(level)][p])));
    }
    // Float storage of positions/normals and a different summation order: 1e-5.
    EXPECT_LT(worst, 1e-5) << "level " << level;
  }
}
