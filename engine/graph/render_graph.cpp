#include "engine/graph/render_graph.hpp"

#include <algorithm>
#include <queue>
#include <set>

namespace ar {

// --- declaration ----------------------------------------------------------------------

PassDecl& PassBuilder::decl() { return graph_->passes_[index_]; }

PassBuilder& PassBuilder::read(ImageHandle image, Access access) {
  decl().uses.push_back({image, access, UseDirection::Read});
  return *this;
}

PassBuilder& PassBuilder::write(ImageHandle image, Access access) {
  decl().uses.push_back({image, access, UseDirection::Write});
  return *this;
}

PassBuilder& PassBuilder::colorAttachment(ImageHandle image, VkClearColorValue clear) {
  AttachmentDecl a{image, {}};
  a.clear.color = clear;
  decl().colorAttachments.push_back(a);
  decl().uses.push_back({image, Access::ColorAttachmentWrite});
  return *this;
}

PassBuilder& PassBuilder::depthAttachment(ImageHandle image, float clearDepth) {
  AttachmentDecl a{image, {}};
  a.clear.depthStencil = {clearDepth, 0};
  decl().depthAttachment = a;
  decl().hasDepth = true;
  decl().uses.push_back({image, Access::DepthAttachmentReadWrite});
  return *this;
}

PassBuilder& PassBuilder::sideEffect() {
  decl().sideEffect = true;
  return *this;
}

PassBuilder& PassBuilder::onSetup(std::function<Result<void>(PassResources&)> fn) {
  decl().setup = std::move(fn);
  return *this;
}

PassBuilder& PassBuilder::onRecord(std::function<void(PassRecordContext&)> fn) {
  decl().record = std::move(fn);
  return *this;
}

ImageHandle RenderGraph::createImage(std::string name, const ImageDesc& desc) {
  ImageDecl d;
  d.name = std::move(name);
  d.desc = desc;
  images_.push_back(std::move(d));
  return ImageHandle{static_cast<uint32_t>(images_.size() - 1)};
}

ImageHandle RenderGraph::importImage(std::string name, const ImportedImageDesc& desc) {
  ImageDecl d;
  d.name = std::move(name);
  d.desc = ImageDesc{desc.format, desc.width, desc.height};
  d.imported = true;
  d.import = desc;
  images_.push_back(std::move(d));
  return ImageHandle{static_cast<uint32_t>(images_.size() - 1)};
}

PassBuilder RenderGraph::addPass(std::string name, PassType type) {
  PassDecl p;
  p.name = std::move(name);
  p.type = type;
  passes_.push_back(std::move(p));
  return PassBuilder(*this, static_cast<uint32_t>(passes_.size() - 1));
}

void RenderGraph::markOutput(ImageHandle image, ExternalState finalState) {
  if (!image.valid() || image.index >= images_.size()) return;
  images_[image.index].output = true;
  images_[image.index].outputState = finalState;
}

uint32_t RenderGraph::imageWidth(ImageHandle h) const {
  const uint32_t w = images_[h.index].desc.width;
  return w ? w : width_;
}

uint32_t RenderGraph::imageHeight(ImageHandle h) const {
  const uint32_t v = images_[h.index].desc.height;
  return v ? v : height_;
}

ImageHandle RenderGraph::findImage(const std::string& name) const {
  for (uint32_t i = 0; i < images_.size(); ++i)
    if (images_[i].name == name) return ImageHandle{i};
  return {};
}

bool GraphPlan::aliases(uint32_t a, uint32_t b) const {
  const Placement& pa = placements[a];
  const Placement& pb = placements[b];
  if (pa.block < 0 || pa.block != pb.block) return false;
  return pa.offset < pb.offset + pb.size && pb.offset < pa.offset + pa.size;
}

// --- compilation ----------------------------------------------------------------------

namespace {

// The combined effect of all of a pass's uses of one image.
struct MergedUse {
  uint32_t image;
  VkPipelineStageFlags2 stages = 0;
  VkAccessFlags2 access = 0;
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  bool reads = false;
  bool writes = false;
};

Result<std::vector<MergedUse>> mergeUses(const RenderGraph& g, const PassDecl& pass) {
  std::vector<MergedUse> merged;
  for (const ImageUse& u : pass.uses) {
    if (!u.image.valid() || u.image.index >= g.images().size())
      return makeError(ErrorCode::InvalidGraph, "pass '" + pass.name + "' uses an invalid image handle");
    const AccessInfo& info = accessInfo(u.access);
    // A read() that writes would make the pass a hidden writer (ordering, culling, barriers);
    // a write() that only reads would order readers after a pass that changes nothing.
    if ((u.direction == UseDirection::Read && info.writes) || (u.direction == UseDirection::Write && !info.writes))
      return makeError(ErrorCode::InvalidGraph, "pass '" + pass.name + "' declares " +
                                                    (u.direction == UseDirection::Read ? "read(" : "write(") + "'" +
                                                    g.images()[u.image.index].name + "', " + info.name + "), but " +
                                                    info.name + (info.writes ? " writes" : " does not write"));
    auto it = std::find_if(merged.begin(), merged.end(), [&](const MergedUse& m) { return m.image == u.image.index; });
    if (it == merged.end()) {
      merged.push_back(MergedUse{u.image.index, info.stages, info.access, info.layout, info.reads, info.writes});
      continue;
    }
    if (it->layout != info.layout)
      return makeError(ErrorCode::InvalidGraph, "pass '" + pass.name + "' uses image '" + g.images()[u.image.index].name +
                                                    "' in two layouts at once");
    it->stages |= info.stages;
    it->access |= info.access;
    it->reads |= info.reads;
    it->writes |= info.writes;
  }
  return merged;
}

// Synchronization state of one image while walking the execution order.
struct SyncState {
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkPipelineStageFlags2 writeStages = 0;  // last write (or layout transition)
  VkAccessFlags2 writeAccess = 0;
  VkPipelineStageFlags2 visibleStages = 0;  // readers the last write was made visible to
  VkAccessFlags2 visibleAccess = 0;
  VkPipelineStageFlags2 readStages = 0;  // readers since the last write
  bool touched = false;
};

VkDeviceSize alignUp(VkDeviceSize v, VkDeviceSize a) { return a ? (v + a - 1) / a * a : v; }

// planGraph's stages, in order, over one shared state.
struct Planner {
  const RenderGraph& g;
  const std::vector<ImageDecl>& images;
  const std::vector<PassDecl>& passes;
  const uint32_t nPasses, nImages;
  GraphPlan plan;
  std::vector<std::vector<MergedUse>> uses;
  std::vector<std::set<uint32_t>> deps;              // passes each pass must follow
  std::vector<std::vector<uint32_t>> writers, readers;  // per image, in declaration order
  std::vector<SyncState> state;                       // per image, while walking the order

