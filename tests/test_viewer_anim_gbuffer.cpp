// The viewer's animated G-buffer (tools/viewer/animated_gbuffer.hpp) driven as ar-view drives
// it: the validated test device handed over as the host's, AnimatedGBuffer::record and
// arRecordView (AR_GBUFFER_HOST) in command buffers the test submits itself, results read
// back through a staging-buffer copy recorded in the same command buffer.
//  (a) the raster covers the mesh's projection and nothing else, the background is cleared
//      to 0, and the curvature image holds the deformer's curvatures: per vertex the
//      deformer equals the double CPU estimator on the same positions and rest topology, and
//      at visible vertices the pixel's (k1, k2) lies in the range of its neighbourhood;
//  (b) two times of the animation give different images;
//  (c) several frames in a row with two frames in flight raise no validation message.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "apparent_relief/apparent_relief.h"
#include "engine/anim/frame_curvature.hpp"
#include "engine/mesh/prepare.hpp"
#include "engine/scene/camera.hpp"
#include "engine/vk/resources.hpp"
#include "engine/vk/transfer.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tools/viewer/animated_gbuffer.hpp"

namespace ar::test {
namespace {

constexpr uint32_t W = 160, H = 128;
constexpr float kPoison = -12345.0f;  // what every output holds before the GPU run
constexpr VkFormat kTwoChannels = VK_FORMAT_R32G32_SFLOAT;

std::string animPath() { return std::string(AR_SHARED_DATA_DIR) + "/gltf/bulge_morph.glb"; }

struct ModuleErrors {
  std::vector<std::string> errors;
  static void callback(ArMessageSeverity s, const char* text, void* ud) {
    if (s >= AR_MESSAGE_SEVERITY_ERROR) static_cast<ModuleErrors*>(ud)->errors.emplace_back(text);
  }
};

// What one frame left in the images, read back after its fence.
struct FrameResult {
  std::vector<float> curvature;  // G-buffer (k1, k2, depth, m), RGBA32F
  std::vector<float> s;          // AR_OUTPUT_S (x, y)
  std::vector<float> smoothed;   // AR_OUTPUT_SMOOTHED_CURVATURE (k1*, k2*)
};

class ViewerAnimGBufferTest : public GpuTest {
protected:
  void SetUp() override {
    GpuTest::SetUp();
    if (HasFatalFailure()) return;
    ArContextCreateInfo ci = AR_CONTEXT_CREATE_INFO_INIT;
    ci.instance = ctx().instance();
    ci.physicalDevice = ctx().physicalDevice();
    ci.device = ctx().device();
    ci.queueFamilyIndex = ctx().queueFamilyIndex();
    ci.getInstanceProcAddr = vkGetInstanceProcAddr;
    ci.getDeviceProcAddr =
        reinterpret_cast<PFN_vkGetDeviceProcAddr>(vkGetInstanceProcAddr(ctx().instance(), "vkGetDeviceProcAddr"));
    ci.messageCallback = ModuleErrors::callback;
    ci.messageUserData = &errors_;
    ASSERT_EQ(arCreateContext(&ci, &context_), AR_SUCCESS) << arGetLastError(nullptr);
  }
  void TearDown() override {
    if (ctx_) ctx().vk().vkDeviceWaitIdle(ctx().device());
    arDestroyView(view_);  // it refers to anim_->mesh()
    anim_.reset();
    arDestroyContext(context_);
    for (const auto& e : errors_.errors) ADD_FAILURE() << "module error: " << e;
    GpuTest::TearDown();
  }

