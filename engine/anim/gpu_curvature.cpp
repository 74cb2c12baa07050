#include "engine/anim/gpu_curvature.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <system_error>
#include <utility>
#include <vector>

#include "engine/anim/gpu_deform.hpp"
#include "engine/mesh/mesh_repair.hpp"
#include "engine/mesh/parallel.hpp"
#include "engine/vk/transfer.hpp"

// Assigns the value of a Result expression or returns its error.
#define AR_GPU_ASSIGN(lhs, expr)        \
  do {                                  \
    auto ar_a_ = (expr);                \
    if (!ar_a_) return ar_a_.error();   \
    lhs = std::move(*ar_a_);            \
  } while (0)

namespace ar {

namespace {

constexpr uint32_t kGroup = 128;
constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

Result<void> checkRange(const VulkanContext& ctx, VkDeviceSize bytes) {
  if (bytes > ctx.properties().limits.maxStorageBufferRange)
    return makeError(ErrorCode::OutOfMemory, "mesh too large for the GPU curvature pass: a buffer of " +
                                                 std::to_string(bytes) + " bytes exceeds the device's storage buffer range of " +
                                                 std::to_string(ctx.properties().limits.maxStorageBufferRange));
  return {};
}

template <typename Container>  // std::vector or detail::ScratchVector
Result<Buffer> upload(const VulkanContext& ctx, const Container& data, VkBufferUsageFlags usage) {
  using T = typename Container::value_type;
  AR_TRY(checkRange(ctx, data.size() * sizeof(T)));
  if (data.empty()) {
    const T zero{};
    return createBufferWithData(ctx, &zero, sizeof(T), usage);
  }
  return createBufferWithData(ctx, data.data(), data.size() * sizeof(T), usage);
}

Result<Buffer> deviceBuffer(const VulkanContext& ctx, VkDeviceSize bytes, VkBufferUsageFlags usage) {
  AR_TRY(checkRange(ctx, bytes));
  return Buffer::create(ctx, std::max<VkDeviceSize>(bytes, 16), usage, MemoryUsage::DeviceLocal);
}


// The rest pose's neighbour sets of every level, nested, as one list per welded vertex.
// computeMultiScaleNormals reaches q at level i when an edge path p → q exists whose vertices
// (p excepted) all lie within 2.5·s_i of p. So q belongs to level i iff its bottleneck
// distance b(q) = min over paths of the max |x − p|² along the path is below (2.5 s_i)²: a
// Dijkstra with max instead of + finds b, and sorting by b makes every level's set a prefix.
struct Neighbourhoods {
  std::vector<uint32_t> offsets, levelEnds, list;
};
Neighbourhoods findNeighbourhoods(const WeldedMesh& w, const std::vector<double>& reach2) {
  const size_t nv = w.vertexCount();
  const size_t L = reach2.size();
  const double outer = reach2.back();
  std::vector<std::vector<uint32_t>> lists(nv);
  std::vector<std::vector<uint32_t>> ends(nv);
  unsigned threads = detail::resolveThreadCount(0, nv, 256);
  // parallelRanges: one distance array per thread, not per chunk.
  detail::parallelRanges(nv, threads, [&](unsigned, size_t begin, size_t end) {
    std::vector<double> best(nv, -1.0);
    std::vector<uint32_t> touched;
    std::vector<std::pair<double, uint32_t>> heap, done;
    auto cmp = [](const std::pair<double, uint32_t>& a, const std::pair<double, uint32_t>& b) { return a > b; };
    for (size_t p = begin; p < end; ++p) {
      const glm::dvec3 pp = w.positions[p];
      heap.clear();
      done.clear();
      touched.clear();
      heap.push_back({0.0, uint32_t(p)});
      best[p] = 0.0;
      touched.push_back(uint32_t(p));
      while (!heap.empty()) {
        std::pop_heap(heap.begin(), heap.end(), cmp);
        auto [b, q] = heap.back();
        heap.pop_back();
        if (b > best[q]) continue;
        done.push_back({b, q});
        best[q] = -2.0 - b;  // settled marker (never improved again)
        for (uint32_t k = w.neighbourOffsets[q]; k < w.neighbourOffsets[q + 1]; ++k) {
          uint32_t r = w.neighbours[k];
          if (best[r] <= -2.0) continue;
          glm::dvec3 d = w.positions[r] - pp;
          double d2 = glm::dot(d, d);
          if (d2 >= outer) continue;
          double nb = std::max(b, d2);
          if (best[r] < 0.0 || nb < best[r]) {
            if (best[r] < 0.0) touched.push_back(r);
            best[r] = nb;
            heap.push_back({nb, r});
            std::push_heap(heap.begin(), heap.end(), cmp);
          }
        }
      }
      for (uint32_t t : touched) best[t] = -1.0;
      // `done` is in ascending b (Dijkstra order); ties keep the settle order.
      auto& out = lists[p];
      out.reserve(done.size());
      for (auto& e : done) out.push_back(e.second);
      auto& le = ends[p];
      le.resize(L);
      size_t j = 0;
      for (size_t l = 0; l < L; ++l) {
        while (j < done.size() && done[j].first < reach2[l]) ++j;
        le[l] = uint32_t(j);
      }
    }
  });
  Neighbourhoods n;
  n.offsets.resize(nv + 1, 0);
  n.levelEnds.resize(nv * L);
  size_t total = 0;
  for (size_t p = 0; p < nv; ++p) total += lists[p].size();
  n.list.reserve(total);
  for (size_t p = 0; p < nv; ++p) {
    n.offsets[p] = uint32_t(n.list.size());
    for (size_t l = 0; l < L; ++l) n.levelEnds[p * L + l] = uint32_t(n.list.size() + ends[p][l]);
    n.list.insert(n.list.end(), lists[p].begin(), lists[p].end());
  }
  n.offsets[nv] = uint32_t(n.list.size());
  return n;
}

struct LevelsPush {
  uint32_t count, levels, pad0, pad1;
  float invS2[16];
};

} // namespace

GpuCurvature::~GpuCurvature() = default;

float GpuCurvature::levelWidth(int level) const {
  if (level <= 0 || size_t(level) >= widths_.size() + 1) return 0.0f;
  return widths_[size_t(level) - 1];
}

Result<std::unique_ptr<GpuCurvature>> GpuCurvature::create(const VulkanContext& ctx, const Mesh& rest,
                                                           const GpuCurvatureOptions& options) {
  try {
    if (options.framesInFlight < 1 || options.framesInFlight > 8)
      return makeError(ErrorCode::InvalidArgument, "framesInFlight must be in [1, 8]");
    if (options.normalLevels < 0 || options.normalLevels > 16)
      return makeError(ErrorCode::InvalidArgument, "normal levels = " + std::to_string(options.normalLevels) +
                                                       " is outside [0, 16]");
    if (rest.indices.empty()) return makeError(ErrorCode::InvalidMesh, "mesh '" + rest.name + "' has no triangles");
    auto built = buildWeldedMesh(rest);
    if (!built) return built.error();
    const WeldedMesh& w = *built;
    if (rest.positions.size() >= (1u << 28) || w.triangles.size() >= (1u << 30))
      return makeError(ErrorCode::InvalidMesh, "mesh too large for the GPU curvature pass");

    std::unique_ptr<GpuCurvature> g(new GpuCurvature(ctx));
    g->splitCount_ = uint32_t(rest.positions.size());
    g->weldedCount_ = uint32_t(w.vertexCount());
    g->faceCount_ = uint32_t(w.triangleCount());
    g->framesInFlight_ = options.framesInFlight;
    const uint32_t ns = g->splitCount_, nv = g->weldedCount_, nf = g->faceCount_;
    const uint32_t L = uint32_t(options.normalLevels);

    // The CSR slot of every corner: corner c = 3f + j sits at position slot[c] of `corners`.
    std::vector<uint32_t> slot(w.corners.size());
    for (size_t k = 0; k < w.corners.size(); ++k) slot[w.corners[k]] = uint32_t(k);
    AR_GPU_ASSIGN(g->vertexOf_, upload(ctx, w.vertexOf, kStorage));
    AR_GPU_ASSIGN(g->representative_, upload(ctx, w.representative, kStorage));
    // Per face (i0, i1, i2, slot0) and (slot1, slot2).
    std::vector<glm::uvec4> faceTri(nf);
    std::vector<glm::uvec2> faceSlot(nf);
    for (size_t f = 0; f < nf; ++f) {
      faceTri[f] = glm::uvec4(w.triangles[3 * f], w.triangles[3 * f + 1], w.triangles[3 * f + 2], slot[3 * f]);
      faceSlot[f] = glm::uvec2(slot[3 * f + 1], slot[3 * f + 2]);
    }
    AR_GPU_ASSIGN(g->triangles_, upload(ctx, faceTri, kStorage));
    AR_GPU_ASSIGN(g->cornerOffsets_, upload(ctx, w.cornerOffsets, kStorage));
    AR_GPU_ASSIGN(g->slots_, upload(ctx, faceSlot, kStorage));
    AR_GPU_ASSIGN(g->indices_, upload(ctx, rest.indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT | kStorage));

    AR_GPU_ASSIGN(g->wpos_, deviceBuffer(ctx, VkDeviceSize(nv) * 16, kStorage));
    AR_GPU_ASSIGN(g->wnrm_, deviceBuffer(ctx, VkDeviceSize(nv) * 16, kStorage));
    // Per-corner terms, one float buffer per component (3 × faces floats each): the normal
    // terms use 0-2, the tensor terms 0-3 after them, the raw areas 4 (with normal levels only).
    // One vec4 per corner; bound as two ranges when the buffer exceeds maxStorageBufferRange.
    {
      const VkDeviceSize bytes = VkDeviceSize(nf) * 48, limit = ctx.properties().limits.maxStorageBufferRange;
      const VkDeviceSize align = std::max<VkDeviceSize>(16, ctx.properties().limits.minStorageBufferOffsetAlignment);
      const VkDeviceSize first = options.maxCornerBindingBytes ? std::min<VkDeviceSize>(options.maxCornerBindingBytes, limit) : limit;
      const VkDeviceSize lo = bytes <= first ? bytes : std::max(first / align * align, align);
      if (bytes - lo > limit) return makeError(ErrorCode::OutOfMemory, "mesh too large for the GPU curvature pass");
      auto b = Buffer::create(ctx, std::max<VkDeviceSize>(bytes, 16), kStorage, MemoryUsage::DeviceLocal);
      if (!b) return b.error();
      g->corner_[0] = std::move(*b);
      g->cornerSplit_ = uint32_t(lo / 16);
      g->cornerLoBytes_ = std::max<VkDeviceSize>(lo, 16);
    }
    AR_GPU_ASSIGN(g->corner_[4], deviceBuffer(ctx, L > 0 ? VkDeviceSize(nf) * 12 : 16, kStorage));
    AR_GPU_ASSIGN(g->resA_, deviceBuffer(ctx, VkDeviceSize(nv) * 16, kStorage));
    AR_GPU_ASSIGN(g->resB_, deviceBuffer(ctx, VkDeviceSize(nv) * 8, kStorage));
    const VkBufferUsageFlags outUsage = kStorage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                                        VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    AR_GPU_ASSIGN(g->vertices_, deviceBuffer(ctx, VkDeviceSize(ns) * 32, outUsage));
    AR_GPU_ASSIGN(g->curvatures_, deviceBuffer(ctx, options.curvatureBuffer ? VkDeviceSize(ns) * 8 : 16, outUsage));

    if (L > 0) {
      double fs = rest.featureSize > 0.0f ? double(rest.featureSize) : medianWeldedEdgeLength(w);
      if (options.featureSize > 0.0f) fs = options.featureSize;
      if (!(fs > 0.0)) return makeError(ErrorCode::InvalidMesh, "no feature size for the multi-scale normals");
      std::vector<double> reach2;
      double s = 0.4 * fs;
      for (uint32_t l = 0; l < L; ++l, s *= std::sqrt(2.0)) {
        g->widths_.push_back(float(s));
        g->invS2_.push_back(float(1.0 / (s * s)));
        reach2.push_back(6.25 * s * s);
      }
      Neighbourhoods nb = findNeighbourhoods(w, reach2);
      AR_GPU_ASSIGN(g->nbOffsets_, upload(ctx, nb.offsets, kStorage));
      AR_GPU_ASSIGN(g->nbLevelEnds_, upload(ctx, nb.levelEnds, kStorage));
      AR_GPU_ASSIGN(g->neighbours_, upload(ctx, nb.list, kStorage));
      AR_GPU_ASSIGN(g->weldedLevels_, deviceBuffer(ctx, VkDeviceSize(nv) * L * 16, kStorage));
      AR_GPU_ASSIGN(g->levels_, deviceBuffer(ctx, VkDeviceSize(ns) * (L + 1) * 12, outUsage));
      g->levelCount_ = L + 1;
    } else {
      AR_GPU_ASSIGN(g->weldedLevels_, deviceBuffer(ctx, 16, kStorage));
      AR_GPU_ASSIGN(g->levels_, deviceBuffer(ctx, 16, outUsage));
    }

    const std::vector<VkDescriptorType> sb(12, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
    auto kernel = [&](const char* name, uint32_t bindings, uint32_t push, std::span<const SpecConstant> spec = {}) {
      return ComputeKernel::create(ctx, name, std::span(sb.data(), bindings), push, spec);
    };
    AR_GPU_ASSIGN(g->gather_, kernel("curvature_gather_positions.comp", 5, 12));
    const uint32_t splitCorners = g->corner_[0].size() > g->cornerLoBytes_ ? 1u : 0u;
    const SpecConstant areas[2] = {{0, L > 0 ? 1u : 0u}, {1, splitCorners}};
    AR_GPU_ASSIGN(g->faceNormals_, kernel("curvature_face_normals.comp", 5, 8, areas));
    AR_GPU_ASSIGN(g->normals_, kernel("curvature_vertex_normals.comp", 4, 8, areas));
    AR_GPU_ASSIGN(g->faces_, kernel("curvature_face_tensor.comp", 7, 8, areas));
    AR_GPU_ASSIGN(g->tensor_, kernel("curvature_vertex_tensor.comp", 7, 8, areas));
    const SpecConstant spec[2] = {{0, options.curvatureBuffer ? 1u : 0u}, {1, L}};
    AR_GPU_ASSIGN(g->write_, kernel("curvature_write_vertices.comp", 7, 4, spec));
    if (L > 0) AR_GPU_ASSIGN(g->levelsKernel_, kernel("curvature_normal_levels.comp", 7, sizeof(LevelsPush)));

    for (uint32_t i = 0; i < options.framesInFlight; ++i) {
      VkDescriptorSet set;
      AR_GPU_ASSIGN(set, g->gather_.allocateSet(g->descriptors_));
      g->gather_.writeBuffer(set, 1, g->vertexOf_.handle());
      g->gather_.writeBuffer(set, 2, g->representative_.handle());
      g->gather_.writeBuffer(set, 3, g->wpos_.handle());
      g->gather_.writeBuffer(set, 4, g->vertices_.handle());
      g->gatherSets_.push_back(set);
    }
    AR_GPU_ASSIGN(g->faceNormalsSet_, g->faceNormals_.allocateSet(g->descriptors_));
    g->faceNormals_.writeBuffer(g->faceNormalsSet_, 0, g->wpos_.handle());
    g->faceNormals_.writeBuffer(g->faceNormalsSet_, 1, g->triangles_.handle());
    g->faceNormals_.writeBuffer(g->faceNormalsSet_, 2, g->slots_.handle());
    auto bindCorners = [&](const ComputeKernel& k, VkDescriptorSet set, uint32_t binding) {
      k.writeBuffer(set, binding, g->corner_[0].handle(), 0, g->cornerLoBytes_);
      const VkDeviceSize hi = g->corner_[0].size() > g->cornerLoBytes_ ? g->cornerLoBytes_ : 0;
      k.writeBuffer(set, binding + 1, g->corner_[0].handle(), hi, hi ? VK_WHOLE_SIZE : 16);
    };
    bindCorners(g->faceNormals_, g->faceNormalsSet_, 3);
    AR_GPU_ASSIGN(g->normalsSet_, g->normals_.allocateSet(g->descriptors_));
    g->normals_.writeBuffer(g->normalsSet_, 0, g->cornerOffsets_.handle());
    bindCorners(g->normals_, g->normalsSet_, 1);
    g->normals_.writeBuffer(g->normalsSet_, 3, g->wnrm_.handle());
    AR_GPU_ASSIGN(g->facesSet_, g->faces_.allocateSet(g->descriptors_));
    g->faces_.writeBuffer(g->facesSet_, 0, g->wpos_.handle());
    g->faces_.writeBuffer(g->facesSet_, 1, g->wnrm_.handle());
    g->faces_.writeBuffer(g->facesSet_, 2, g->triangles_.handle());
    g->faces_.writeBuffer(g->facesSet_, 3, g->slots_.handle());
    bindCorners(g->faces_, g->facesSet_, 4);
    g->faces_.writeBuffer(g->facesSet_, 6, g->corner_[4].handle());
    AR_GPU_ASSIGN(g->tensorSet_, g->tensor_.allocateSet(g->descriptors_));
    g->tensor_.writeBuffer(g->tensorSet_, 0, g->wnrm_.handle());
    g->tensor_.writeBuffer(g->tensorSet_, 1, g->cornerOffsets_.handle());
    bindCorners(g->tensor_, g->tensorSet_, 2);
    g->tensor_.writeBuffer(g->tensorSet_, 4, g->corner_[4].handle());
    g->tensor_.writeBuffer(g->tensorSet_, 5, g->resA_.handle());
    g->tensor_.writeBuffer(g->tensorSet_, 6, g->resB_.handle());
    if (L > 0) {
      AR_GPU_ASSIGN(g->levelsSet_, g->levelsKernel_.allocateSet(g->descriptors_));
      g->levelsKernel_.writeBuffer(g->levelsSet_, 0, g->wpos_.handle());
      g->levelsKernel_.writeBuffer(g->levelsSet_, 1, g->resA_.handle());
      g->levelsKernel_.writeBuffer(g->levelsSet_, 2, g->resB_.handle());
      g->levelsKernel_.writeBuffer(g->levelsSet_, 3, g->nbOffsets_.handle());
      g->levelsKernel_.writeBuffer(g->levelsSet_, 4, g->nbLevelEnds_.handle());
      g->levelsKernel_.writeBuffer(g->levelsSet_, 5, g->neighbours_.handle());
      g->levelsKernel_.writeBuffer(g->levelsSet_, 6, g->weldedLevels_.handle());
    }
    AR_GPU_ASSIGN(g->writeSet_, g->write_.allocateSet(g->descriptors_));
    g->write_.writeBuffer(g->writeSet_, 0, g->vertexOf_.handle());
    g->write_.writeBuffer(g->writeSet_, 1, g->resA_.handle());
    g->write_.writeBuffer(g->writeSet_, 2, g->resB_.handle());
    g->write_.writeBuffer(g->writeSet_, 3, g->vertices_.handle());
    g->write_.writeBuffer(g->writeSet_, 4, g->curvatures_.handle());
    g->write_.writeBuffer(g->writeSet_, 5, g->weldedLevels_.handle());
    g->write_.writeBuffer(g->writeSet_, 6, g->levels_.handle());
    return g;
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while preparing the GPU curvature pass");
  } catch (const std::system_error& e) {
    return makeError(ErrorCode::Internal, std::string("could not start worker threads: ") + e.what());
  }
}

Result<void> GpuCurvature::record(VkCommandBuffer cmd, const PositionSource& src) {
  if (src.buffer == VK_NULL_HANDLE) return makeError(ErrorCode::InvalidArgument, "position source has no buffer");
  if (src.format != VK_FORMAT_R32G32B32_SFLOAT)
    return makeError(ErrorCode::InvalidArgument, "position source format must be VK_FORMAT_R32G32B32_SFLOAT");
  if (src.offset % 4 != 0 || src.stride % 4 != 0 || src.stride < 12)
    return makeError(ErrorCode::InvalidArgument, "position source offset and stride must be multiples of 4, stride >= 12");
  const VkDeviceSize align = std::max<VkDeviceSize>(4, ctx_->properties().limits.minStorageBufferOffsetAlignment);
  const VkDeviceSize bound = src.offset / align * align;
  const VkDeviceSize range = (src.offset - bound) + VkDeviceSize(splitCount_ - 1) * src.stride + 12;
  if (range > ctx_->properties().limits.maxStorageBufferRange)
    return makeError(ErrorCode::InvalidArgument, "position source spans more than the device's storage buffer range");
  const VkDescriptorSet set = gatherSets_[frame_++ % framesInFlight_];
  gather_.writeBuffer(set, 0, src.buffer, bound, range);

  uint32_t stamp = timestampFirst_;
  auto timestamp = [&] {
    if (timestampPool_)
      ctx_->vk().vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, timestampPool_, stamp++);
  };
  if (timestampPool_) ctx_->vk().vkCmdResetQueryPool(cmd, timestampPool_, timestampFirst_, kTimestampCount);
  detail::computeWriteAfterReadBarrier(*ctx_, cmd);
  timestamp();
  const uint32_t gp[3] = {splitCount_, uint32_t((src.offset - bound) / 4), uint32_t(src.stride / 4)};
  gather_.dispatch(cmd, set, gp, sizeof(gp), groupCount(splitCount_, kGroup), 1);
  detail::computeToComputeBarrier(*ctx_, cmd);
  timestamp();
  const uint32_t facePush[2] = {faceCount_, cornerSplit_}, vertexPush[2] = {weldedCount_, cornerSplit_};
  faceNormals_.dispatch(cmd, faceNormalsSet_, facePush, 8, groupCount(faceCount_, kGroup), 1);
  detail::computeToComputeBarrier(*ctx_, cmd);
  timestamp();
  normals_.dispatch(cmd, normalsSet_, vertexPush, 8, groupCount(weldedCount_, kGroup), 1);
  detail::computeToComputeBarrier(*ctx_, cmd);
  timestamp();
  faces_.dispatch(cmd, facesSet_, facePush, 8, groupCount(faceCount_, kGroup), 1);
  detail::computeToComputeBarrier(*ctx_, cmd);
  timestamp();
  tensor_.dispatch(cmd, tensorSet_, vertexPush, 8, groupCount(weldedCount_, kGroup), 1);
  detail::computeToComputeBarrier(*ctx_, cmd);
  timestamp();
  if (levelCount_ > 0) {
    LevelsPush lp{};
    lp.count = weldedCount_;
    lp.levels = levelCount_ - 1;
    for (size_t l = 0; l < invS2_.size(); ++l) lp.invS2[l] = invS2_[l];
    levelsKernel_.dispatch(cmd, levelsSet_, &lp, sizeof(lp), groupCount(weldedCount_, kGroup), 1);
    detail::computeToComputeBarrier(*ctx_, cmd);
  }
  timestamp();
  write_.dispatch(cmd, writeSet_, &splitCount_, 4, groupCount(splitCount_, kGroup), 1);
  detail::computeToConsumersBarrier(*ctx_, cmd);
  timestamp();
  return {};
}

} // namespace ar