  explicit Planner(const RenderGraph& graph)
      : g(graph), images(graph.images()), passes(graph.passes()), nPasses(uint32_t(passes.size())),
        nImages(uint32_t(images.size())), uses(nPasses), deps(nPasses), writers(nImages), readers(nImages),
        state(nImages) {
    plan.culled.assign(nPasses, true);
    plan.lifetimes.assign(nImages, Lifetime{});
    plan.placements.assign(nImages, Placement{});
    plan.usage.assign(nImages, 0);
  }

  // Each pass's uses, merged per image and checked against the access table.
  Result<void> mergeAll() {
    for (uint32_t p = 0; p < nPasses; ++p) {
      auto m = mergeUses(g, passes[p]);
      if (!m) return m.error();
      uses[p] = std::move(*m);
      if (passes[p].type != PassType::Raster && (!passes[p].colorAttachments.empty() || passes[p].hasDepth))
        return makeError(ErrorCode::InvalidGraph, "pass '" + passes[p].name + "' has attachments but is not a raster pass");
    }
    return {};
  }

  // Dependencies: writers of an image in declaration order; readers after every writer.
  void dependencies() {
    for (uint32_t p = 0; p < nPasses; ++p)
      for (const MergedUse& u : uses[p]) {
        if (u.writes) writers[u.image].push_back(p);
        else readers[u.image].push_back(p);
      }
    for (uint32_t i = 0; i < nImages; ++i) {
      for (size_t k = 1; k < writers[i].size(); ++k) deps[writers[i][k]].insert(writers[i][k - 1]);
      for (uint32_t r : readers[i])
        for (uint32_t w : writers[i]) deps[r].insert(w);
    }
  }