  void createAnim(uint32_t framesInFlight) {
    arview::DeviceRefs refs{ctx().instance(), ctx().physicalDevice(), ctx().device(), ctx().queueFamilyIndex(),
                            vkGetInstanceProcAddr};
    auto a = arview::AnimatedGBuffer::create(context_, refs, animPath(), framesInFlight);
    ASSERT_TRUE(a.ok()) << a.error().describe();
    anim_ = std::move(*a);
    AR_ASSERT_OK(anim_->resize(W, H));
    ASSERT_FALSE(anim_->animations().empty()) << animPath() << " has no animation";

    ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
    vi.width = W;
    vi.height = H;
    vi.gbufferSource = AR_GBUFFER_HOST;
    vi.mesh = anim_->mesh();  // the automatic α of the rest pose
    vi.outputs = 1u << AR_OUTPUT_S | 1u << AR_OUTPUT_SMOOTHED_CURVATURE;
    vi.maxFramesInFlight = framesInFlight;
    ASSERT_EQ(arCreateView(context_, &vi, &view_), AR_SUCCESS) << arGetLastError(context_);

    // The camera frames the rest pose's bounds.
    ArMeshInfo info{};
    info.structSize = sizeof info;
    ASSERT_EQ(arGetMeshInfo(anim_->mesh(), &info), AR_SUCCESS);
    const glm::vec3 lo = glm::make_vec3(info.boundsMin), hi = glm::make_vec3(info.boundsMax);
    OrbitParams o;
    o.azimuthDeg = 25.0f;
    o.elevationDeg = 20.0f;
    auto cam = orbitCamera(0.5f * (lo + hi), 0.5f * glm::length(hi - lo), float(W) / float(H), o);
    AR_ASSERT_OK(cam);
    camera_ = *cam;
    radius_ = 0.5f * glm::length(hi - lo);

    for (auto* img : {&s_, &smoothed_}) {
      auto r = DeviceImage::create(ctx(), {kTwoChannels, W, H,
                                           VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                               VK_IMAGE_USAGE_SAMPLED_BIT});
      AR_ASSERT_OK(r);
      *img = std::move(*r);
    }
  }

