// Curvature accuracy on regular and irregular triangulations of ~10k vertices with
// closed-form truth (issue 12), per estimator. Prints the table of docs/OBJECT_SPACE.md
// ("Accuracy on irregular triangulations"):
//
//   build/tests/ar_tests --gtest_filter='CurvatureAccuracy.*'
//
// Metric (both principal curvatures together, over every vertex, boundary-free meshes):
//   RMS = sqrt(Σ_v (Δk1² + Δk2²) / 2V) / max|k|,  max = max_v max(|Δk1|, |Δk2|) / max|k|,
// where max|k| is the largest exact |k1|, |k2| over the mesh's vertices.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "engine/mesh/curvature.hpp"
#include "engine/mesh/mesh_repair.hpp"
#include "engine/mesh/prepare.hpp"
#include "tests/support/mesh_shapes.hpp"

using namespace ar;
using namespace ar::test;

namespace {

using Exact = std::function<Principal(const glm::dvec3&)>;

struct Case {
  std::string name;
  Mesh mesh;          ///< no normals: repairMesh computes them (angle-weighted)
  Mesh exactNormals;  ///< the same mesh with the surface's exact normals supplied
  Exact exact;
};

struct Accuracy {
  double rms = 0.0, max = 0.0;
};

// Max 1999 vertex normals: face normals weighted by sin(angle) / (|e1| |e2|), i.e. the
// cross product of the two corner edges over their squared lengths (exact on a sphere).
ar::detail::ScratchVector<glm::dvec3> maxNormals(const WeldedMesh& w) {
  ar::detail::ScratchVector<glm::dvec3> n(w.vertexCount(), glm::dvec3(0.0));
  for (size_t f = 0; f < w.triangleCount(); ++f)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = w.triangles[3 * f + k], b = w.triangles[3 * f + (k + 1) % 3], c = w.triangles[3 * f + (k + 2) % 3];
      glm::dvec3 e1 = w.positions[b] - w.positions[a], e2 = w.positions[c] - w.positions[a];
      n[a] += glm::cross(e1, e2) / (glm::dot(e1, e1) * glm::dot(e2, e2));
    }
  for (size_t v = 0; v < n.size(); ++v) {
    double len = glm::length(n[v]);
    n[v] = len > 0.0 ? n[v] / len : w.normals[v];
  }
  return n;
}

Accuracy measure(const WeldedMesh& w, const WeldedCurvatures& c, const Exact& exact) {
  double kmax = 0.0, sum = 0.0, emax = 0.0;
  size_t count = 0;
  for (size_t v = 0; v < w.vertexCount(); ++v) {
    if (!w.referenced(uint32_t(v))) continue;
    Principal k = exact(w.positions[v]);
    kmax = std::max({kmax, std::abs(k.k1), std::abs(k.k2)});
    double d1 = c.k1[v] - k.k1, d2 = c.k2[v] - k.k2;
    sum += d1 * d1 + d2 * d2;
    emax = std::max({emax, std::abs(d1), std::abs(d2)});
    ++count;
  }
  return {std::sqrt(sum / double(2 * count)) / kmax, emax / kmax};
}

