#pragma once
/// @file resources.hpp
/// Move-only RAII handles for the module's persistent Vulkan objects. A persistent resource
/// gets its own allocation; transient images of a compiled render graph are placed inside
/// shared blocks by the graph instead (engine/graph/compiled_graph.hpp).

#include <cstdint>
#include <utility>

#include "engine/vk/context.hpp"

namespace ar {

/// Where a buffer lives and how the host reaches it.
enum class MemoryUsage {
  DeviceLocal,  ///< GPU only
  Upload,       ///< host-visible, coherent, persistently mapped (staging, constants)
  Readback,     ///< host-visible, preferably cached, persistently mapped
};

/// A VkBuffer with its own memory.
class Buffer {
public:
  Buffer() = default;
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer() { reset(); }

  static Result<Buffer> create(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUsage memory);

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  /// Host pointer for Upload/Readback buffers (or DeviceLocal ones that happen to be mappable).
  void* mapped() const { return mapped_; }
  /// Makes host writes visible / device writes readable for non-coherent memory.
  void flush() const;
  void invalidate() const;
  void reset();

private:
  const VulkanContext* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  MemoryAllocation memory_{};
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
  bool coherent_ = true;
};

/// Creation parameters of a 2-D single-mip image.
struct ImageCreateInfo {
  VkFormat format = VK_FORMAT_R32_SFLOAT;
  uint32_t width = 0;
  uint32_t height = 0;
  VkImageUsageFlags usage = 0;
};

/// A 2-D VkImage with a view and, unless it is placed by a render graph, its own memory.
class DeviceImage {
public:
  DeviceImage() = default;
  DeviceImage(DeviceImage&& o) noexcept { *this = std::move(o); }
  DeviceImage& operator=(DeviceImage&& o) noexcept;
  DeviceImage(const DeviceImage&) = delete;
  DeviceImage& operator=(const DeviceImage&) = delete;
  ~DeviceImage() { reset(); }

  /// Creates the image; with `allocate` it also allocates dedicated memory, binds it and
  /// creates the view. Without, call bind() once memory is placed.
  static Result<DeviceImage> create(const VulkanContext& ctx, const ImageCreateInfo& info, bool allocate = true);
  /// Binds to externally owned memory (a render graph block) and creates the view.
  Result<void> bind(VkDeviceMemory memory, VkDeviceSize offset);
  VkMemoryRequirements memoryRequirements() const;

  VkImage handle() const { return image_; }
  VkImageView view() const { return view_; }
  VkFormat format() const { return info_.format; }
  uint32_t width() const { return info_.width; }
  uint32_t height() const { return info_.height; }
  const ImageCreateInfo& info() const { return info_; }
  void reset();

private:
  const VulkanContext* ctx_ = nullptr;
  VkImage image_ = VK_NULL_HANDLE;
  VkImageView view_ = VK_NULL_HANDLE;
  MemoryAllocation memory_{};  // empty when placed by a graph
  ImageCreateInfo info_{};
};

/// Bytes per texel of the formats the module uses (0 for others).
uint32_t formatTexelSize(VkFormat format);
/// Channel count of the formats the module uses (0 for others).
uint32_t formatChannels(VkFormat format);
/// Whether `format` is a depth format.
bool isDepthFormat(VkFormat format);

/// Creates a view of the whole 2-D image.
Result<VkImageView> createImageView(const VulkanContext& ctx, VkImage image, VkFormat format);

} // namespace ar
