#include "engine/graph/compiled_graph.hpp"

#include <algorithm>
#include <limits>

namespace ar {

VkImage PassResources::image(ImageHandle h) const { return graph_->image(h); }
VkImageView PassResources::view(ImageHandle h) const { return graph_->view(h); }
VkFormat PassResources::format(ImageHandle h) const { return graph_->format(h); }
VkExtent2D PassResources::extent(ImageHandle h) const { return graph_->extent(h); }
const VulkanContext& PassResources::context() const { return graph_->context(); }
DescriptorAllocator& PassResources::descriptors() const { return *graph_->descriptors_; }
bool PassResources::consumed(ImageHandle h) const { return graph_->isConsumed(h); }

bool CompiledGraph::isConsumed(ImageHandle h) const {
  if (!h.valid() || h.index >= graph_.images().size()) return false;
  const ImageDecl& d = graph_.images()[h.index];
  if (d.imported || d.output) return true;
  for (uint32_t p : plan_.order)
    for (const ImageUse& u : graph_.passes()[p].uses)
      if (u.image.index == h.index && accessInfo(u.access).reads) return true;
  return false;
}
std::weak_ptr<DescriptorAllocator> PassResources::descriptorOwner() const { return graph_->descriptors_; }

VkDeviceSize CompiledGraph::persistentBytes() const {
  VkDeviceSize total = 0;
  for (uint32_t i = 0; i < images_.size(); ++i)
    if (!graph_.images()[i].imported && plan_.placements[i].block < 0 && images_[i].handle())
      total += images_[i].memoryRequirements().size;
  return total;
}

VkImage CompiledGraph::image(ImageHandle h) const {
  const ImageDecl& d = graph_.images()[h.index];
  return d.imported ? d.import.image : images_[h.index].handle();
}

VkImageView CompiledGraph::view(ImageHandle h) const {
  const ImageDecl& d = graph_.images()[h.index];
  return d.imported ? d.import.view : images_[h.index].view();
}

Result<std::unique_ptr<CompiledGraph>> CompiledGraph::compile(const VulkanContext& ctx, RenderGraph graph,
                                                             const CompileOptions& options) {
  std::unique_ptr<CompiledGraph> cg(new CompiledGraph(ctx, std::move(graph)));
  cg->options_ = options;
  const RenderGraph& g = cg->graph_;
  const auto& decls = g.images();

  // Plan against a usage computed from the declaration, then create images with it.
  auto usageOnly = planGraph(g, [](uint32_t) { return MemoryNeeds{1, 1, ~0u}; }, options.plan);
  if (!usageOnly) return usageOnly.error();
  cg->images_.resize(decls.size());
  for (uint32_t i = 0; i < decls.size(); ++i) {
    if (decls[i].imported || !usageOnly->lifetimes[i].used()) continue;
    VkImageUsageFlags usage = usageOnly->usage[i];
    if (options.poisonImages && !isDepthFormat(decls[i].desc.format)) usage |= VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    ImageCreateInfo ci{decls[i].desc.format, g.imageWidth({i}), g.imageHeight({i}), usage};
    auto img = DeviceImage::create(ctx, ci, /*allocate=*/decls[i].output);
    if (!img) return Error{img.error().code, "image '" + decls[i].name + "': " + img.error().message, img.error().vkResult};
    cg->images_[i] = std::move(*img);
  }
  auto plan = planGraph(g, [&](uint32_t i) {
    const VkMemoryRequirements r = cg->images_[i].memoryRequirements();
    return MemoryNeeds{r.size, r.alignment, r.memoryTypeBits};
  }, options.plan);
  if (!plan) return plan.error();
  cg->plan_ = std::move(*plan);

  for (const MemoryBlock& b : cg->plan_.blocks) {
    VkMemoryRequirements req{b.size, 1, b.memoryTypeBits};
    auto mem = ctx.allocateMemory(req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!mem) return Error{mem.error().code, "transient memory of the render graph: " + mem.error().message, mem.error().vkResult};
    cg->blockMemory_.push_back(mem->memory);
  }
  for (uint32_t i = 0; i < decls.size(); ++i) {
    const Placement& pl = cg->plan_.placements[i];
    if (pl.block >= 0) AR_TRY(cg->images_[i].bind(cg->blockMemory_[pl.block], pl.offset));
  }

  if (options.timestamps && ctx.timestampValidBits() > 0 && !cg->plan_.order.empty()) {
    VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    if (cg->options_.timestampRanges == 0) cg->options_.timestampRanges = 1;
    qci.queryCount = static_cast<uint32_t>(cg->plan_.order.size() * 2) * cg->options_.timestampRanges;
    AR_VK(ctx.vk().vkCreateQueryPool(ctx.device(), &qci, ctx.allocationCallbacks(), &cg->queryPool_));
  }

  // One set per live pass is the common case; the allocator grows if a pass needs more.
  cg->descriptors_ = std::make_shared<DescriptorAllocator>(ctx, static_cast<uint32_t>(cg->plan_.order.size()) + 4);
  PassResources resources(*cg);
  for (uint32_t p : cg->plan_.order) {
    const PassDecl& pass = g.passes()[p];
    if (pass.setup) {
      auto r = pass.setup(resources);
      if (!r) return Error{r.error().code, "pass '" + pass.name + "': " + r.error().message, r.error().vkResult};
    }
  }
  return cg;
}

CompiledGraph::~CompiledGraph() {
  descriptors_.reset();
  images_.clear();
  for (VkDeviceMemory m : blockMemory_) ctx_->freeMemory(m);
  if (queryPool_) ctx_->vk().vkDestroyQueryPool(ctx_->device(), queryPool_, ctx_->allocationCallbacks());
}

void CompiledGraph::emitBarriers(VkCommandBuffer cmd, const std::vector<PlannedBarrier>& barriers) const {
  if (barriers.empty()) return;
  std::vector<VkImageMemoryBarrier2> vkb;
  vkb.reserve(barriers.size());
  for (const PlannedBarrier& b : barriers) {
    VkImageMemoryBarrier2 m{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    m.srcStageMask = b.srcStages;
    m.srcAccessMask = b.srcAccess;
    m.dstStageMask = b.dstStages;
    m.dstAccessMask = b.dstAccess;
    m.oldLayout = b.oldLayout;
    m.newLayout = b.newLayout;
    m.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    m.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    m.image = image(ImageHandle{b.image});
    const bool depth = isDepthFormat(graph_.images()[b.image].desc.format);
    m.subresourceRange = {static_cast<VkImageAspectFlags>(depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT), 0, 1, 0, 1};
    vkb.push_back(m);
  }
  VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
  dep.imageMemoryBarrierCount = static_cast<uint32_t>(vkb.size());
  dep.pImageMemoryBarriers = vkb.data();
  ctx_->vk().vkCmdPipelineBarrier2(cmd, &dep);
}

void CompiledGraph::record(VkCommandBuffer cmd, uint64_t frame) {
  const uint32_t perRange = static_cast<uint32_t>(plan_.order.size() * 2);
  const uint32_t range = queryPool_ ? static_cast<uint32_t>(frame % options_.timestampRanges) : 0;
  if (queryPool_) ctx_->vk().vkCmdResetQueryPool(cmd, queryPool_, range * perRange, perRange);
  for (uint32_t slot = 0; slot < plan_.order.size(); ++slot)
    recordSlot(cmd, slot, queryPool_ != VK_NULL_HANDLE, range * perRange);
  emitBarriers(cmd, plan_.finalBarriers);
  recorded_ = true;
  lastRange_ = range;
}

void CompiledGraph::recordSlots(VkCommandBuffer cmd, uint32_t first, uint32_t last, bool finalBarriers) {
  last = std::min<uint32_t>(last, static_cast<uint32_t>(plan_.order.size()));
  for (uint32_t slot = first; slot < last; ++slot) recordSlot(cmd, slot, false, 0);
  if (finalBarriers) emitBarriers(cmd, plan_.finalBarriers);
}

const std::string& CompiledGraph::slotName(uint32_t slot) const { return graph_.passes()[plan_.order[slot]].name; }

void CompiledGraph::recordSlot(VkCommandBuffer cmd, uint32_t slot, bool timestamps, uint32_t queryBase) {
  const auto& vk = ctx_->vk();
  const bool labels = options_.debugLabels && ctx_->debugUtils();
  PassRecordContext rc(*this, cmd);
  const PassDecl& pass = graph_.passes()[plan_.order[slot]];
  if (labels) {
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = pass.name.c_str();
    ctx_->cmdBeginDebugLabel()(cmd, &label);
  }
  if (options_.poisonImages) poisonFirstUses(cmd, slot);
  else emitBarriers(cmd, plan_.barriers[slot]);
  if (timestamps) vk.vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queryPool_, queryBase + slot * 2);
  if (pass.type == PassType::Raster) {
    std::vector<VkRenderingAttachmentInfo> colors;
    VkExtent2D ext{graph_.width(), graph_.height()};
    for (const AttachmentDecl& a : pass.colorAttachments) {
      VkRenderingAttachmentInfo ai{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
      ai.imageView = view(a.image);
      ai.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
      ai.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      ai.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      ai.clearValue = a.clear;
      colors.push_back(ai);
      ext = extent(a.image);
    }
    VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    if (pass.hasDepth) {
      depth.imageView = view(pass.depthAttachment.image);
      depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
      depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      depth.clearValue = pass.depthAttachment.clear;
      if (pass.colorAttachments.empty()) ext = extent(pass.depthAttachment.image);
    }
    VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
    ri.renderArea = {{0, 0}, ext};
    ri.layerCount = 1;
    ri.colorAttachmentCount = static_cast<uint32_t>(colors.size());
    ri.pColorAttachments = colors.data();
    ri.pDepthAttachment = pass.hasDepth ? &depth : nullptr;
    vk.vkCmdBeginRendering(cmd, &ri);
    // Viewport with negative height would flip; the module keeps Vulkan's convention and
    // flips in the projection instead, so row 0 is the top of the image.
    VkViewport vp{0.0f, 0.0f, static_cast<float>(ext.width), static_cast<float>(ext.height), 0.0f, 1.0f};
    VkRect2D sc{{0, 0}, ext};
    vk.vkCmdSetViewport(cmd, 0, 1, &vp);
    vk.vkCmdSetScissor(cmd, 0, 1, &sc);
    if (pass.record) pass.record(rc);
    vk.vkCmdEndRendering(cmd);
  } else if (pass.record) {
    pass.record(rc);
  }
  if (timestamps) vk.vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queryPool_, queryBase + slot * 2 + 1);
  if (labels) ctx_->cmdEndDebugLabel()(cmd);
}

void CompiledGraph::poisonFirstUses(VkCommandBuffer cmd, uint32_t slot) const {
  // A first use of a graph-created colour image becomes: discard -> clear to NaN -> the
  // planned layout and access, with the planned source scope on the first barrier.
  std::vector<PlannedBarrier> before, after, rest;
  std::vector<uint32_t> cleared;
  for (const PlannedBarrier& b : plan_.barriers[slot]) {
    const ImageDecl& d = graph_.images()[b.image];
    if (!d.imported && !isDepthFormat(d.desc.format) && plan_.lifetimes[b.image].first == slot) {
      PlannedBarrier toClear = b;
      toClear.dstStages = VK_PIPELINE_STAGE_2_CLEAR_BIT;
      toClear.dstAccess = VK_ACCESS_2_TRANSFER_WRITE_BIT;
      toClear.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
      toClear.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
      before.push_back(toClear);
      PlannedBarrier fromClear = b;
      fromClear.srcStages = VK_PIPELINE_STAGE_2_CLEAR_BIT;
      fromClear.srcAccess = VK_ACCESS_2_TRANSFER_WRITE_BIT;
      fromClear.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
      after.push_back(fromClear);
      cleared.push_back(b.image);
    } else {
      rest.push_back(b);
    }
  }
  emitBarriers(cmd, before);
  VkClearColorValue nan{};
  for (float& f : nan.float32) f = std::numeric_limits<float>::quiet_NaN();
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  for (uint32_t i : cleared)
    ctx_->vk().vkCmdClearColorImage(cmd, image(ImageHandle{i}), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &nan, 1, &range);
  rest.insert(rest.end(), after.begin(), after.end());
  emitBarriers(cmd, rest);
}

std::vector<PassTiming> CompiledGraph::timingsOf(const std::vector<uint64_t>& ticks) const {
  std::vector<PassTiming> out;
  const double period = ctx_->properties().limits.timestampPeriod;
  const uint32_t bits = ctx_->timestampValidBits();
  const uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  for (uint32_t slot = 0; slot < plan_.order.size(); ++slot) {
    const uint64_t dt = (ticks[slot * 2 + 1] - ticks[slot * 2]) & mask;
    out.push_back({graph_.passes()[plan_.order[slot]].name, static_cast<double>(dt) * period * 1e-6});
  }
  return out;
}

Result<std::vector<PassTiming>> CompiledGraph::timings() const {
  if (!queryPool_ || !recorded_) return std::vector<PassTiming>{};
  const uint32_t n = static_cast<uint32_t>(plan_.order.size() * 2);
  std::vector<uint64_t> ticks(n);
  AR_VK(ctx_->vk().vkGetQueryPoolResults(ctx_->device(), queryPool_, lastRange_ * n, n, n * sizeof(uint64_t), ticks.data(),
                                         sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  return timingsOf(ticks);
}

Result<std::optional<std::vector<PassTiming>>> CompiledGraph::timingsOfRange(uint32_t range) const {
  if (!queryPool_ || range >= options_.timestampRanges) return std::optional<std::vector<PassTiming>>{};
  const uint32_t n = static_cast<uint32_t>(plan_.order.size() * 2);
  // Each query: its value, then its availability (non-zero once written).
  std::vector<uint64_t> raw(2 * static_cast<size_t>(n));
  const VkResult r = ctx_->vk().vkGetQueryPoolResults(ctx_->device(), queryPool_, range * n, n, raw.size() * sizeof(uint64_t),
                                                      raw.data(), 2 * sizeof(uint64_t),
                                                      VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
  if (r != VK_SUCCESS && r != VK_NOT_READY) AR_VK(r);
  std::vector<uint64_t> ticks(n);
  for (uint32_t q = 0; q < n; ++q) {
    if (raw[2 * q + 1] == 0) return std::optional<std::vector<PassTiming>>{};
    ticks[q] = raw[2 * q];
  }
  return std::optional<std::vector<PassTiming>>{timingsOf(ticks)};
}

} // namespace ar