  // Fills the output images (and, with `gbuffer`, the G-buffer images) with kPoison; they are
  // left in TRANSFER_DST_OPTIMAL after the clear, which the next recordings start from.
  void poison(bool gbuffer) {
    auto clear = [&](VkCommandBuffer cmd, VkImage image) {
      VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
      b.dstStageMask = VK_PIPELINE_STAGE_2_CLEAR_BIT;
      b.dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
      b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
      b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
      b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      b.image = image;
      b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
      dep.imageMemoryBarrierCount = 1;
      dep.pImageMemoryBarriers = &b;
      ctx().vk().vkCmdPipelineBarrier2(cmd, &dep);
      const VkClearColorValue v{{kPoison, kPoison, kPoison, kPoison}};
      const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      ctx().vk().vkCmdClearColorImage(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &v, 1, &range);
    };
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) {
      clear(cmd, s_.handle());
      clear(cmd, smoothed_.handle());
      if (gbuffer) {
        clear(cmd, anim_->normalImage());
        clear(cmd, anim_->curvatureImage());
      }
    }));
    outputState_ = {VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_CLEAR_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT};
    if (gbuffer)
      anim_->setImageState({VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_CLEAR_BIT,
                            VK_ACCESS_2_TRANSFER_WRITE_BIT});
  }

  ArImage outputImage(const DeviceImage& img) const {
    ArImage a{};
    a.image = img.handle();
    a.view = img.view();
    a.format = kTwoChannels;
    a.usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    a.width = W;
    a.height = H;
    a.currentLayout = outputState_.layout;
    a.currentStages = outputState_.stages;
    a.currentAccess = outputState_.access;
    a.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    a.finalStages = VK_PIPELINE_STAGE_2_COPY_BIT;
    a.finalAccess = VK_ACCESS_2_TRANSFER_READ_BIT;
    return a;
  }

  // Records one frame per time, `perCommandBuffer` frames in each command buffer (frame f
  // uses position slot f % framesInFlight), and submits with framesInFlight / perCommandBuffer
  // command buffers in flight: a command buffer's fence is waited for only when it comes
  // round again, which is when the slots of its frames come round. Every frame is read back
  // (a staging-buffer copy recorded after its arRecordView).
  std::vector<FrameResult> runFrames(const std::vector<double>& times, uint32_t framesInFlight,
                                     uint32_t perCommandBuffer = 1) {
    std::vector<FrameResult> results(times.size());
    const auto& vk = ctx().vk();
    const VkDevice d = ctx().device();
    const VkDeviceSize rgbaBytes = VkDeviceSize(W) * H * 16, rgBytes = VkDeviceSize(W) * H * 8;
    const VkDeviceSize frameBytes = rgbaBytes + 2 * rgBytes;
    struct Slot {
      VkCommandBuffer cmd = VK_NULL_HANDLE;
      VkFence fence = VK_NULL_HANDLE;
      Buffer readback;
      std::vector<size_t> frames;  // the frames whose results the slot holds
    };
    EXPECT_EQ(framesInFlight % perCommandBuffer, 0u);
    std::vector<Slot> slots(std::max(1u, framesInFlight / perCommandBuffer));
    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = ctx().queueFamilyIndex();
    EXPECT_EQ(vk.vkCreateCommandPool(d, &pci, nullptr, &pool), VK_SUCCESS);
    for (auto& s : slots) {
      VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
      ai.commandPool = pool;
      ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      ai.commandBufferCount = 1;
      EXPECT_EQ(vk.vkAllocateCommandBuffers(d, &ai, &s.cmd), VK_SUCCESS);
      VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
      fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
      EXPECT_EQ(vk.vkCreateFence(d, &fci, nullptr, &s.fence), VK_SUCCESS);
      auto b = Buffer::create(ctx(), perCommandBuffer * frameBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUsage::Readback);
      EXPECT_TRUE(b.ok());
      if (b) s.readback = std::move(*b);
    }
    auto collect = [&](Slot& s) {
      EXPECT_EQ(vk.vkWaitForFences(d, 1, &s.fence, VK_TRUE, UINT64_MAX), VK_SUCCESS);
      s.readback.invalidate();
      for (size_t j = 0; j < s.frames.size(); ++j) {
        const float* p = static_cast<const float*>(s.readback.mapped()) + j * frameBytes / 4;
        FrameResult& r = results[s.frames[j]];
        r.curvature.assign(p, p + rgbaBytes / 4);
        r.s.assign(p + rgbaBytes / 4, p + (rgbaBytes + rgBytes) / 4);
        r.smoothed.assign(p + (rgbaBytes + rgBytes) / 4, p + frameBytes / 4);
      }
      s.frames.clear();
    };
    for (size_t first = 0, c = 0; first < times.size(); first += perCommandBuffer, ++c) {
      Slot& s = slots[c % slots.size()];
      collect(s);  // the recordings that last used this command buffer and its frames' slots completed
      EXPECT_EQ(vk.vkResetFences(d, 1, &s.fence), VK_SUCCESS);
      EXPECT_EQ(vk.vkResetCommandBuffer(s.cmd, 0), VK_SUCCESS);
      VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
      bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
      EXPECT_EQ(vk.vkBeginCommandBuffer(s.cmd, &bi), VK_SUCCESS);
      for (size_t f = first; f < std::min(times.size(), first + perCommandBuffer); ++f) {
        auto gb = anim_->record(s.cmd, uint32_t(f % framesInFlight), 0, times[f], glm::value_ptr(camera_.view),
                                glm::value_ptr(camera_.projection));
        EXPECT_TRUE(gb.ok()) << gb.error().describe();
        if (!gb) return {};
        const ArOutputImage outs[2] = {{AR_OUTPUT_S, outputImage(s_)},
                                       {AR_OUTPUT_SMOOTHED_CURVATURE, outputImage(smoothed_)}};
        ArRecordInfo ri = AR_RECORD_INFO_INIT;
        ri.frameIndex = frameIndex_++;
        ri.gbuffer = &*gb;
        ri.outputs = outs;
        ri.outputCount = 2;
        EXPECT_EQ(arRecordView(view_, s.cmd, &ri), AR_SUCCESS) << arGetLastError(context_);
        outputState_ = {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};

        // The G-buffer curvature image, from where arRecordView left it, to a copy source.
        VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        b.srcStageMask = gb->curvature.finalStages;
        b.srcAccessMask = gb->curvature.finalAccess;
        b.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        b.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
        b.oldLayout = gb->curvature.finalLayout;
        b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.image = gb->curvature.image;
        b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dep.imageMemoryBarrierCount = 1;
        dep.pImageMemoryBarriers = &b;
        vk.vkCmdPipelineBarrier2(s.cmd, &dep);
        // The readback buffer's previous host reads happened before this submission; each
        // frame of the command buffer has its own part of it.
        const VkDeviceSize base = (f - first) * frameBytes;
        auto copy = [&](VkImage image, VkDeviceSize offset) {
          VkBufferImageCopy region{};
          region.bufferOffset = base + offset;
          region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
          region.imageExtent = {W, H, 1};
          vk.vkCmdCopyImageToBuffer(s.cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, s.readback.handle(), 1, &region);
        };
        copy(gb->curvature.image, 0);
        copy(s_.handle(), rgbaBytes);
        copy(smoothed_.handle(), rgbaBytes + rgBytes);
        // The normal image is where arRecordView left it; the curvature image is now a copy
        // source, which the next record() must know.
        anim_->setImageState({gb->normal.finalLayout, gb->normal.finalStages, gb->normal.finalAccess},
                             {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                              VK_ACCESS_2_TRANSFER_READ_BIT});
        s.frames.push_back(f);
      }
      memoryBarrier(ctx(), s.cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                    VK_ACCESS_2_HOST_READ_BIT);
      EXPECT_EQ(vk.vkEndCommandBuffer(s.cmd), VK_SUCCESS);
      VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
      si.commandBufferCount = 1;
      si.pCommandBuffers = &s.cmd;
      EXPECT_EQ(vk.vkQueueSubmit(ctx().queue(), 1, &si, s.fence), VK_SUCCESS);
    }
    for (auto& s : slots) collect(s);
    for (auto& s : slots) vk.vkDestroyFence(d, s.fence, nullptr);
    vk.vkDestroyCommandPool(d, pool, nullptr);
    return results;
  }
  ArContext context_ = nullptr;
  ArView view_ = nullptr;
  std::unique_ptr<arview::AnimatedGBuffer> anim_;
  Camera camera_;
  float radius_ = 1.0f;
  DeviceImage s_, smoothed_;
  arview::ImageState outputState_{};
  uint64_t frameIndex_ = 0;
  ModuleErrors errors_;
};

