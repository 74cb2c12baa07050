// Build-only check (target ar_viewer_anim_link_check): animated_gbuffer.hpp is usable in a
// translation unit that includes <vulkan/vulkan.h> with the loader's prototypes, as the
// viewer's are (the header includes vulkan_core.h itself, so the order of the two does not
// matter), and ar_viewer_anim links beside libvulkan: the module's volk names are renamed.
// Running it needs no device: it asks the loader for its version and the library for a
// refusal.
#include <vulkan/vulkan.h>

#include <cstdio>

#include "tools/viewer/animated_gbuffer.hpp"

int main() {
  uint32_t version = 0;
  const VkResult r = vkEnumerateInstanceVersion(&version);  // the loader's own function
  const arview::DeviceRefs refs{VK_NULL_HANDLE, VK_NULL_HANDLE, VK_NULL_HANDLE, 0, &vkGetInstanceProcAddr};
  auto refused = arview::AnimatedGBuffer::create(nullptr, refs, "none.glb", 2);  // no ArContext
  std::printf("loader %d (1.%u); library: %s\n", int(r), VK_API_VERSION_MINOR(version),
              refused ? "accepted?" : refused.error().message.c_str());
  return r == VK_SUCCESS && !refused ? 0 : 1;
}
