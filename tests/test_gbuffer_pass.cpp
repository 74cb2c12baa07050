// GBufferPass on analytic meshes: what lands in each channel, the back-face rule, coverage,
// linear depth and the multi-scale normal levels.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/graph/compiled_graph.hpp"
#include "engine/vk/transfer.hpp"
#include "passes/gbuffer_pass.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/mesh_shapes.hpp"

namespace ar {
namespace {

using test::GpuTest;

// Per-vertex analytic normals and curvatures, so that this test checks the raster alone.
Mesh analyticSphere(float r) {
  test::ShapeOptions o;
  o.analyticNormals = true;
  Mesh m = test::icosphere(r, 4, o);
  m.normals.resize(m.positions.size());
  for (size_t i = 0; i < m.positions.size(); ++i) m.normals[i] = glm::normalize(m.positions[i]);
  m.k1.assign(m.positions.size(), 1.0f / r);
  m.k2.assign(m.positions.size(), 1.0f / r);
  return m;
}

struct GBufferReadback {
  uint32_t w, h;
  std::vector<float> normal, curvature;
  std::vector<std::vector<float>> levels;
  const float* n(uint32_t x, uint32_t y) const { return &normal[(y * w + x) * 4]; }
  const float* k(uint32_t x, uint32_t y) const { return &curvature[(y * w + x) * 4]; }
};

Result<GBufferReadback> renderGBuffer(const VulkanContext& ctx, const Mesh& mesh, const Camera& cam, uint32_t w, uint32_t h,
                                      uint32_t levels = 0) {
  auto gm = GpuMesh::upload(ctx, mesh);
  if (!gm) return gm.error();
  auto pass = GBufferPass::create(ctx, &*gm, levels);
  if (!pass) return pass.error();
  (*pass)->setCamera(cam);
  RenderGraph g(w, h);
  GBufferImages gb = (*pass)->addTo(g);
  g.markOutput(gb.normal);
  g.markOutput(gb.curvature);
  for (auto l : gb.normalLevels) g.markOutput(l);
  CompileOptions co;
  co.poisonImages = true;
  auto cg = CompiledGraph::compile(ctx, std::move(g), co);
  if (!cg) return cg.error();
  AR_TRY(ctx.submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  GBufferReadback out{w, h, {}, {}, {}};
  const ExternalState st = externalStateOf(Access::TransferRead);
  auto n = readbackImageFloat(ctx, (*cg)->image(gb.normal), kGBufferNormalFormat, w, h, st);
  if (!n) return n.error();
  auto k = readbackImageFloat(ctx, (*cg)->image(gb.curvature), kGBufferCurvatureFormat, w, h, st);
  if (!k) return k.error();
  out.normal = std::move(*n);
  out.curvature = std::move(*k);
  for (auto l : gb.normalLevels) {
    auto v = readbackImageFloat(ctx, (*cg)->image(l), kGBufferNormalFormat, w, h, st);
    if (!v) return v.error();
    out.levels.push_back(std::move(*v));
  }
  return out;
}

Camera lookFromZ(float distance, float aspect) {
  OrbitParams o;
  o.azimuthDeg = 0.0f;
  o.elevationDeg = 0.0f;
  o.distance = distance;
  o.fovYDeg = 40.0f;
  return *orbitCamera(glm::vec3(0.0f), 1.0f, aspect, o);
}

TEST_F(GpuTest, GBufferOfASphere) {
  const uint32_t W = 64, H = 48;
  const Mesh sphere = analyticSphere(1.0f);
  auto gb = renderGBuffer(ctx(), sphere, lookFromZ(3.0f, float(W) / H), W, H);
  AR_ASSERT_OK(gb);
  // Centre pixel: facing the camera, convex, at depth ≈ distance − radius.
  const float* n = gb->n(W / 2, H / 2);
  const float* k = gb->k(W / 2, H / 2);
  EXPECT_NEAR(n[2], 1.0f, 0.01f);
  EXPECT_EQ(n[3], 1.0f);
  EXPECT_NEAR(k[0], 1.0f, 1e-5f);
  EXPECT_NEAR(k[1], 1.0f, 1e-5f);
  EXPECT_NEAR(k[2], 2.0f, 0.01f) << "linear depth = -z_camera";
  EXPECT_EQ(k[3], 1.0f);
  // Corners see background: every channel exactly 0 (no NaN poison left either).
  for (uint32_t c = 0; c < 4; ++c) {
    EXPECT_EQ(gb->n(0, 0)[c], 0.0f);
    EXPECT_EQ(gb->k(W - 1, H - 1)[c], 0.0f);
  }
  // Up in camera space is the top of the image: the pixel above the centre tilts to +y.
  EXPECT_GT(gb->n(W / 2, H / 4)[1], 0.3f);
  EXPECT_GT(gb->n(3 * W / 4, H / 2)[0], 0.3f) << "+x is to the right";
  // Every covered pixel: unit normal facing the viewer, depth within the sphere's range.
  uint32_t covered = 0;
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      const float* p = gb->n(x, y);
      ASSERT_FALSE(std::isnan(p[0])) << x << "," << y;
      if (p[3] == 0.0f) continue;
      ++covered;
      EXPECT_NEAR(p[0] * p[0] + p[1] * p[1] + p[2] * p[2], 1.0f, 1e-4f);
      EXPECT_GT(p[2], -0.05f);
      EXPECT_GE(gb->k(x, y)[2], 1.99f);
      EXPECT_LE(gb->k(x, y)[2], 3.0f);
    }
  // Disc of radius ≈ f/sqrt(d²−1) pixels: f = (H/2)/tan(20°).
  const double f = (H / 2.0) / std::tan(glm::radians(20.0));
  const double rpx = f / std::sqrt(3.0 * 3.0 - 1.0);
  EXPECT_NEAR(covered, M_PI * rpx * rpx, 0.06 * M_PI * rpx * rpx);
}

TEST_F(GpuTest, GBufferBackFacesAreFlippedAndSwapCurvatures) {
  // An open cylinder seen from inside its end: the far inner wall shows back faces.
  test::ShapeOptions o;
  o.analyticNormals = true;
  Mesh cyl = test::openCylinder(1.0, 6.0, 48, 24, o);
  cyl.normals.resize(cyl.positions.size());
  for (size_t i = 0; i < cyl.positions.size(); ++i)
    cyl.normals[i] = glm::normalize(glm::vec3(cyl.positions[i].x, cyl.positions[i].y, 0.0f));
  cyl.k1.assign(cyl.positions.size(), 1.0f);  // outside: (1/r, 0)
  cyl.k2.assign(cyl.positions.size(), 0.0f);
  // The cylinder's axis is z (0..6): look along -z from a point inside the top rim.
  Camera cam;
  cam.view = glm::lookAtRH(glm::vec3(0.0f, 0.0f, 5.9f), glm::vec3(0.0f, 0.0f, -1.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  cam.projection = perspectiveVulkan(glm::radians(60.0f), 1.0f, 0.05f, 20.0f);
  const uint32_t W = 32, H = 32;
  auto gb = renderGBuffer(ctx(), cyl, cam, W, H);
  AR_ASSERT_OK(gb);
  // A pixel near the image edge sees the inner wall (back faces): the normal is flipped to
  // face the viewer and the curvatures become (-k2, -k1) = (0, -1): a concave valley.
  const float* n = gb->n(2, H / 2);
  const float* k = gb->k(2, H / 2);
  ASSERT_EQ(n[3], 1.0f);
  // The wall on the left has outward normal -x; the viewer inside sees it flipped to +x.
  EXPECT_GT(n[0], 0.9f) << "flipped towards the viewer";
  EXPECT_NEAR(k[0], 0.0f, 1e-6f);
  EXPECT_NEAR(k[1], -1.0f, 1e-6f);
  // The centre looks down the open tube: background.
  EXPECT_EQ(gb->n(W / 2, H / 2)[3], 0.0f);
}

TEST_F(GpuTest, GBufferNormalLevelsFollowTheGeometry) {
  const uint32_t W = 40, H = 40;
  Mesh sphere = analyticSphere(1.0f);
  // Seven levels (two raster passes): level i is the normal rotated by a per-level amount.
  const uint32_t L = 7;
  sphere.normalLevels.resize(L);
  for (uint32_t l = 0; l < L; ++l) {
    sphere.normalLevels[l].resize(sphere.positions.size());
    for (size_t i = 0; i < sphere.positions.size(); ++i)
      sphere.normalLevels[l][i] = glm::normalize(sphere.normals[i] + glm::vec3(0.1f * l, 0.0f, 0.0f));
  }
  auto gb = renderGBuffer(ctx(), sphere, lookFromZ(3.0f, 1.0f), W, H, L);
  AR_ASSERT_OK(gb);
  ASSERT_EQ(gb->levels.size(), L);
  for (uint32_t l = 0; l < L; ++l) {
    const float* c = &gb->levels[l][(H / 2 * W + W / 2) * 4];
    const glm::vec3 expect = glm::normalize(glm::vec3(0.1f * l, 0.0f, 1.0f));
    EXPECT_NEAR(c[0], expect.x, 0.02f) << "level " << l;
    EXPECT_NEAR(c[2], expect.z, 0.02f) << "level " << l;
    // Same coverage as the G-buffer, pixel for pixel.
    for (uint32_t i = 0; i < W * H; ++i) ASSERT_EQ(gb->levels[l][i * 4 + 3], gb->normal[i * 4 + 3]) << "level " << l << " px " << i;
  }
}

} // namespace
} // namespace ar