// The CPU reference of a frame: the rest pose (animation 0's first key) prepared by the CPU
// stage, as arCreateMesh prepares it, then the positions of meshAt(animation, t) on its
// topology and welding (meshAtPositions: normals and curvatures in double). A fresh
// prepareMesh of meshAt(t) could drop faces that the pose made degenerate; the deformer keeps
// the rest's, so this is the estimator on the deformer's own input.
Result<Mesh> cpuFrame(const AnimatedAsset& a, int animation, double t) {
  auto rest = a.meshAt(0, a.animations()[0].start);
  if (!rest) return rest.error();
  AR_TRY(prepareMesh(*rest));
  auto posed = a.meshAt(animation, t);
  if (!posed) return posed.error();
  return meshAtPositions(*rest, posed->positions);
}

double maxAbsCurvature(const Mesh& m) {
  double k = 0.0;
  for (size_t v = 0; v < m.k1.size(); ++v) k = std::max({k, std::abs(double(m.k1[v])), std::abs(double(m.k2[v]))});
  return k;
}

TEST_F(ViewerAnimGBufferTest, CurvatureImageHoldsTheDeformersCurvatures) {
  createAnim(1);
  if (HasFatalFailure()) return;
  poison(/*gbuffer=*/true);
  const AnimatedAsset& asset = anim_->asset();
  const AnimationInfo& info = anim_->animations()[0];
  const double t = info.start + 0.5 * (info.end - info.start);
  auto frames = runFrames({t}, 1);
  ASSERT_EQ(frames.size(), 1u);
  const FrameResult& fr = frames[0];
  ASSERT_EQ(fr.curvature.size(), size_t(W) * H * 4);

  auto ref = cpuFrame(asset, 0, t);
  AR_ASSERT_OK(ref);
  const size_t n = ref->positions.size();
  const double maxK = maxAbsCurvature(*ref);
  ASSERT_GT(maxK, 0.0);
  // GPU float against the double estimator: 1e-4 × max|k| (the budget of
  // tests/test_gpu_curvature.cpp, measured there at 2.7e-7 to 3.9e-6).
  const double tol = 1e-4 * maxK;

  // 1. The deformer's vertex stream (what the raster drew): positions of the pose, and the
  //    CPU estimator's curvatures at every vertex.
  const ArDeformerOutputs outs = anim_->deformerOutputs();
  ASSERT_EQ(outs.vertexCount, n);
  auto bytes = readbackBuffer(ctx(), outs.vertices, n * 32);
  AR_ASSERT_OK(bytes);
  std::vector<float> stream(n * 8);
  std::memcpy(stream.data(), bytes->data(), n * 32);
  double posErr = 0.0, kErr = 0.0;
  for (size_t v = 0; v < n; ++v) {
    posErr = std::max(posErr, double(glm::length(glm::make_vec3(&stream[8 * v]) - ref->positions[v])));
    kErr = std::max({kErr, std::abs(double(stream[8 * v + 6]) - ref->k1[v]), std::abs(double(stream[8 * v + 7]) - ref->k2[v])});
  }
  EXPECT_LE(posErr, 1e-5 * radius_) << "the deformer drew other positions than the pose's";
  EXPECT_LE(kErr, tol) << "max|k| " << maxK;

  // 2. Coverage: covered pixels (m = 1) lie inside the projected bounds of the posed
  //    vertices and fill a good part of them (a sphere's disc fills π/4 of its square);
  //    the background is the cleared 0, no poison is left.
  const glm::mat4 viewProj = camera_.projection * camera_.view;
  glm::vec2 lo(1e30f), hi(-1e30f);
  std::vector<glm::vec2> pixel(n);
  std::vector<float> depth(n);
  for (size_t v = 0; v < n; ++v) {
    const glm::vec4 clip = viewProj * glm::vec4(ref->positions[v], 1.0f);
    pixel[v] = glm::vec2((clip.x / clip.w * 0.5f + 0.5f) * W, (clip.y / clip.w * 0.5f + 0.5f) * H);
    depth[v] = -(camera_.view * glm::vec4(ref->positions[v], 1.0f)).z;
    lo = glm::min(lo, pixel[v]);
    hi = glm::max(hi, pixel[v]);
  }
  ASSERT_GT(lo.x, 0.0f);
  ASSERT_GT(lo.y, 0.0f);
  ASSERT_LT(hi.x, float(W));
  ASSERT_LT(hi.y, float(H));
  size_t covered = 0, outside = 0, badBackground = 0;
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      const float* c = &fr.curvature[4 * (size_t(y) * W + x)];
      if (c[3] == 1.0f) {
        ++covered;
        const float cx = x + 0.5f, cy = y + 0.5f;
        if (cx < lo.x - 1 || cx > hi.x + 1 || cy < lo.y - 1 || cy > hi.y + 1) ++outside;
      } else if (c[0] != 0.0f || c[1] != 0.0f || c[2] != 0.0f || c[3] != 0.0f) {
        ++badBackground;
      }
    }
  const double boxArea = double(hi.x - lo.x) * double(hi.y - lo.y);
  EXPECT_EQ(outside, 0u) << "pixels covered outside the mesh's projection";
  EXPECT_EQ(badBackground, 0u) << "background pixels not cleared to 0";
  EXPECT_GT(double(covered), 0.6 * boxArea) << "covered " << covered << " of a " << boxArea << " px box";

  // 3. Per visible vertex: the pixel under it holds a value interpolated inside the triangles
  //    around the vertex, so its (k1, k2) lies within the range of the vertex's 2-ring
  //    (welded by position: split copies at seams carry identical values). Checked where that
  //    reasoning holds: the vertex faces the camera, so does its whole 2-ring (front faces, no
  //    back-face flip), its 1-ring spreads over > 1.5 px (the pixel centre, within 0.71 px of
  //    the vertex, is inside the fan), and the pixel's depth is the vertex's (not occluded).
  std::map<std::tuple<float, float, float>, uint32_t> weldOf;
  std::vector<uint32_t> weld(n);
  for (size_t v = 0; v < n; ++v) {
    const auto key = std::make_tuple(ref->positions[v].x, ref->positions[v].y, ref->positions[v].z);
    weld[v] = weldOf.emplace(key, uint32_t(weldOf.size())).first->second;
  }
  std::vector<uint32_t> repOf(weldOf.size());
  for (size_t v = 0; v < n; ++v) repOf[weld[v]] = uint32_t(v);
  std::vector<std::set<uint32_t>> ring(weldOf.size());
  for (size_t i = 0; i + 2 < ref->indices.size(); i += 3)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (a != b) ring[weld[ref->indices[i + a]]].insert(weld[ref->indices[i + b]]);
  const glm::mat3 viewRot(camera_.view);
  auto facing = [&](uint32_t v) {
    const glm::vec3 pc = glm::vec3(camera_.view * glm::vec4(ref->positions[v], 1.0f));
    return glm::dot(glm::normalize(viewRot * ref->normals[v]), -glm::normalize(pc));
  };
  size_t checked = 0, failed = 0;
  for (uint32_t w = 0; w < ring.size(); ++w) {
    const uint32_t v = repOf[w];
    const glm::vec2 p = pixel[v];
    if (p.x < 2 || p.y < 2 || p.x > W - 2 || p.y > H - 2 || facing(v) < 0.5f) continue;
    std::set<uint32_t> two = ring[w];
    for (uint32_t u : ring[w]) two.insert(ring[u].begin(), ring[u].end());
    bool usable = true;
    for (uint32_t u : ring[w]) usable = usable && glm::length(pixel[repOf[u]] - p) > 1.5f;
    for (uint32_t u : two) usable = usable && facing(repOf[u]) > 0.2f;
    const float* c = &fr.curvature[4 * (size_t(p.y) * W + size_t(p.x))];
    if (!usable || c[3] != 1.0f || std::abs(c[2] - depth[v]) > 0.02f * radius_) continue;
    double k1lo = 1e30, k1hi = -1e30, k2lo = 1e30, k2hi = -1e30;
    for (uint32_t u : two) {
      const uint32_t r = repOf[u];
      k1lo = std::min(k1lo, double(ref->k1[r]));
      k1hi = std::max(k1hi, double(ref->k1[r]));
      k2lo = std::min(k2lo, double(ref->k2[r]));
      k2hi = std::max(k2hi, double(ref->k2[r]));
    }
    ++checked;
    const bool ok = c[0] >= k1lo - tol && c[0] <= k1hi + tol && c[1] >= k2lo - tol && c[1] <= k2hi + tol;
    if (!ok) {
      ++failed;
      ADD_FAILURE() << "vertex " << v << " at pixel (" << p.x << ", " << p.y << "): (" << c[0] << ", " << c[1]
                    << ") outside k1 [" << k1lo << ", " << k1hi << "], k2 [" << k2lo << ", " << k2hi << "]";
      if (failed > 5) break;
    }
  }
  EXPECT_GE(checked, 100u) << "too few visible vertices to check";

  // 4. The module's outputs of that G-buffer: written everywhere (no poison), finite, and S
  //    not constant over the covered pixels.
  size_t poisoned = 0, nonFinite = 0;
  float sMin = 1e30f, sMax = -1e30f;
  for (size_t i = 0; i < size_t(W) * H; ++i) {
    for (const auto* img : {&fr.s, &fr.smoothed})
      for (int ch = 0; ch < 2; ++ch) {
        const float x = (*img)[2 * i + ch];
        poisoned += x == kPoison;
        nonFinite += !std::isfinite(x);
      }
    if (fr.curvature[4 * i + 3] == 1.0f) {
      sMin = std::min(sMin, fr.s[2 * i]);
      sMax = std::max(sMax, fr.s[2 * i]);
    }
  }
  EXPECT_EQ(poisoned, 0u);
  EXPECT_EQ(nonFinite, 0u);
  EXPECT_LT(sMin, sMax) << "S is constant on the mesh";
}