  // Culling: walk back from the roots (passes with side effects, writers of imported or
  // output images).
  void cull() {
    std::vector<uint32_t> stack;
    for (uint32_t p = 0; p < nPasses; ++p) {
      bool root = passes[p].sideEffect;
      for (const MergedUse& u : uses[p])
        if (u.writes && (images[u.image].imported || images[u.image].output)) root = true;
      if (root) stack.push_back(p);
    }
    while (!stack.empty()) {
      const uint32_t p = stack.back();
      stack.pop_back();
      if (!plan.culled[p]) continue;
      plan.culled[p] = false;
      for (uint32_t d : deps[p])
        if (plan.culled[d]) stack.push_back(d);
    }
  }

  // Every image a live pass reads must be produced by a live pass or imported.
  Result<void> checkReadsAreProduced() const {
    for (uint32_t p = 0; p < nPasses; ++p) {
      if (plan.culled[p]) continue;
      for (const MergedUse& u : uses[p])
        if (u.reads && !u.writes && writers[u.image].empty() && !images[u.image].imported)
          return makeError(ErrorCode::InvalidGraph, "pass '" + passes[p].name + "' reads image '" + images[u.image].name +
                                                        "' that no pass writes");
    }
    return {};
  }

  // Execution order: Kahn's algorithm, ties broken by declaration order.
  Result<void> orderPasses() {
    std::vector<uint32_t> indegree(nPasses, 0);
    std::vector<std::vector<uint32_t>> users(nPasses);
    for (uint32_t p = 0; p < nPasses; ++p) {
      if (plan.culled[p]) continue;
      for (uint32_t d : deps[p]) {
        ++indegree[p];
        users[d].push_back(p);
      }
    }
    std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> ready;
    uint32_t live = 0;
    for (uint32_t p = 0; p < nPasses; ++p)
      if (!plan.culled[p]) {
        ++live;
        if (indegree[p] == 0) ready.push(p);
      }
    while (!ready.empty()) {
      const uint32_t p = ready.top();
      ready.pop();
      plan.order.push_back(p);
      for (uint32_t u : users[p])
        if (--indegree[u] == 0) ready.push(u);
    }
    if (plan.order.size() != live) {
      std::string names;
      for (uint32_t p = 0; p < nPasses; ++p)
        if (!plan.culled[p] && indegree[p] > 0) names += (names.empty() ? "" : ", ") + passes[p].name;
      return makeError(ErrorCode::InvalidGraph, "the passes form a dependency cycle: " + names);
    }
    return {};
  }

  // Lifetimes (first and last slot of each image) and the usage flags its accesses need.
  Result<void> lifetimesAndUsage() {
    for (uint32_t slot = 0; slot < plan.order.size(); ++slot)
      for (const MergedUse& u : uses[plan.order[slot]]) {
        Lifetime& lt = plan.lifetimes[u.image];
        lt.first = std::min(lt.first, slot);
        lt.last = std::max(lt.last, slot);
      }
    for (uint32_t p = 0; p < nPasses; ++p)
      for (const ImageUse& u : passes[p].uses) plan.usage[u.image.index] |= accessInfo(u.access).usage;
    for (uint32_t i = 0; i < nImages; ++i) {
      if (images[i].output) plan.usage[i] |= VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
      if (images[i].imported && (plan.usage[i] & ~images[i].import.usage) && images[i].import.usage != 0)
        return makeError(ErrorCode::InvalidGraph, "imported image '" + images[i].name +
                                                      "' lacks a usage flag that its accesses need");
    }
    return {};
  }

