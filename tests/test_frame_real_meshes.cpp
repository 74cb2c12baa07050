// Robustness of the whole frame on the real meshes of ../shared/data (scans with holes, CAD
// creases, open patches, glTF seams): every channel finite, S inside the unit disc, styles in
// [0, 1], under validation, with every graph image poisoned before use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

#include "engine/mesh/prepare.hpp"
#include "renderer/frame_renderer.hpp"
#include "tests/support/gpu_fixture.hpp"

namespace ar {
namespace {

class RealMeshFrame : public test::GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(RealMeshFrame, EveryChannelIsFiniteAndInRange) {
  const std::string path = std::string(AR_SHARED_DATA_DIR) + "/" + GetParam();
  ASSERT_TRUE(std::filesystem::exists(path)) << "test data missing: " << path;
  StyleParams style;
  PrepareOptions po;
  po.multiScaleLevels = static_cast<int>(style.levels);
  auto mesh = prepareMesh(path, po);
  AR_ASSERT_OK(mesh);
  FrameConfig cfg;
  cfg.width = 72;
  cfg.height = 56;
  cfg.descriptor.alpha = mesh->autoAlpha;
  cfg.poisonImages = true;
  auto fr = FrameRenderer::create(ctx(), *mesh, cfg);
  AR_ASSERT_OK(fr);
  auto cam = orbitCameraFit(mesh->positions, 72.0f / 56.0f, OrbitParams{});
  AR_ASSERT_OK(cam);
  (*fr)->setCamera(*cam);
  auto rf = (*fr)->render();  // render() itself refuses non-finite channels
  AR_ASSERT_OK(rf);
  const ExrChannel *mask = nullptr, *sx = nullptr, *sy = nullptr;
  for (const auto& c : rf->channels) {
    if (c.name == "mask") mask = &c;
    if (c.name == "S.X") sx = &c;
    if (c.name == "S.Y") sy = &c;
  }
  ASSERT_TRUE(mask && sx && sy);
  size_t covered = 0;
  for (size_t i = 0; i < mask->data.size(); ++i) {
    covered += mask->data[i] > 0.5f;
    ASSERT_LE(std::hypot(sx->data[i], sy->data[i]), 1.0f + 1e-5f) << i;
  }
  EXPECT_GT(covered, mask->data.size() / 20) << "the framed mesh covers part of the image";
  ASSERT_EQ(rf->styles.size(), allStyles().size());
  for (const auto& [s, img] : rf->styles)
    for (float v : img.pixels) {
      ASSERT_TRUE(std::isfinite(v)) << styleName(s);
      ASSERT_GE(v, -1e-6f) << styleName(s);
      ASSERT_LE(v, 1.0f + 1e-6f) << styleName(s);
    }
}

// render()'s `recycled` frame: its buffers are reused when they have the frame's sizes (every
// sample overwritten: a recycled frame poisoned with NaN renders exactly what a fresh one does,
// and render() refuses any NaN left behind), re-sized beside the graph's submission when they
// have not (fewer channels, wrong sizes, a picture of another shape), and a fresh frame's
// buffers are sized there too. All three give the fresh render, bit for bit.
class FrameRecycling : public test::GpuTest {};

TEST_F(FrameRecycling, RecycledFramesRenderWhatAFreshOneDoes) {
  PrepareOptions po;
  po.multiScaleLevels = static_cast<int>(StyleParams{}.levels);
  auto mesh = prepareMesh(std::string(AR_SHARED_DATA_DIR) + "/meshes/spot.obj", po);
  AR_ASSERT_OK(mesh);
  FrameConfig cfg;
  cfg.width = 64;
  cfg.height = 48;
  cfg.descriptor.alpha = mesh->autoAlpha;
  auto fr = FrameRenderer::create(ctx(), *mesh, cfg);
  AR_ASSERT_OK(fr);
  auto cam = orbitCameraFit(mesh->positions, 64.0f / 48.0f, OrbitParams{});
  AR_ASSERT_OK(cam);
  (*fr)->setCamera(*cam);
  auto fresh = (*fr)->render();
  AR_ASSERT_OK(fresh);
  ASSERT_FALSE(fresh->channels.empty());
  ASSERT_FALSE(fresh->styles.empty());
  auto expectSame = [&](const RenderedFrame& rf, const char* what) {
    ASSERT_EQ(rf.channels.size(), fresh->channels.size()) << what;
    for (size_t i = 0; i < rf.channels.size(); ++i) {
      EXPECT_EQ(rf.channels[i].name, fresh->channels[i].name) << what;
      ASSERT_EQ(rf.channels[i].data.size(), fresh->channels[i].data.size()) << what << " " << rf.channels[i].name;
      EXPECT_EQ(std::memcmp(rf.channels[i].data.data(), fresh->channels[i].data.data(), rf.channels[i].data.size() * sizeof(float)), 0)
          << what << " " << rf.channels[i].name;
    }
    ASSERT_EQ(rf.styles.size(), fresh->styles.size()) << what;
    for (size_t i = 0; i < rf.styles.size(); ++i) {
      EXPECT_EQ(rf.styles[i].first, fresh->styles[i].first) << what;
      ASSERT_EQ(rf.styles[i].second.pixels.size(), fresh->styles[i].second.pixels.size()) << what;
      EXPECT_EQ(rf.styles[i].second.width, fresh->styles[i].second.width) << what;
      EXPECT_EQ(std::memcmp(rf.styles[i].second.pixels.data(), fresh->styles[i].second.pixels.data(),
                            rf.styles[i].second.pixels.size() * sizeof(float)), 0)
          << what << " " << styleName(rf.styles[i].first);
    }
  };
  // Same sizes, every sample poisoned, the names wrong.
  RenderedFrame poisoned = *fresh;
  for (auto& c : poisoned.channels) {
    std::fill(c.data.begin(), c.data.end(), std::numeric_limits<float>::quiet_NaN());
    c.name = "stale";
  }
  for (auto& [st, img] : poisoned.styles) std::fill(img.pixels.begin(), img.pixels.end(), std::numeric_limits<float>::quiet_NaN());
  auto reused = (*fr)->render({}, std::move(poisoned));
  AR_ASSERT_OK(reused);
  expectSame(*reused, "reused");
  // Wrong sizes: channels missing, a plane too short, a picture of another shape (same count).
  RenderedFrame odd = *fresh;
  odd.channels.resize(odd.channels.size() / 2);
  odd.channels[0].data.resize(7, std::numeric_limits<float>::quiet_NaN());
  odd.styles[0].second = Image::filled(48, 64, 3, std::numeric_limits<float>::quiet_NaN());
  auto resized = (*fr)->render({}, std::move(odd));
  AR_ASSERT_OK(resized);
  expectSame(*resized, "resized");
  auto again = (*fr)->render();
  AR_ASSERT_OK(again);
  expectSame(*again, "fresh again");
}

// render()'s read-back check: the component copied, and any NaN or infinity in it (wherever
// it is, and in no other component) reported.
TEST(FrameReadback, CopyComponentReportsNonFiniteValues) {
  const size_t pixels = 1000, comps = 4;
  std::vector<float> src(pixels * comps), dst(pixels);
  for (size_t i = 0; i < src.size(); ++i) src[i] = float(i) * 0.25f - 300.0f;
  for (size_t c = 0; c < comps; ++c) {
    EXPECT_TRUE(copyComponent(src.data(), comps, c, pixels, dst.data()));
    for (size_t k = 0; k < pixels; ++k) ASSERT_EQ(dst[k], src[k * comps + c]);
  }
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()})
    for (size_t at : {size_t(0), size_t(517), pixels - 1}) {
      std::vector<float> s = src;
      s[at * comps + 2] = bad;
      EXPECT_FALSE(copyComponent(s.data(), comps, 2, pixels, dst.data())) << bad << " at " << at;
      EXPECT_TRUE(copyComponent(s.data(), comps, 1, pixels, dst.data())) << "another component";
    }
  std::vector<float> huge(pixels, std::numeric_limits<float>::max());
  EXPECT_TRUE(copyComponent(huge.data(), 1, 0, pixels, dst.data())) << "large finite values are fine";
}