std::vector<Case> cases() {
  std::vector<Case> out;
  const double a = 1.5, b = 1.0, c = 0.6;
  Exact ell = [=](const glm::dvec3& p) { return ellipsoidCurvature(a, b, c, p); };
  auto tor = [](double R, double r) { return Exact([=](const glm::dvec3& p) { return torusCurvature(R, r, p); }); };
  using Make = std::function<Mesh(const ShapeOptions&)>;
  // `noise`: Gaussian noise on every coordinate, σ = noise × `edge` (the same on both meshes).
  auto add = [&](const std::string& name, const Make& make, ShapeOptions o, const Exact& exact, double noise = 0.0,
                 double edge = 0.0) {
    ShapeOptions exactNormals = o;
    exactNormals.analyticNormals = true;
    Case cs{name, make(o), make(exactNormals), exact};
    if (noise > 0.0)
      for (Mesh* m : {&cs.mesh, &cs.exactNormals}) {
        std::mt19937 rng(3);
        std::normal_distribution<double> g(0.0, noise * edge);
        for (auto& p : m->positions) p += glm::vec3(glm::dvec3(g(rng), g(rng), g(rng)));
      }
    out.push_back(std::move(cs));
  };
  ShapeOptions regular, jit, irregular, mixed;
  jit.jitter = 0.6;  // ±30% of a cell (of an edge on the icosphere)
  irregular.jitter = 0.6;
  irregular.randomDiagonals = true;
  mixed = irregular;
  mixed.warp = 0.6;  // cells 4× longer on one side of the torus than on the other
  add("ellipsoid 1.5x1x0.6, icosphere s=5", [=](const ShapeOptions& o) { return ellipsoid(a, b, c, 5, o); }, regular, ell);
  add("ellipsoid, jittered icosphere (30% edge)", [=](const ShapeOptions& o) { return ellipsoid(a, b, c, 5, o); }, jit, ell);
  add("torus 1/0.3 160x64, jitter 30% + diagonals", [](const ShapeOptions& o) { return torus(1.0, 0.3, 160, 64, o); },
      irregular, tor(1.0, 0.3));
  add("fat torus 1/0.8 128x80, regular", [](const ShapeOptions& o) { return torus(1.0, 0.8, 128, 80, o); }, regular,
      tor(1.0, 0.8));
  add("torus 1/0.3 320x32 anisotropic (~3:1), irreg.", [](const ShapeOptions& o) { return torus(1.0, 0.3, 320, 32, o); },
      irregular, tor(1.0, 0.3));
  add("torus 1/0.3 160x64, mixed density 4:1, irreg.", [](const ShapeOptions& o) { return torus(1.0, 0.3, 160, 64, o); },
      mixed, tor(1.0, 0.3));
  add("fat torus 1/0.8 128x80, jitter + diagonals", [](const ShapeOptions& o) { return torus(1.0, 0.8, 128, 80, o); },
      irregular, tor(1.0, 0.8));
  add("torus 1/0.3 160x64, jitter + diag. + noise 1% edge", [](const ShapeOptions& o) { return torus(1.0, 0.3, 160, 64, o); },
      irregular, tor(1.0, 0.3), 0.01, 0.035);
  return out;
}

struct Row {
  std::string name;
  size_t vertices = 0;
  Accuracy rus, rusMax, rusExact, rusJet, jet;
};

std::vector<Row> table() {
  std::vector<Row> rows;
  for (Case& cs : cases()) {
    auto r = repairMesh(cs.mesh);
    EXPECT_TRUE(r) << r.error().describe();
    auto w = buildWeldedMesh(cs.mesh);
    EXPECT_TRUE(w) << w.error().describe();
    if (!w) continue;
    Row row;
    row.name = cs.name;
    row.vertices = w->vertexCount();
    row.rus = measure(*w, estimateCurvatures(*w, 0), cs.exact);
    row.jet = measure(*w, estimateJetCurvatures(*w, 0), cs.exact);
    WeldedMesh wm = *w;
    wm.normals = maxNormals(wm);
    row.rusMax = measure(wm, estimateCurvatures(wm, 0), cs.exact);
    wm.normals = estimateJetNormals(*w, 0);
    row.rusJet = measure(wm, estimateCurvatures(wm, 0), cs.exact);
    auto re = repairMesh(cs.exactNormals);
    EXPECT_TRUE(re) << re.error().describe();
    auto we = buildWeldedMesh(cs.exactNormals);
    EXPECT_TRUE(we) << we.error().describe();
    if (we) row.rusExact = measure(*we, estimateCurvatures(*we, 0), cs.exact);
    rows.push_back(row);
  }
  return rows;
}

} // namespace

