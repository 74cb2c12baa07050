#pragma once
/// @file render_graph.hpp
/// An explicit render graph (after Granite, vuk and kajiya).
///
/// A graph is *declared* once per configuration: images (created by the graph, sized from
/// the graph's resolution or explicitly, or imported from the host with their current and
/// promised final state) and passes, each listing what it reads and writes with an Access
/// kind (access.hpp). `planGraph` then compiles the declaration without a device:
///   - an execution order that respects the dependencies (Kahn, ties by declaration order);
///   - culling of passes whose results nothing uses (roots: passes with side effects and
///     passes that write an imported or an output image);
///   - the lifetime of each transient image, and its placement inside shared memory blocks
///     so that images with disjoint lifetimes alias;
///   - the synchronization2 barriers before every pass and after the last one, all derived
///     from the access table.
/// `CompiledGraph` (compiled_graph.hpp) realizes the plan on a device and records it into a
/// command buffer it is given, as many times as wanted. The graph never submits or waits.
///
/// Dependency semantics: writers of one image run in declaration order; every reader of an
/// image runs after all of its writers (it sees the final content). An intermediate value
/// that must be read before it is overwritten belongs in its own image.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <volk.h>

#include "engine/core/result.hpp"
#include "engine/graph/access.hpp"

namespace ar {

class PassResources;
class PassRecordContext;

/// Handle of an image declared in a RenderGraph.
struct ImageHandle {
  uint32_t index = std::numeric_limits<uint32_t>::max();
  bool valid() const { return index != std::numeric_limits<uint32_t>::max(); }
  friend bool operator==(ImageHandle a, ImageHandle b) { return a.index == b.index; }
};

/// An image created by the graph. width/height 0 means the graph's resolution.
struct ImageDesc {
  VkFormat format = VK_FORMAT_R32_SFLOAT;
  uint32_t width = 0;
  uint32_t height = 0;
};

/// An image owned by the host. The graph transitions it from `initial` at its first use and
/// leaves it in `final` after the last pass that uses it.
struct ImportedImageDesc {
  VkImage image = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0;
  uint32_t height = 0;
  VkImageUsageFlags usage = 0;  ///< the usage it was created with (checked against the accesses)
  ExternalState initial{};
  ExternalState final{};
};

enum class PassType : uint8_t { Compute, Raster, Transfer };

/// How a pass declared a use: PassBuilder::read, PassBuilder::write, or an attachment.
enum class UseDirection : uint8_t { Read, Write, Attachment };

/// One declared use of an image by a pass. planGraph refuses a read() whose access writes or a
/// write() whose access does not (a StorageReadWriteCompute use is a write()).
struct ImageUse {
  ImageHandle image;
  Access access;
  UseDirection direction = UseDirection::Attachment;
};

/// A colour or depth attachment of a raster pass; it is cleared when the pass begins.
struct AttachmentDecl {
  ImageHandle image;
  VkClearValue clear{};
};

/// Everything the graph knows about a pass.
struct PassDecl {
  std::string name;
  PassType type = PassType::Compute;
  std::vector<ImageUse> uses;
  std::vector<AttachmentDecl> colorAttachments;
  AttachmentDecl depthAttachment{};
  bool hasDepth = false;
  bool sideEffect = false;
  std::function<Result<void>(PassResources&)> setup;  ///< once, after images exist (descriptor writes)
  std::function<void(PassRecordContext&)> record;     ///< every recording
};

/// Everything the graph knows about an image.
struct ImageDecl {
  std::string name;
  ImageDesc desc;
  bool imported = false;
  ImportedImageDesc import{};
  bool output = false;         ///< graph-owned, kept alive (not aliased), left in `outputState`
  ExternalState outputState{};
};

class RenderGraph;

/// Fluent declaration of one pass; obtained from RenderGraph::addPass.
class PassBuilder {
public:
  PassBuilder& read(ImageHandle image, Access access);
  PassBuilder& write(ImageHandle image, Access access);
  /// A colour attachment (raster passes), cleared to `clear` at the start of the pass.
  PassBuilder& colorAttachment(ImageHandle image, VkClearColorValue clear = {});
  /// The depth attachment (raster passes), cleared to `clearDepth`.
  PassBuilder& depthAttachment(ImageHandle image, float clearDepth = 1.0f);
  /// The pass is never culled.
  PassBuilder& sideEffect();
  PassBuilder& onSetup(std::function<Result<void>(PassResources&)> fn);
  PassBuilder& onRecord(std::function<void(PassRecordContext&)> fn);

private:
  friend class RenderGraph;
  PassBuilder(RenderGraph& g, uint32_t index) : graph_(&g), index_(index) {}
  PassDecl& decl();
  RenderGraph* graph_;
  uint32_t index_;
};

/// The declaration of a graph.
class RenderGraph {
public:
  RenderGraph(uint32_t width, uint32_t height) : width_(width), height_(height) {}

