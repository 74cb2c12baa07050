#include "engine/vk/transfer.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <future>
#include <memory>
#include <system_error>

namespace ar {
namespace {

VkImageMemoryBarrier2 imageBarrier(VkImage image, VkPipelineStageFlags2 srcStages, VkAccessFlags2 srcAccess,
                                   VkImageLayout oldLayout, VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess,
                                   VkImageLayout newLayout) {
  VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  b.srcStageMask = srcStages;
  b.srcAccessMask = srcAccess;
  b.dstStageMask = dstStages;
  b.dstAccessMask = dstAccess;
  b.oldLayout = oldLayout;
  b.newLayout = newLayout;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  return b;
}

void barrier(const VulkanContext& ctx, VkCommandBuffer cmd, const VkImageMemoryBarrier2& b) {
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.imageMemoryBarrierCount = 1;
  dep.pImageMemoryBarriers = &b;
  ctx.vk().vkCmdPipelineBarrier2(cmd, &dep);
}

Result<size_t> imageBytes(VkFormat format, uint32_t w, uint32_t h) {
  const uint32_t texel = formatTexelSize(format);
  if (!texel) return makeError(ErrorCode::InvalidArgument, "transfer of an unsupported format " + std::to_string(format));
  return static_cast<size_t>(w) * h * texel;
}

} // namespace

Result<void> uploadImage(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t w, uint32_t h,
                         const void* data, size_t bytes, const ExternalState& fin) {
  auto need = imageBytes(format, w, h);
  if (!need) return need.error();
  if (bytes != *need) return makeError(ErrorCode::InvalidArgument, "upload of " + std::to_string(bytes) + " bytes into an image of " +
                                                                       std::to_string(*need));
  auto staging = Buffer::create(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload);
  if (!staging) return staging.error();
  std::memcpy(staging->mapped(), data, bytes);
  staging->flush();
  auto shared = std::make_shared<Buffer>(std::move(*staging));
  const VulkanContext* c = &ctx;
  auto record = [c, image, src = shared->handle(), w, h, fin](VkCommandBuffer cmd) {
    // From UNDEFINED: the whole image is overwritten. The source stages cover earlier readers
    // of an image uploaded in place (an execution dependency is all a write-after-read needs).
    barrier(*c, cmd, imageBarrier(image, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, 0, VK_IMAGE_LAYOUT_UNDEFINED,
                                  VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL));
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {w, h, 1};
    c->vk().vkCmdCopyBufferToImage(cmd, src, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
    const VkImageLayout finalLayout = fin.layout == VK_IMAGE_LAYOUT_UNDEFINED ? VK_IMAGE_LAYOUT_GENERAL : fin.layout;
    barrier(*c, cmd, imageBarrier(image, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, fin.stages ? fin.stages : VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                                  fin.access ? fin.access : VK_ACCESS_2_MEMORY_READ_BIT, finalLayout));
  };
  if (ctx.recordsUploads()) {
    ctx.enqueueUpload(reinterpret_cast<uint64_t>(image), std::move(record), shared);
    return {};
  }
  return ctx.submitAndWait(record);
}

namespace {
// Copies the image into `staging` (at least the image's size) and waits.
Result<void> copyImageInto(const VulkanContext& ctx, const Buffer& staging, VkImage image, uint32_t w, uint32_t h,
                           const ExternalState& state) {
  return ctx.submitAndWait([&](VkCommandBuffer cmd) {
    barrier(ctx, cmd, imageBarrier(image, state.stages ? state.stages : VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                                   state.access ? state.access : VK_ACCESS_2_MEMORY_WRITE_BIT, state.layout,
                                   VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                                   VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL));
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {w, h, 1};
    ctx.vk().vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.handle(), 1, &copy);
    VkBufferMemoryBarrier2 hb{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
    hb.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    hb.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    hb.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    hb.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    hb.srcQueueFamilyIndex = hb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    hb.buffer = staging.handle();
    hb.size = VK_WHOLE_SIZE;
    const VkImageMemoryBarrier2 back = imageBarrier(image, VK_PIPELINE_STAGE_2_COPY_BIT, 0, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                                    VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, 0, state.layout);
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.bufferMemoryBarrierCount = 1;
    dep.pBufferMemoryBarriers = &hb;
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &back;
    ctx.vk().vkCmdPipelineBarrier2(cmd, &dep);
  });
}

// The image through a staging buffer of its own: copied, waited for, and the mapped bytes handed
// to `take` (which copies them out once, into whatever element type the caller wants).
Result<void> readbackImageInto(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t w, uint32_t h,
                               const ExternalState& state, const std::function<void(const void*, size_t)>& take) {
  auto need = imageBytes(format, w, h);
  if (!need) return need.error();
  auto staging = Buffer::create(ctx, *need, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback);
  if (!staging) return staging.error();
  AR_TRY(copyImageInto(ctx, *staging, image, w, h, state));
  staging->invalidate();
  take(staging->mapped(), size_t(*need));
  return {};
}
} // namespace

Result<void> ReadbackStaging::readAll(const VulkanContext& ctx, const std::vector<ReadbackSource>& sources,
                                      const std::function<void(size_t, const void*, size_t)>& take) {
  std::vector<size_t> bytes(sources.size());
  size_t most = 0;
  for (size_t i = 0; i < sources.size(); ++i) {
    auto need = imageBytes(sources[i].format, sources[i].width, sources[i].height);
    if (!need) return need.error();
    bytes[i] = size_t(*need);
    most = std::max(most, bytes[i]);
  }
  const size_t used = sources.size() > 1 ? 2 : sources.size();
  for (size_t b = 0; b < used; ++b)
    if (!buffers_[b].handle() || buffers_[b].size() < most) {
      buffers_[b].reset();
      auto made = Buffer::create(ctx, most, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback);
      if (!made) return made.error();
      buffers_[b] = std::move(*made);
    }
  auto copy = [&](size_t i) {
    const ReadbackSource& s = sources[i];
    return copyImageInto(ctx, buffers_[i % 2], s.image, s.width, s.height, s.state);
  };
  if (sources.empty()) return {};
  Result<void> copied = copy(0);
  for (size_t i = 0; i < sources.size(); ++i) {
    if (!copied) return copied;
    // The next copy is submitted from a helper thread (the queue is guarded by the context),
    // which waits for it while this thread reads the buffer just filled. Without a thread to
    // spare it runs after the reading.
    std::future<Result<void>> next;
    bool deferred = false;
    if (i + 1 < sources.size()) {
      try {
        next = std::async(std::launch::async, copy, i + 1);
      } catch (const std::system_error&) {
        deferred = true;
      }
    }
    buffers_[i % 2].invalidate();
    take(i, buffers_[i % 2].mapped(), bytes[i]);
    if (next.valid()) copied = next.get();
    else if (deferred) copied = copy(i + 1);
  }
  return {};
}

Result<std::vector<uint8_t>> readbackImage(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t w,
                                           uint32_t h, const ExternalState& state) {
  std::vector<uint8_t> out;
  AR_TRY(readbackImageInto(ctx, image, format, w, h, state, [&](const void* p, size_t n) {
    out.resize(n);
    std::memcpy(out.data(), p, n);
  }));
  return out;
}

Result<std::vector<float>> readbackImageFloat(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t w,
                                              uint32_t h, const ExternalState& state) {
  if (format != VK_FORMAT_R32_SFLOAT && format != VK_FORMAT_R32G32_SFLOAT && format != VK_FORMAT_R32G32B32A32_SFLOAT &&
      format != VK_FORMAT_D32_SFLOAT)
    return makeError(ErrorCode::InvalidArgument, "readbackImageFloat needs a 32-bit float format");
  std::vector<float> out;
  AR_TRY(readbackImageInto(ctx, image, format, w, h, state, [&](const void* p, size_t n) {
    out.resize(n / sizeof(float));
    std::memcpy(out.data(), p, n);
  }));
  return out;
}

Result<std::vector<uint8_t>> readbackBuffer(const VulkanContext& ctx, VkBuffer buffer, VkDeviceSize bytes) {
  auto staging = Buffer::create(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback);
  if (!staging) return staging.error();
  AR_TRY(ctx.submitAndWait([&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, 0, bytes};
    ctx.vk().vkCmdCopyBuffer(cmd, buffer, staging->handle(), 1, &region);
    memoryBarrier(ctx, cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                  VK_ACCESS_2_HOST_READ_BIT);
  }));
  staging->invalidate();
  std::vector<uint8_t> out(bytes);
  std::memcpy(out.data(), staging->mapped(), bytes);
  return out;
}

void memoryBarrier(const VulkanContext& ctx, VkCommandBuffer cmd, VkPipelineStageFlags2 srcStages, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess) {
  VkMemoryBarrier2 mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
  mb.srcStageMask = srcStages;
  mb.srcAccessMask = srcAccess;
  mb.dstStageMask = dstStages;
  mb.dstAccessMask = dstAccess;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.memoryBarrierCount = 1;
  dep.pMemoryBarriers = &mb;
  ctx.vk().vkCmdPipelineBarrier2(cmd, &dep);
}

Result<Buffer> createBufferWithData(const VulkanContext& ctx, const void* data, size_t bytes, VkBufferUsageFlags usage) {
  auto buf = Buffer::create(ctx, bytes, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::DeviceLocal);
  if (!buf) return buf.error();
  if (buf->mapped()) {
    std::memcpy(buf->mapped(), data, bytes);
    buf->flush();
    return buf;
  }
  auto staging = Buffer::create(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUsage::Upload);
  if (!staging) return staging.error();
  std::memcpy(staging->mapped(), data, bytes);
  staging->flush();
  if (ctx.recordsUploads()) {
    // The context's flush adds the memory barrier that makes the copy visible.
    auto shared = std::make_shared<Buffer>(std::move(*staging));
    const VulkanContext* cp = &ctx;
    ctx.enqueueUpload(reinterpret_cast<uint64_t>(buf->handle()), [cp, src = shared->handle(), dst = buf->handle(), bytes](VkCommandBuffer cmd) {
      VkBufferCopy c{0, 0, bytes};
      cp->vk().vkCmdCopyBuffer(cmd, src, dst, 1, &c);
    }, shared);
    return buf;
  }
  auto r = ctx.submitAndWait([&](VkCommandBuffer cmd) {
    VkBufferCopy c{0, 0, bytes};
    ctx.vk().vkCmdCopyBuffer(cmd, staging->handle(), buf->handle(), 1, &c);
    memoryBarrier(ctx, cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                  VK_ACCESS_2_MEMORY_READ_BIT);
  });
  if (!r) return r.error();
  return buf;
}

} // namespace ar