TEST_F(ViewerAnimGBufferTest, TwoTimesGiveDifferentImages) {
  createAnim(1);
  if (HasFatalFailure()) return;
  poison(/*gbuffer=*/false);
  const AnimationInfo& info = anim_->animations()[0];
  const double t0 = info.start, t1 = info.start + 0.5 * (info.end - info.start);
  auto frames = runFrames({t0, t1}, 1);
  ASSERT_EQ(frames.size(), 2u);
  auto ref0 = cpuFrame(anim_->asset(), 0, t0);
  AR_ASSERT_OK(ref0);
  const double maxK = maxAbsCurvature(*ref0);
  size_t covered = 0, curvatureDiffers = 0, sDiffers = 0;
  for (size_t i = 0; i < size_t(W) * H; ++i) {
    const float* a = &frames[0].curvature[4 * i];
    const float* b = &frames[1].curvature[4 * i];
    if (a[3] != 1.0f && b[3] != 1.0f) continue;
    ++covered;
    curvatureDiffers += a[3] != b[3] || std::abs(a[0] - b[0]) > 1e-3 * maxK || std::abs(a[1] - b[1]) > 1e-3 * maxK;
    sDiffers += std::abs(frames[0].s[2 * i] - frames[1].s[2 * i]) > 1e-4f ||
                std::abs(frames[0].s[2 * i + 1] - frames[1].s[2 * i + 1]) > 1e-4f;
  }
  ASSERT_GT(covered, 0u);
  // The bulge changes the curvature over a good part of the sphere, not in a few pixels.
  EXPECT_GT(curvatureDiffers, covered / 20) << "of " << covered;
  EXPECT_GT(sDiffers, covered / 20) << "of " << covered;
  // And the same time twice gives the same image (nothing leaks from the previous frame).
  auto again = runFrames({t1}, 1);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].curvature, frames[1].curvature);
}

