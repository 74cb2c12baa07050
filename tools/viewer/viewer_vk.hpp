#pragma once
/// @file viewer_vk.hpp
/// ar-view's own Vulkan host: the instance (with validation on request), the device the
/// module would pick among those that can present to the window, one graphics+compute queue,
/// and the swapchain with its render pass and framebuffers. The viewer calls Vulkan through
/// the loader's prototypes; the module is handed the same device through the C ABI.

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

struct GLFWwindow;

namespace arview {

/// Failure of a viewer-side Vulkan or window call; caught in main and reported.
struct ViewerError {
  std::string message;
  VkResult result = VK_SUCCESS;  ///< VK_ERROR_DEVICE_LOST etc., when a Vulkan call failed
};
void vkCheck(VkResult r, const char* what);
#define ARV_CHECK(call) ::arview::vkCheck((call), #call)

struct HostOptions {
  bool validate = false;        ///< Khronos validation with synchronization validation
  std::string deviceName;       ///< substring of the device name; empty = the module's ranking
};

/// Instance, surface, device and queue. Counts validation messages (warnings and errors).
class VulkanHost {
public:
  VulkanHost(GLFWwindow* window, const HostOptions& options);
  ~VulkanHost();
  VulkanHost(const VulkanHost&) = delete;
  VulkanHost& operator=(const VulkanHost&) = delete;

  VkInstance instance = VK_NULL_HANDLE;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memory{};
  VkDevice device = VK_NULL_HANDLE;
  uint32_t family = 0;
  VkQueue queue = VK_NULL_HANDLE;

  uint32_t memoryType(uint32_t bits, VkMemoryPropertyFlags want) const;
  static unsigned validationMessages();

private:
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
};

/// A device image with its memory and (optionally) a view.
struct OwnedImage {
  VkDevice device = VK_NULL_HANDLE;
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkImageUsageFlags usage = 0;
  uint32_t width = 0, height = 0;
  void create(const VulkanHost& host, uint32_t w, uint32_t h, VkFormat fmt, VkImageUsageFlags use, bool withView);
  void destroy();
  ~OwnedImage() { destroy(); }
};

/// A host-visible, coherent, persistently mapped buffer.
struct HostBuffer {
  VkDevice device = VK_NULL_HANDLE;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  VkDeviceSize size = 0;
  void create(const VulkanHost& host, VkDeviceSize bytes, VkBufferUsageFlags usage);
  void destroy();
  ~HostBuffer() { destroy(); }
};

/// The swapchain, one render pass (colour only, the composite and the UI) and framebuffers.
class Swapchain {
public:
  Swapchain(VulkanHost& host);
  ~Swapchain();
  /// (Re)creates for the surface's current extent; returns false (nothing created) when the
  /// extent is zero (a minimised window). The GPU must be idle.
  bool recreate(uint32_t fallbackWidth, uint32_t fallbackHeight);
  void destroy();

  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkSurfaceFormatKHR format{};
  VkExtent2D extent{};
  VkRenderPass renderPass = VK_NULL_HANDLE;
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkFramebuffer> framebuffers;
  std::vector<VkSemaphore> renderDone;  ///< one per image: signalled by the submit, waited by present
  uint32_t minImageCount = 2;
  bool canCopyFrom = false;             ///< TRANSFER_SRC usage: screenshots

private:
  void destroyImages();
  VulkanHost& host_;
};

}  // namespace arview