  // Placement of transients: largest first, lowest offset that collides with no image whose
  // lifetime overlaps, within a block of the same memory-type set.
  void placeTransients(const std::function<MemoryNeeds(uint32_t)>& needs, const PlanOptions& options) {
    std::vector<uint32_t> transients;
    std::vector<MemoryNeeds> need(nImages);
    for (uint32_t i = 0; i < nImages; ++i) {
      if (images[i].imported || !plan.lifetimes[i].used()) continue;
      need[i] = needs(i);
      if (images[i].output) continue;
      transients.push_back(i);
      plan.unaliasedBytes += need[i].size;
    }
    std::stable_sort(transients.begin(), transients.end(), [&](uint32_t a, uint32_t b) { return need[a].size > need[b].size; });
    std::vector<uint32_t> placed;
    for (uint32_t i : transients) {
      int block = -1;
      for (size_t b = 0; b < plan.blocks.size(); ++b)
        if (plan.blocks[b].memoryTypeBits == need[i].memoryTypeBits) block = static_cast<int>(b);
      if (block < 0 || !options.aliasing) {
        plan.blocks.push_back(MemoryBlock{0, need[i].memoryTypeBits});
        block = static_cast<int>(plan.blocks.size() - 1);
      }
      // Candidate offsets: 0 and the end of every conflicting range.
      std::vector<std::pair<VkDeviceSize, VkDeviceSize>> busy;
      for (uint32_t j : placed) {
        if (plan.placements[j].block != block) continue;
        const Lifetime &a = plan.lifetimes[i], &b = plan.lifetimes[j];
        if (a.first <= b.last && b.first <= a.last)
          busy.emplace_back(plan.placements[j].offset, plan.placements[j].offset + plan.placements[j].size);
      }
      std::vector<VkDeviceSize> candidates{0};
      for (auto& r : busy) candidates.push_back(alignUp(r.second, need[i].alignment));
      std::sort(candidates.begin(), candidates.end());
      VkDeviceSize offset = 0;
      for (VkDeviceSize c : candidates) {
        bool fits = true;
        for (auto& r : busy)
          if (c < r.second && r.first < c + need[i].size) { fits = false; break; }
        if (fits) { offset = c; break; }
      }
      plan.placements[i] = Placement{block, offset, need[i].size};
      plan.blocks[block].size = std::max(plan.blocks[block].size, offset + need[i].size);
      placed.push_back(i);
    }
    for (const MemoryBlock& b : plan.blocks) plan.transientBytes += b.size;
  }

  // Barriers before each pass, from the access table and each image's synchronization state.
  // Per image, the stages and writes of its last use in the order: the first use of an image
  // (or of memory it aliases) in the next recording must wait for them.
  // The writes count wherever they are in the lifetime, not only in its last use: a reader
  // need not read every texel a writer wrote (a region dispatch, a tile that nothing
  // reads), and the texels it leaves alone were last touched by that write.
  void lastUses(std::vector<VkPipelineStageFlags2>& lastStages, std::vector<VkAccessFlags2>& lastWriteAccess) const {
    for (uint32_t slot = 0; slot < plan.order.size(); ++slot)
      for (const MergedUse& u : uses[plan.order[slot]]) {
        const bool last = plan.lifetimes[u.image].last == slot;
        if (last || u.writes) lastStages[u.image] |= u.stages;
        if (u.writes) lastWriteAccess[u.image] |= u.access & (VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                                                            VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT);
      }
  }

  // The barrier before pass `p`'s use `u`, if one is needed (`emit`); marks the image touched.
  Result<void> barrierFor(uint32_t p, const MergedUse& u, const std::vector<VkPipelineStageFlags2>& lastStages,
                          const std::vector<VkAccessFlags2>& lastWriteAccess, PlannedBarrier& b, bool& emit) {
    const ImageDecl& img = images[u.image];
    SyncState& s = state[u.image];
    b.image = u.image;
    b.dstStages = u.stages;
    b.dstAccess = u.access;
    b.newLayout = u.layout;
    if (!s.touched) {
      s.touched = true;
      if (img.imported) {
        b.oldLayout = img.import.initial.layout;
        b.srcStages = img.import.initial.stages;
        b.srcAccess = img.import.initial.access;
        emit = true;
      } else {
        // Contents from before this recording are never needed: discard them, but order
        // after the previous recording's (or an alias's) last use of the same memory.
        if (u.reads && !u.writes)
          return makeError(ErrorCode::InvalidGraph, "image '" + img.name + "' is read by pass '" + passes[p].name +
                                                        "' before any pass writes it");
        b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        for (uint32_t j = 0; j < nImages; ++j)
          if (j == u.image || plan.aliases(j, u.image)) {
            b.srcStages |= lastStages[j];
            b.srcAccess |= lastWriteAccess[j];
          }
        if (img.output) {
          b.srcStages |= img.outputState.stages;
          b.srcAccess |= img.outputState.access & (VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT |
                                                   VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT);
        }
        emit = true;
      }
    } else if (s.layout != u.layout || u.writes) {
      b.oldLayout = s.layout;
      b.srcStages = s.writeStages | s.readStages;
      b.srcAccess = s.writeAccess;
      emit = true;
    } else if (s.writeStages && ((u.stages & ~s.visibleStages) || (u.access & ~s.visibleAccess))) {
      b.oldLayout = s.layout;
      b.srcStages = s.writeStages;
      b.srcAccess = s.writeAccess;
      emit = true;
    }
    return {};
  }

