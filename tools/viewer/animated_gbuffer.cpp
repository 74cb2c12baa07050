// The animated-glTF G-buffer of ar-view (animated_gbuffer.hpp). Vulkan is called through a
// VulkanContext adopted from the host's handles (a volk device table loaded with the host's
// vkGetDeviceProcAddr), never through the loader's globals; nothing is submitted here.
#include "tools/viewer/animated_gbuffer.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "engine/anim/deformation.hpp"
#include "engine/vk/context.hpp"
#include "engine/vk/pipeline.hpp"
#include "engine/vk/resources.hpp"

#include "anim_gbuffer_frag.h"
#include "anim_gbuffer_vert.h"

namespace arview {
namespace {

ar::Error apiError(ArContext context, ArResult r, const char* what) {
  ar::ErrorCode code = ar::ErrorCode::Internal;
  switch (r) {
    case AR_ERROR_INVALID_ARGUMENT:
    case AR_ERROR_INVALID_HANDLE:
    case AR_ERROR_STRUCT_SIZE:
    case AR_ERROR_INVALID_STATE: code = ar::ErrorCode::InvalidArgument; break;
    case AR_ERROR_INVALID_MESH: code = ar::ErrorCode::InvalidMesh; break;
    case AR_ERROR_UNSUPPORTED_DEVICE: code = ar::ErrorCode::UnsupportedDevice; break;
    case AR_ERROR_UNSUPPORTED_FORMAT: code = ar::ErrorCode::UnsupportedFormat; break;
    case AR_ERROR_VULKAN: code = ar::ErrorCode::VulkanError; break;
    case AR_ERROR_OUT_OF_MEMORY: code = ar::ErrorCode::OutOfMemory; break;
    default: break;
  }
  return ar::makeError(code, std::string(what) + ": " + arResultString(r) + ": " + arGetLastError(context));
}

// The G-buffer's state right after the raster (what ArGBuffer::*.current* reports).
constexpr ImageState kAfterRaster{VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT};
// The default hand-over: arRecordView leaves the images ready for sampling (its own reads,
// or the viewer showing a G-buffer channel).
constexpr ImageState kDefaultFinal{VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                                   VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                   VK_ACCESS_2_SHADER_SAMPLED_READ_BIT};
constexpr VkImageUsageFlags kColorUsage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                          VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
constexpr VkPipelineStageFlags2 kDepthStages =
    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;

struct PushConstants {
  float view[16];
  float projection[16];
};

} // namespace

struct AnimatedGBuffer::Impl {
  ArContext context = nullptr;
  std::unique_ptr<ar::VulkanContext> vk;  // adopted: the host's device, record-only
  std::unique_ptr<ar::AnimatedAsset> asset;
  ArMesh mesh = nullptr;
  ArDeformer deformer = nullptr;
  ArDeformerOutputs outputs{};
  uint32_t framesInFlight = 0;
  std::vector<ar::Buffer> positions;  // one host-visible buffer per frame in flight
  ar::Buffer indices;                 // host-visible, written once
  uint32_t indexCount = 0;
  ar::GraphicsPipeline pipeline;
  ar::DeviceImage normal, curvature, depth;
  ImageState normalState{};           // the colour images, as their last user left them
  ImageState curvatureState{};
  bool depthUsed = false;             // the depth image has been written since resize()
  ImageState finalState = kDefaultFinal;

  ~Impl() {
    // The ArDeformer and ArMesh belong to the host's ArContext; the Vulkan objects to vk.
    arDestroyDeformer(deformer);
    arDestroyMesh(mesh);
    pipeline.reset();
    normal.reset();
    curvature.reset();
    depth.reset();
    positions.clear();
    indices.reset();
  }

