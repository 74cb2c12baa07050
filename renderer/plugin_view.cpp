#include "renderer/plugin_view.hpp"

#include <algorithm>
#include <string>

#include "engine/styles/textures.hpp"
#include "engine/vk/pipeline.hpp"
#include "engine/vk/resources.hpp"
#include "passes/descriptor_chain.hpp"
#include "passes/gbuffer_pass.hpp"
#include "passes/style_pass.hpp"

namespace ar {
namespace {

// TRANSFER_SRC: the curvature output copies the imported curvature image.
constexpr VkImageUsageFlags kImportUsage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
// The graph leaves every output ready for either copy command.
const ExternalState kOutputReady{VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT,
                                 VK_ACCESS_2_TRANSFER_READ_BIT};
// Where the import pass leaves the two RGBA32F G-buffer images for the graph, and where the
// graph leaves them for the next frame's import.
const ExternalState kImportWritten{VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                   VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT};
const ExternalState kImportRead{VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                VK_ACCESS_2_SHADER_STORAGE_READ_BIT};

struct ImportPush {
  int32_t width, height;
  uint32_t renormalize;
  uint32_t pad;
};

VkImageMemoryBarrier2 barrierOf(VkImage image, const ExternalState& from, const ExternalState& to) {
  VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
  b.srcStageMask = from.stages ? from.stages : VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  b.srcAccessMask = from.access;
  b.dstStageMask = to.stages ? to.stages : VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  b.dstAccessMask = to.access;
  b.oldLayout = from.layout;
  b.newLayout = to.layout;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  return b;
}

void emit(const VulkanContext& ctx, VkCommandBuffer cmd, const std::vector<VkImageMemoryBarrier2>& barriers) {
  if (barriers.empty()) return;
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.imageMemoryBarrierCount = static_cast<uint32_t>(barriers.size());
  dep.pImageMemoryBarriers = barriers.data();
  ctx.vk().vkCmdPipelineBarrier2(cmd, &dep);
}

bool isHostGBufferFormat(VkFormat f) {
  return f == VK_FORMAT_R32G32B32A32_SFLOAT || f == VK_FORMAT_R16G16B16A16_SFLOAT;
}

// Colour formats a result may be copied into: float, UNORM and sRGB (vkCmdBlitImage converts
// float sources into them; integer formats cannot take a float blit).
bool isOutputFormat(VkFormat f) {
  switch (f) {
    case VK_FORMAT_R8_UNORM: case VK_FORMAT_R8G8_UNORM: case VK_FORMAT_R8G8B8A8_UNORM: case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_UNORM: case VK_FORMAT_B8G8R8A8_SRGB: case VK_FORMAT_A2B10G10R10_UNORM_PACK32:
    case VK_FORMAT_A2R10G10B10_UNORM_PACK32: case VK_FORMAT_R16_UNORM: case VK_FORMAT_R16G16_UNORM:
    case VK_FORMAT_R16G16B16A16_UNORM: case VK_FORMAT_R16_SFLOAT: case VK_FORMAT_R16G16_SFLOAT:
    case VK_FORMAT_R16G16B16A16_SFLOAT: case VK_FORMAT_B10G11R11_UFLOAT_PACK32: case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R32G32_SFLOAT: case VK_FORMAT_R32G32B32A32_SFLOAT:
      return true;
    default:
      return false;
  }
}

bool isStyleOutput(ViewOutput o) { return static_cast<uint32_t>(o) <= static_cast<uint32_t>(ViewOutput::Descriptor); }

} // namespace

const char* viewOutputName(ViewOutput o) {
  switch (o) {
    case ViewOutput::Cel: return "cel";
    case ViewOutput::Cartoon: return "cartoon";
    case ViewOutput::Minimal: return "minimal";
    case ViewOutput::Exaggerated: return "exaggerated";
    case ViewOutput::Descriptor: return "descriptor";
    case ViewOutput::S: return "S";
    case ViewOutput::L: return "L";
    case ViewOutput::Lambda: return "lambda";
    case ViewOutput::SmoothedCurvature: return "smoothedCurvature";
    case ViewOutput::Sigma: return "sigma";
    case ViewOutput::Relief: return "relief";
    case ViewOutput::Curvature: return "curvature";
    case ViewOutput::Count: break;
  }
  return "unknown";
}

struct PluginView::Impl {
  std::unique_ptr<GBufferPass> gbuffer;
  std::unique_ptr<DescriptorChain> chain;
  std::unique_ptr<StyleStage> styles;
  Camera camera{};
  // Host G-buffer import: kernel, sampler and one descriptor set per frame in flight (kept
  // across resizes); the two images it writes (rebuilt by resize).
  ComputeKernel importKernel;
  Sampler nearest;
  std::unique_ptr<DescriptorAllocator> ringAllocator;
  std::vector<VkDescriptorSet> ring;
  DeviceImage importNormal, importCurvature;
  bool importFresh = true;  // the import images have not been written since they were created
};

PluginView::~PluginView() {
  graph_.reset();  // its closures point into impl_'s pass objects
  impl_.reset();
}

Result<std::unique_ptr<PluginView>> PluginView::create(const VulkanContext& ctx, PluginViewConfig config) {
  if (config.framesInFlight == 0) config.framesInFlight = 3;
  if (config.framesInFlight > 16)
    return makeError(ErrorCode::InvalidArgument, "maxFramesInFlight = " + std::to_string(config.framesInFlight) +
                                                     " is outside [1, 16]");
  if (!config.hostGBuffer && !config.mesh)
    return makeError(ErrorCode::InvalidArgument, "a view that rasterizes its own G-buffer needs a mesh");
  if (config.hostGBuffer && std::find(config.styles.begin(), config.styles.end(), Style::Exaggerated) != config.styles.end())
    return makeError(ErrorCode::InvalidArgument,
                     "the exaggerated style needs the mesh's multi-scale normals, which a host G-buffer does not carry");
  if (config.outputs >> static_cast<uint32_t>(ViewOutput::Count))
    return makeError(ErrorCode::InvalidArgument, "outputs holds unknown output bits");
  for (Style s : config.styles) config.outputs |= 1u << static_cast<uint32_t>(s);
  for (uint32_t o = 0; o <= static_cast<uint32_t>(ViewOutput::Descriptor); ++o)
    if ((config.outputs >> o & 1u) &&
        std::find(config.styles.begin(), config.styles.end(), static_cast<Style>(o)) == config.styles.end())
      return makeError(ErrorCode::InvalidArgument, std::string("output '") + viewOutputName(static_cast<ViewOutput>(o)) +
                                                       "' needs its style enabled in the view's styles");
  if (config.outputs == 0) return makeError(ErrorCode::InvalidArgument, "a view needs at least one style or output");
  AR_TRY(validate(config.descriptor));
  AR_TRY(validate(config.style));
  if (config.descriptor.lod == LodMode::Map)
    return makeError(ErrorCode::InvalidArgument, "LOD mode 'map' is not offered through the plugin view");

  std::unique_ptr<PluginView> v(new PluginView());
  v->ctx_ = &ctx;
  v->config_ = std::move(config);
  v->impl_ = std::make_unique<Impl>();
  Impl& im = *v->impl_;
  const PluginViewConfig& c = v->config_;

  auto stage = StyleStage::create(ctx, c.style, c.styles);
  if (!stage) return stage.error();
  im.styles = std::move(*stage);
  auto chain = DescriptorChain::create(ctx, c.descriptor);
  if (!chain) return chain.error();
  im.chain = std::move(*chain);

  if (!c.hostGBuffer) {
    const uint32_t levels = static_cast<uint32_t>(im.styles->normalLevelCount());
    if (levels > c.mesh->gpu.levelCount())
      return makeError(ErrorCode::InvalidArgument, "the exaggerated style with levels = " + std::to_string(c.style.levels) +
                                                       " needs a mesh created with multiScaleLevels >= " +
                                                       std::to_string(c.style.levels));
    auto gp = GBufferPass::create(ctx, &c.mesh->gpu, levels);
    if (!gp) return gp.error();
    im.gbuffer = std::move(*gp);
  } else {
    const VkDescriptorType bindings[] = {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                                         VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE};
    auto k = ComputeKernel::create(ctx, "gbuffer_import.comp", bindings, sizeof(ImportPush));
    if (!k) return k.error();
    im.importKernel = std::move(*k);
    auto s = Sampler::create(ctx, false);
    if (!s) return s.error();
    im.nearest = std::move(*s);
    im.ringAllocator = std::make_unique<DescriptorAllocator>(ctx, c.framesInFlight);
    for (uint32_t i = 0; i < c.framesInFlight; ++i) {
      auto set = im.importKernel.allocateSet(*im.ringAllocator);
      if (!set) return set.error();
      im.ring.push_back(*set);
    }
  }
  AR_TRY(v->resize(c.width, c.height));
  return v;
}

Result<void> PluginView::resize(uint32_t width, uint32_t height) {
  const uint32_t maxDim = ctx_->properties().limits.maxImageDimension2D;
  if (width == 0 || height == 0 || width > maxDim || height > maxDim)
    return makeError(ErrorCode::InvalidArgument, "view size " + std::to_string(width) + "x" + std::to_string(height) +
                                                     " is outside the device's limit of 1.." + std::to_string(maxDim) +
                                                     " per side");
  // The old graph goes first: the pass objects' state belongs to the latest graph.
  graph_.reset();
  config_.width = width;
  config_.height = height;
  return build();
}

Result<void> PluginView::build() {
  Impl& im = *impl_;
  const uint32_t w = config_.width, h = config_.height;
  outputHandles_.fill(ImageHandle{});

  if (!cameraSet_ && config_.mesh) {
    auto cam = orbitCameraFit(config_.mesh->mesh.positions, static_cast<float>(w) / static_cast<float>(h), OrbitParams{});
    if (!cam) return cam.error();
    im.camera = *cam;
  }
  if (im.gbuffer) im.gbuffer->setCamera(im.camera);

  RenderGraph g(w, h);
  GBufferImages gb;
  if (config_.hostGBuffer) {
    im.importNormal.reset();
    im.importCurvature.reset();
    for (DeviceImage* img : {&im.importNormal, &im.importCurvature}) {
      auto di = DeviceImage::create(*ctx_, {kGBufferNormalFormat, w, h, kImportUsage});
      if (!di) return di.error();
      *img = std::move(*di);
    }
    im.importFresh = true;
    gb.normal = g.importImage("host.gbuffer.normal", {im.importNormal.handle(), im.importNormal.view(), kGBufferNormalFormat,
                                                      w, h, kImportUsage, kImportWritten, kImportRead});
    gb.curvature = g.importImage("host.gbuffer.curvature", {im.importCurvature.handle(), im.importCurvature.view(),
                                                            kGBufferCurvatureFormat, w, h, kImportUsage, kImportWritten,
                                                            kImportRead});
  } else {
    gb = im.gbuffer->addTo(g);
  }
  auto di = im.chain->addTo(g, gb);
  if (!di) return di.error();
  auto si = im.styles->addTo(g, di->S, gb);
  if (!si) return si.error();
  // The raw G-buffer curvatures as the descriptor reads them (raster or imported), copied
  // into an output image of their own (the G-buffer image itself stays transient).
  ImageHandle curvatureOut;
  if (config_.outputs >> static_cast<uint32_t>(ViewOutput::Curvature) & 1u) {
    curvatureOut = g.createImage("output.curvature", {kGBufferCurvatureFormat, 0, 0});
    const ImageHandle src = gb.curvature;
    g.addPass("Curvature output", PassType::Transfer)
        .read(src, Access::TransferRead)
        .write(curvatureOut, Access::TransferWrite)
        .onRecord([src, curvatureOut](PassRecordContext& rc) {
          const VkExtent2D e = rc.extent(src);
          VkImageCopy region{};
          region.srcSubresource = region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
          region.extent = {e.width, e.height, 1};
          rc.vk().vkCmdCopyImage(rc.cmd(), rc.image(src), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, rc.image(curvatureOut),
                                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        });
  }

  for (uint32_t o = 0; o < static_cast<uint32_t>(ViewOutput::Count); ++o) {
    if (!(config_.outputs >> o & 1u)) continue;
    const ViewOutput out = static_cast<ViewOutput>(o);
    ImageHandle handle;
    if (isStyleOutput(out)) handle = si->of(static_cast<Style>(o));
    else if (out == ViewOutput::S) handle = di->S;
    else if (out == ViewOutput::L) handle = di->L;
    else if (out == ViewOutput::Lambda) handle = di->lambda;
    else if (out == ViewOutput::SmoothedCurvature) handle = di->smoothedCurvature;
    else if (out == ViewOutput::Sigma) handle = di->sigma;
    else if (out == ViewOutput::Curvature) handle = curvatureOut;
    else handle = si->relief;
    if (!handle.valid())
      return makeError(ErrorCode::InvalidArgument, std::string("output '") + viewOutputName(out) +
                                                       "' is not produced by this configuration");
    g.markOutput(handle, kOutputReady);
    outputHandles_[o] = handle;
  }
  CompileOptions co;
  // One timestamp range per frame in flight, reset and written inside each recording, so
  // that recordings the GPU runs at once never share queries.
  co.timestamps = true;
  co.timestampRanges = config_.framesInFlight;
  auto cg = CompiledGraph::compile(*ctx_, std::move(g), co);
  if (!cg) return cg.error();
  graph_ = std::move(*cg);
  timedFrames_.assign(config_.framesInFlight, std::nullopt);
  return {};
}

void PluginView::setCamera(const Camera& camera) {
  impl_->camera = camera;
  cameraSet_ = true;
  if (impl_->gbuffer) impl_->gbuffer->setCamera(camera);
}

Result<void> PluginView::setParams(const DescriptorParams* descriptor, const StyleParams* style) {
  // Validate both before changing either, so that a refused call changes nothing.
  if (descriptor) AR_TRY(validate(*descriptor));
  if (style) {
    AR_TRY(validate(*style));
    if (style->levels != config_.style.levels && impl_->styles->hasStyle(Style::Exaggerated))
      return makeError(ErrorCode::InvalidArgument, "levels is fixed at view creation (it sets the number of normal-level images)");
  }
  if (descriptor) {
    AR_TRY(impl_->chain->setParams(*descriptor));
    config_.descriptor = *descriptor;
  }
  if (style) {
    AR_TRY(impl_->styles->setParams(*style));
    config_.style = *style;
  }
  return {};
}

Result<void> PluginView::setArmData(const Image& arm) {
  if (!arm.valid() || arm.width < 2 || arm.height < 2 || arm.channels < 1 || arm.channels > 4)
    return makeError(ErrorCode::InvalidArgument, "ARM data: " + std::to_string(arm.width) + "x" + std::to_string(arm.height) +
                                                     "x" + std::to_string(arm.channels) +
                                                     " is not an image of at least 2x2 texels with 1-4 channels");
  // As a file holding these texels would load (a gray RGB(A) picture becomes a gray ARM).
  AR_TRY(impl_->styles->setArm(collapseGrayArm(arm), kMemoryArmName));
  config_.style.arm = kMemoryArmName;
  return {};
}

std::vector<PassTiming> PluginView::passTimings(uint64_t frameIndex, TimingsMissing& missing) const {
  missing = TimingsMissing::None;
  if (!graph_) {  // a failed resize: nothing recorded since
    missing = TimingsMissing::NotRecorded;
    return {};
  }
  if (!graph_->hasTimestamps()) {
    missing = TimingsMissing::NoTimestamps;
    return {};
  }
  const auto& last = timedFrames_[frameIndex % timedFrames_.size()];
  if (!last || *last != frameIndex) {
    missing = TimingsMissing::NotRecorded;
    return {};
  }
  auto t = graph_->timingsOfRange(static_cast<uint32_t>(frameIndex % timedFrames_.size()));
  if (!t || !*t) {
    missing = TimingsMissing::NotAvailable;
    return {};
  }
  return std::move(**t);
}

Result<void> PluginView::checkHostImage(const HostImage& img, const char* what, bool input) const {
  const std::string name(what);
  if (!img.image) return makeError(ErrorCode::InvalidArgument, name + ": the VkImage is null");
  if (img.width != config_.width || img.height != config_.height)
    return makeError(ErrorCode::UnsupportedFormat, name + " is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                                     ", the view is " + std::to_string(config_.width) + "x" +
                                                     std::to_string(config_.height));
  if (img.final.layout == VK_IMAGE_LAYOUT_UNDEFINED || img.final.layout == VK_IMAGE_LAYOUT_PREINITIALIZED)
    return makeError(ErrorCode::InvalidArgument, name + ": the final layout must be a real layout, not UNDEFINED/PREINITIALIZED");
  VkFormatProperties props{};
  ctx_->instanceFunctions().getPhysicalDeviceFormatProperties(ctx_->physicalDevice(), img.format, &props);
  if (input) {
    if (!img.view) return makeError(ErrorCode::InvalidArgument, name + ": the VkImageView is null");
    if (!isHostGBufferFormat(img.format))
      return makeError(ErrorCode::UnsupportedFormat, name + ": format " + std::to_string(img.format) +
                                                         " is not R32G32B32A32_SFLOAT or R16G16B16A16_SFLOAT");
    if (!(img.usage & VK_IMAGE_USAGE_SAMPLED_BIT))
      return makeError(ErrorCode::UnsupportedFormat, name + " was not created with VK_IMAGE_USAGE_SAMPLED_BIT");
    if (img.current.layout == VK_IMAGE_LAYOUT_UNDEFINED)
      return makeError(ErrorCode::InvalidArgument, name + ": current layout UNDEFINED would discard the G-buffer");
  } else {
    if (!isOutputFormat(img.format))
      return makeError(ErrorCode::UnsupportedFormat, name + ": format " + std::to_string(img.format) +
                                                         " is not a float, UNORM or sRGB colour format");
    if (!(img.usage & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
      return makeError(ErrorCode::UnsupportedFormat, name + " was not created with VK_IMAGE_USAGE_TRANSFER_DST_BIT");
    if (!(props.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_DST_BIT))
      return makeError(ErrorCode::UnsupportedFormat, name + ": the device cannot blit into format " +
                                                         std::to_string(img.format) + " (VK_FORMAT_FEATURE_BLIT_DST_BIT)");
  }
  return {};
}

Result<void> PluginView::record(VkCommandBuffer cmd, uint64_t frameIndex, const HostImage* gbN, const HostImage* gbK,
                                std::span<const std::pair<ViewOutput, HostImage>> outputs) {
  if (!graph_) return makeError(ErrorCode::InvalidArgument, "the view has no graph (its last resize failed)");
  if (!cmd) return makeError(ErrorCode::InvalidArgument, "the command buffer is null");
  Impl& im = *impl_;
  if (config_.hostGBuffer) {
    if (!gbN || !gbK) return makeError(ErrorCode::InvalidArgument, "this view imports a host G-buffer: give its two images");
    AR_TRY(checkHostImage(*gbN, "G-buffer normal image", true));
    AR_TRY(checkHostImage(*gbK, "G-buffer curvature image", true));
    if (gbN->image == gbK->image)
      return makeError(ErrorCode::InvalidArgument, "the G-buffer normal and curvature images must be distinct images");
  } else if (gbN || gbK) {
    return makeError(ErrorCode::InvalidArgument, "this view rasterizes its own G-buffer: give no host G-buffer");
  }
  for (size_t i = 0; i < outputs.size(); ++i) {
    const auto& [which, img] = outputs[i];
    if (static_cast<uint32_t>(which) >= static_cast<uint32_t>(ViewOutput::Count))
      return makeError(ErrorCode::InvalidArgument, "output " + std::to_string(i) + " names an unknown output");
    if (!outputHandles_[static_cast<size_t>(which)].valid())
      return makeError(ErrorCode::InvalidArgument, std::string("output '") + viewOutputName(which) +
                                                       "' was not requested when the view was created");
    AR_TRY(checkHostImage(img, (std::string("output image '") + viewOutputName(which) + "'").c_str(), false));
    for (size_t j = 0; j < i; ++j)
      if (outputs[j].second.image == img.image)
        return makeError(ErrorCode::InvalidArgument, "two outputs write the same host image");
  }

  const VulkanContext& ctx = *ctx_;
  ctx.recordPendingUploads(cmd);

  if (config_.hostGBuffer) {
    const ExternalState sampled{VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                VK_ACCESS_2_SHADER_SAMPLED_READ_BIT};
    const ExternalState undefined{};
    std::vector<VkImageMemoryBarrier2> before{
        barrierOf(gbN->image, gbN->current, sampled), barrierOf(gbK->image, gbK->current, sampled),
        barrierOf(im.importNormal.handle(), im.importFresh ? undefined : kImportRead, kImportWritten),
        barrierOf(im.importCurvature.handle(), im.importFresh ? undefined : kImportRead, kImportWritten)};
    emit(ctx, cmd, before);
    // This frame's set: the recording that last used it (frameIndex − framesInFlight) has
    // completed, by the host's contract, so it may be rewritten now.
    const VkDescriptorSet set = im.ring[frameIndex % im.ring.size()];
    im.importKernel.writeImage(set, 0, gbN->view, im.nearest.handle());
    im.importKernel.writeImage(set, 1, gbK->view, im.nearest.handle());
    im.importKernel.writeImage(set, 2, im.importNormal.view());
    im.importKernel.writeImage(set, 3, im.importCurvature.view());
    const ImportPush push{static_cast<int32_t>(config_.width), static_cast<int32_t>(config_.height),
                          gbN->format == VK_FORMAT_R16G16B16A16_SFLOAT ? 1u : 0u, 0u};
    im.importKernel.dispatch(cmd, set, &push, sizeof(push), groupCount(config_.width, 8), groupCount(config_.height, 8));
    std::vector<VkImageMemoryBarrier2> after{
        barrierOf(gbN->image, {sampled.layout, sampled.stages, VK_ACCESS_2_NONE}, gbN->final),
        barrierOf(gbK->image, {sampled.layout, sampled.stages, VK_ACCESS_2_NONE}, gbK->final)};
    emit(ctx, cmd, after);
    im.importFresh = false;
  }

  graph_->record(cmd, frameIndex);
  if (!timedFrames_.empty()) timedFrames_[frameIndex % timedFrames_.size()] = frameIndex;

  if (outputs.empty()) return {};
  const ExternalState dst{VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT,
                          VK_ACCESS_2_TRANSFER_WRITE_BIT};
  std::vector<VkImageMemoryBarrier2> before, after;
  for (const auto& [which, img] : outputs) {
    before.push_back(barrierOf(img.image, img.current, dst));
    after.push_back(barrierOf(img.image, dst, img.final));
  }
  emit(ctx, cmd, before);
  for (const auto& [which, img] : outputs) {
    const ImageHandle src = outputHandles_[static_cast<size_t>(which)];
    const VkImage srcImage = graph_->image(src);
    if (graph_->format(src) == img.format) {
      VkImageCopy region{};
      region.srcSubresource = region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.extent = {config_.width, config_.height, 1};
      ctx.vk().vkCmdCopyImage(cmd, srcImage, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, img.image,
                              VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    } else {
      VkImageBlit region{};
      region.srcSubresource = region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.srcOffsets[1] = region.dstOffsets[1] = {static_cast<int32_t>(config_.width),
                                                     static_cast<int32_t>(config_.height), 1};
      ctx.vk().vkCmdBlitImage(cmd, srcImage, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, img.image,
                              VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region, VK_FILTER_NEAREST);
    }
  }
  emit(ctx, cmd, after);
  return {};
}

ViewMemory PluginView::memory() const {
  ViewMemory m;
  if (!graph_) return m;
  m.persistentBytes = graph_->persistentBytes();
  if (config_.hostGBuffer)
    m.persistentBytes += impl_->importNormal.memoryRequirements().size + impl_->importCurvature.memoryRequirements().size;
  m.transientBytes = graph_->plan().transientBytes;
  m.unaliasedTransientBytes = graph_->plan().unaliasedBytes;
  m.descriptorSets = graph_->descriptorAllocator().setCount();
  m.descriptorPools = graph_->descriptorAllocator().poolCount();
  m.passes = graph_->slotCount();
  return m;
}

} // namespace ar
