// What the descriptor means, on rendered analytic scenes (the whole frame: curvature
// estimation on the mesh, G-buffer raster, descriptor chain): caps, ridges, saddles, planes,
// silhouettes, and the level of detail that comes with image-space scale.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/mesh/curvature.hpp"
#include "renderer/frame_renderer.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/mesh_shapes.hpp"

namespace ar {
namespace {

using test::GpuTest;

struct Frame {
  uint32_t w = 0, h = 0;
  std::map<std::string, std::vector<float>> c;
  float at(const char* name, uint32_t x, uint32_t y) const { return c.at(name)[y * w + x]; }
  double angleDeg(uint32_t x, uint32_t y) const {
    return std::atan2(at("S.Y", x, y), at("S.X", x, y)) * 180.0 / M_PI;
  }
  std::vector<int> edge;  // Chebyshev distance to the nearest background pixel
  int edgeDistance(uint32_t x, uint32_t y) const { return edge[y * w + x]; }
  // Two-pass chamfer transform: exact for the Chebyshev metric.
  void computeEdgeDistance() {
    const int big = 1 << 20;
    edge.assign(static_cast<size_t>(w) * h, big);
    for (uint32_t i = 0; i < w * h; ++i)
      if (c.at("mask")[i] < 0.5f) edge[i] = 0;
    auto relax = [&](int x, int y, int dx, int dy) {
      const int u = x + dx, v = y + dy;
      if (u < 0 || v < 0 || u >= int(w) || v >= int(h)) return;
      edge[y * w + x] = std::min(edge[y * w + x], edge[v * w + u] + 1);
    };
    for (int y = 0; y < int(h); ++y)
      for (int x = 0; x < int(w); ++x)
        for (auto [dx, dy] : {std::pair{-1, 0}, {-1, -1}, {0, -1}, {1, -1}}) relax(x, y, dx, dy);
    for (int y = int(h) - 1; y >= 0; --y)
      for (int x = int(w) - 1; x >= 0; --x)
        for (auto [dx, dy] : {std::pair{1, 0}, {1, 1}, {0, 1}, {-1, 1}}) relax(x, y, dx, dy);
  }
};

Result<Frame> renderFrame(const VulkanContext& ctx, Mesh mesh, uint32_t w, uint32_t h, const OrbitParams& orbit,
                          DescriptorParams d = {}) {
  AR_TRY(computeCurvatures(mesh));
  d.alpha = mesh.autoAlpha;
  FrameConfig cfg;
  cfg.width = w;
  cfg.height = h;
  cfg.descriptor = d;
  cfg.styles = {};
  cfg.channels = {"mask", "k1", "k2", "k1s", "k2s", "L", "S.X", "S.Y", "sigma"};
  cfg.poisonImages = true;
  auto fr = FrameRenderer::create(ctx, mesh, cfg);
  if (!fr) return fr.error();
  auto cam = orbitCameraFit(mesh.positions, float(w) / float(h), orbit);
  if (!cam) return cam.error();
  (*fr)->setCamera(*cam);
  auto rf = (*fr)->render();
  if (!rf) return rf.error();
  Frame f{w, h, {}, {}};
  for (auto& ch : rf->channels) f.c[ch.name] = std::move(ch.data);
  f.computeEdgeDistance();
  return f;
}

OrbitParams side(float elevation = 0.0f, float distance = 0.0f) {
  OrbitParams o;
  o.azimuthDeg = 0.0f;
  o.elevationDeg = elevation;
  o.distance = distance;
  o.fovYDeg = 30.0f;
  return o;
}

TEST_F(GpuTest, SphereCentreIsACapAndItsSilhouetteIsSalient) {
  auto f = renderFrame(ctx(), test::icosphere(1.0, 5), 96, 96, side());
  AR_ASSERT_OK(f);
  const uint32_t c = 48;
  ASSERT_EQ(f->at("mask", c, c), 1.0f);
  // Cap: S along (1, 1) (45° in the shape domain); the estimator's k1 ≈ k2 ≈ 1.
  EXPECT_NEAR(f->angleDeg(c, c), 45.0, 2.0);
  EXPECT_GT(f->at("S.X", c, c), 0.0f);
  // Curvedness: low where normals vary slowly, high at the silhouette.
  double inner = 0, rim = 0;
  int nInner = 0, nRim = 0;
  for (uint32_t y = 0; y < f->h; ++y)
    for (uint32_t x = 0; x < f->w; ++x) {
      if (f->at("mask", x, y) < 0.5f) continue;
      const int d = f->edgeDistance(x, y);
      if (d <= 1) rim += f->at("L", x, y), ++nRim;
      else if (std::hypot(x - 48.0, y - 48.0) < 8.0) inner += f->at("L", x, y), ++nInner;
    }
  ASSERT_GT(nRim, 20);
  ASSERT_GT(nInner, 20);
  EXPECT_GT(rim / nRim, 0.8) << "silhouettes have high curvedness";
  EXPECT_LT(inner / nInner, 0.3);
  EXPECT_GT(rim / nRim, 4.0 * inner / nInner);
}

TEST_F(GpuTest, CylinderSeenSideOnIsARidge) {
  // Axis along z (mesh_shapes), seen from the side (+y): the image's centre column region.
  OrbitParams o = side();
  o.azimuthDeg = 90.0f;  // look along -x
  auto f = renderFrame(ctx(), test::openCylinder(1.0, 4.0, 96, 64), 96, 96, o);
  AR_ASSERT_OK(f);
  int n = 0;
  for (uint32_t y = 40; y < 56; ++y)
    for (uint32_t x = 40; x < 56; ++x) {
      if (f->at("mask", x, y) < 0.5f) continue;
      EXPECT_NEAR(f->angleDeg(x, y), 0.0, 3.0) << x << "," << y;  // ridge: S along (1, 0)
      ++n;
    }
  EXPECT_GT(n, 100);
}

TEST_F(GpuTest, TorusInnerSideIsASaddle) {
  // A torus seen from 55° above its plane: the inner wall of the far half faces the camera.
  const double R = 1.0, r = 0.45;
  auto f = renderFrame(ctx(), test::torus(R, r, 128, 64), 128, 96, side(55.0f));
  AR_ASSERT_OK(f);
  int saddles = 0, inner = 0;
  for (uint32_t y = 0; y < f->h; ++y)
    for (uint32_t x = 0; x < f->w; ++x) {
      if (f->at("mask", x, y) < 0.5f || f->edgeDistance(x, y) < 4) continue;
      // Raw curvatures at the inner side: k1 = 1/r > 0 > k2 = -1/(R - r).
      if (f->at("k2", x, y) < -0.5 / (R - r)) {
        ++inner;
        EXPECT_GT(f->at("k1", x, y), 0.5 / r);
        const double a = f->angleDeg(x, y);
        if (a < -10.0 && a > -80.0) ++saddles;  // between ridge (0°) and valley (-90°)
      }
    }
  ASSERT_GT(inner, 40);
  EXPECT_GT(saddles, 0.9 * inner) << saddles << " of " << inner;
}

TEST_F(GpuTest, TiltedPlaneHasNoReliefAwayFromItsSilhouette) {
  DescriptorParams d;
  d.sigma = 2.0f;
  auto f = renderFrame(ctx(), test::planeGrid(2.0, 40), 96, 64, side(35.0f), d);
  AR_ASSERT_OK(f);
  int n = 0;
  for (uint32_t y = 0; y < f->h; ++y)
    for (uint32_t x = 0; x < f->w; ++x) {
      if (f->at("mask", x, y) < 0.5f || f->edgeDistance(x, y) <= 3 * 2 + 2) continue;
      ++n;
      EXPECT_LT(std::hypot(f->at("S.X", x, y), f->at("S.Y", x, y)), 1e-3) << x << "," << y;
    }
  EXPECT_GT(n, 200);
}

// A sphere with small bumps: near, the bumps span many pixels and the descriptor follows
// each of them (its direction changes from bump to valley); far, each bump is a few pixels
// and the same σ integrates them into one coherent cue over the whole interior. Measured by
// the mean resultant length R of the descriptor's direction over the interior (R = 1 when
// every pixel has the same direction, near 0 when directions are spread).
TEST_F(GpuTest, SameSigmaRevealsCoarserCuesFartherAway) {
  Mesh bumpy = test::icosphere(1.0, 5);
  for (glm::vec3& p : bumpy.positions) {
    const glm::vec3 u = glm::normalize(p);
    const float bumps = std::sin(14.0f * u.x) * std::sin(14.0f * u.y) * std::sin(14.0f * u.z);
    p = u * (1.0f + 0.035f * bumps);
  }
  bumpy.normals.clear();
  const uint32_t W = 160;
  auto coherence = [&](float distance, int* covered) -> double {
    auto f = renderFrame(ctx(), bumpy, W, W, side(20.0f, distance));
    EXPECT_TRUE(f.ok()) << f.error().describe();
    if (!f) return -1;
    double cx = 0, cy = 0;
    int n = 0;
    for (uint32_t y = 0; y < W; ++y)
      for (uint32_t x = 0; x < W; ++x) {
        if (f->at("mask", x, y) < 0.5f) continue;
        ++*covered;
        if (f->edgeDistance(x, y) <= 2) continue;  // silhouettes are cues at every distance
        const double a = f->angleDeg(x, y) * M_PI / 180.0;
        cx += std::cos(a);
        cy += std::sin(a);
        ++n;
      }
    return n ? std::hypot(cx, cy) / n : -1;
  };
  int nearPixels = 0, farPixels = 0;
  const double nearR = coherence(3.2f, &nearPixels);
  const double farR = coherence(40.0f, &farPixels);
  ASSERT_GT(nearPixels, 10 * farPixels) << "the far object covers far fewer pixels";
  ASSERT_GT(farPixels, 30);
  // Measured on lavapipe: near R ≈ 0.73, far R ≈ 0.999.
  EXPECT_LT(nearR, 0.85) << "near: the bumps give cues of varying kind";
  EXPECT_GT(farR, 0.98);
  EXPECT_GT(farR, nearR + 0.15) << "far: one coherent, coarser cue (near R " << nearR << ", far R " << farR << ")";
}

TEST_F(GpuTest, FocusModeSigmaFollowsItsFormula) {
  DescriptorParams d;
  d.lod = LodMode::Focus;
  d.focusX = 20.0f;
  d.focusY = 30.0f;
  d.focusRadius = 25.0f;
  auto f = renderFrame(ctx(), test::icosphere(1.0, 3), 64, 48, side(), d);
  AR_ASSERT_OK(f);
  for (uint32_t y = 0; y < f->h; ++y)
    for (uint32_t x = 0; x < f->w; ++x) {
      const double t = std::clamp(std::hypot(x - 20.0, y - 30.0) / 25.0, 0.0, 1.0);
      const double expect = d.sigmaMin + (d.sigmaMax - d.sigmaMin) * t * t * (3 - 2 * t);
      ASSERT_NEAR(f->at("sigma", x, y), expect, 1e-4 * expect) << x << "," << y;
    }
}

} // namespace
} // namespace ar
