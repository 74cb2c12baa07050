#include "engine/vk/resources.hpp"

namespace ar {

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    reset();
    ctx_ = std::exchange(o.ctx_, nullptr);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, MemoryAllocation{});
    size_ = std::exchange(o.size_, 0);
    mapped_ = std::exchange(o.mapped_, nullptr);
    coherent_ = o.coherent_;
  }
  return *this;
}

void Buffer::reset() {
  if (!ctx_) return;
  const auto& vk = ctx_->vk();
  if (mapped_) vk.vkUnmapMemory(ctx_->device(), memory_.memory);
  if (buffer_ && ctx_->recordsUploads()) ctx_->cancelUploads(reinterpret_cast<uint64_t>(buffer_));
  if (buffer_) vk.vkDestroyBuffer(ctx_->device(), buffer_, ctx_->allocationCallbacks());
  ctx_->freeMemory(memory_.memory);
  ctx_ = nullptr;
  buffer_ = VK_NULL_HANDLE;
  memory_ = {};
  mapped_ = nullptr;
  size_ = 0;
}

Result<Buffer> Buffer::create(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUsage usageKind) {
  if (size == 0) return makeError(ErrorCode::InvalidArgument, "buffer of size 0");
  Buffer b;
  b.ctx_ = &ctx;
  b.size_ = size;
  const auto& vk = ctx.vk();
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = size;
  bci.usage = usage;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  AR_VK(vk.vkCreateBuffer(ctx.device(), &bci, ctx.allocationCallbacks(), &b.buffer_));
  VkMemoryRequirements req{};
  vk.vkGetBufferMemoryRequirements(ctx.device(), b.buffer_, &req);
  VkMemoryPropertyFlags required = 0, preferred = 0;
  switch (usageKind) {
    case MemoryUsage::DeviceLocal: preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
    case MemoryUsage::Upload:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case MemoryUsage::Readback:
      required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
      preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
      break;
  }
  auto mem = ctx.allocateMemory(req, required, preferred);
  if (!mem) return mem.error();
  b.memory_ = *mem;
  AR_VK(vk.vkBindBufferMemory(ctx.device(), b.buffer_, b.memory_.memory, 0));
  const VkMemoryPropertyFlags flags = ctx.memoryTypeFlags(b.memory_.typeIndex);
  b.coherent_ = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  if (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)
    AR_VK(vk.vkMapMemory(ctx.device(), b.memory_.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped_));
  return b;
}

void Buffer::flush() const {
  if (!ctx_ || coherent_ || !mapped_) return;
  VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  r.memory = memory_.memory;
  r.size = VK_WHOLE_SIZE;
  ctx_->vk().vkFlushMappedMemoryRanges(ctx_->device(), 1, &r);
}