// The one-pass split behind render(): every requested plane and the RGB picture hold their
// components (texel counts that are not a multiple of the chunk included), null planes are
// skipped, and only values copied to a plane are checked.
TEST(FrameReadback, SplitComponentsFillsEveryPlaneInOnePass) {
  for (size_t comps : {size_t(1), size_t(2), size_t(4)})
    for (size_t pixels : {size_t(1), size_t(1023), size_t(1025), size_t(5000)}) {
      std::vector<float> src(pixels * comps);
      for (size_t i = 0; i < src.size(); ++i) src[i] = float(i % 977) * 0.5f - 100.0f;
      std::vector<std::vector<float>> planes(comps, std::vector<float>(pixels, -1.0f));
      std::vector<float*> dst(comps);
      for (size_t c = 0; c < comps; ++c) dst[c] = c == 1 ? nullptr : planes[c].data();  // plane 1 not wanted
      std::vector<float> rgb(comps >= 3 ? 3 * pixels : 0, -1.0f);
      ASSERT_TRUE(splitComponents(src.data(), comps, pixels, dst.data(), rgb.empty() ? nullptr : rgb.data()));
      for (size_t c = 0; c < comps; ++c)
        for (size_t k = 0; k < pixels; ++k)
          ASSERT_EQ(planes[c][k], c == 1 ? -1.0f : src[k * comps + c]) << comps << " components, " << pixels << " px";
      for (size_t k = 0; k < rgb.size() / 3; ++k)
        for (size_t c = 0; c < 3; ++c) ASSERT_EQ(rgb[3 * k + c], src[k * comps + c]);
    }
  const size_t pixels = 3000, comps = 4;
  std::vector<float> src(pixels * comps, 1.0f), a(pixels), rgb(3 * pixels);
  src[1777 * comps + 2] = std::numeric_limits<float>::quiet_NaN();
  float* only0[4] = {a.data(), nullptr, nullptr, nullptr};
  float* with2[4] = {nullptr, nullptr, a.data(), nullptr};
  EXPECT_TRUE(splitComponents(src.data(), comps, pixels, only0, rgb.data())) << "the picture is not checked";
  EXPECT_FALSE(splitComponents(src.data(), comps, pixels, with2)) << "a NaN in a requested plane";
  EXPECT_FALSE(splitComponents(src.data(), 5, pixels, with2)) << "5 components";
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealMeshFrame,
                         ::testing::Values("meshes/stanford-bunny.obj", "meshes/cow.obj", "meshes/fandisk.obj",
                                           "meshes/spot.obj", "meshes/teapot.obj", "gltf/suzanne.gltf",
                                           "gltf/bulge_morph.glb", "gltf/bending_tube_skin.glb"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           std::string n = std::filesystem::path(i.param).stem().string();
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

} // namespace
} // namespace ar