TEST_F(ViewerAnimGBufferTest, FramesInFlightRaiseNoValidationMessage) {
  createAnim(2);
  if (HasFatalFailure()) return;
  poison(/*gbuffer=*/false);  // the G-buffer starts UNDEFINED
  const uint32_t before = ctx().validationMessageCount();
  const AnimationInfo& info = anim_->animations()[0];
  std::vector<double> times;
  for (int f = 0; f < 6; ++f) times.push_back(info.start + (info.end - info.start) * f / 5.0);
  auto frames = runFrames(times, 2);
  ASSERT_EQ(frames.size(), times.size());
  EXPECT_EQ(ctx().validationMessageCount(), before);
  for (const auto& m : ctx().validationMessages()) ADD_FAILURE() << m;
  for (size_t f = 0; f < frames.size(); ++f) {
    size_t covered = 0;
    for (size_t i = 0; i < size_t(W) * H; ++i) covered += frames[f].curvature[4 * i + 3] == 1.0f;
    EXPECT_GT(covered, size_t(W) * H / 10) << "frame " << f;
  }
  // The layer in use checks synchronization within a command buffer: two frames recorded
  // into one (slots 0 and 1) put the hand-over from one frame's arRecordView to the next
  // frame's raster under its eyes, twice in a row.
  auto together = runFrames({times[1], times[2], times[3], times[4]}, 2, /*perCommandBuffer=*/2);
  ASSERT_EQ(together.size(), 4u);
  EXPECT_EQ(together[1].curvature, frames[2].curvature) << "the same time gives the same image";
  // A resize starts from UNDEFINED again; the next frames stay clean.
  ctx().vk().vkDeviceWaitIdle(ctx().device());
  AR_ASSERT_OK(anim_->resize(W, H));
  auto more = runFrames({times[1], times[2]}, 2, 2);
  EXPECT_EQ(more.size(), 2u);
  EXPECT_EQ(ctx().validationMessageCount(), before);
}