  ImageHandle createImage(std::string name, const ImageDesc& desc);
  ImageHandle importImage(std::string name, const ImportedImageDesc& desc);
  PassBuilder addPass(std::string name, PassType type);
  /// Keeps a graph-owned image after the graph (for readback or export) and says in which
  /// state the graph leaves it; passes that contribute to it are never culled.
  void markOutput(ImageHandle image, ExternalState finalState = externalStateOf(Access::TransferRead));

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  const std::vector<ImageDecl>& images() const { return images_; }
  const std::vector<PassDecl>& passes() const { return passes_; }
  std::vector<PassDecl>& passes() { return passes_; }
  /// Resolved size of an image.
  uint32_t imageWidth(ImageHandle h) const;
  uint32_t imageHeight(ImageHandle h) const;
  /// Image lookup by name (invalid handle if absent).
  ImageHandle findImage(const std::string& name) const;

private:
  friend class PassBuilder;
  uint32_t width_, height_;
  std::vector<ImageDecl> images_;
  std::vector<PassDecl> passes_;
};

/// One image memory barrier, before a pass or at the end of the graph.
struct PlannedBarrier {
  uint32_t image = 0;
  VkPipelineStageFlags2 srcStages = VK_PIPELINE_STAGE_2_NONE;
  VkAccessFlags2 srcAccess = VK_ACCESS_2_NONE;
  VkPipelineStageFlags2 dstStages = VK_PIPELINE_STAGE_2_NONE;
  VkAccessFlags2 dstAccess = VK_ACCESS_2_NONE;
  VkImageLayout oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImageLayout newLayout = VK_IMAGE_LAYOUT_UNDEFINED;
};

/// Memory needs of an image, as the device reports them (vkGetImageMemoryRequirements).
struct MemoryNeeds {
  VkDeviceSize size = 0;
  VkDeviceSize alignment = 1;
  uint32_t memoryTypeBits = ~0u;
};

/// Where a transient image lives.
struct Placement {
  int block = -1;           ///< index into GraphPlan::blocks, -1 for imported/output/unused images
  VkDeviceSize offset = 0;
  VkDeviceSize size = 0;
};

/// A shared memory block for transient images.
struct MemoryBlock {
  VkDeviceSize size = 0;
  uint32_t memoryTypeBits = ~0u;
};

/// Lifetime of an image in execution slots (inclusive); first > last means unused.
struct Lifetime {
  uint32_t first = std::numeric_limits<uint32_t>::max();
  uint32_t last = 0;
  bool used() const { return first <= last; }
};

struct PlanOptions {
  bool aliasing = true;  ///< place transient images with disjoint lifetimes in the same memory
};

/// The device-independent result of compiling a graph.
struct GraphPlan {
  std::vector<uint32_t> order;                         ///< pass indices in execution order
  std::vector<bool> culled;                            ///< per declared pass
  std::vector<Lifetime> lifetimes;                     ///< per image
  std::vector<std::vector<PlannedBarrier>> barriers;   ///< per execution slot, before the pass
  std::vector<PlannedBarrier> finalBarriers;           ///< after the last pass
  std::vector<Placement> placements;                   ///< per image
  std::vector<MemoryBlock> blocks;
  std::vector<VkImageUsageFlags> usage;                ///< per image: union of its accesses
  VkDeviceSize transientBytes = 0;                     ///< sum of block sizes
  VkDeviceSize unaliasedBytes = 0;                     ///< what the transients would take without aliasing

  /// Whether the memory ranges of two images overlap (both placed in the same block).
  bool aliases(uint32_t a, uint32_t b) const;
};

/// Compiles a declaration. `needs(image)` gives the memory needs of each graph-created image
/// (on a device: from vkGetImageMemoryRequirements; in unit tests: anything).
Result<GraphPlan> planGraph(const RenderGraph& graph, const std::function<MemoryNeeds(uint32_t image)>& needs,
                            const PlanOptions& options = {});

} // namespace ar
