#pragma once
/// @file access.hpp
/// The one table from which every barrier of the render graph is derived: each kind of
/// access a pass can declare maps to a (pipeline stage, access mask, image layout) triple
/// and to the image usage it requires. Passes never write barriers themselves.

#include <cstdint>

#include <volk.h>

namespace ar {

/// How a pass touches an image.
enum class Access : uint8_t {
  SampledReadCompute,       ///< texture() in a compute shader
  SampledReadFragment,      ///< texture() in a fragment shader
  StorageReadCompute,       ///< imageLoad() in a compute shader
  StorageWriteCompute,      ///< imageStore() in a compute shader (the whole image is overwritten)
  StorageReadWriteCompute,  ///< imageLoad() and imageStore() on the same image
  ColorAttachmentWrite,     ///< colour attachment of a raster pass (cleared or overwritten)
  DepthAttachmentReadWrite, ///< depth attachment with depth test and write
  TransferRead,             ///< source of a copy
  TransferWrite,            ///< destination of a copy or clear
  Count
};

/// What an access means for synchronization.
struct AccessInfo {
  VkPipelineStageFlags2 stages;
  VkAccessFlags2 access;
  VkImageLayout layout;
  VkImageUsageFlags usage;
  bool reads;
  bool writes;
  const char* name;
};

/// The table entry of an access kind.
const AccessInfo& accessInfo(Access access);

/// The state an image is in outside the graph (imports and exports): a layout plus the
/// stages and accesses that touched it last (before the graph) or will touch it next (after).
struct ExternalState {
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkPipelineStageFlags2 stages = VK_PIPELINE_STAGE_2_NONE;
  VkAccessFlags2 access = VK_ACCESS_2_NONE;
};

/// The external state equal to one access kind (e.g. "leave it ready for sampling").
inline ExternalState externalStateOf(Access a) {
  const AccessInfo& i = accessInfo(a);
  return ExternalState{i.layout, i.stages, i.access};
}

} // namespace ar
