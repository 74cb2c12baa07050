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

/// Reads images back through one staging buffer kept between calls (made at the first call,
/// grown when an image needs more), for a renderer that reads the same images every frame:
/// after its first frame nothing is allocated, so the OS zero-fills no fresh pages (at
/// 1920×1080 that was a third of ar-dump's read-back time). One read at a time; move-only.
class ReadbackStaging {
public:
  /// Copies the image (in `state`, left in its layout) into the staging buffer, waits, and
  /// hands `take` the mapped, tightly packed texels and their byte count.
  Result<void> read(const VulkanContext& ctx, VkImage image, VkFormat format, uint32_t width, uint32_t height,
                    const ExternalState& state, const std::function<void(const void*, size_t)>& take);

private:
  Buffer buffer_;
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
