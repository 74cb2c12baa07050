#pragma once
/// @file transfer.hpp
/// Upload and readback helpers for tools and tests. They submit and wait on the context's
/// queue (standalone runner), so they are never used inside a render graph recording.

#include <cstdint>
#include <functional>
#include <vector>

#include "engine/graph/access.hpp"
#include "engine/vk/resources.hpp"

namespace ar {

/// Copies tightly packed texels into the whole of a 2-D colour image whose contents may be
/// discarded, and leaves it in `finalState`.
Result<void> uploadImage(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t width, uint32_t height,
                         const void* data, size_t bytes, const ExternalState& finalState);

/// Reads the whole of a 2-D colour image that is in `state` (its layout and the stages and
/// accesses that wrote it last) and leaves it in the same layout.
Result<std::vector<uint8_t>> readbackImage(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t width,
                                           uint32_t height, const ExternalState& state);

/// Reads the first `bytes` of a buffer that commands submitted earlier wrote (their writes
/// made available to transfers, as GpuCurvature::record leaves its outputs).
Result<std::vector<uint8_t>> readbackBuffer(const VulkanContext& ctx, VkBuffer buffer, VkDeviceSize bytes);

/// One image for ReadbackStaging::readAll: the whole of a 2-D colour image in `state` (its
/// layout and the stages and accesses that wrote it last), left in that layout.
struct ReadbackSource {
  VkImage image = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0;
  uint32_t height = 0;
  ExternalState state;
};

/// Reads images back through two staging buffers kept between calls (made at the first call,
/// grown when an image needs more), for a renderer that reads the same images every frame:
/// after its first frame nothing is allocated, so the OS zero-fills no fresh pages (at
/// 1920×1080 that was a third of ar-dump's read-back time). While the caller takes one
/// image's texels out of one buffer, the next image is copied into the other (on a helper
/// thread that submits and waits), so the device's copy and the host's reading overlap. One
/// call at a time; move-only.
class ReadbackStaging {
public:
  /// Copies each source in turn and hands `take` its index, its mapped, tightly packed texels
  /// and their byte count, in the order given, each on the calling thread. Stops at the first
  /// failure (after the copy in flight has finished); `take` is not called for that source or
  /// any after it.
  Result<void> readAll(const VulkanContext& ctx, const std::vector<ReadbackSource>& sources,
                       const std::function<void(size_t, const void*, size_t)>& take);

private:
  Buffer buffers_[2];
};

/// readbackImage for 32-bit float formats, as floats (channels interleaved).
Result<std::vector<float>> readbackImageFloat(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t width,
                                              uint32_t height, const ExternalState& state);

/// Records one global synchronization2 memory barrier (no layout change).
void memoryBarrier(const VulkanContext& ctx, VkCommandBuffer cmd, VkPipelineStageFlags2 srcStages, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStages, VkAccessFlags2 dstAccess);

/// A device buffer filled with `bytes` of `data` (through a staging copy when the memory is
/// not host-visible).
Result<Buffer> createBufferWithData(const VulkanContext& ctx, const void* data, size_t bytes, VkBufferUsageFlags usage);

} // namespace ar
