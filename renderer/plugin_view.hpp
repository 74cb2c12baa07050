#pragma once
/// @file plugin_view.hpp
/// The engine plugin's per-output object behind the C API's ArView
/// (include/apparent_relief/apparent_relief.h): one frame graph (G-buffer raster or the
/// import of a host G-buffer, descriptor chain, relief and styles) for one resolution,
/// recorded into the host's command buffer with the results copied into host images.
///
/// What lives where:
///  - created once per view and kept across resizes: the G-buffer pipelines, the descriptor
///    chain's kernels and tap tables, the style stage (pipelines and textures), the import
///    kernel and its per-frame descriptor sets;
///  - rebuilt by resize(): the RenderGraph declaration, the CompiledGraph (its images,
///    transient memory and descriptor sets) and, with a host G-buffer, the two RGBA32F
///    images the host's G-buffer is imported into.
/// Nothing here submits: uploads go through the context's recorded-upload queue.

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/image/image.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/mesh/mesh.hpp"
#include "engine/scene/camera.hpp"
#include "engine/scene/gpu_mesh.hpp"
#include "engine/styles/style_params.hpp"

namespace ar {

/// A prepared mesh and its device copy, shared by the views that draw it.
struct PluginMesh {
  Mesh mesh;
  GpuMesh gpu;
};

/// The results a view can copy into host images (the values of the C API's ArOutput).
enum class ViewOutput : uint32_t {
  Cel = 0, Cartoon, Minimal, Exaggerated, Descriptor,  // the styles, in Style order
  S, L, Lambda, SmoothedCurvature, Sigma, Relief,
  Curvature,  ///< the G-buffer's curvature image as the descriptor reads it: (k1, k2, depth, m)
  Count
};

/// A host image for one recording: what it is and the states around the module's use.
struct HostImage {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkImageUsageFlags usage = 0;
  uint32_t width = 0, height = 0;
  ExternalState current{};  ///< before the recorded commands
  ExternalState final{};    ///< after them
};

struct PluginViewConfig {
  uint32_t width = 0, height = 0;
  bool hostGBuffer = false;               ///< the host supplies normal + curvature images per frame
  std::shared_ptr<const PluginMesh> mesh; ///< required without hostGBuffer (drawn); optional with (α)
  std::vector<Style> styles;
  uint32_t outputs = 0;                   ///< bits 1 << ViewOutput the host may ask for (styles implied)
  DescriptorParams descriptor{};          ///< α resolved (alphaMode Fixed) by the caller
  StyleParams style{};
  uint32_t framesInFlight = 3;
};

struct ViewMemory {
  VkDeviceSize persistentBytes = 0;
  VkDeviceSize transientBytes = 0;
  VkDeviceSize unaliasedTransientBytes = 0;
  uint32_t descriptorSets = 0;
  uint32_t descriptorPools = 0;
  uint32_t passes = 0;
};

class PluginView {
public:
  /// Validates the configuration (InvalidArgument naming the field), creates the pass
  /// objects and compiles the graph.
  static Result<std::unique_ptr<PluginView>> create(const VulkanContext& ctx, PluginViewConfig config);
  ~PluginView();
  PluginView(const PluginView&) = delete;
  PluginView& operator=(const PluginView&) = delete;

  /// Rebuilds the graph at a new size; pipelines and textures are kept. A size outside the
  /// device's limits is refused with the view unchanged; a failure while rebuilding leaves
  /// the view without a graph, refusing record() until a resize succeeds.
  Result<void> resize(uint32_t width, uint32_t height);
  /// Camera of the raster G-buffer. Until called, a camera framing the mesh is used.
  void setCamera(const Camera& camera);
  /// Record-time parameters (null = unchanged); see DescriptorChain/StyleStage::setParams.
  Result<void> setParams(const DescriptorParams* descriptor, const StyleParams* style);
  /// Uses `arm` (1–4 channels, ≥ 2×2, finite values in [0, 1]) as the ARM, exactly like a
  /// file holding these texels named in StyleParams::arm; the style's `arm` then reads
  /// kMemoryArmName. Same rule as a new ARM name: the GPU must have finished every recording
  /// of the view. InvalidArgument (view unchanged) for an unusable image.
  Result<void> setArmData(const Image& arm);

  /// Why passTimings has nothing for a frame.
  enum class TimingsMissing { None, NoTimestamps, NotRecorded, NotAvailable };
  /// Per-pass GPU times of the recording `frameIndex`, read without waiting: empty with
  /// `missing` set when the device writes no timestamps, when that frame is not the last one
  /// recorded into its timestamp range (frameIndex % framesInFlight) since the graph was
  /// built, or when its queries are not available yet. Names: graph()->slotName(i).
  std::vector<PassTiming> passTimings(uint64_t frameIndex, TimingsMissing& missing) const;

  /// Checks every host image, then records uploads, the import of the host G-buffer (when
  /// configured), the graph and the copies into the outputs. Nothing is recorded on error.
  Result<void> record(VkCommandBuffer cmd, uint64_t frameIndex, const HostImage* gbufferNormal,
                      const HostImage* gbufferCurvature, std::span<const std::pair<ViewOutput, HostImage>> outputs);

  const PluginViewConfig& config() const { return config_; }
  ViewMemory memory() const;
  /// The graph image behind an output (invalid when not produced), for tests.
  ImageHandle outputImage(ViewOutput output) const { return outputHandles_[static_cast<size_t>(output)]; }
  const CompiledGraph* graph() const { return graph_.get(); }

private:
  struct Impl;
  PluginView() = default;
  Result<void> build();
  Result<void> checkHostImage(const HostImage& img, const char* what, bool input) const;

  const VulkanContext* ctx_ = nullptr;
  PluginViewConfig config_;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<CompiledGraph> graph_;
  std::array<ImageHandle, static_cast<size_t>(ViewOutput::Count)> outputHandles_{};
  bool cameraSet_ = false;
  // Per timestamp range (frame % framesInFlight): the frame last recorded into it.
  std::vector<std::optional<uint64_t>> timedFrames_;
};

/// What StyleParams::arm reads after PluginView::setArmData.
inline constexpr const char* kMemoryArmName = "<memory>";

/// Name of an output ("cel", "S", "lambda", ...), for messages.
const char* viewOutputName(ViewOutput output);

} // namespace ar
