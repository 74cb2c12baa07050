#pragma once
/// @file animated_gbuffer.hpp
/// The animated-glTF G-buffer of the viewer (ar-view), a host of the C ABI: the pose is
/// evaluated on the CPU (ar::AnimatedAsset), the deformed positions go into a host-visible
/// buffer per frame in flight, an ArDeformer recomputes normals and curvatures on the GPU,
/// and a raster pass of the deformed mesh writes the two G-buffer images through
/// include/apparent_relief/ar_gbuffer.glsl. The result is handed to arRecordView of a view
/// created with AR_GBUFFER_HOST.
///
/// Per frame (one command buffer, recording, outside a render pass):
///   auto gb = anim->record(cmd, slot, animation, t, view, projection);
///   ArRecordInfo ri = AR_RECORD_INFO_INIT;  ri.gbuffer = &*gb;  ...  arRecordView(v, cmd, &ri);
/// The images are left by arRecordView in gb->normal.final* (SHADER_READ_ONLY_OPTIMAL,
/// sampled by fragment or compute shaders): the next record() starts from that state. A host
/// that uses the images otherwise after arRecordView tells it with setImageState().
/// The images are shared by the frames in flight: each frame's barriers wait for the
/// previous frame's uses in submission order, so one set suffices.
///
/// This header can be included by a translation unit that uses the Vulkan loader's
/// prototypes (<vulkan/vulkan.h> without VK_NO_PROTOTYPES): see the note below.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan_core.h>

#include "apparent_relief/apparent_relief.h"

// The module's C++ headers include volk.h, which refuses a translation unit where vulkan.h
// declared the loader's prototypes. Of volk, ar::Result and ar::AnimationInfo need only
// VkResult (vulkan_core.h), so in such a unit volk.h is skipped through its include guard.
// Units built with the module's flags (VK_NO_PROTOTYPES) include volk.h as usual.
#if !defined(VK_NO_PROTOTYPES) && !defined(VOLK_H_)
#define VOLK_H_
#define AR_VIEWER_SKIPPED_VOLK_H
#endif
#include "engine/anim/gltf_animation.hpp"
#include "engine/core/result.hpp"
#ifdef AR_VIEWER_SKIPPED_VOLK_H
#undef VOLK_H_
#undef AR_VIEWER_SKIPPED_VOLK_H
#endif

namespace arview {

/// The host's device, as given to arCreateContext.
struct DeviceRefs {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  /// The host's vkGetInstanceProcAddr (e.g. the loader's). nullptr: the module loads the
  /// Vulkan loader itself (volkInitialize) and uses its vkGetInstanceProcAddr.
  PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;
};

/// A G-buffer image's state between two uses (layout and the stages/accesses of its last use).
struct ImageState {
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkPipelineStageFlags2 stages = VK_PIPELINE_STAGE_2_NONE;
  VkAccessFlags2 access = VK_ACCESS_2_NONE;
};

class AnimatedGBuffer {
public:
  /// Formats of the G-buffer images (ArGBuffer contract) and of the depth attachment.
  static constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
  static constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

  /// Loads the glTF (ar::loadAnimatedGltf), creates the rest-pose ArMesh (the split vertices
  /// at animation 0's first key, the deformation's vertex order), its ArDeformer, one
  /// host-visible position buffer per frame in flight and the raster pipeline. Submits
  /// nothing: the mesh's upload goes with the caller's next arRecordUploads, or else with the
  /// first record() (arRecordDeformer records pending uploads first).
  /// resize() must be called before the first record().
  static ar::Result<std::unique_ptr<AnimatedGBuffer>> create(ArContext context, const DeviceRefs& device,
                                                             const std::string& gltfPath, uint32_t framesInFlight);
  /// The GPU must be idle (no recording of this object still running), and views that
  /// refer to mesh() destroyed first (arDestroyMesh's rule).
  ~AnimatedGBuffer();
  AnimatedGBuffer(const AnimatedGBuffer&) = delete;
  AnimatedGBuffer& operator=(const AnimatedGBuffer&) = delete;

  /// The rest pose, for α and framing (owned by this object).
  ArMesh mesh() const;
  const std::vector<ar::AnimationInfo>& animations() const;
  /// The CPU asset (pose evaluation, vertex order of the deformer).
  const ar::AnimatedAsset& asset() const;
  /// The deformer's output buffers (vertex stream of the last recorded frame).
  ArDeformerOutputs deformerOutputs() const;
  uint32_t framesInFlight() const;
  uint32_t width() const;
  uint32_t height() const;

  /// (Re)creates the normal and curvature images (R32G32B32A32_SFLOAT, SAMPLED |
  /// COLOR_ATTACHMENT | TRANSFER_SRC | TRANSFER_DST) and the D32 depth. The GPU must have
  /// finished every recording that used the previous images. Their first use starts from
  /// UNDEFINED.
  ar::Result<void> resize(uint32_t width, uint32_t height);

  /// Evaluates the pose at time t of `animation` (-1: the nodes' own TRS) on the CPU, writes
  /// the positions into slot `frameSlot` (< framesInFlight; the recording that last used the
  /// slot must have completed), records arRecordDeformer, then the raster of the deformed
  /// mesh into the G-buffer (cleared to 0). view / projection: column-major, as ArCamera.
  /// Returns the G-buffer for ArRecordInfo::gbuffer: current* = colour-attachment writes of
  /// the raster, final* = finalState() (by default SHADER_READ_ONLY_OPTIMAL, fragment and
  /// compute sampled reads), which the next record() takes as the images' starting state.
  ar::Result<ArGBuffer> record(VkCommandBuffer cmd, uint32_t frameSlot, int animation, double t, const float view[16],
                               const float projection[16]);

  /// The state the returned ArGBuffer asks arRecordView to leave the images in.
  ImageState finalState() const;
  void setFinalState(const ImageState& state);
  /// For a host that used the images after arRecordView (or skipped arRecordView): the state
  /// each image is in now; the next record() starts from it.
  void setImageState(const ImageState& normal, const ImageState& curvature);
  void setImageState(const ImageState& both) { setImageState(both, both); }

  /// The G-buffer images (e.g. to show a channel); VK_NULL_HANDLE before resize().
  VkImage normalImage() const;
  VkImage curvatureImage() const;
  VkImageView normalView() const;
  VkImageView curvatureView() const;

private:
  struct Impl;
  explicit AnimatedGBuffer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

} // namespace arview