void Buffer::invalidate() const {
  if (!ctx_ || coherent_ || !mapped_) return;
  VkMappedMemoryRange r{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
  r.memory = memory_.memory;
  r.size = VK_WHOLE_SIZE;
  ctx_->vk().vkInvalidateMappedMemoryRanges(ctx_->device(), 1, &r);
}

DeviceImage& DeviceImage::operator=(DeviceImage&& o) noexcept {
  if (this != &o) {
    reset();
    ctx_ = std::exchange(o.ctx_, nullptr);
    image_ = std::exchange(o.image_, VK_NULL_HANDLE);
    view_ = std::exchange(o.view_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, MemoryAllocation{});
    info_ = o.info_;
  }
  return *this;
}

void DeviceImage::reset() {
  if (!ctx_) return;
  const auto& vk = ctx_->vk();
  if (view_) vk.vkDestroyImageView(ctx_->device(), view_, ctx_->allocationCallbacks());
  if (image_ && ctx_->recordsUploads()) ctx_->cancelUploads(reinterpret_cast<uint64_t>(image_));
  if (image_) vk.vkDestroyImage(ctx_->device(), image_, ctx_->allocationCallbacks());
  ctx_->freeMemory(memory_.memory);
  ctx_ = nullptr;
  image_ = VK_NULL_HANDLE;
  view_ = VK_NULL_HANDLE;
  memory_ = {};
}

Result<DeviceImage> DeviceImage::create(const VulkanContext& ctx, const ImageCreateInfo& info, bool allocate) {
  if (info.width == 0 || info.height == 0)
    return makeError(ErrorCode::InvalidArgument, "image of size " + std::to_string(info.width) + "x" + std::to_string(info.height));
  const uint32_t maxDim = ctx.properties().limits.maxImageDimension2D;
  if (info.width > maxDim || info.height > maxDim)
    return makeError(ErrorCode::OutOfMemory, "image of " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                                                 " exceeds the device limit of " + std::to_string(maxDim) + " per side");
  DeviceImage img;
  img.ctx_ = &ctx;
  img.info_ = info;
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = info.format;
  ici.extent = {info.width, info.height, 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = info.usage;
  ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  AR_VK(ctx.vk().vkCreateImage(ctx.device(), &ici, ctx.allocationCallbacks(), &img.image_));
  if (allocate) {
    auto mem = ctx.allocateMemory(img.memoryRequirements(), 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!mem) return mem.error();
    img.memory_ = *mem;
    AR_TRY(img.bind(img.memory_.memory, 0));
  }
  return img;
}

VkMemoryRequirements DeviceImage::memoryRequirements() const {
  VkMemoryRequirements req{};
  ctx_->vk().vkGetImageMemoryRequirements(ctx_->device(), image_, &req);
  return req;
}

Result<void> DeviceImage::bind(VkDeviceMemory memory, VkDeviceSize offset) {
  AR_VK(ctx_->vk().vkBindImageMemory(ctx_->device(), image_, memory, offset));
  // An image used only by copies (e.g. a graph output written with vkCmdCopyImage) cannot
  // have a view: VkImageViewCreateInfo needs a usage that views serve.
  constexpr VkImageUsageFlags kViewUsage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT |
                                           VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT |
                                           VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT;
  if (!(info_.usage & kViewUsage)) return {};
  auto view = createImageView(*ctx_, image_, info_.format);
  if (!view) return view.error();
  view_ = *view;
  return {};
}

Result<VkImageView> createImageView(const VulkanContext& ctx, VkImage image, VkFormat format) {
  VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vci.image = image;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = format;
  vci.subresourceRange = {static_cast<VkImageAspectFlags>(isDepthFormat(format) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT), 0, 1, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  AR_VK(ctx.vk().vkCreateImageView(ctx.device(), &vci, ctx.allocationCallbacks(), &view));
  return view;
}

uint32_t formatTexelSize(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R32_SFLOAT: case VK_FORMAT_D32_SFLOAT: case VK_FORMAT_R8G8B8A8_UNORM: case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_R32_UINT: case VK_FORMAT_R16G16_SFLOAT: return 4;
    case VK_FORMAT_R32G32_SFLOAT: case VK_FORMAT_R16G16B16A16_SFLOAT: case VK_FORMAT_R16G16B16A16_UNORM: return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    case VK_FORMAT_R16_SFLOAT: case VK_FORMAT_R16_UNORM: return 2;
    case VK_FORMAT_R8_UNORM: return 1;
    default: return 0;
  }
}

uint32_t formatChannels(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R32_SFLOAT: case VK_FORMAT_D32_SFLOAT: case VK_FORMAT_R32_UINT: case VK_FORMAT_R16_SFLOAT:
    case VK_FORMAT_R16_UNORM: case VK_FORMAT_R8_UNORM: return 1;
    case VK_FORMAT_R32G32_SFLOAT: case VK_FORMAT_R16G16_SFLOAT: return 2;
    case VK_FORMAT_R32G32B32A32_SFLOAT: case VK_FORMAT_R16G16B16A16_SFLOAT: case VK_FORMAT_R16G16B16A16_UNORM:
    case VK_FORMAT_R8G8B8A8_UNORM: case VK_FORMAT_R8G8B8A8_SRGB: return 4;
    default: return 0;
  }
}

bool isDepthFormat(VkFormat f) {
  return f == VK_FORMAT_D32_SFLOAT || f == VK_FORMAT_D16_UNORM || f == VK_FORMAT_D24_UNORM_S8_UINT ||
         f == VK_FORMAT_D32_SFLOAT_S8_UINT;
}

} // namespace ar