  static void imageBarrier(VkImage image, VkImageAspectFlags aspect, const ImageState& from,
                           const ImageState& to, std::vector<VkImageMemoryBarrier2>& out) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = from.stages;
    b.srcAccessMask = from.access;
    b.dstStageMask = to.stages;
    b.dstAccessMask = to.access;
    b.oldLayout = from.layout;
    b.newLayout = to.layout;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, 1, 0, 1};
    out.push_back(b);
  }
};

AnimatedGBuffer::AnimatedGBuffer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
AnimatedGBuffer::~AnimatedGBuffer() = default;

ar::Result<std::unique_ptr<AnimatedGBuffer>> AnimatedGBuffer::create(ArContext context, const DeviceRefs& device,
                                                                     const std::string& gltfPath,
                                                                     uint32_t framesInFlight) {
  if (!context) return ar::makeError(ar::ErrorCode::InvalidArgument, "AnimatedGBuffer: no ArContext");
  if (framesInFlight < 1 || framesInFlight > 8)
    return ar::makeError(ar::ErrorCode::InvalidArgument,
                         "AnimatedGBuffer: framesInFlight must be in [1, 8], not " + std::to_string(framesInFlight));
  auto impl = std::make_unique<Impl>();
  impl->context = context;
  impl->framesInFlight = framesInFlight;

  // The host's device, adopted: device calls through a table loaded with its getDeviceProcAddr.
  PFN_vkGetInstanceProcAddr gipa = device.getInstanceProcAddr;
  if (!gipa) {
    if (!vkGetInstanceProcAddr && volkInitialize() != VK_SUCCESS)
      return ar::makeError(ar::ErrorCode::UnsupportedDevice, "AnimatedGBuffer: the Vulkan loader could not be loaded");
    gipa = vkGetInstanceProcAddr;
  }
  ar::AdoptOptions ao{};
  ao.instance = device.instance;
  ao.physicalDevice = device.physicalDevice;
  ao.device = device.device;
  ao.queueFamilyIndex = device.queueFamily;
  ao.getInstanceProcAddr = gipa;
  ao.getDeviceProcAddr = reinterpret_cast<PFN_vkGetDeviceProcAddr>(gipa(device.instance, "vkGetDeviceProcAddr"));
  ao.recordUploads = true;  // never submits
  auto vkc = ar::VulkanContext::adopt(ao);
  if (!vkc) return vkc.error();
  impl->vk = std::move(*vkc);
  const ar::VulkanContext& vk = *impl->vk;

  auto asset = ar::loadAnimatedGltf(gltfPath);
  if (!asset) return asset.error();
  impl->asset = std::make_unique<ar::AnimatedAsset>(std::move(*asset));
  const ar::AnimatedAsset& a = *impl->asset;

  // The rest pose: animation 0 at its first key (docs/ANIMATION.md), the nodes' TRS without one.
  const int restAnimation = a.animations().empty() ? -1 : 0;
  auto rest = a.meshAt(restAnimation, restAnimation < 0 ? 0.0 : a.animations()[0].start);
  if (!rest) return rest.error();
  const size_t n = a.deformation().vertexCount();
  if (rest->positions.size() != n || n == 0 || a.indices().empty())
    return ar::makeError(ar::ErrorCode::InvalidMesh, "AnimatedGBuffer: " + gltfPath + ": no vertices or triangles");
  ArMeshCreateInfo mi = AR_MESH_CREATE_INFO_INIT;
  mi.positions = &rest->positions[0].x;
  mi.positionStride = sizeof(glm::vec3);
  mi.vertexCount = static_cast<uint32_t>(n);
  mi.indices = a.indices().data();
  mi.indexCount = static_cast<uint32_t>(a.indices().size());
  mi.name = gltfPath.c_str();
  if (ArResult r = arCreateMesh(context, &mi, &impl->mesh); r != AR_SUCCESS) return apiError(context, r, "arCreateMesh");

  ArDeformerCreateInfo di = AR_DEFORMER_CREATE_INFO_INIT;
  di.mesh = impl->mesh;
  di.maxFramesInFlight = framesInFlight;
  if (ArResult r = arCreateDeformer(context, &di, &impl->deformer); r != AR_SUCCESS)
    return apiError(context, r, "arCreateDeformer");
  impl->outputs.structSize = sizeof impl->outputs;
  if (ArResult r = arGetDeformerOutputs(impl->deformer, &impl->outputs); r != AR_SUCCESS)
    return apiError(context, r, "arGetDeformerOutputs");
  if (impl->outputs.vertexCount != n || impl->outputs.vertexStride != 32)
    return ar::makeError(ar::ErrorCode::Internal, "AnimatedGBuffer: the deformer's vertex stream is not the mesh's");

  for (uint32_t i = 0; i < framesInFlight; ++i) {
    auto b = ar::Buffer::create(vk, n * sizeof(glm::vec3), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, ar::MemoryUsage::Upload);
    if (!b) return b.error();
    impl->positions.push_back(std::move(*b));
  }
  // Indices never change: a host-visible index buffer written now needs no upload.
  impl->indexCount = static_cast<uint32_t>(a.indices().size());
  auto ib = ar::Buffer::create(vk, a.indices().size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                               ar::MemoryUsage::Upload);
  if (!ib) return ib.error();
  std::memcpy(ib->mapped(), a.indices().data(), a.indices().size() * sizeof(uint32_t));
  ib->flush();
  impl->indices = std::move(*ib);

  // The raster: the deformer's vertex stream, no culling (ar_gbuffer.glsl applies the
  // back-face rule), counter-clockwise fronts with a y-flipping projection.
  const VkVertexInputBindingDescription binding{0, 32, VK_VERTEX_INPUT_RATE_VERTEX};
  const std::array<VkVertexInputAttributeDescription, 3> attributes{{{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                                                                     {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12},
                                                                     {2, 0, VK_FORMAT_R32G32_SFLOAT, 24}}};
  const std::array<VkFormat, 2> colorFormats{kColorFormat, kColorFormat};
  ar::GraphicsPipelineInfo gi{};
  gi.vertexCode = std::span<const uint32_t>(anim_gbuffer_vert_spv, std::size(anim_gbuffer_vert_spv));
  gi.fragmentCode = std::span<const uint32_t>(anim_gbuffer_frag_spv, std::size(anim_gbuffer_frag_spv));
  gi.label = "ar-view animated G-buffer";
  gi.vertexBindings = std::span(&binding, 1);
  gi.vertexAttributes = attributes;
  gi.colorFormats = colorFormats;
  gi.depthFormat = kDepthFormat;
  gi.cullMode = VK_CULL_MODE_NONE;
  gi.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  gi.depthCompare = VK_COMPARE_OP_LESS;
  gi.pushConstantBytes = sizeof(PushConstants);
  auto pipeline = ar::GraphicsPipeline::create(vk, gi);
  if (!pipeline) return pipeline.error();
  impl->pipeline = std::move(*pipeline);

  return std::unique_ptr<AnimatedGBuffer>(new AnimatedGBuffer(std::move(impl)));
}

ArMesh AnimatedGBuffer::mesh() const { return impl_->mesh; }
const std::vector<ar::AnimationInfo>& AnimatedGBuffer::animations() const { return impl_->asset->animations(); }
const ar::AnimatedAsset& AnimatedGBuffer::asset() const { return *impl_->asset; }
ArDeformerOutputs AnimatedGBuffer::deformerOutputs() const { return impl_->outputs; }
uint32_t AnimatedGBuffer::framesInFlight() const { return impl_->framesInFlight; }
uint32_t AnimatedGBuffer::width() const { return impl_->normal.width(); }
uint32_t AnimatedGBuffer::height() const { return impl_->normal.height(); }
ImageState AnimatedGBuffer::finalState() const { return impl_->finalState; }
void AnimatedGBuffer::setFinalState(const ImageState& state) { impl_->finalState = state; }
void AnimatedGBuffer::setImageState(const ImageState& normal, const ImageState& curvature) {
  impl_->normalState = normal;
  impl_->curvatureState = curvature;
}
VkImage AnimatedGBuffer::normalImage() const { return impl_->normal.handle(); }
VkImage AnimatedGBuffer::curvatureImage() const { return impl_->curvature.handle(); }
VkImageView AnimatedGBuffer::normalView() const { return impl_->normal.view(); }
VkImageView AnimatedGBuffer::curvatureView() const { return impl_->curvature.view(); }

ar::Result<void> AnimatedGBuffer::resize(uint32_t width, uint32_t height) {
  if (width == 0 || height == 0)
    return ar::makeError(ar::ErrorCode::InvalidArgument, "AnimatedGBuffer::resize: zero size");
  Impl& s = *impl_;
  s.normal.reset();
  s.curvature.reset();
  s.depth.reset();
  auto n = ar::DeviceImage::create(*s.vk, {kColorFormat, width, height, kColorUsage});
  if (!n) return n.error();
  auto k = ar::DeviceImage::create(*s.vk, {kColorFormat, width, height, kColorUsage});
  if (!k) return k.error();
  auto d = ar::DeviceImage::create(*s.vk, {kDepthFormat, width, height, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT});
  if (!d) return d.error();
  s.normal = std::move(*n);
  s.curvature = std::move(*k);
  s.depth = std::move(*d);
  s.normalState = s.curvatureState = ImageState{};  // new images: UNDEFINED, nothing to wait for
  s.depthUsed = false;
  return {};
}

ar::Result<ArGBuffer> AnimatedGBuffer::record(VkCommandBuffer cmd, uint32_t frameSlot, int animation, double t,
                                              const float view[16], const float projection[16]) {
  Impl& s = *impl_;
  if (!cmd || !view || !projection)
    return ar::makeError(ar::ErrorCode::InvalidArgument, "AnimatedGBuffer::record: null command buffer or matrix");
  if (frameSlot >= s.framesInFlight)
    return ar::makeError(ar::ErrorCode::InvalidArgument, "AnimatedGBuffer::record: frame slot " +
                                                             std::to_string(frameSlot) + " out of " +
                                                             std::to_string(s.framesInFlight));
  if (!s.normal.handle())
    return ar::makeError(ar::ErrorCode::InvalidArgument, "AnimatedGBuffer::record: resize() was never called");
  const auto& vk = s.vk->vk();

  // 1. The pose on the CPU, into this slot's host-visible buffer (host writes are made
  //    visible to the device by the submission).
  auto pose = s.asset->pose(animation, t);
  if (!pose) return pose.error();
  const std::vector<glm::vec3> p = ar::deformPositions(s.asset->deformation(), *pose);
  const ar::Buffer& buf = s.positions[frameSlot];
  std::memcpy(buf.mapped(), p.data(), p.size() * sizeof(glm::vec3));
  buf.flush();

  // 2. Normals and curvatures of the deformed positions (compute passes of the module).
  const ArVertexPositions src{buf.handle(),
                              0,
                              sizeof(glm::vec3),
                              VK_FORMAT_R32G32B32_SFLOAT,
                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                              VK_PIPELINE_STAGE_2_HOST_BIT,
                              VK_ACCESS_2_HOST_WRITE_BIT};
  if (ArResult r = arRecordDeformer(s.deformer, cmd, &src); r != AR_SUCCESS)
    return apiError(s.context, r, "arRecordDeformer");

  // 3. The G-buffer images, from the state their last user left them in (UNDEFINED after
  //    resize; else the final* of the previous frame's arRecordView), to colour attachments.
  //    Depth is cleared every frame: its old contents are discarded, its previous writes waited for.
  std::vector<VkImageMemoryBarrier2> barriers;
  Impl::imageBarrier(s.normal.handle(), VK_IMAGE_ASPECT_COLOR_BIT, s.normalState, kAfterRaster, barriers);
  Impl::imageBarrier(s.curvature.handle(), VK_IMAGE_ASPECT_COLOR_BIT, s.curvatureState, kAfterRaster, barriers);
  const ImageState depthFrom{VK_IMAGE_LAYOUT_UNDEFINED, s.depthUsed ? kDepthStages : VK_PIPELINE_STAGE_2_NONE,
                             s.depthUsed ? VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT : VK_ACCESS_2_NONE};
  const ImageState depthTo{VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, kDepthStages,
                           VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT};
  Impl::imageBarrier(s.depth.handle(), VK_IMAGE_ASPECT_DEPTH_BIT, depthFrom, depthTo, barriers);
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.imageMemoryBarrierCount = static_cast<uint32_t>(barriers.size());
  dep.pImageMemoryBarriers = barriers.data();
  vk.vkCmdPipelineBarrier2(cmd, &dep);

  // 4. The raster (dynamic rendering), cleared to 0 (background: m = 0) and depth 1.
  const uint32_t w = s.normal.width(), h = s.normal.height();
  std::array<VkRenderingAttachmentInfo, 2> colors{};
  const VkImageView colorViews[2] = {s.normal.view(), s.curvature.view()};
  for (size_t i = 0; i < colors.size(); ++i) {
    colors[i].sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO;
    colors[i].imageView = colorViews[i];
    colors[i].imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colors[i].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    colors[i].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    colors[i].clearValue.color = {{0.0f, 0.0f, 0.0f, 0.0f}};
  }
  VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  depthAttachment.imageView = s.depth.view();
  depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depthAttachment.clearValue.depthStencil = {1.0f, 0};
  VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
  ri.renderArea = {{0, 0}, {w, h}};
  ri.layerCount = 1;
  ri.colorAttachmentCount = static_cast<uint32_t>(colors.size());
  ri.pColorAttachments = colors.data();
  ri.pDepthAttachment = &depthAttachment;
  vk.vkCmdBeginRendering(cmd, &ri);
  const VkViewport viewport{0.0f, 0.0f, float(w), float(h), 0.0f, 1.0f};
  const VkRect2D scissor{{0, 0}, {w, h}};
  vk.vkCmdSetViewport(cmd, 0, 1, &viewport);
  vk.vkCmdSetScissor(cmd, 0, 1, &scissor);
  vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, s.pipeline.pipeline());
  PushConstants pc{};
  std::memcpy(pc.view, view, sizeof pc.view);
  std::memcpy(pc.projection, projection, sizeof pc.projection);
  vk.vkCmdPushConstants(cmd, s.pipeline.layout(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                        sizeof pc, &pc);
  const VkDeviceSize zero = 0;
  vk.vkCmdBindVertexBuffers(cmd, 0, 1, &s.outputs.vertices, &zero);
  vk.vkCmdBindIndexBuffer(cmd, s.indices.handle(), 0, VK_INDEX_TYPE_UINT32);
  vk.vkCmdDrawIndexed(cmd, s.indexCount, 1, 0, 0, 0);
  vk.vkCmdEndRendering(cmd);
  s.depthUsed = true;

  // 5. The hand-over: the caller's arRecordView moves the images from the raster's state
  //    to finalState, where the next record() picks them up.
  auto image = [&](const ar::DeviceImage& img) {
    ArImage a{};
    a.image = img.handle();
    a.view = img.view();
    a.format = kColorFormat;
    a.usage = kColorUsage;
    a.width = w;
    a.height = h;
    a.currentLayout = kAfterRaster.layout;
    a.currentStages = kAfterRaster.stages;
    a.currentAccess = kAfterRaster.access;
    a.finalLayout = s.finalState.layout;
    a.finalStages = s.finalState.stages;
    a.finalAccess = s.finalState.access;
    return a;
  };
  s.normalState = s.curvatureState = s.finalState;
  return ArGBuffer{image(s.normal), image(s.curvature)};
}

} // namespace arview
