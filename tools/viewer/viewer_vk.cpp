#include "viewer_vk.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace arview {

namespace {

std::atomic<unsigned> gValidationMessages{0};

VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                             VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
  if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
    ++gValidationMessages;
    std::fprintf(stderr, "ar-view: [vulkan] %s\n", data && data->pMessage ? data->pMessage : "(no message)");
  }
  return VK_FALSE;
}

bool hasInstanceExtension(const char* layer, const char* name) {
  uint32_t n = 0;
  if (vkEnumerateInstanceExtensionProperties(layer, &n, nullptr) != VK_SUCCESS) return false;
  std::vector<VkExtensionProperties> props(n);
  vkEnumerateInstanceExtensionProperties(layer, &n, props.data());
  return std::any_of(props.begin(), props.end(), [&](const auto& p) { return std::strcmp(p.extensionName, name) == 0; });
}

// The module's ranking (engine/vk/context.cpp): discrete, integrated, virtual, CPU, other.
int rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

}  // namespace

void vkCheck(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw ViewerError{std::string(what) + " failed: VkResult " + std::to_string(r), r};
}

unsigned VulkanHost::validationMessages() { return gValidationMessages.load(); }

VulkanHost::VulkanHost(GLFWwindow* window, const HostOptions& options) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "ar-view";
  app.apiVersion = VK_API_VERSION_1_3;
  uint32_t glfwCount = 0;
  const char** glfwExtensions = glfwGetRequiredInstanceExtensions(&glfwCount);
  if (!glfwExtensions) throw ViewerError{"GLFW finds no Vulkan surface support (glfwGetRequiredInstanceExtensions)"};
  std::vector<const char*> extensions(glfwExtensions, glfwExtensions + glfwCount);

  VkDebugUtilsMessengerCreateInfoEXT dci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dci.pfnUserCallback = debugCallback;
  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT, &dci, 1, enables, 0, nullptr};
  const char* layer = "VK_LAYER_KHRONOS_validation";
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  const bool debugUtils = options.validate || hasInstanceExtension(nullptr, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (options.validate) {
    if (!hasInstanceExtension(layer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME))
      throw ViewerError{"--validate: VK_LAYER_KHRONOS_validation (with VK_EXT_validation_features) is not installed"};
    ici.enabledLayerCount = 1;
    ici.ppEnabledLayerNames = &layer;
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    ici.pNext = &features;
  }
  if (debugUtils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  ici.enabledExtensionCount = uint32_t(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  ARV_CHECK(vkCreateInstance(&ici, nullptr, &instance));
  if (debugUtils) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    if (create) ARV_CHECK(create(instance, &dci, nullptr, &messenger_));
  }
  ARV_CHECK(glfwCreateWindowSurface(instance, window, nullptr, &surface));

  uint32_t n = 0;
  ARV_CHECK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> devices(n);
  ARV_CHECK(vkEnumeratePhysicalDevices(instance, &n, devices.data()));
  int bestRank = 99;
  std::string seen;
  for (VkPhysicalDevice d : devices) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(d, &p);
    seen += std::string(seen.empty() ? "" : ", ") + p.deviceName;
    if (p.apiVersion < VK_API_VERSION_1_3) continue;
    if (!options.deviceName.empty() && !std::strstr(p.deviceName, options.deviceName.c_str())) continue;
    uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> families(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &qn, families.data());
    for (uint32_t i = 0; i < qn; ++i) {
      VkBool32 present = VK_FALSE;
      vkGetPhysicalDeviceSurfaceSupportKHR(d, i, surface, &present);
      const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
      if ((families[i].queueFlags & need) == need && present && rank(p.deviceType) < bestRank) {
        bestRank = rank(p.deviceType);
        physical = d;
        properties = p;
        family = i;
        break;
      }
    }
  }
  if (!physical)
    throw ViewerError{"no Vulkan 1.3 device with a graphics+compute queue that can present to the window" +
                      (options.deviceName.empty() ? std::string() : " named like '" + options.deviceName + "'") +
                      " (devices: " + (seen.empty() ? "none" : seen) + ")"};
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);

  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.synchronization2 = f13.dynamicRendering = f13.maintenance4 = VK_TRUE;
  VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f13};
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = family;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  const char* deviceExtensions[] = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  VkDeviceCreateInfo dvci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &f2};
  dvci.queueCreateInfoCount = 1;
  dvci.pQueueCreateInfos = &qci;
  dvci.enabledExtensionCount = 1;
  dvci.ppEnabledExtensionNames = deviceExtensions;
  ARV_CHECK(vkCreateDevice(physical, &dvci, nullptr, &device));
  vkGetDeviceQueue(device, family, 0, &queue);
}