TEST(CurvatureAccuracy, TablePerEstimator) {
  std::vector<Row> rows = table();
  ASSERT_EQ(rows.size(), 8u);
  std::printf("| mesh | vertices | rusinkiewicz (default) | rusinkiewicz, Max 1999 normals | rusinkiewicz, exact normals | rusinkiewicz, jet normals | quadric (jet) |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  auto cell = [](const Accuracy& e) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.2f%% / %.2f%%", 100 * e.rms, 100 * e.max);
    return std::string(buf);
  };
  for (const Row& r : rows)
    std::printf("| %s | %zu | %s | %s | %s | %s | %s |\n", r.name.c_str(), r.vertices, cell(r.rus).c_str(),
                cell(r.rusMax).c_str(), cell(r.rusExact).c_str(), cell(r.rusJet).c_str(), cell(r.jet).c_str());
  std::fflush(stdout);
}

// What this table asserts. The meshes are deterministic (fixed seeds), so the bounds only
// leave room for rounding and compiler differences: about 1.3× the measured values
// (docs/OBJECT_SPACE.md), except the targets, asserted as they are.
TEST(CurvatureAccuracy, QuadricMeetsTheTargetsAndRusinkiewiczDoesNotRegress) {
  std::vector<Row> rows = table();
  ASSERT_EQ(rows.size(), 8u);
  const Row &ell = rows[0], &ellJit = rows[1], &tor = rows[2], &fat = rows[3], &aniso = rows[4],
            &mixed = rows[5], &fatJit = rows[6], &noisy = rows[7];
  // Issue 12 targets for the quadric estimator: ≤ 1% max on the ellipsoid; RMS ≤ 1% and
  // max ≤ 5% on irregular triangulations; regular meshes no worse than Rusinkiewicz.
  EXPECT_LE(ell.jet.max, 0.01);
  EXPECT_LE(ellJit.jet.max, 0.01);
  for (const Row* r : {&ellJit, &tor, &aniso, &mixed, &fatJit}) {
    EXPECT_LE(r->jet.rms, 0.01) << r->name;
    EXPECT_LE(r->jet.max, 0.05) << r->name;
  }
  EXPECT_LE(fat.jet.rms, fat.rus.rms * 1.3);
  EXPECT_LE(fat.jet.max, fat.rus.max * 1.3);
  // 3:1 cells on a thin tube (0.2 radians of the tube per cell): the plain cubic jet's
  // truncation error (2.0% / 9.1%) is what the circle-corrected height removes; measured
  // 0.14% / 1.15%, held to about 1.3× that.
  EXPECT_LE(aniso.jet.rms, 0.0019);
  EXPECT_LE(aniso.jet.max, 0.015);
  // Noise of 1% of an edge: the jet fit amplifies it a little more than the per-face fit in
  // RMS (measured 8.7% against 7.5%), less in max.
  EXPECT_LE(noisy.jet.rms, 1.3 * noisy.rus.rms);
  EXPECT_LE(noisy.jet.max, noisy.rus.max);
  // The default estimator stays where it was measured (regression bounds).
  EXPECT_LE(ell.rus.rms, 0.0030);
  EXPECT_LE(ell.rus.max, 0.050);
  EXPECT_LE(fat.rus.rms, 0.0012);
  EXPECT_LE(fat.rus.max, 0.0050);
  EXPECT_LE(tor.rus.rms, 0.057);
  // Max 1999 normals (an experiment, not an option): about half the irregular-torus error of
  // angle-weighted normals, as trimesh2 shows, but still far from the target.
  EXPECT_LT(tor.rusMax.rms, tor.rus.rms);
  EXPECT_GT(tor.rusMax.max, 0.05);
  // The vertex normals are what costs Rusinkiewicz's estimator its accuracy on irregular
  // meshes: started from exact normals, or from the jet fit's normals (as good), it is within
  // 1% RMS on every irregular mesh here.
  for (const Row* r : {&ellJit, &tor, &mixed, &fatJit}) {
    EXPECT_LE(r->rusExact.rms, 0.01) << r->name;
    EXPECT_LE(r->rusJet.rms, 0.01) << r->name;
    EXPECT_LE(r->rusJet.rms, r->rusExact.rms * 1.3) << r->name;
  }
}

