// Compile-only check (target ar_viewer_anim_header_check): animated_gbuffer.hpp is usable in a
// translation unit that includes <vulkan/vulkan.h> with the loader's prototypes, as the
// viewer's are (the header includes vulkan_core.h itself, so the order of the two does not matter).
#include <vulkan/vulkan.h>

#include "tools/viewer/animated_gbuffer.hpp"

namespace {
[[maybe_unused]] PFN_vkGetInstanceProcAddr loaderEntry() { return &vkGetInstanceProcAddr; }
[[maybe_unused]] arview::DeviceRefs refs() { return {VK_NULL_HANDLE, VK_NULL_HANDLE, VK_NULL_HANDLE, 0, &vkGetInstanceProcAddr}; }
} // namespace
