#pragma once
/// @file compiled_graph.hpp
/// A render graph realized on a device: images created, transient memory placed, passes set
/// up. Compile once per configuration, then `record` into any number of command buffers.
/// Recording emits the planned barriers, per-pass debug labels and GPU timestamps; it never
/// submits or waits, so a host engine records the module into its own frame.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/graph/render_graph.hpp"
#include "engine/vk/context.hpp"
#include "engine/vk/descriptor_allocator.hpp"
#include "engine/vk/resources.hpp"

namespace ar {

class CompiledGraph;

/// What a pass sees of the graph's images.
class PassResources {
public:
  VkImage image(ImageHandle h) const;
  VkImageView view(ImageHandle h) const;
  VkFormat format(ImageHandle h) const;
  VkExtent2D extent(ImageHandle h) const;
  const VulkanContext& context() const;
  /// Whether anything needs the image's contents: it is imported or exported, or a pass that
  /// was not culled reads it. A pass may leave an output nothing consumes unwritten.
  bool consumed(ImageHandle h) const;
  /// The graph's descriptor sets come from here; they live as long as the compiled graph.
  DescriptorAllocator& descriptors() const;
  /// Expires when the compiled graph (and so every set of descriptors()) is destroyed: for
  /// objects outside the graph that remember its sets (style textures rewrite them).
  std::weak_ptr<DescriptorAllocator> descriptorOwner() const;

protected:
  friend class CompiledGraph;
  explicit PassResources(const CompiledGraph& g) : graph_(&g) {}
  const CompiledGraph* graph_;
};

/// What a pass gets when it records: its command buffer and the graph's images.
class PassRecordContext : public PassResources {
public:
  VkCommandBuffer cmd() const { return cmd_; }
  const VolkDeviceTable& vk() const { return context().vk(); }

private:
  friend class CompiledGraph;
  PassRecordContext(const CompiledGraph& g, VkCommandBuffer cmd) : PassResources(g), cmd_(cmd) {}
  VkCommandBuffer cmd_;
};

struct CompileOptions {
  PlanOptions plan{};
  bool timestamps = true;   ///< per-pass GPU timestamps (when the queue family supports them)
  /// Number of timestamp ranges (one per frame in flight): record(cmd, frame) resets and
  /// writes range frame % timestampRanges inside `cmd`, so recordings in flight at once
  /// never share queries. 1 for a renderer that waits for each frame.
  uint32_t timestampRanges = 1;
  bool debugLabels = true;  ///< per-pass VK_EXT_debug_utils labels (when available)
  /// Debugging and tests: fill every graph-created colour image with NaN just before its
  /// first use in each recording, so that a pixel no pass writes shows up as NaN (and stale
  /// data of an aliased image cannot pass for a result).
  bool poisonImages = false;
};

/// GPU time of one pass of the last completed recording.
struct PassTiming {
  std::string name;
  double milliseconds = 0.0;
};

class CompiledGraph {
public:
  /// Plans the graph, creates and places its images and runs every live pass's setup.
  static Result<std::unique_ptr<CompiledGraph>> compile(const VulkanContext& ctx, RenderGraph graph,
                                                        const CompileOptions& options = {});
  ~CompiledGraph();
  CompiledGraph(const CompiledGraph&) = delete;
  CompiledGraph& operator=(const CompiledGraph&) = delete;

  /// Records every live pass with its barriers into `cmd` (which must be recording), with
  /// its timestamps in range 0.
  void record(VkCommandBuffer cmd) { record(cmd, 0); }
  /// As record(cmd), with the timestamps (reset, then written, both inside `cmd`) in range
  /// frame % CompileOptions::timestampRanges.
  void record(VkCommandBuffer cmd, uint64_t frame);

  /// Records only the execution slots [first, last) with their barriers (and, with
  /// `finalBarriers`, the graph's closing barriers), without timestamps. Recording every slot
  /// in order, in one or several command buffers submitted in that order, is equivalent to
  /// record(): profilers use it to time each pass on the host where device timestamps are
  /// unreliable (lavapipe attributes compute work to later timestamps).
  void recordSlots(VkCommandBuffer cmd, uint32_t first, uint32_t last, bool finalBarriers);
  uint32_t slotCount() const { return static_cast<uint32_t>(plan_.order.size()); }
  const std::string& slotName(uint32_t slot) const;

  const GraphPlan& plan() const { return plan_; }
  const RenderGraph& graph() const { return graph_; }
  const VulkanContext& context() const { return *ctx_; }

  VkImage image(ImageHandle h) const;
  VkImageView view(ImageHandle h) const;
  VkFormat format(ImageHandle h) const { return graph_.images()[h.index].desc.format; }
  VkExtent2D extent(ImageHandle h) const { return {graph_.imageWidth(h), graph_.imageHeight(h)}; }
  bool isLive(ImageHandle h) const { return h.valid() && plan_.lifetimes[h.index].used(); }
  /// See PassResources::consumed.
  bool isConsumed(ImageHandle h) const;

  /// Device memory of the images kept across recordings (outputs), in bytes.
  VkDeviceSize persistentBytes() const;
  const DescriptorAllocator& descriptorAllocator() const { return *descriptors_; }

  /// Timings of the last recording, once the GPU has finished it (waits for the queries).
  /// Empty when disabled.
  Result<std::vector<PassTiming>> timings() const;
  /// Timings held in timestamp range `range` (< timestampRanges()), read without waiting:
  /// nullopt when a query of the range is not available (never written, reset by a recording
  /// the GPU has not finished). The caller knows which recording last wrote the range.
  Result<std::optional<std::vector<PassTiming>>> timingsOfRange(uint32_t range) const;
  /// Whether passes write timestamps (enabled and supported by the queue family).
  bool hasTimestamps() const { return queryPool_ != VK_NULL_HANDLE; }
  uint32_t timestampRanges() const { return queryPool_ ? options_.timestampRanges : 0; }

private:
  CompiledGraph(const VulkanContext& ctx, RenderGraph graph) : ctx_(&ctx), graph_(std::move(graph)) {}
  void emitBarriers(VkCommandBuffer cmd, const std::vector<PlannedBarrier>& barriers) const;
  void poisonFirstUses(VkCommandBuffer cmd, uint32_t slot) const;
  void recordSlot(VkCommandBuffer cmd, uint32_t slot, bool timestamps, uint32_t queryBase);
  std::vector<PassTiming> timingsOf(const std::vector<uint64_t>& ticks) const;

  const VulkanContext* ctx_;
  RenderGraph graph_;
  GraphPlan plan_;
  CompileOptions options_;
  std::vector<DeviceImage> images_;                // per declared image; empty for imported ones
  std::vector<VkDeviceMemory> blockMemory_;  // transient blocks
  VkQueryPool queryPool_ = VK_NULL_HANDLE;
  std::shared_ptr<DescriptorAllocator> descriptors_;
  bool recorded_ = false;
  uint32_t lastRange_ = 0;  // timestamp range of the last record()
  friend class PassResources;
};

} // namespace ar