TEST_F(ViewerAnimGBufferTest, RefusesBadArguments) {
  arview::DeviceRefs refs{ctx().instance(), ctx().physicalDevice(), ctx().device(), ctx().queueFamilyIndex(),
                          vkGetInstanceProcAddr};
  auto missing = arview::AnimatedGBuffer::create(context_, refs, std::string(AR_TEST_DATA_DIR) + "/no_such.glb", 2);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::FileNotFound);
  auto zero = arview::AnimatedGBuffer::create(context_, refs, animPath(), 0);
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().code, ErrorCode::InvalidArgument);
  // Without the host's vkGetInstanceProcAddr the module's own loader entry is used.
  refs.getInstanceProcAddr = nullptr;
  auto a = arview::AnimatedGBuffer::create(context_, refs, animPath(), 2);
  ASSERT_TRUE(a.ok()) << a.error().describe();
  const glm::mat4 id(1.0f);
  AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) {
    auto r = (*a)->record(cmd, 0, 0, 0.0, glm::value_ptr(id), glm::value_ptr(id));
    EXPECT_FALSE(r.ok()) << "record before resize";
    AR_ASSERT_OK((*a)->resize(8, 8));
    r = (*a)->record(cmd, 2, 0, 0.0, glm::value_ptr(id), glm::value_ptr(id));
    EXPECT_FALSE(r.ok()) << "slot out of range";
    r = (*a)->record(cmd, 0, 7, 0.0, glm::value_ptr(id), glm::value_ptr(id));
    EXPECT_FALSE(r.ok()) << "unknown animation";
  }));
}

} // namespace
} // namespace ar::test