// computeCurvatures() with the quadric estimator: the same guarantees as the default
// (finite, k1 ≥ k2, d1 ⟂ d2 unit and tangent to the normal), on closed, open, tiny and flat
// meshes, through prepareMesh(); d1 follows the exact principal direction on a torus.
TEST(CurvatureAccuracy, QuadricThroughPrepareMeshIsWellFormed) {
  ShapeOptions irregular;
  irregular.jitter = 0.6;
  irregular.randomDiagonals = true;
  Mesh tetra;
  tetra.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  std::vector<Mesh> meshes = {torus(1.0, 0.3, 80, 32, irregular), saddlePatch(1.0, 20, irregular),
                              planeGrid(1.0, 10), icosphere(1.0, 0), tetra};
  PrepareOptions po;
  po.estimator = CurvatureEstimator::Quadric;
  for (size_t i = 0; i < meshes.size(); ++i) {
    Mesh& m = meshes[i];
    auto r = prepareMesh(m, po);
    ASSERT_TRUE(r) << i << ": " << r.error().describe();
    for (size_t v = 0; v < m.vertexCount(); ++v) {
      ASSERT_GE(m.k1[v], m.k2[v]) << i << " vertex " << v;
      ASSERT_NEAR(glm::dot(m.d1[v], m.d2[v]), 0.0f, 1e-5f) << i << " vertex " << v;
      ASSERT_NEAR(glm::dot(m.d1[v], m.normals[v]), 0.0f, 1e-5f) << i << " vertex " << v;
      ASSERT_NEAR(glm::dot(m.d2[v], m.normals[v]), 0.0f, 1e-5f) << i << " vertex " << v;
    }
  }
  for (size_t v = 0; v < meshes[2].vertexCount(); ++v) {  // a plane: zero
    EXPECT_NEAR(meshes[2].k1[v], 0.0f, 1e-4f);
    EXPECT_NEAR(meshes[2].k2[v], 0.0f, 1e-4f);
  }
  // Torus: k1 = 1/r around the tube everywhere (k2 = cos θ/(R + r cos θ) < 1/r), so d1 is
  // the tube's meridian direction (−sin θ cos φ, −sin θ sin φ, cos θ).
  const Mesh& t = meshes[0];
  size_t aligned = 0;
  for (size_t v = 0; v < t.vertexCount(); ++v) {
    glm::dvec3 p(t.positions[v]);
    double rho = std::hypot(p.x, p.y), c = (rho - 1.0) / 0.3, s = p.z / 0.3;
    glm::dvec3 meridian(-s * p.x / rho, -s * p.y / rho, c);
    if (std::abs(glm::dot(glm::dvec3(t.d1[v]), meridian)) > 0.99) ++aligned;
  }
  EXPECT_GE(double(aligned), 0.99 * double(t.vertexCount()));
  // Same values for every thread count (each vertex is fitted on its own).
  Mesh a = torus(1.0, 0.3, 80, 32, irregular), b = a;
  CurvatureOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.estimator = two.estimator = CurvatureEstimator::Quadric;
  ASSERT_TRUE(computeCurvatures(a, one));
  ASSERT_TRUE(computeCurvatures(b, two));
  EXPECT_EQ(a.k1, b.k1);
  EXPECT_EQ(a.k2, b.k2);
}

// The circle-corrected height makes the jet fit exact on a sphere once its frame is the
// surface normal; the frame comes from the first (plain) fit, so what remains is that
// fit's normal error, squared: measured 1.1e-5 and 1.2e-5 of k on jittered icospheres
// (the plain cubic jet: 2.2% and 1.3%), asserted at 1e-4.
TEST(CurvatureAccuracy, QuadricIsNearlyExactOnASphere) {
  ShapeOptions jit;
  jit.jitter = 0.6;
  for (int s : {3, 4}) {
    Mesh m = icosphere(2.0, s, jit);
    ASSERT_TRUE(repairMesh(m));
    auto w = buildWeldedMesh(m);
    ASSERT_TRUE(w);
    WeldedCurvatures c = estimateJetCurvatures(*w, 0);
    double err = 0.0;
    for (size_t v = 0; v < w->vertexCount(); ++v)
      err = std::max({err, std::abs(c.k1[v] - 0.5), std::abs(c.k2[v] - 0.5)});
    EXPECT_LE(err / 0.5, 1e-4) << "subdivision " << s;
  }
}
