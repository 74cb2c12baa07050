// ReadbackStaging::readAll, the frame renderer's read-back: each image's texels reach the
// caller exactly, in order, while the next image is copied into the other staging buffer; the
// buffers are reused and grown across calls; a bad source is an error before any copy.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "engine/vk/transfer.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/random_gbuffer.hpp"

namespace ar {
namespace {

using test::GpuTest;

const ExternalState kAfterCopy{VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT};

struct Filled {
  DeviceImage image;
  VkFormat format;
  uint32_t width, height, components;
  std::vector<float> texels;
};

uint32_t componentsOf(VkFormat f) {
  return f == VK_FORMAT_R32_SFLOAT ? 1 : f == VK_FORMAT_R32G32_SFLOAT ? 2 : 4;
}

// An image of random texels (values of both signs and wide range), left in GENERAL after the copy.
Filled makeFilled(const VulkanContext& ctx, VkFormat format, uint32_t w, uint32_t h, std::mt19937& rng) {
  auto img = DeviceImage::create(ctx, {format, w, h, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                                        VK_IMAGE_USAGE_TRANSFER_SRC_BIT});
  EXPECT_TRUE(img) << (img ? "" : img.error().message);
  Filled f{std::move(*img), format, w, h, componentsOf(format), {}};
  std::uniform_real_distribution<float> u(-1e3f, 1e3f);
  f.texels.resize(size_t(w) * h * f.components);
  for (float& v : f.texels) v = u(rng);
  EXPECT_TRUE(uploadImage(ctx, f.image.handle(), format, w, h, f.texels.data(), f.texels.size() * sizeof(float), kAfterCopy));
  return f;
}

// Reads every image through `staging` and checks each take: its index in order, its byte
// count and its texels bit for bit.
void readAndCheck(const VulkanContext& ctx, ReadbackStaging& staging, const std::vector<const Filled*>& images) {
  std::vector<ReadbackSource> sources;
  for (const Filled* f : images) sources.push_back({f->image.handle(), f->format, f->width, f->height, kAfterCopy});
  size_t expected = 0;
  auto r = staging.readAll(ctx, sources, [&](size_t i, const void* p, size_t bytes) {
    ASSERT_EQ(i, expected) << "sources taken out of order";
    ++expected;
    const Filled& f = *images[i];
    ASSERT_EQ(bytes, f.texels.size() * sizeof(float)) << "image " << i;
    const float* got = static_cast<const float*>(p);
    for (size_t k = 0; k < f.texels.size(); ++k) ASSERT_EQ(got[k], f.texels[k]) << "image " << i << ", float " << k;
  });
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(expected, images.size());
}

TEST_F(GpuTest, ReadbackStagingHandsEveryImageBackInOrder) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  std::mt19937 rng(seed);
  // Formats and sizes mixed, so that a texel copied from the wrong buffer (the other image's,
  // or a larger one's leftovers) shows.
  std::vector<Filled> imgs;
  imgs.push_back(makeFilled(ctx(), VK_FORMAT_R32_SFLOAT, 20, 12, rng));
  imgs.push_back(makeFilled(ctx(), VK_FORMAT_R32G32B32A32_SFLOAT, 33, 7, rng));
  imgs.push_back(makeFilled(ctx(), VK_FORMAT_R32G32_SFLOAT, 16, 16, rng));
  imgs.push_back(makeFilled(ctx(), VK_FORMAT_R32_SFLOAT, 9, 5, rng));
  imgs.push_back(makeFilled(ctx(), VK_FORMAT_R32G32B32A32_SFLOAT, 5, 5, rng));
  imgs.push_back(makeFilled(ctx(), VK_FORMAT_R32G32B32A32_SFLOAT, 64, 40, rng));  // grows the buffers below
  ReadbackStaging staging;
  readAndCheck(ctx(), staging, {&imgs[0], &imgs[1], &imgs[2], &imgs[3], &imgs[4]});
  // Again, reusing the buffers, in another order and with one image larger than any before.
  readAndCheck(ctx(), staging, {&imgs[4], &imgs[5], &imgs[0], &imgs[3]});
  // One image alone (a single buffer), twice.
  readAndCheck(ctx(), staging, {&imgs[2]});
  std::vector<float> one;
  auto r = staging.readAll(ctx(), {{imgs[1].image.handle(), imgs[1].format, imgs[1].width, imgs[1].height, kAfterCopy}},
                           [&](size_t, const void* p, size_t bytes) {
                             one.assign(static_cast<const float*>(p), static_cast<const float*>(p) + bytes / sizeof(float));
                           });
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(one, imgs[1].texels);
  // Every image is still in the layout it was read in (a wrong one is a validation error) and unchanged.
  for (const Filled& f : imgs) {
    auto back = readbackImageFloat(ctx(), f.image.handle(), f.format, f.width, f.height, kAfterCopy);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(*back, f.texels);
  }
  // No sources: nothing taken, no error.
  ASSERT_TRUE(staging.readAll(ctx(), {}, [&](size_t, const void*, size_t) { ADD_FAILURE() << "take without a source"; }));
}

TEST_F(GpuTest, ReadbackStagingRejectsABadSourceBeforeCopying) {
  std::mt19937 rng(test::freshSeed());
  Filled good = makeFilled(ctx(), VK_FORMAT_R32_SFLOAT, 8, 8, rng);
  ReadbackStaging staging;
  std::vector<ReadbackSource> sources = {{good.image.handle(), good.format, 8, 8, kAfterCopy},
                                         {good.image.handle(), VK_FORMAT_UNDEFINED, 8, 8, kAfterCopy}};
  size_t taken = 0;
  auto r = staging.readAll(ctx(), sources, [&](size_t, const void*, size_t) { ++taken; });
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument) << r.error().message;
  EXPECT_EQ(taken, 0u);
}

} // namespace
} // namespace ar
