#include "tests/support/gpu_gbuffer.hpp"

#include "engine/vk/transfer.hpp"

namespace ar::test {

namespace {
const ExternalState kAfterUpload{VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT};
}

ImportedImageDesc UploadedImage::importDesc() const {
  ImportedImageDesc d;
  d.image = image.handle();
  d.view = image.view();
  d.format = image.format();
  d.width = image.width();
  d.height = image.height();
  d.usage = image.info().usage;
  d.initial = kAfterUpload;
  d.final = externalStateOf(Access::StorageReadCompute);
  return d;
}

ImageHandle UploadedImage::import(RenderGraph& graph, const char* name) const { return graph.importImage(name, importDesc()); }

Result<UploadedImage> uploadFloatImage(const VulkanContext& ctx, VkFormat format, int width, int height,
                                       const std::vector<float>& texels) {
  const uint32_t w = static_cast<uint32_t>(width), h = static_cast<uint32_t>(height);
  const size_t channels = formatChannels(format);
  if (channels == 0 || texels.size() != channels * w * h)
    return makeError(ErrorCode::InvalidArgument, "uploadFloatImage: texel count does not match the format and size");
  auto img = DeviceImage::create(ctx, {format, w, h,
                                 VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                     VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT});
  if (!img) return img.error();
  AR_TRY(uploadImage(ctx, img->handle(), format, w, h, texels.data(), texels.size() * sizeof(float), kAfterUpload));
  UploadedImage out;
  out.image = std::move(*img);
  return out;
}

std::vector<float> interleave(const std::vector<const ref::ImageD*>& planes, int channels) {
  const int w = planes.front()->w, h = planes.front()->h;
  std::vector<float> t(static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(channels), 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (size_t c = 0; c < planes.size(); ++c)
        t[(static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)) * static_cast<size_t>(channels) + c] =
            static_cast<float>(planes[c]->at(x, y));
  return t;
}

ref::GBuffer contractGBuffer(const ref::GBuffer& gb, bool keepBackground) {
  ref::GBuffer out = gb;
  auto round = [](double v) { return static_cast<double>(static_cast<float>(v)); };
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const bool bg = !(gb.mask.at(x, y) > 0.5) && !keepBackground;
      for (int c = 0; c < 3; ++c) out.normal.at(x, y, c) = bg ? 0.0 : round(gb.normal.at(x, y, c));
      out.k1.at(x, y) = bg ? 0.0 : round(gb.k1.at(x, y));
      out.k2.at(x, y) = bg ? 0.0 : round(gb.k2.at(x, y));
      out.depth.at(x, y) = bg ? 0.0 : round(gb.depth.at(x, y));
      out.mask.at(x, y) = bg ? 0.0 : round(gb.mask.at(x, y));
    }
  return out;
}

GBufferImages GpuGBuffer::import(RenderGraph& graph) const {
  GBufferImages g;
  g.normal = normal.import(graph, "gbuffer.normal");
  g.curvature = curvature.import(graph, "gbuffer.curvature");
  return g;
}

Result<GpuGBuffer> uploadGBuffer(const VulkanContext& ctx, const ref::GBuffer& gb) {
  const ref::ImageD nx = gb.normal.channel(0), ny = gb.normal.channel(1), nz = gb.normal.channel(2);
  auto n = uploadFloatImage(ctx, kGBufferNormalFormat, gb.w, gb.h, interleave({&nx, &ny, &nz, &gb.mask}, 4));
  if (!n) return n.error();
  auto c = uploadFloatImage(ctx, kGBufferCurvatureFormat, gb.w, gb.h, interleave({&gb.k1, &gb.k2, &gb.depth, &gb.mask}, 4));
  if (!c) return c.error();
  GpuGBuffer out;
  out.normal = std::move(*n);
  out.curvature = std::move(*c);
  return out;
}

} // namespace ar::test