VulkanHost::~VulkanHost() {
  if (device) vkDestroyDevice(device, nullptr);
  if (surface) vkDestroySurfaceKHR(instance, surface, nullptr);
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance, messenger_, nullptr);
  }
  if (instance) vkDestroyInstance(instance, nullptr);
}

uint32_t VulkanHost::memoryType(uint32_t bits, VkMemoryPropertyFlags want) const {
  for (uint32_t i = 0; i < memory.memoryTypeCount; ++i)
    if ((bits >> i & 1u) && (memory.memoryTypes[i].propertyFlags & want) == want) return i;
  throw ViewerError{"no memory type with property flags " + std::to_string(want)};
}

void OwnedImage::create(const VulkanHost& host, uint32_t w, uint32_t h, VkFormat fmt, VkImageUsageFlags use,
                        bool withView) {
  destroy();
  device = host.device;
  format = fmt;
  usage = use;
  width = w;
  height = h;
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = fmt;
  ici.extent = {w, h, 1};
  ici.mipLevels = ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.usage = use;
  ARV_CHECK(vkCreateImage(device, &ici, nullptr, &image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device, image, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = host.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  ARV_CHECK(vkAllocateMemory(device, &mai, nullptr, &memory));
  ARV_CHECK(vkBindImageMemory(device, image, memory, 0));
  if (withView) {
    VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vci.image = image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = fmt;
    vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    ARV_CHECK(vkCreateImageView(device, &vci, nullptr, &view));
  }
}

void OwnedImage::destroy() {
  if (!device) return;
  if (view) vkDestroyImageView(device, view, nullptr);
  if (image) vkDestroyImage(device, image, nullptr);
  if (memory) vkFreeMemory(device, memory, nullptr);
  view = VK_NULL_HANDLE;
  image = VK_NULL_HANDLE;
  memory = VK_NULL_HANDLE;
}

void HostBuffer::create(const VulkanHost& host, VkDeviceSize bytes, VkBufferUsageFlags usage) {
  destroy();
  device = host.device;
  size = bytes;
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = bytes;
  bci.usage = usage;
  ARV_CHECK(vkCreateBuffer(device, &bci, nullptr, &buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, buffer, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex =
      host.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  ARV_CHECK(vkAllocateMemory(device, &mai, nullptr, &memory));
  ARV_CHECK(vkBindBufferMemory(device, buffer, memory, 0));
  ARV_CHECK(vkMapMemory(device, memory, 0, VK_WHOLE_SIZE, 0, &mapped));
}

void HostBuffer::destroy() {
  if (!device) return;
  if (buffer) vkDestroyBuffer(device, buffer, nullptr);
  if (memory) vkFreeMemory(device, memory, nullptr);
  buffer = VK_NULL_HANDLE;
  memory = VK_NULL_HANDLE;
  mapped = nullptr;
}

Swapchain::Swapchain(VulkanHost& host) : host_(host) {}
Swapchain::~Swapchain() { destroy(); }

void Swapchain::destroyImages() {
  for (VkFramebuffer f : framebuffers) vkDestroyFramebuffer(host_.device, f, nullptr);
  for (VkImageView v : views) vkDestroyImageView(host_.device, v, nullptr);
  for (VkSemaphore s : renderDone) vkDestroySemaphore(host_.device, s, nullptr);
  framebuffers.clear();
  views.clear();
  renderDone.clear();
  images.clear();
}

void Swapchain::destroy() {
  destroyImages();
  if (swapchain) vkDestroySwapchainKHR(host_.device, swapchain, nullptr);
  if (renderPass) vkDestroyRenderPass(host_.device, renderPass, nullptr);
  swapchain = VK_NULL_HANDLE;
  renderPass = VK_NULL_HANDLE;
}

bool Swapchain::recreate(uint32_t fallbackWidth, uint32_t fallbackHeight) {
  VkSurfaceCapabilitiesKHR caps;
  ARV_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(host_.physical, host_.surface, &caps));
  VkExtent2D want = caps.currentExtent;
  if (want.width == UINT32_MAX) want = {fallbackWidth, fallbackHeight};
  want.width = std::clamp(want.width, caps.minImageExtent.width, caps.maxImageExtent.width);
  want.height = std::clamp(want.height, caps.minImageExtent.height, caps.maxImageExtent.height);
  if (want.width == 0 || want.height == 0 || fallbackWidth == 0 || fallbackHeight == 0) return false;

  if (!renderPass || format.format == VK_FORMAT_UNDEFINED) {
    uint32_t n = 0;
    ARV_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(host_.physical, host_.surface, &n, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(n);
    ARV_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(host_.physical, host_.surface, &n, formats.data()));
    if (formats.empty()) throw ViewerError{"the window surface offers no formats"};
    format = formats[0];
    // An sRGB swapchain: the module's colours are linear and the blend hardware encodes them.
    for (const auto& f : formats)
      if ((f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB) &&
          f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
        format = f;
        break;
      }
    VkAttachmentDescription color{};
    color.format = format.format;
    color.samples = VK_SAMPLE_COUNT_1_BIT;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    color.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &ref;
    // In: the acquire semaphore is waited at colour output; the layout transition and the
    // clear happen after it. Out: a screenshot copy (transfer) may follow the render pass.
    VkSubpassDependency deps[2]{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[0].srcAccessMask = 0;
    deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_READ_BIT;
    deps[1].srcSubpass = 0;
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    VkRenderPassCreateInfo rpci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rpci.attachmentCount = 1;
    rpci.pAttachments = &color;
    rpci.subpassCount = 1;
    rpci.pSubpasses = &sub;
    rpci.dependencyCount = 2;
    rpci.pDependencies = deps;
    ARV_CHECK(vkCreateRenderPass(host_.device, &rpci, nullptr, &renderPass));
  }

  destroyImages();
  VkSwapchainKHR old = swapchain;
  minImageCount = std::max(2u, caps.minImageCount);
  if (caps.maxImageCount) minImageCount = std::min(minImageCount + 1, caps.maxImageCount);
  canCopyFrom = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
  VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  sci.surface = host_.surface;
  sci.minImageCount = minImageCount;
  sci.imageFormat = format.format;
  sci.imageColorSpace = format.colorSpace;
  sci.imageExtent = want;
  sci.imageArrayLayers = 1;
  sci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (canCopyFrom ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
  sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  sci.preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
                         ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
                         : caps.currentTransform;
  sci.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                           ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                           : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
  sci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always available
  sci.clipped = VK_TRUE;
  sci.oldSwapchain = old;
  ARV_CHECK(vkCreateSwapchainKHR(host_.device, &sci, nullptr, &swapchain));
  if (old) vkDestroySwapchainKHR(host_.device, old, nullptr);
  extent = want;

  uint32_t n = 0;
  ARV_CHECK(vkGetSwapchainImagesKHR(host_.device, swapchain, &n, nullptr));
  images.resize(n);
  ARV_CHECK(vkGetSwapchainImagesKHR(host_.device, swapchain, &n, images.data()));
  for (VkImage img : images) {
    VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vci.image = img;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = format.format;
    vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView v;
    ARV_CHECK(vkCreateImageView(host_.device, &vci, nullptr, &v));
    views.push_back(v);
    VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fci.renderPass = renderPass;
    fci.attachmentCount = 1;
    fci.pAttachments = &v;
    fci.width = want.width;
    fci.height = want.height;
    fci.layers = 1;
    VkFramebuffer fb;
    ARV_CHECK(vkCreateFramebuffer(host_.device, &fci, nullptr, &fb));
    framebuffers.push_back(fb);
    VkSemaphoreCreateInfo semci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore s;
    ARV_CHECK(vkCreateSemaphore(host_.device, &semci, nullptr, &s));
    renderDone.push_back(s);
  }
  return true;
}

}  // namespace arview