  // The synchronization state after use `u` (with or without a barrier `b` before it).
  static void advance(SyncState& s, const MergedUse& u, bool emit, const PlannedBarrier& b) {
    const bool transition = emit && b.oldLayout != b.newLayout;
    if (u.writes) {
      s.writeStages = u.stages;
      s.writeAccess = u.access;
      s.visibleStages = 0;
      s.visibleAccess = 0;
      s.readStages = 0;
    } else {
      if (transition) {
        // The layout transition is a write that happens before u.stages.
        s.writeStages = u.stages;
        s.writeAccess = 0;
        s.visibleStages = u.stages;
        s.visibleAccess = u.access;
        s.readStages = u.stages;
      } else {
        if (emit) {
          s.visibleStages |= u.stages;
          s.visibleAccess |= u.access;
        }
        s.readStages |= u.stages;
      }
    }
    s.layout = u.layout;
  }

  // Barriers before each pass, from the access table and each image's synchronization state.
  Result<void> barriers() {
    std::vector<VkPipelineStageFlags2> lastStages(nImages, 0);
    std::vector<VkAccessFlags2> lastWriteAccess(nImages, 0);
    lastUses(lastStages, lastWriteAccess);
    plan.barriers.resize(plan.order.size());
    for (uint32_t slot = 0; slot < plan.order.size(); ++slot) {
      const uint32_t p = plan.order[slot];
      for (const MergedUse& u : uses[p]) {
        PlannedBarrier b;
        bool emit = false;
        AR_TRY(barrierFor(p, u, lastStages, lastWriteAccess, b, emit));
        if (emit) {
          if (b.srcStages == 0) b.srcStages = VK_PIPELINE_STAGE_2_NONE;
          plan.barriers[slot].push_back(b);
        }
        advance(state[u.image], u, emit, b);
      }
    }
    return {};
  }

  // Leave imported and output images in their promised state.
  void finalBarriers() {
    for (uint32_t i = 0; i < nImages; ++i) {
      const ImageDecl& img = images[i];
      if (!(img.imported || img.output) || !state[i].touched) continue;
      const ExternalState& fin = img.imported ? img.import.final : img.outputState;
      PlannedBarrier b;
      b.image = i;
      b.srcStages = state[i].writeStages | state[i].readStages;
      b.srcAccess = state[i].writeAccess;
      b.dstStages = fin.stages;
      b.dstAccess = fin.access;
      b.oldLayout = state[i].layout;
      b.newLayout = fin.layout == VK_IMAGE_LAYOUT_UNDEFINED ? state[i].layout : fin.layout;
      plan.finalBarriers.push_back(b);
    }
  }
};

} // namespace

Result<GraphPlan> planGraph(const RenderGraph& g, const std::function<MemoryNeeds(uint32_t)>& needs,
                            const PlanOptions& options) {
  Planner planner(g);
  AR_TRY(planner.mergeAll());
  planner.dependencies();
  planner.cull();
  AR_TRY(planner.checkReadsAreProduced());
  AR_TRY(planner.orderPasses());
  AR_TRY(planner.lifetimesAndUsage());
  planner.placeTransients(needs, options);
  AR_TRY(planner.barriers());
  planner.finalBarriers();
  return std::move(planner.plan);
}

} // namespace ar
