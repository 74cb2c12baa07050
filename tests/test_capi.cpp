// The C ABI of include/apparent_relief/apparent_relief.h, driven as a host engine drives it:
// the validated test device is handed over as the host's (its instance, device and
// vkGet*ProcAddr), every recording goes into a command buffer the test submits itself.
//  - bad input at the boundary: null and stale handles, struct sizes, meshes, parameters,
//    host images of the wrong format/usage/size/layout, an unsupported device;
//  - record-only: the module's device table is wrapped and must never reach a queue;
//  - results equal the C++ path (FrameRenderer) bit for bit, and a host G-buffer written
//    like the module's raster gives the module's result;
//  - 1000 resizes: no descriptor-pool growth, no device or host memory growth;
//  - random call sequences: every call answers with a result, the view keeps working.
#include <gtest/gtest.h>

#include <cstddef>

#include <malloc.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <glm/gtc/packing.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "apparent_relief/apparent_relief.h"
#include "engine/anim/frame_curvature.hpp"
#include "engine/image/image_io.hpp"
#include "engine/mesh/prepare.hpp"
#include "engine/vk/resources.hpp"
#include "engine/styles/textures.hpp"
#include "engine/vk/transfer.hpp"
#include "renderer/frame_renderer.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/mesh_shapes.hpp"

namespace ar::test {
namespace {

// --- The module's device functions, wrapped: any queue call it makes is counted ----------
std::atomic<int> gModuleQueueCalls{0};
std::atomic<int> gModulePipelines{0};  // pipelines the module created
PFN_vkCreateComputePipelines gRealCreateCompute = nullptr;
PFN_vkCreateGraphicsPipelines gRealCreateGraphics = nullptr;
PFN_vkQueueSubmit gRealQueueSubmit = nullptr;
PFN_vkQueueSubmit2 gRealQueueSubmit2 = nullptr;
PFN_vkQueueWaitIdle gRealQueueWaitIdle = nullptr;
PFN_vkDeviceWaitIdle gRealDeviceWaitIdle = nullptr;
PFN_vkWaitForFences gRealWaitForFences = nullptr;

VKAPI_ATTR VkResult VKAPI_CALL countQueueSubmit(VkQueue q, uint32_t n, const VkSubmitInfo* s, VkFence f) {
  ++gModuleQueueCalls;
  return gRealQueueSubmit(q, n, s, f);
}
VKAPI_ATTR VkResult VKAPI_CALL countQueueSubmit2(VkQueue q, uint32_t n, const VkSubmitInfo2* s, VkFence f) {
  ++gModuleQueueCalls;
  return gRealQueueSubmit2(q, n, s, f);
}
VKAPI_ATTR VkResult VKAPI_CALL countQueueWaitIdle(VkQueue q) {
  ++gModuleQueueCalls;
  return gRealQueueWaitIdle(q);
}
VKAPI_ATTR VkResult VKAPI_CALL countDeviceWaitIdle(VkDevice d) {
  ++gModuleQueueCalls;
  return gRealDeviceWaitIdle(d);
}
VKAPI_ATTR VkResult VKAPI_CALL countCreateCompute(VkDevice d, VkPipelineCache c, uint32_t n,
                                                  const VkComputePipelineCreateInfo* ci, const VkAllocationCallbacks* a,
                                                  VkPipeline* p) {
  gModulePipelines += static_cast<int>(n);
  return gRealCreateCompute(d, c, n, ci, a, p);
}
VKAPI_ATTR VkResult VKAPI_CALL countCreateGraphics(VkDevice d, VkPipelineCache c, uint32_t n,
                                                   const VkGraphicsPipelineCreateInfo* ci, const VkAllocationCallbacks* a,
                                                   VkPipeline* p) {
  gModulePipelines += static_cast<int>(n);
  return gRealCreateGraphics(d, c, n, ci, a, p);
}
VKAPI_ATTR VkResult VKAPI_CALL countWaitForFences(VkDevice d, uint32_t n, const VkFence* f, VkBool32 all, uint64_t t) {
  ++gModuleQueueCalls;
  return gRealWaitForFences(d, n, f, all, t);
}
PFN_vkGetDeviceProcAddr gGetDeviceProcAddr = nullptr;  // the loader's, for the test's instance

VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL countingGetDeviceProcAddr(VkDevice d, const char* name) {
  const PFN_vkVoidFunction real = gGetDeviceProcAddr(d, name);
  if (!real) return real;
  auto is = [&](const char* n) { return std::strcmp(name, n) == 0; };
  if (is("vkQueueSubmit")) {
    gRealQueueSubmit = reinterpret_cast<PFN_vkQueueSubmit>(real);
    return reinterpret_cast<PFN_vkVoidFunction>(countQueueSubmit);
  }
  if (is("vkQueueSubmit2") || is("vkQueueSubmit2KHR")) {
    gRealQueueSubmit2 = reinterpret_cast<PFN_vkQueueSubmit2>(real);
    return reinterpret_cast<PFN_vkVoidFunction>(countQueueSubmit2);
  }
  if (is("vkQueueWaitIdle")) {
    gRealQueueWaitIdle = reinterpret_cast<PFN_vkQueueWaitIdle>(real);
    return reinterpret_cast<PFN_vkVoidFunction>(countQueueWaitIdle);
  }
  if (is("vkDeviceWaitIdle")) {
    gRealDeviceWaitIdle = reinterpret_cast<PFN_vkDeviceWaitIdle>(real);
    return reinterpret_cast<PFN_vkVoidFunction>(countDeviceWaitIdle);
  }
  if (is("vkCreateComputePipelines")) {
    gRealCreateCompute = reinterpret_cast<PFN_vkCreateComputePipelines>(real);
    return reinterpret_cast<PFN_vkVoidFunction>(countCreateCompute);
  }
  if (is("vkCreateGraphicsPipelines")) {
    gRealCreateGraphics = reinterpret_cast<PFN_vkCreateGraphicsPipelines>(real);
    return reinterpret_cast<PFN_vkVoidFunction>(countCreateGraphics);
  }
  if (is("vkWaitForFences")) {
    gRealWaitForFences = reinterpret_cast<PFN_vkWaitForFences>(real);
    return reinterpret_cast<PFN_vkVoidFunction>(countWaitForFences);
  }
  return real;
}

// --- A host allocator that counts what is live --------------------------------------------
struct CountingAllocator {
  std::mutex mutex;
  std::map<void*, size_t> live;
  size_t total = 0;
  static void* allocate(void* ud, size_t size, size_t alignment) {
    auto* a = static_cast<CountingAllocator*>(ud);
    void* p = std::aligned_alloc(std::max<size_t>(alignment, sizeof(void*)),
                                 (size + alignment - 1) / alignment * alignment + alignment);
    std::lock_guard<std::mutex> lock(a->mutex);
    a->live[p] = size;
    ++a->total;
    return p;
  }
  static void* reallocate(void* ud, void* p, size_t size, size_t alignment) {
    auto* a = static_cast<CountingAllocator*>(ud);
    if (!p) return allocate(ud, size, alignment);
    if (size == 0) {
      release(ud, p);
      return nullptr;
    }
    void* q = allocate(ud, size, alignment);
    size_t old = 0;
    {
      std::lock_guard<std::mutex> lock(a->mutex);
      old = a->live.at(p);
    }
    std::memcpy(q, p, std::min(old, size));
    release(ud, p);
    return q;
  }
  static void release(void* ud, void* p) {
    if (!p) return;
    auto* a = static_cast<CountingAllocator*>(ud);
    {
      std::lock_guard<std::mutex> lock(a->mutex);
      EXPECT_EQ(a->live.erase(p), 1u) << "free of a pointer the allocator never gave";
    }
    std::free(p);
  }
  size_t liveCount() {
    std::lock_guard<std::mutex> lock(mutex);
    return live.size();
  }
  ArAllocationCallbacks callbacks() { return {this, allocate, reallocate, release}; }
};

struct CountingDeviceMemory {
  const VulkanContext* ctx = nullptr;
  std::atomic<int> live{0};
  std::atomic<int> total{0};
  static VkResult allocate(void* ud, const VkMemoryAllocateInfo* info, VkDeviceMemory* memory) {
    auto* m = static_cast<CountingDeviceMemory*>(ud);
    const VkResult r = m->ctx->vk().vkAllocateMemory(m->ctx->device(), info, nullptr, memory);
    if (r == VK_SUCCESS) {
      ++m->live;
      ++m->total;
    }
    return r;
  }
  static void release(void* ud, VkDeviceMemory memory) {
    auto* m = static_cast<CountingDeviceMemory*>(ud);
    m->ctx->vk().vkFreeMemory(m->ctx->device(), memory, nullptr);
    --m->live;
  }
  ArDeviceMemoryCallbacks callbacks() { return {this, allocate, release}; }
};

// --- Messages from the module ---------------------------------------------------------------
struct Messages {
  std::vector<std::string> errors;
  static void callback(ArMessageSeverity s, const char* text, void* ud) {
    if (s >= AR_MESSAGE_SEVERITY_ERROR) static_cast<Messages*>(ud)->errors.emplace_back(text);
  }
};

class CApiTest : public GpuTest {
protected:
  ArContextCreateInfo contextInfo(bool countQueues = false) {
    ArContextCreateInfo ci = AR_CONTEXT_CREATE_INFO_INIT;
    ci.instance = ctx().instance();
    ci.physicalDevice = ctx().physicalDevice();
    ci.device = ctx().device();
    ci.queueFamilyIndex = ctx().queueFamilyIndex();
    ci.getInstanceProcAddr = vkGetInstanceProcAddr;
    gGetDeviceProcAddr =
        reinterpret_cast<PFN_vkGetDeviceProcAddr>(vkGetInstanceProcAddr(ctx().instance(), "vkGetDeviceProcAddr"));
    ci.getDeviceProcAddr = countQueues ? countingGetDeviceProcAddr : gGetDeviceProcAddr;
    ci.messageCallback = Messages::callback;
    ci.messageUserData = &messages_;
    return ci;
  }
  ArContext makeContext(bool countQueues = false) {
    ArContextCreateInfo ci = contextInfo(countQueues);
    ArContext c = nullptr;
    EXPECT_EQ(arCreateContext(&ci, &c), AR_SUCCESS) << arGetLastError(nullptr);
    return c;
  }
  // An icosphere (radius 1) as a host hands it over: positions and indices only.
  static Mesh sphere() { return icosphere(1.0, 3); }
  ArMesh makeMesh(ArContext c, const Mesh& m, uint32_t levels = 0) {
    ArMeshCreateInfo mi = AR_MESH_CREATE_INFO_INIT;
    mi.positions = &m.positions[0].x;
    mi.vertexCount = static_cast<uint32_t>(m.positions.size());
    mi.indices = m.indices.data();
    mi.indexCount = static_cast<uint32_t>(m.indices.size());
    mi.multiScaleLevels = levels;
    ArMesh mesh = nullptr;
    EXPECT_EQ(arCreateMesh(c, &mi, &mesh), AR_SUCCESS) << arGetLastError(c);
    return mesh;
  }
  // A host image of its own, as the test's device creates it.
  DeviceImage hostImage(VkFormat format, uint32_t w, uint32_t h, VkImageUsageFlags usage) {
    // SAMPLED too: DeviceImage makes a view, which needs a view-compatible usage.
    auto img = DeviceImage::create(ctx(), {format, w, h, usage | VK_IMAGE_USAGE_SAMPLED_BIT});
    EXPECT_TRUE(img.ok());
    return img ? std::move(*img) : DeviceImage{};
  }
  static ArImage outputImage(const DeviceImage& img, VkFormat format, uint32_t w, uint32_t h) {
    ArImage a{};
    a.image = img.handle();
    a.view = img.view();
    a.format = format;
    a.usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    a.width = w;
    a.height = h;
    a.currentLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    a.finalLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    a.finalStages = VK_PIPELINE_STAGE_2_COPY_BIT;
    a.finalAccess = VK_ACCESS_2_TRANSFER_READ_BIT;
    return a;
  }
  static ExternalState afterOutput() {
    return {VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
  }
  ArResult recordAndSubmit(ArView v, const ArRecordInfo& info) {
    ArResult r = AR_SUCCESS;
    auto s = ctx().submitAndWait([&](VkCommandBuffer cmd) { r = arRecordView(v, cmd, &info); });
    EXPECT_TRUE(s.ok());
    return r;
  }
  std::vector<float> readFloat(const DeviceImage& img, VkFormat f, uint32_t w, uint32_t h) {
    auto d = readbackImageFloat(ctx(), img.handle(), f, w, h, afterOutput());
    EXPECT_TRUE(d.ok());
    return d ? *d : std::vector<float>{};
  }
  void TearDown() override {
    for (const auto& e : messages_.errors) ADD_FAILURE() << "unexpected module error: " << e;
    GpuTest::TearDown();
  }
  // Tests that provoke errors on purpose clear them.
  void expectErrors() { messages_.errors.clear(); }
  Messages messages_;
};

const Camera& testCamera() {
  static const Camera cam = [] {
    Camera c;
    OrbitParams o;
    o.azimuthDeg = 20.0f;
    o.elevationDeg = 15.0f;
    auto r = orbitCamera(glm::vec3(0.0f), 1.0f, 72.0f / 56.0f, o);
    if (r) c = *r;
    return c;
  }();
  return cam;
}

ArCamera toArCamera(const Camera& c) {
  ArCamera a{sizeof(ArCamera), {}, {}};
  std::memcpy(a.view, glm::value_ptr(c.view), sizeof a.view);
  std::memcpy(a.projection, glm::value_ptr(c.projection), sizeof a.projection);
  return a;
}

} // namespace

TEST(CApiNoDevice, VersionAndResultStrings) {
  EXPECT_EQ(arGetVersion(), AR_VERSION);
  EXPECT_EQ(AR_MAKE_VERSION(1, 2, 3), (1u << 22) | (2u << 12) | 3u);
  char expected[32];
  std::snprintf(expected, sizeof expected, "%u.%u.%u", AR_VERSION_MAJOR, AR_VERSION_MINOR, AR_VERSION_PATCH);
  EXPECT_STREQ(expected, AR_VERSION_STRING);
  std::set<std::string> names;
  for (int r = AR_ERROR_INTERNAL; r <= AR_SUCCESS; ++r) {
    const char* s = arResultString(static_cast<ArResult>(r));
    ASSERT_NE(s, nullptr);
    names.insert(s);
  }
  EXPECT_EQ(names.size(), 13u) << "each result has its own name";
  for (int unknown : {-13, 1, 42, -1000, 0x7fffffff}) {
    const char* s = arResultString(static_cast<ArResult>(unknown));
    ASSERT_NE(s, nullptr);
    EXPECT_STREQ(s, "AR_ERROR_UNKNOWN");
  }
}

TEST(CApiNoDevice, NullHandlesAndPointers) {
  ArContext c = nullptr;
  EXPECT_EQ(arCreateContext(nullptr, &c), AR_ERROR_INVALID_ARGUMENT);
  ArContextCreateInfo ci = AR_CONTEXT_CREATE_INFO_INIT;
  EXPECT_EQ(arCreateContext(&ci, nullptr), AR_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(arCreateContext(&ci, &c), AR_ERROR_INVALID_ARGUMENT);  // no handles
  EXPECT_EQ(c, nullptr);
  EXPECT_NE(std::string(arGetLastError(nullptr)).find("instance"), std::string::npos) << arGetLastError(nullptr);
  ci.structSize = 8;
  EXPECT_EQ(arCreateContext(&ci, &c), AR_ERROR_STRUCT_SIZE);
  ArMesh m = nullptr;
  ArMeshCreateInfo mi = AR_MESH_CREATE_INFO_INIT;
  EXPECT_EQ(arCreateMesh(nullptr, &mi, &m), AR_ERROR_INVALID_HANDLE);
  EXPECT_EQ(arRecordUploads(nullptr, nullptr), AR_ERROR_INVALID_HANDLE);
  EXPECT_EQ(arReleaseStaging(nullptr), AR_ERROR_INVALID_HANDLE);
  ArMeshInfo info{sizeof(ArMeshInfo), 0, 0, 0, 0, 0, {}, {}};
  EXPECT_EQ(arGetMeshInfo(nullptr, &info), AR_ERROR_INVALID_HANDLE);
  float k[2];
  EXPECT_EQ(arGetMeshCurvatures(nullptr, k, 1), AR_ERROR_INVALID_HANDLE);
  EXPECT_EQ(arResizeView(nullptr, 4, 4), AR_ERROR_INVALID_HANDLE);
  EXPECT_EQ(arSetViewParams(nullptr, nullptr, nullptr), AR_ERROR_INVALID_HANDLE);
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  EXPECT_EQ(arRecordView(nullptr, nullptr, &ri), AR_ERROR_INVALID_HANDLE);
  // A pointer that was never a handle is refused, not dereferenced.
  int bogus = 0;
  EXPECT_EQ(arResizeView(reinterpret_cast<ArView>(&bogus), 4, 4), AR_ERROR_INVALID_HANDLE);
  arDestroyView(nullptr);
  arDestroyMesh(nullptr);
  arDestroyContext(nullptr);
  arDestroyContext(reinterpret_cast<ArContext>(&bogus));
  ArDescriptorParams dp;
  arDefaultDescriptorParams(&dp);
  EXPECT_EQ(dp.structSize, sizeof(ArDescriptorParams));
  EXPECT_EQ(dp.sigma, DescriptorParams{}.sigma);
  EXPECT_EQ(dp.alpha, 0.0f);
  arDefaultDescriptorParams(nullptr);
  arDefaultStyleParams(nullptr);
}

TEST_F(CApiTest, StaleHandlesAndStructSizes) {
  ArContext c = makeContext();
  ASSERT_NE(c, nullptr);
  ArMesh mesh = makeMesh(c, sphere());
  ASSERT_NE(mesh, nullptr);
  ArMeshInfo info{};
  info.structSize = 4;
  EXPECT_EQ(arGetMeshInfo(mesh, &info), AR_ERROR_STRUCT_SIZE);
  // A newer host's larger struct is accepted; the module fills what it knows.
  struct {
    ArMeshInfo info;
    uint32_t future[4];
  } bigger{};
  bigger.info.structSize = sizeof bigger;
  EXPECT_EQ(arGetMeshInfo(mesh, &bigger.info), AR_SUCCESS);
  EXPECT_EQ(bigger.info.vertexCount, sphere().positions.size());
  EXPECT_GT(bigger.info.autoAlpha, 0.0f);

  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = 16;
  vi.height = 16;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT;
  ArView view = nullptr;
  vi.structSize = sizeof(ArViewCreateInfo) - 4;
  EXPECT_EQ(arCreateView(c, &vi, &view), AR_ERROR_STRUCT_SIZE);
  vi.structSize = sizeof(ArViewCreateInfo);
  ASSERT_EQ(arCreateView(c, &vi, &view), AR_SUCCESS) << arGetLastError(c);
  ArCamera cam = toArCamera(testCamera());
  cam.structSize = 0;
  EXPECT_EQ(arSetViewCamera(view, &cam), AR_ERROR_STRUCT_SIZE);
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  ri.structSize = 1;
  EXPECT_EQ(recordAndSubmit(view, ri), AR_ERROR_STRUCT_SIZE);
  ArMemoryInfo mem{};
  EXPECT_EQ(arGetViewMemory(view, &mem), AR_ERROR_STRUCT_SIZE);
  mem.structSize = sizeof mem;
  EXPECT_EQ(arGetViewMemory(view, &mem), AR_SUCCESS);
  EXPECT_GT(mem.persistentBytes, 0u);
  EXPECT_GT(mem.passes, 0u);

  // The mesh handle dies, the view that draws it keeps working.
  arDestroyMesh(mesh);
  EXPECT_EQ(arGetMeshInfo(mesh, &bigger.info), AR_ERROR_INVALID_HANDLE);
  ri = AR_RECORD_INFO_INIT;
  EXPECT_EQ(recordAndSubmit(view, ri), AR_SUCCESS) << arGetLastError(c);
  arDestroyView(view);
  EXPECT_EQ(arResizeView(view, 8, 8), AR_ERROR_INVALID_HANDLE);
  arDestroyView(view);  // twice: a no-op
  arDestroyContext(c);
  EXPECT_EQ(arCreateMesh(c, nullptr, &mesh), AR_ERROR_INVALID_HANDLE);
  expectErrors();
}

// The fast-mode fields appended in 0.2: defaults, a pyramid view (two passes more at σ = 8:
// the reduction and the expansion), a 0.1-sized struct accepted with the defaults (whatever
// lies beyond its size), a bad mode refused, and the mode fixed for the view's life.
TEST_F(CApiTest, PyramidFilterAndTheFirstVersionOfDescriptorParams) {
  ArContext c = makeContext();
  ASSERT_NE(c, nullptr);
  ArMesh mesh = makeMesh(c, sphere());
  ASSERT_NE(mesh, nullptr);
  ArDescriptorParams dp;
  arDefaultDescriptorParams(&dp);
  EXPECT_EQ(dp.filter, AR_FILTER_EXACT);
  EXPECT_EQ(dp.pyramidMinSigma, 2.0f);
  dp.sigma = 8.0f;
  auto passesOf = [&](const ArDescriptorParams& p, ArResult* created) {
    ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
    vi.width = 40;
    vi.height = 30;
    vi.mesh = mesh;
    vi.styles = AR_STYLE_CEL_BIT;
    vi.descriptor = &p;
    ArView view = nullptr;
    *created = arCreateView(c, &vi, &view);
    if (*created != AR_SUCCESS) return uint32_t(0);
    ArRecordInfo ri = AR_RECORD_INFO_INIT;
    EXPECT_EQ(recordAndSubmit(view, ri), AR_SUCCESS) << arGetLastError(c);
    ArMemoryInfo mem{};
    mem.structSize = sizeof mem;
    EXPECT_EQ(arGetViewMemory(view, &mem), AR_SUCCESS);
    if (p.structSize >= sizeof(ArDescriptorParams) && p.filter == AR_FILTER_PYRAMID) {
      ArDescriptorParams other = p;
      other.filter = AR_FILTER_EXACT;
      EXPECT_EQ(arSetViewParams(view, &other, nullptr), AR_ERROR_INVALID_ARGUMENT);
      EXPECT_NE(std::string(arGetLastError(c)).find("filter"), std::string::npos) << arGetLastError(c);
    }
    arDestroyView(view);
    return mem.passes;
  };
  ArResult r = AR_SUCCESS;
  const uint32_t exact = passesOf(dp, &r);
  ASSERT_EQ(r, AR_SUCCESS) << arGetLastError(c);
  ArDescriptorParams fast = dp;
  fast.filter = AR_FILTER_PYRAMID;
  // σ = 8 on level 2: PyramidReduce[1], [2], PyramidH, V, Expand instead of DescriptorH, V
  // (CoverageTiles in both).
  EXPECT_EQ(passesOf(fast, &r), exact + 3);
  ASSERT_EQ(r, AR_SUCCESS) << arGetLastError(c);
  ArDescriptorParams old = fast;
  old.structSize = static_cast<uint32_t>(offsetof(ArDescriptorParams, filter));
  old.filter = static_cast<ArFilterMode>(7);  // beyond the given size: never read
  EXPECT_EQ(passesOf(old, &r), exact);
  EXPECT_EQ(r, AR_SUCCESS) << arGetLastError(c);
  ArDescriptorParams bad = fast;
  bad.filter = static_cast<ArFilterMode>(7);
  passesOf(bad, &r);
  EXPECT_EQ(r, AR_ERROR_INVALID_ARGUMENT);
  bad = fast;
  bad.pyramidMinSigma = 1.0f;
  passesOf(bad, &r);
  EXPECT_EQ(r, AR_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(arGetLastError(c)).find("pyramidMinSigma"), std::string::npos) << arGetLastError(c);
  arDestroyMesh(mesh);
  arDestroyContext(c);
  expectErrors();
}

TEST_F(CApiTest, BadMeshesAndFiles) {
  ArContext c = makeContext();
  ASSERT_NE(c, nullptr);
  ArMesh m = nullptr;
  const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0};
  const uint32_t tri[] = {0, 1, 2, 0, 1};
  ArMeshCreateInfo mi = AR_MESH_CREATE_INFO_INIT;
  EXPECT_EQ(arCreateMesh(c, &mi, &m), AR_ERROR_INVALID_MESH);  // nothing
  mi.positions = pos;
  mi.vertexCount = 3;
  mi.indices = tri;
  mi.indexCount = 5;
  EXPECT_EQ(arCreateMesh(c, &mi, &m), AR_ERROR_INVALID_MESH);  // not a multiple of 3
  const uint32_t degenerate[] = {0, 3, 0};
  mi.vertexCount = 4;
  mi.indices = degenerate;
  mi.indexCount = 3;
  EXPECT_EQ(arCreateMesh(c, &mi, &m), AR_ERROR_INVALID_MESH);  // zero area only
  const float nan = std::nanf("");
  const float nanPos[] = {nan, 0, 0, 1, nan, 0, 0, 1, nan};
  mi.positions = nanPos;
  mi.vertexCount = 3;
  mi.indices = tri;
  EXPECT_EQ(arCreateMesh(c, &mi, &m), AR_ERROR_INVALID_MESH);
  mi.positions = pos;
  mi.positionStride = 6;
  EXPECT_EQ(arCreateMesh(c, &mi, &m), AR_ERROR_INVALID_ARGUMENT);
  mi.positionStride = 0;
  mi.multiScaleLevels = 99;
  EXPECT_EQ(arCreateMesh(c, &mi, &m), AR_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(m, nullptr);

  ArMeshFileInfo fi = AR_MESH_FILE_INFO_INIT;
  EXPECT_EQ(arCreateMeshFromFile(c, &fi, &m), AR_ERROR_INVALID_ARGUMENT);
  fi.path = "/nonexistent/mesh.obj";
  EXPECT_EQ(arCreateMeshFromFile(c, &fi, &m), AR_ERROR_FILE_NOT_FOUND);
  const std::string bad = ::testing::TempDir() + "capi_bad.ply";
  {
    FILE* f = std::fopen(bad.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nend_header\n\x01", f);
    std::fclose(f);
  }
  fi.path = bad.c_str();
  const ArResult r = arCreateMeshFromFile(c, &fi, &m);
  EXPECT_TRUE(r == AR_ERROR_PARSE || r == AR_ERROR_INVALID_MESH) << arResultString(r);
  std::remove(bad.c_str());
  fi.path = AR_SHARED_DATA_DIR "/meshes/spot.obj";
  {
    ASSERT_EQ(arCreateMeshFromFile(c, &fi, &m), AR_SUCCESS) << arGetLastError(c);
    ArMeshInfo info{};
    info.structSize = sizeof info;
    ASSERT_EQ(arGetMeshInfo(m, &info), AR_SUCCESS);
    std::vector<float> k(2 * info.vertexCount);
    EXPECT_EQ(arGetMeshCurvatures(m, k.data(), info.vertexCount - 1), AR_ERROR_INVALID_ARGUMENT);
    ASSERT_EQ(arGetMeshCurvatures(m, k.data(), info.vertexCount), AR_SUCCESS);
    for (uint32_t i = 0; i < info.vertexCount; ++i) {
      ASSERT_TRUE(std::isfinite(k[2 * i]) && std::isfinite(k[2 * i + 1]));
      ASSERT_GE(k[2 * i], k[2 * i + 1]);
    }
  }
  arDestroyContext(c);  // destroys the mesh with it
  expectErrors();
}

TEST_F(CApiTest, CurvaturesAreThoseOfTheObjectSpaceStage) {
  ArContext c = makeContext();
  Mesh ref = sphere();
  ArMesh m = makeMesh(c, ref);
  ASSERT_NE(m, nullptr);
  AR_ASSERT_OK(prepareMesh(ref));
  std::vector<float> k(2 * ref.positions.size());
  ASSERT_EQ(arGetMeshCurvatures(m, k.data(), static_cast<uint32_t>(ref.positions.size())), AR_SUCCESS);
  for (size_t i = 0; i < ref.positions.size(); ++i) {
    ASSERT_EQ(k[2 * i], ref.k1[i]);
    ASSERT_EQ(k[2 * i + 1], ref.k2[i]);
    ASSERT_NEAR(k[2 * i], 1.0f, 0.05f);  // unit sphere: k1 = k2 = 1
  }
  std::vector<float> p(3 * ref.positions.size());
  std::vector<uint32_t> idx(ref.indices.size());
  ASSERT_EQ(arGetMeshGeometry(m, p.data(), nullptr, static_cast<uint32_t>(ref.positions.size()), idx.data(),
                              static_cast<uint32_t>(idx.size())),
            AR_SUCCESS);
  EXPECT_EQ(idx, ref.indices);
  arDestroyContext(c);
}

TEST_F(CApiTest, BadViewParameters) {
  ArContext c = makeContext();
  ArMesh mesh = makeMesh(c, sphere());
  ArView v = nullptr;
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = 16;
  vi.height = 16;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT;
  ArDescriptorParams dp;
  arDefaultDescriptorParams(&dp);
  ArStyleParams sp;
  arDefaultStyleParams(&sp);
  vi.descriptor = &dp;
  vi.style = &sp;
  auto expect = [&](ArResult want, const char* word) {
    ArView out = reinterpret_cast<ArView>(&vi);  // must be reset to NULL on failure
    EXPECT_EQ(arCreateView(c, &vi, &out), want) << word << ": " << arGetLastError(c);
    EXPECT_EQ(out, nullptr);
    EXPECT_NE(std::string(arGetLastError(c)).find(word), std::string::npos) << arGetLastError(c);
  };
  dp.sigma = 100.0f;
  expect(AR_ERROR_INVALID_ARGUMENT, "sigma");
  dp.sigma = 2.0f;
  dp.alpha = -1.0f;
  expect(AR_ERROR_INVALID_ARGUMENT, "alpha");
  dp.alpha = 0.0f;
  dp.lod = static_cast<ArLodMode>(9);
  expect(AR_ERROR_INVALID_ARGUMENT, "lod");
  dp.lod = AR_LOD_OFF;
  sp.arm = nullptr;
  expect(AR_ERROR_INVALID_ARGUMENT, "arm");
  sp.arm = "no-such-arm";
  {
    ArView out = nullptr;
    EXPECT_NE(arCreateView(c, &vi, &out), AR_SUCCESS);
    EXPECT_EQ(out, nullptr);
  }
  arDefaultStyleParams(&sp);
  sp.light[0] = sp.light[1] = sp.light[2] = 0.0f;
  expect(AR_ERROR_INVALID_ARGUMENT, "light");
  arDefaultStyleParams(&sp);
  vi.styles = 1u << 7;
  expect(AR_ERROR_INVALID_ARGUMENT, "styles");
  vi.styles = AR_STYLE_CEL_BIT;
  vi.outputs = 1u << AR_OUTPUT_MINIMAL;
  expect(AR_ERROR_INVALID_ARGUMENT, "minimal");
  vi.outputs = 1u << 20;
  expect(AR_ERROR_INVALID_ARGUMENT, "output");
  vi.outputs = 0;
  vi.width = 0;
  expect(AR_ERROR_INVALID_ARGUMENT, "size");
  vi.width = 100000;
  expect(AR_ERROR_INVALID_ARGUMENT, "size");
  vi.width = 16;
  vi.gbufferSource = AR_GBUFFER_HOST;
  vi.styles = AR_STYLE_EXAGGERATED_BIT;
  expect(AR_ERROR_INVALID_ARGUMENT, "exaggerated");
  vi.gbufferSource = AR_GBUFFER_MESH;
  expect(AR_ERROR_INVALID_ARGUMENT, "multiScaleLevels");  // the mesh has no normal levels
  vi.styles = AR_STYLE_CEL_BIT;
  vi.mesh = nullptr;
  expect(AR_ERROR_INVALID_ARGUMENT, "mesh");
  vi.gbufferSource = AR_GBUFFER_HOST;
  expect(AR_ERROR_INVALID_ARGUMENT, "alpha");  // automatic α without a mesh
  vi.gbufferSource = static_cast<ArGBufferSource>(5);
  expect(AR_ERROR_INVALID_ARGUMENT, "gbufferSource");
  vi.gbufferSource = AR_GBUFFER_MESH;
  vi.mesh = mesh;
  vi.maxFramesInFlight = 100;
  expect(AR_ERROR_INVALID_ARGUMENT, "maxFramesInFlight");
  vi.maxFramesInFlight = 0;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);

  // Per-frame changes that need a new view are refused and change nothing.
  dp.sigma = 3.0f;
  EXPECT_EQ(arSetViewParams(v, &dp, nullptr), AR_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(arGetLastError(c)).find("sigma"), std::string::npos) << arGetLastError(c);
  dp.sigma = 2.0f;
  dp.alphaL = 0.3f;
  EXPECT_EQ(arSetViewParams(v, &dp, nullptr), AR_SUCCESS) << arGetLastError(c);
  sp.levels = 3;
  EXPECT_EQ(arSetViewParams(v, nullptr, &sp), AR_SUCCESS) << "levels only matters with exaggerated";
  EXPECT_EQ(arResizeView(v, 0, 5), AR_ERROR_INVALID_ARGUMENT);
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  EXPECT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << "a refused size leaves the view as it was";
  EXPECT_EQ(arResizeView(v, 12, 9), AR_SUCCESS);
  EXPECT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
  ArCamera cam = toArCamera(testCamera());
  cam.view[3] = std::nanf("");
  EXPECT_EQ(arSetViewCamera(v, &cam), AR_ERROR_INVALID_ARGUMENT);
  arDestroyContext(c);
  expectErrors();
}

TEST_F(CApiTest, BadHostImagesAreRefusedBeforeAnythingIsRecorded) {
  ArContext c = makeContext();
  ArMesh mesh = makeMesh(c, sphere());
  const uint32_t W = 20, H = 14;
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = W;
  vi.height = H;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT;
  vi.outputs = 1u << AR_OUTPUT_S;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  DeviceImage good = hostImage(VK_FORMAT_R8G8B8A8_UNORM, W, H, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  DeviceImage small = hostImage(VK_FORMAT_R8G8B8A8_UNORM, W - 1, H, VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  DeviceImage integer = hostImage(VK_FORMAT_R8G8B8A8_UINT, W, H, VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  DeviceImage noDst = hostImage(VK_FORMAT_R8G8B8A8_UNORM, W, H, VK_IMAGE_USAGE_SAMPLED_BIT);

  auto attempt = [&](ArOutputImage o, ArResult want, const char* word) {
    ArRecordInfo ri = AR_RECORD_INFO_INIT;
    ri.outputs = &o;
    ri.outputCount = 1;
    EXPECT_EQ(recordAndSubmit(v, ri), want) << word << ": " << arGetLastError(c);
    EXPECT_NE(std::string(arGetLastError(c)).find(word), std::string::npos) << arGetLastError(c);
  };
  ArOutputImage o{AR_OUTPUT_CEL, outputImage(good, VK_FORMAT_R8G8B8A8_UNORM, W, H)};
  o.image.width = W - 1;
  attempt(o, AR_ERROR_UNSUPPORTED_FORMAT, "view is");
  o.image = outputImage(small, VK_FORMAT_R8G8B8A8_UNORM, W, H);
  o.image.width = W - 1;
  attempt(o, AR_ERROR_UNSUPPORTED_FORMAT, "view is");
  o.image = outputImage(integer, VK_FORMAT_R8G8B8A8_UINT, W, H);
  attempt(o, AR_ERROR_UNSUPPORTED_FORMAT, "format");
  o.image = outputImage(noDst, VK_FORMAT_R8G8B8A8_UNORM, W, H);
  o.image.usage = VK_IMAGE_USAGE_SAMPLED_BIT;
  attempt(o, AR_ERROR_UNSUPPORTED_FORMAT, "TRANSFER_DST");
  o.image = outputImage(good, VK_FORMAT_R8G8B8A8_UNORM, W, H);
  o.image.finalLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  attempt(o, AR_ERROR_INVALID_ARGUMENT, "final layout");
  o.image = outputImage(good, VK_FORMAT_R8G8B8A8_UNORM, W, H);
  o.output = AR_OUTPUT_L;
  attempt(o, AR_ERROR_INVALID_ARGUMENT, "not requested");
  o.output = static_cast<ArOutput>(77);
  attempt(o, AR_ERROR_INVALID_ARGUMENT, "ArOutput");
  o.output = AR_OUTPUT_CEL;
  o.image.image = VK_NULL_HANDLE;
  attempt(o, AR_ERROR_INVALID_ARGUMENT, "null");
  {
    ArOutputImage two[2] = {{AR_OUTPUT_CEL, outputImage(good, VK_FORMAT_R8G8B8A8_UNORM, W, H)},
                            {AR_OUTPUT_S, outputImage(good, VK_FORMAT_R8G8B8A8_UNORM, W, H)}};
    ArRecordInfo ri = AR_RECORD_INFO_INIT;
    ri.outputs = two;
    ri.outputCount = 2;
    EXPECT_EQ(recordAndSubmit(v, ri), AR_ERROR_INVALID_ARGUMENT);
    ri.outputCount = 1;
    ri.outputs = nullptr;
    EXPECT_EQ(recordAndSubmit(v, ri), AR_ERROR_INVALID_ARGUMENT);
  }
  {
    ArRecordInfo ri = AR_RECORD_INFO_INIT;
    EXPECT_EQ(arRecordView(v, VK_NULL_HANDLE, &ri), AR_ERROR_INVALID_ARGUMENT);
    ArGBuffer gb{};
    ri.gbuffer = &gb;
    EXPECT_EQ(recordAndSubmit(v, ri), AR_ERROR_INVALID_ARGUMENT) << "a raster view takes no host G-buffer";
  }
  // The same call with a good image works: nothing was left half-recorded.
  o.image = outputImage(good, VK_FORMAT_R8G8B8A8_UNORM, W, H);
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  ri.outputs = &o;
  ri.outputCount = 1;
  EXPECT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);

  // A host-G-buffer view: the G-buffer's format, usage and layout are checked too.
  vi.gbufferSource = AR_GBUFFER_HOST;
  ArView hv = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &hv), AR_SUCCESS) << arGetLastError(c);
  DeviceImage n32 = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  DeviceImage k32 = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  auto gbImage = [&](const DeviceImage& img, VkFormat f) {
    ArImage a{};
    a.image = img.handle();
    a.view = img.view();
    a.format = f;
    a.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    a.width = W;
    a.height = H;
    a.currentLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    a.currentStages = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    a.finalLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    a.finalStages = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    a.finalAccess = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    return a;
  };
  ArGBuffer gb{gbImage(n32, VK_FORMAT_R32G32B32A32_SFLOAT), gbImage(k32, VK_FORMAT_R32G32B32A32_SFLOAT)};
  ri = AR_RECORD_INFO_INIT;
  EXPECT_EQ(recordAndSubmit(hv, ri), AR_ERROR_INVALID_ARGUMENT) << "no G-buffer given";
  ri.gbuffer = &gb;
  gb.normal.format = VK_FORMAT_R8G8B8A8_UNORM;
  EXPECT_EQ(recordAndSubmit(hv, ri), AR_ERROR_UNSUPPORTED_FORMAT);
  gb.normal.format = VK_FORMAT_R32G32B32A32_SFLOAT;
  gb.normal.usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  EXPECT_EQ(recordAndSubmit(hv, ri), AR_ERROR_UNSUPPORTED_FORMAT);
  gb.normal.usage |= VK_IMAGE_USAGE_SAMPLED_BIT;
  gb.curvature.currentLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  EXPECT_EQ(recordAndSubmit(hv, ri), AR_ERROR_INVALID_ARGUMENT);
  gb.curvature = gb.normal;
  EXPECT_EQ(recordAndSubmit(hv, ri), AR_ERROR_INVALID_ARGUMENT) << "the same image twice";
  gb.curvature = gbImage(k32, VK_FORMAT_R32G32B32A32_SFLOAT);
  gb.normal.view = VK_NULL_HANDLE;
  EXPECT_EQ(recordAndSubmit(hv, ri), AR_ERROR_INVALID_ARGUMENT);
  arDestroyContext(c);
  expectErrors();
}

TEST_F(CApiTest, UnsupportedDeviceIsRefused) {
  // The host's instance functions report a Vulkan 1.2 device: the module must refuse it.
  static PFN_vkGetPhysicalDeviceProperties real = nullptr;
  struct Fake {
    static VKAPI_ATTR void VKAPI_CALL props(VkPhysicalDevice pd, VkPhysicalDeviceProperties* p) {
      real(pd, p);
      p->apiVersion = VK_MAKE_API_VERSION(0, 1, 2, 0);
    }
    static VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL gipa(VkInstance i, const char* name) {
      if (std::strcmp(name, "vkGetPhysicalDeviceProperties") == 0) {
        real = reinterpret_cast<PFN_vkGetPhysicalDeviceProperties>(vkGetInstanceProcAddr(i, name));
        return reinterpret_cast<PFN_vkVoidFunction>(props);
      }
      return vkGetInstanceProcAddr(i, name);
    }
  };
  ArContextCreateInfo ci = contextInfo();
  ci.getInstanceProcAddr = Fake::gipa;
  ArContext c = nullptr;
  EXPECT_EQ(arCreateContext(&ci, &c), AR_ERROR_UNSUPPORTED_DEVICE);
  EXPECT_EQ(c, nullptr);
  EXPECT_NE(std::string(arGetLastError(nullptr)).find("1.3"), std::string::npos) << arGetLastError(nullptr);
  ci = contextInfo();
  ci.queueFamilyIndex = 999;
  EXPECT_NE(arCreateContext(&ci, &c), AR_SUCCESS);
  ci = contextInfo();
  ArAllocationCallbacks half{nullptr, CountingAllocator::allocate, nullptr, nullptr};
  ci.allocator = &half;
  EXPECT_EQ(arCreateContext(&ci, &c), AR_ERROR_INVALID_ARGUMENT);
  expectErrors();
}

// The same frame through the C API and through FrameRenderer (the tools' C++ path).
TEST_F(CApiTest, ResultsEqualTheCppPathBitForBit) {
  const uint32_t W = 72, H = 56;
  Mesh m = sphere();
  Mesh prepared = m;
  AR_ASSERT_OK(prepareMesh(prepared));

  FrameConfig fc;
  fc.width = W;
  fc.height = H;
  fc.styles = {Style::Cel, Style::Descriptor, Style::Minimal};
  fc.channels = {"S.X", "S.Y", "L"};
  fc.descriptor.alpha = prepared.autoAlpha;
  fc.descriptor.alphaMode = AlphaMode::Fixed;
  fc.timestamps = false;
  auto fr = FrameRenderer::create(ctx(), prepared, fc);
  AR_ASSERT_OK(fr);
  (*fr)->setCamera(testCamera());
  auto frame = (*fr)->render();
  AR_ASSERT_OK(frame);

  ArContext c = makeContext();
  ArMesh mesh = makeMesh(c, m);
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = W;
  vi.height = H;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT | AR_STYLE_DESCRIPTOR_BIT | AR_STYLE_MINIMAL_BIT;
  vi.outputs = 1u << AR_OUTPUT_S | 1u << AR_OUTPUT_L;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  const ArCamera cam = toArCamera(testCamera());
  ASSERT_EQ(arSetViewCamera(v, &cam), AR_SUCCESS);

  const VkImageUsageFlags usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  DeviceImage cel = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, usage);
  DeviceImage desc = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, usage);
  DeviceImage minimal = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, usage);
  DeviceImage S = hostImage(VK_FORMAT_R32G32_SFLOAT, W, H, usage);
  DeviceImage L = hostImage(VK_FORMAT_R32_SFLOAT, W, H, usage);
  const ArOutputImage outs[] = {{AR_OUTPUT_CEL, outputImage(cel, VK_FORMAT_R32G32B32A32_SFLOAT, W, H)},
                                {AR_OUTPUT_DESCRIPTOR, outputImage(desc, VK_FORMAT_R32G32B32A32_SFLOAT, W, H)},
                                {AR_OUTPUT_MINIMAL, outputImage(minimal, VK_FORMAT_R32G32B32A32_SFLOAT, W, H)},
                                {AR_OUTPUT_S, outputImage(S, VK_FORMAT_R32G32_SFLOAT, W, H)},
                                {AR_OUTPUT_L, outputImage(L, VK_FORMAT_R32_SFLOAT, W, H)}};
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  ri.outputs = outs;
  ri.outputCount = 5;
  ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);

  const size_t n = static_cast<size_t>(W) * H;
  auto channel = [&](const std::string& name) -> const std::vector<float>& {
    for (const auto& ch : frame->channels)
      if (ch.name == name) return ch.data;
    static const std::vector<float> none;
    ADD_FAILURE() << "no channel " << name;
    return none;
  };
  const std::vector<float> s = readFloat(S, VK_FORMAT_R32G32_SFLOAT, W, H);
  const std::vector<float> l = readFloat(L, VK_FORMAT_R32_SFLOAT, W, H);
  ASSERT_EQ(s.size(), 2 * n);
  size_t covered = 0;
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(std::memcmp(&s[2 * i], &channel("S.X")[i], 4), 0) << "S.X at " << i;
    ASSERT_EQ(std::memcmp(&s[2 * i + 1], &channel("S.Y")[i], 4), 0) << "S.Y at " << i;
    ASSERT_EQ(std::memcmp(&l[i], &channel("L")[i], 4), 0) << "L at " << i;
    covered += (s[2 * i] != 0.0f || s[2 * i + 1] != 0.0f);
  }
  EXPECT_GT(covered, n / 4) << "the sphere covers the middle of the frame";
  for (const auto& [style, image] : frame->styles) {
    const DeviceImage& mine = style == Style::Cel ? cel : style == Style::Descriptor ? desc : minimal;
    const std::vector<float> px = readFloat(mine, VK_FORMAT_R32G32B32A32_SFLOAT, W, H);
    for (size_t i = 0; i < n; ++i)
      for (int ch = 0; ch < 3; ++ch)
        ASSERT_EQ(std::memcmp(&px[4 * i + ch], &image.pixels[3 * i + ch], 4), 0) << styleName(style) << " at " << i;
  }
  arDestroyContext(c);
}

// A host G-buffer holding exactly what the module's raster writes gives the module's result.
TEST_F(CApiTest, HostGBufferEqualsTheModulesRaster) {
  const uint32_t W = 64, H = 48;
  Mesh m = sphere();
  ArContext c = makeContext();
  ArMesh mesh = makeMesh(c, m);
  Mesh prepared = m;
  AR_ASSERT_OK(prepareMesh(prepared));

  // The module's own G-buffer, read back as the SPEC section 11 channels.
  FrameConfig fc;
  fc.width = W;
  fc.height = H;
  fc.styles = {Style::Cel};
  fc.channels = {"N.X", "N.Y", "N.Z", "mask", "k1", "k2", "depth", "S.X", "S.Y"};
  fc.descriptor.alpha = prepared.autoAlpha;
  fc.descriptor.alphaMode = AlphaMode::Fixed;
  fc.timestamps = false;
  auto fr = FrameRenderer::create(ctx(), prepared, fc);
  AR_ASSERT_OK(fr);
  (*fr)->setCamera(testCamera());
  auto frame = (*fr)->render();
  AR_ASSERT_OK(frame);
  std::map<std::string, const std::vector<float>*> ch;
  for (const auto& x : frame->channels) ch[x.name] = &x.data;
  const size_t n = static_cast<size_t>(W) * H;
  std::vector<float> normal(4 * n), curvature(4 * n);
  for (size_t i = 0; i < n; ++i) {
    normal[4 * i] = (*ch["N.X"])[i];
    normal[4 * i + 1] = (*ch["N.Y"])[i];
    normal[4 * i + 2] = (*ch["N.Z"])[i];
    normal[4 * i + 3] = (*ch["mask"])[i];
    curvature[4 * i] = (*ch["k1"])[i];
    curvature[4 * i + 1] = (*ch["k2"])[i];
    curvature[4 * i + 2] = (*ch["depth"])[i];
    curvature[4 * i + 3] = (*ch["mask"])[i];
  }
  // Poison: the host's background pixels hold garbage where m = 0; the import zeroes them.
  for (size_t i = 0; i < n; ++i)
    if (normal[4 * i + 3] == 0.0f) normal[4 * i] = curvature[4 * i] = 123.0f;

  const ExternalState sampled{VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                              VK_ACCESS_2_SHADER_SAMPLED_READ_BIT};
  const VkImageUsageFlags usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  DeviceImage hn = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, usage);
  DeviceImage hk = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, usage);
  AR_ASSERT_OK(uploadImage(ctx(), hn.handle(), VK_FORMAT_R32G32B32A32_SFLOAT, W, H, normal.data(), normal.size() * 4, sampled));
  AR_ASSERT_OK(uploadImage(ctx(), hk.handle(), VK_FORMAT_R32G32B32A32_SFLOAT, W, H, curvature.data(), curvature.size() * 4, sampled));
  // The compact layout: the same values in half floats.
  DeviceImage hn16 = hostImage(VK_FORMAT_R16G16B16A16_SFLOAT, W, H, usage);
  DeviceImage hk16 = hostImage(VK_FORMAT_R16G16B16A16_SFLOAT, W, H, usage);
  auto toHalf = [](const std::vector<float>& f) {
    std::vector<uint16_t> h(f.size());
    for (size_t i = 0; i < f.size(); ++i) h[i] = glm::packHalf1x16(f[i]);
    return h;
  };
  const auto n16 = toHalf(normal), k16 = toHalf(curvature);
  AR_ASSERT_OK(uploadImage(ctx(), hn16.handle(), VK_FORMAT_R16G16B16A16_SFLOAT, W, H, n16.data(), n16.size() * 2, sampled));
  AR_ASSERT_OK(uploadImage(ctx(), hk16.handle(), VK_FORMAT_R16G16B16A16_SFLOAT, W, H, k16.data(), k16.size() * 2, sampled));

  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = W;
  vi.height = H;
  vi.gbufferSource = AR_GBUFFER_HOST;
  vi.mesh = mesh;  // for the automatic α
  vi.styles = AR_STYLE_CEL_BIT;
  vi.outputs = 1u << AR_OUTPUT_S;
  vi.maxFramesInFlight = 2;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  auto gbImage = [&](const DeviceImage& img, VkFormat f) {
    ArImage a{};
    a.image = img.handle();
    a.view = img.view();
    a.format = f;
    a.usage = usage;
    a.width = W;
    a.height = H;
    a.currentLayout = sampled.layout;
    a.currentStages = sampled.stages;
    a.currentAccess = sampled.access;
    a.finalLayout = sampled.layout;
    a.finalStages = sampled.stages;
    a.finalAccess = sampled.access;
    return a;
  };
  DeviceImage S = hostImage(VK_FORMAT_R32G32_SFLOAT, W, H, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  for (int layout = 0; layout < 2; ++layout) {
    const bool half = layout == 1;
    const VkFormat f = half ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R32G32B32A32_SFLOAT;
    const ArGBuffer gb{gbImage(half ? hn16 : hn, f), gbImage(half ? hk16 : hk, f)};
    ArOutputImage out{AR_OUTPUT_S, outputImage(S, VK_FORMAT_R32G32_SFLOAT, W, H)};
    ArRecordInfo ri = AR_RECORD_INFO_INIT;
    ri.frameIndex = static_cast<uint64_t>(layout);
    ri.gbuffer = &gb;
    ri.outputs = &out;
    ri.outputCount = 1;
    ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
    const std::vector<float> s = readFloat(S, VK_FORMAT_R32G32_SFLOAT, W, H);
    double maxDiff = 0.0;
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 2; ++k) {
        const float mine = s[2 * i + k], ref = (*ch[k ? "S.Y" : "S.X"])[i];
        ASSERT_TRUE(std::isfinite(mine));
        if (!half) {
          ASSERT_EQ(std::memcmp(&mine, &ref, 4), 0) << "S at " << i;
        }
        maxDiff = std::max(maxDiff, std::abs(static_cast<double>(mine) - ref));
      }
    // Half floats carry 11 significant bits (relative error 2^-11 ≈ 4.9e-4) in n and k; S is a
    // smooth function of both (tanh, Gaussian sums, a square root away from zero), so its error
    // stays within a few times that, far below the 1e-2 allowed here.
    if (half) {
      EXPECT_LT(maxDiff, 1e-2) << "compact G-buffer";
    } else {
      EXPECT_EQ(maxDiff, 0.0);
    }
  }
  arDestroyContext(c);
}

TEST_F(CApiTest, NeverSubmitsOrWaitsAndResizesKeepPipelines) {
  gModuleQueueCalls = 0;
  ArContext c = makeContext(/*countQueues=*/true);
  ASSERT_NE(c, nullptr);
  ArMesh mesh = makeMesh(c, icosphere(1.0, 2), 2);
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = 24;
  vi.height = 24;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT | AR_STYLE_CARTOON_BIT | AR_STYLE_EXAGGERATED_BIT;
  ArStyleParams sp;
  arDefaultStyleParams(&sp);
  sp.levels = 2;
  vi.style = &sp;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  DeviceImage out = hostImage(VK_FORMAT_R8G8B8A8_UNORM, 24, 24, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  ArOutputImage o{AR_OUTPUT_CARTOON, outputImage(out, VK_FORMAT_R8G8B8A8_UNORM, 24, 24)};
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  ri.outputs = &o;
  ri.outputCount = 1;
  for (uint64_t f = 0; f < 3; ++f) {
    ri.frameIndex = f;
    ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
    o.image.currentLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  }
  EXPECT_EQ(arReleaseStaging(c), AR_SUCCESS);
  sp.arm = "three-tone";
  ASSERT_EQ(arSetViewParams(v, nullptr, &sp), AR_SUCCESS) << arGetLastError(c);  // a new texture: staged
  // Resizes rebuild the graph, not the pipelines.
  const int pipelines = gModulePipelines.load();
  EXPECT_GT(pipelines, 5);
  for (uint32_t s : {31u, 17u, 24u}) ASSERT_EQ(arResizeView(v, s, s), AR_SUCCESS);
  EXPECT_EQ(gModulePipelines.load(), pipelines) << "a resize created pipelines";
  ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
  const std::vector<uint8_t> px = *readbackImage(ctx(), out.handle(), VK_FORMAT_R8G8B8A8_UNORM, 24, 24, afterOutput());
  std::set<uint32_t> colours;
  for (size_t i = 0; i < px.size(); i += 4) colours.insert(px[i] | px[i + 1] << 8 | px[i + 2] << 16);
  EXPECT_GT(colours.size(), 3u) << "the cartoon image has shading";
  arDestroyContext(c);
  EXPECT_EQ(gModuleQueueCalls.load(), 0) << "the module submitted or waited on the host's device";
}

TEST_F(CApiTest, ThousandResizesNeitherExhaustPoolsNorGrowMemory) {
  CountingAllocator cpu;
  CountingDeviceMemory gpuMem;
  gpuMem.ctx = &ctx();
  const ArAllocationCallbacks ac = cpu.callbacks();
  const ArDeviceMemoryCallbacks dc = gpuMem.callbacks();
  ArContextCreateInfo ci = contextInfo();
  ci.allocator = &ac;
  ci.deviceMemory = &dc;
  ArContext c = nullptr;
  ASSERT_EQ(arCreateContext(&ci, &c), AR_SUCCESS) << arGetLastError(nullptr);
  ArMesh mesh = makeMesh(c, icosphere(1.0, 2));
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = 16;
  vi.height = 16;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT | AR_STYLE_DESCRIPTOR_BIT;
  vi.outputs = 1u << AR_OUTPUT_S;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  EXPECT_GT(cpu.total, 0u) << "Vulkan objects and handles use the host allocator";

  size_t cpuAt100 = 0, heapAt100 = 0;
  int gpuAt100 = 0;
  uint32_t maxPools = 0;
  for (int i = 0; i < 1000; ++i) {
    const bool checkpoint = i == 100 || i == 999;
    const uint32_t w = checkpoint ? 16 : 8 + static_cast<uint32_t>(i % 57);
    const uint32_t h = checkpoint ? 16 : 8 + static_cast<uint32_t>((i * 7) % 43);
    ASSERT_EQ(arResizeView(v, w, h), AR_SUCCESS) << "resize " << i << ": " << arGetLastError(c);
    ArMemoryInfo mem{};
    mem.structSize = sizeof mem;
    ASSERT_EQ(arGetViewMemory(v, &mem), AR_SUCCESS);
    maxPools = std::max(maxPools, mem.descriptorPools);
    if (i % 100 == 0 || i == 999) {
      ArRecordInfo ri = AR_RECORD_INFO_INIT;
      ri.frameIndex = static_cast<uint64_t>(i);
      ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
      ASSERT_EQ(arReleaseStaging(c), AR_SUCCESS);
    }
    if (i == 100 || i == 999) {
      // The same size (16x16) at both points: every resize must have freed what the previous
      // graph held, so the live counts are equal.
      if (i == 100) {
        cpuAt100 = cpu.liveCount();
        gpuAt100 = gpuMem.live.load();
        heapAt100 = mallinfo2().uordblks;
      } else {
        EXPECT_EQ(cpu.liveCount(), cpuAt100) << "host allocations of Vulkan objects grew";
        EXPECT_EQ(gpuMem.live.load(), gpuAt100) << "device allocations grew";
        const double grown = static_cast<double>(mallinfo2().uordblks) - static_cast<double>(heapAt100);
        // 2 MiB over 900 resizes catches a leak of ~2.3 KiB per resize; below that, the driver's
        // worker threads and the allocator's arenas move the figure: 0.30–0.50 MiB in 12 runs
        // alone or beside another GPU test, once 1.04 MiB under ctest -j2 (2026-12-21).
        EXPECT_LT(grown, 2.0 * 1024.0 * 1024.0) << "the C heap grew by " << grown << " bytes over 900 resizes";
      }
    }
  }
  EXPECT_LE(maxPools, 2u) << "the graph's descriptor pools grow with resizes";
  arDestroyContext(c);
  EXPECT_EQ(cpu.liveCount(), 0u) << "everything allocated through the host's callbacks was freed";
  EXPECT_EQ(gpuMem.live.load(), 0);
}

TEST_F(CApiTest, RandomCallSequencesAlwaysAnswer) {
  const uint32_t seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  ArContext c = makeContext();
  ArMesh mesh = makeMesh(c, icosphere(1.0, 2));
  ArDescriptorParams dp;
  arDefaultDescriptorParams(&dp);
  dp.lod = AR_LOD_FOCUS;
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = 24;
  vi.height = 20;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT | AR_STYLE_MINIMAL_BIT | AR_STYLE_DESCRIPTOR_BIT;
  vi.outputs = 1u << AR_OUTPUT_S | 1u << AR_OUTPUT_SIGMA;
  vi.descriptor = &dp;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  uint32_t w = 24, h = 20;
  const bool hasGraph = true;
  auto pick = [&](float lo, float hi) { return lo + (hi - lo) * u(rng); };
  for (int step = 0; step < 120; ++step) {
    const int op = static_cast<int>(rng() % 5);
    ArResult r = AR_SUCCESS;
    if (op == 0) {
      ArDescriptorParams p = dp;
      p.sigma = pick(0.0f, 80.0f);
      p.alphaL = pick(-0.5f, 2.0f);
      p.beta = pick(-15.0f, 15.0f);
      p.epsilon = pick(-0.1f, 1.2f);
      p.focusX = pick(-50.0f, 80.0f);
      p.focusRadius = pick(-5.0f, 200.0f);
      p.scales = rng() % 3 == 0 ? 5 : dp.scales;
      r = arSetViewParams(v, &p, nullptr);
    } else if (op == 1) {
      ArStyleParams s;
      arDefaultStyleParams(&s);
      s.light[0] = pick(-1, 1);
      s.light[1] = pick(-1, 1);
      s.light[2] = rng() % 4 == 0 ? 0.0f : pick(-1, 1);
      if (rng() % 6 == 0) s.light[0] = s.light[1] = s.light[2] = 0.0f;
      s.minimalBand = pick(-0.2f, 1.2f);
      r = arSetViewParams(v, nullptr, &s);
    } else if (op == 2) {
      const uint32_t nw = rng() % 9 == 0 ? 0 : 1 + rng() % 48, nh = 1 + rng() % 40;
      r = arResizeView(v, nw, nh);
      if (r == AR_SUCCESS) {
        w = nw;
        h = nh;
      }
      // A refused size leaves the view as it was (the only failure a resize has here).
      if (r != AR_SUCCESS) {
        EXPECT_EQ(r, AR_ERROR_INVALID_ARGUMENT);
      }
    } else if (op == 3) {
      ArCamera cam = toArCamera(testCamera());
      if (rng() % 5 == 0) cam.projection[rng() % 16] = std::nanf("");
      r = arSetViewCamera(v, &cam);
    } else {
      DeviceImage out = hostImage(VK_FORMAT_R16G16B16A16_SFLOAT, w, h,
                                  VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
      ArOutputImage o{static_cast<ArOutput>(std::array<int, 4>{AR_OUTPUT_CEL, AR_OUTPUT_S, AR_OUTPUT_SIGMA, AR_OUTPUT_L}[rng() % 4]),
                      outputImage(out, VK_FORMAT_R16G16B16A16_SFLOAT, w, h)};
      if (rng() % 4 == 0) o.image.width += 1;
      ArRecordInfo ri = AR_RECORD_INFO_INIT;
      ri.frameIndex = static_cast<uint64_t>(step);
      ri.outputs = &o;
      ri.outputCount = 1;
      r = recordAndSubmit(v, ri);
      const bool expectOk = hasGraph && o.output != AR_OUTPUT_L && o.image.width == w;
      EXPECT_EQ(r == AR_SUCCESS, expectOk) << "step " << step << ": " << arResultString(r) << " " << arGetLastError(c);
    }
    EXPECT_TRUE(r == AR_SUCCESS || r == AR_ERROR_INVALID_ARGUMENT || r == AR_ERROR_UNSUPPORTED_FORMAT)
        << "step " << step << " op " << op << ": " << arResultString(r) << " " << arGetLastError(c);
    if (r != AR_SUCCESS) {
      EXPECT_STRNE(arGetLastError(c), "") << "a failure always says why";
    }
  }
  // Whatever happened, a valid resize and record still give a finite frame.
  ASSERT_EQ(arResizeView(v, 20, 16), AR_SUCCESS);
  DeviceImage S = hostImage(VK_FORMAT_R32G32_SFLOAT, 20, 16, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  ArOutputImage o{AR_OUTPUT_S, outputImage(S, VK_FORMAT_R32G32_SFLOAT, 20, 16)};
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  ri.outputs = &o;
  ri.outputCount = 1;
  ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
  for (float x : readFloat(S, VK_FORMAT_R32G32_SFLOAT, 20, 16)) ASSERT_TRUE(std::isfinite(x) && std::abs(x) <= 1.0f);
  arDestroyContext(c);
  expectErrors();
}

} // namespace ar::test

namespace ar::test {

// A host that skins its own mesh: it hands over its deformed positions each frame, the module
// records the curvature passes and writes (k1, k2) per vertex into a buffer the host binds.
TEST_F(CApiTest, DeformerRecomputesCurvaturesOfTheHostsPositions) {
  gModuleQueueCalls = 0;
  ArContext c = makeContext(/*countQueues=*/true);
  Mesh rest = icosphere(1.0, 3);
  ArMesh mesh = makeMesh(c, rest);
  AR_ASSERT_OK(prepareMesh(rest));
  ArDeformerCreateInfo di = AR_DEFORMER_CREATE_INFO_INIT;
  di.mesh = mesh;
  di.maxFramesInFlight = 2;
  ArDeformer d = nullptr;
  ASSERT_EQ(arCreateDeformer(c, &di, &d), AR_SUCCESS) << arGetLastError(c);
  ArDeformerOutputs outs{};
  outs.structSize = sizeof outs;
  ASSERT_EQ(arGetDeformerOutputs(d, &outs), AR_SUCCESS);
  EXPECT_EQ(outs.vertexCount, rest.positions.size());
  ASSERT_NE(outs.curvatures, VK_NULL_HANDLE);

  // The host's skinning output: an ellipsoid (the sphere scaled per axis), 16-byte stride.
  const size_t n = rest.positions.size();
  auto host = Buffer::create(ctx(), n * 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                             MemoryUsage::Upload);
  AR_ASSERT_OK(host);
  for (int frame = 0; frame < 3; ++frame) {
    const glm::vec3 scale(1.0f, 0.8f - 0.1f * frame, 0.6f);
    std::vector<glm::vec3> positions(n);
    for (size_t v = 0; v < n; ++v) {
      positions[v] = rest.positions[v] * scale;
      std::memcpy(static_cast<char*>(host->mapped()) + 16 * v, &positions[v], 12);
    }
    host->flush();
    ArVertexPositions src{host->handle(), 0, 16, VK_FORMAT_R32G32B32_SFLOAT,
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                          VK_ACCESS_2_HOST_WRITE_BIT};
    ArResult r = AR_SUCCESS;
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { r = arRecordDeformer(d, cmd, &src); }));
    ASSERT_EQ(r, AR_SUCCESS) << arGetLastError(c);
    auto bytes = readbackBuffer(ctx(), outs.curvatures, n * 8);
    AR_ASSERT_OK(bytes);
    std::vector<float> k(2 * n);
    std::memcpy(k.data(), bytes->data(), k.size() * 4);
    // The CPU estimator (double) on the same positions and the rest's topology.
    auto ref = meshAtPositions(rest, positions);
    AR_ASSERT_OK(ref);
    double maxK = 0.0, err = 0.0;
    for (size_t v = 0; v < n; ++v) {
      maxK = std::max({maxK, std::abs(double(ref->k1[v])), std::abs(double(ref->k2[v]))});
      err = std::max({err, std::abs(double(k[2 * v]) - ref->k1[v]), std::abs(double(k[2 * v + 1]) - ref->k2[v])});
    }
    EXPECT_LE(err, 1e-4 * maxK) << "frame " << frame;
    EXPECT_GT(maxK, 1.5) << "an ellipsoid with semi-axes 1, <0.8, 0.6 bends more than the unit sphere";
  }
  ArVertexPositions bad{host->handle(), 0, 16, VK_FORMAT_R32G32B32_SFLOAT, VK_BUFFER_USAGE_TRANSFER_DST_BIT, 0, 0};
  EXPECT_EQ(arRecordDeformer(d, reinterpret_cast<VkCommandBuffer>(&bad), &bad), AR_ERROR_UNSUPPORTED_FORMAT);
  bad.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  bad.stride = 10;
  EXPECT_EQ(arRecordDeformer(d, reinterpret_cast<VkCommandBuffer>(&bad), &bad), AR_ERROR_INVALID_ARGUMENT);
  bad.format = VK_FORMAT_R16G16B16_SFLOAT;
  EXPECT_EQ(arRecordDeformer(d, reinterpret_cast<VkCommandBuffer>(&bad), &bad), AR_ERROR_UNSUPPORTED_FORMAT);
  EXPECT_EQ(arRecordDeformer(nullptr, nullptr, &bad), AR_ERROR_INVALID_HANDLE);
  di.mesh = nullptr;
  ArDeformer d2 = nullptr;
  EXPECT_EQ(arCreateDeformer(c, &di, &d2), AR_ERROR_INVALID_HANDLE);
  arDestroyContext(c);  // destroys the deformer with it
  EXPECT_EQ(arGetDeformerOutputs(d, &outs), AR_ERROR_INVALID_HANDLE);
  EXPECT_EQ(gModuleQueueCalls.load(), 0) << "the module submitted or waited";
  expectErrors();
}

} // namespace ar::test

// --- What the interactive viewer (ar-view) needs: ARM from memory, the raw curvature output,
// per-pass GPU timings -------------------------------------------------------------------------
namespace ar::test {
namespace {

class CApiViewerTest : public CApiTest {
protected:
  // Renders one cel frame of `v` (module raster) and reads it back (RGBA32F).
  std::vector<float> cel(ArView v, uint32_t W, uint32_t H, uint64_t frame) {
    DeviceImage img = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H,
                                VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    const ArOutputImage out{AR_OUTPUT_CEL, outputImage(img, VK_FORMAT_R32G32B32A32_SFLOAT, W, H)};
    ArRecordInfo ri = AR_RECORD_INFO_INIT;
    ri.frameIndex = frame;
    ri.outputs = &out;
    ri.outputCount = 1;
    EXPECT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(nullptr);
    return readFloat(img, VK_FORMAT_R32G32B32A32_SFLOAT, W, H);
  }
  // An output image filled with NaN, in `state`, so that a pixel the module does not write
  // shows up.
  DeviceImage poisoned(VkFormat f, uint32_t w, uint32_t h, uint32_t channels, const ExternalState& state) {
    DeviceImage img = hostImage(f, w, h, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    const std::vector<float> nan(static_cast<size_t>(w) * h * channels, std::numeric_limits<float>::quiet_NaN());
    EXPECT_TRUE(uploadImage(ctx(), img.handle(), f, w, h, nan.data(), nan.size() * 4, state).ok());
    return img;
  }
};

} // namespace

// The ARM given from memory gives the cel image of the same texels saved as a 16-bit PNG and
// named in ArStyleParams::arm. Texels that are exact 16-bit codes load back as the same floats,
// so those frames are equal bit for bit; arbitrary floats are within the PNG's quantization
// (0.5/65535 per texel), and cel is a convex (bilinear) combination of texels (per channel, the
// gray ink r or 1 − r alike), so the frames differ by at most that.
TEST_F(CApiViewerTest, ArmFromMemoryRendersLikeTheSameTexelsAsA16BitPng) {
  const uint32_t W = 64, H = 48;
  ArContext c = makeContext();
  ArMesh mesh = makeMesh(c, sphere());
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = W;
  vi.height = H;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  const ArCamera cam = toArCamera(testCamera());
  ASSERT_EQ(arSetViewCamera(v, &cam), AR_SUCCESS);

  const std::string dir = (std::filesystem::temp_directory_path() / ("ar-capi-arm-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  uint64_t frame = 0;
  for (int kind = 0; kind < 3; ++kind) {
    // Gray, colour, and a gray picture given as RGB (the file loads as gray: so must memory).
    const uint32_t channels = kind == 0 ? 1u : 3u;
    SCOPED_TRACE(kind);
    const uint32_t AW = 48, AH = 40;  // not the built-ins' 256x256: the texture changes size
    Image arm = Image::filled(AW, AH, channels);
    for (float& x : arm.pixels) x = uni(rng);
    if (kind == 2)
      for (size_t i = 0; i < arm.pixels.size(); i += 3) arm.pixels[i + 1] = arm.pixels[i + 2] = arm.pixels[i];
    const std::string path = dir + "/arm" + std::to_string(kind) + ".png";
    AR_ASSERT_OK(writePng16(path, arm, false));
    auto q = loadArm(path);  // the quantized texels, as the file gives them
    AR_ASSERT_OK(q);
    ASSERT_EQ(q->channels, kind == 1 ? 3u : 1u);
    if (kind == 2) {  // memory gets the RGB texels, quantized, as the host holds them
      std::vector<float> rgb(3 * q->pixels.size());
      for (size_t i = 0; i < q->pixels.size(); ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = q->pixels[i];
      q->pixels = std::move(rgb);
      q->channels = 3;
    }

    ArStyleParams sp;
    arDefaultStyleParams(&sp);
    sp.arm = path.c_str();
    ASSERT_EQ(arSetViewParams(v, nullptr, &sp), AR_SUCCESS) << arGetLastError(c);
    const std::vector<float> fromFile = cel(v, W, H, frame++);

    ArTextureData td = AR_TEXTURE_DATA_INIT;
    td.width = AW;
    td.height = AH;
    td.channels = channels;
    td.pixels = q->pixels.data();
    ASSERT_EQ(arSetViewArmData(v, &td), AR_SUCCESS) << arGetLastError(c);
    const std::vector<float> fromQuantized = cel(v, W, H, frame++);
    ASSERT_EQ(fromQuantized.size(), fromFile.size());
    size_t inked = 0;
    for (size_t i = 0; i < fromFile.size(); ++i) {
      ASSERT_EQ(std::memcmp(&fromQuantized[i], &fromFile[i], 4), 0) << "cel at " << i / 4 << " channel " << i % 4;
      inked += i % 4 == 0 && fromFile[i] != fromFile[0];
    }
    EXPECT_GT(inked, 100u) << "the ARM shows on the sphere";

    td.pixels = arm.pixels.data();  // the unquantized floats
    ASSERT_EQ(arSetViewArmData(v, &td), AR_SUCCESS) << arGetLastError(c);
    const std::vector<float> fromFloats = cel(v, W, H, frame++);
    double maxDiff = 0.0;
    for (size_t i = 0; i < fromFile.size(); ++i) maxDiff = std::max(maxDiff, std::abs(double(fromFloats[i]) - fromFile[i]));
    EXPECT_LE(maxDiff, 0.5 / 65535.0 + 1e-6);

    // The style's arm now names the memory texels: keeping that name keeps them while other
    // fields change; a file name loads the file again.
    sp.arm = AR_ARM_FROM_MEMORY;
    ASSERT_EQ(arSetViewParams(v, nullptr, &sp), AR_SUCCESS) << arGetLastError(c);
    const std::vector<float> kept = cel(v, W, H, frame++);
    ASSERT_EQ(std::memcmp(kept.data(), fromFloats.data(), kept.size() * 4), 0);
    ASSERT_EQ(arSetViewArmData(v, &td), AR_SUCCESS);
    sp.arm = path.c_str();
    ASSERT_EQ(arSetViewParams(v, nullptr, &sp), AR_SUCCESS) << arGetLastError(c);
    const std::vector<float> reloaded = cel(v, W, H, frame++);
    ASSERT_EQ(std::memcmp(reloaded.data(), fromFile.data(), reloaded.size() * 4), 0);
  }

  // Bad data: refused, the view unchanged (it still renders the file's ARM).
  const std::vector<float> before = cel(v, W, H, frame++);
  std::vector<float> px(16 * 16 * 4, 0.5f);
  auto refused = [&](ArTextureData td, const char* what) {
    EXPECT_EQ(arSetViewArmData(v, &td), AR_ERROR_INVALID_ARGUMENT) << what;
  };
  EXPECT_EQ(arSetViewArmData(v, nullptr), AR_ERROR_INVALID_ARGUMENT);
  ArTextureData good = AR_TEXTURE_DATA_INIT;
  good.width = good.height = 16;
  good.channels = 1;
  good.pixels = px.data();
  ArTextureData bad = good;
  bad.width = 0;
  refused(bad, "zero width");
  bad = good;
  bad.height = 0;
  refused(bad, "zero height");
  bad = good;
  bad.width = 1;
  refused(bad, "one texel wide");
  bad = good;
  bad.width = 9000;
  refused(bad, "9000 wide");  // checked before the pixels are read
  bad = good;
  bad.channels = 0;
  refused(bad, "0 channels");
  bad = good;
  bad.channels = 5;
  refused(bad, "5 channels");
  bad = good;
  bad.pixels = nullptr;
  refused(bad, "no pixels");
  px[37] = std::numeric_limits<float>::quiet_NaN();
  refused(good, "a NaN texel");
  px[37] = std::numeric_limits<float>::infinity();
  refused(good, "an infinite texel");
  bad = good;
  bad.structSize = 4;
  EXPECT_EQ(arSetViewArmData(v, &bad), AR_ERROR_STRUCT_SIZE);
  EXPECT_EQ(arSetViewArmData(nullptr, &good), AR_ERROR_INVALID_HANDLE);
  const std::vector<float> after = cel(v, W, H, frame++);
  ASSERT_EQ(std::memcmp(after.data(), before.data(), after.size() * 4), 0) << "a refused ARM changed the view";
  // Out-of-range finite values are clamped, as a file's are.
  px[37] = 7.0f;
  px[38] = -3.0f;
  EXPECT_EQ(arSetViewArmData(v, &good), AR_SUCCESS) << arGetLastError(c);
  std::filesystem::remove_all(dir);
  arDestroyContext(c);
  expectErrors();
}

// AR_OUTPUT_CURVATURE is the G-buffer's (k1, k2, depth, m): for the module's raster of a
// sphere of radius R, k1 = k2 ≈ 1/R on covered pixels (within the mesh's vertex values:
// perspective-correct interpolation is a convex combination), depth = the ray's hit of the
// sphere, background exactly 0; for a host G-buffer, exactly the host's values on covered
// pixels and 0 on the background (the import's zeroing).
TEST_F(CApiViewerTest, CurvatureOutputIsTheGBuffersCurvatureImage) {
  const uint32_t W = 64, H = 48;
  const double R = 2.0;
  ArContext c = makeContext();
  Mesh m = icosphere(R, 4);
  ArMesh mesh = makeMesh(c, m);
  std::vector<float> k1k2(2 * m.positions.size());
  ASSERT_EQ(arGetMeshCurvatures(mesh, k1k2.data(), static_cast<uint32_t>(m.positions.size())), AR_SUCCESS);
  const auto [kMin, kMax] = std::minmax_element(k1k2.begin(), k1k2.end());
  ASSERT_NEAR(*kMin, 1.0 / R, 0.05 / R);
  ASSERT_NEAR(*kMax, 1.0 / R, 0.05 / R);

  Camera camera;
  {
    OrbitParams o;
    o.azimuthDeg = 20.0f;
    o.elevationDeg = 15.0f;
    auto cam = orbitCamera(glm::vec3(0.0f), static_cast<float>(R), float(W) / float(H), o);
    AR_ASSERT_OK(cam);
    camera = *cam;
  }
  const ExternalState ready{VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT};
  auto outputOf = [&](const DeviceImage& img) {
    ArImage a = outputImage(img, VK_FORMAT_R32G32B32A32_SFLOAT, W, H);
    a.currentLayout = ready.layout;  // the poisoned content is there to be overwritten
    a.currentStages = ready.stages;
    a.currentAccess = ready.access;
    return a;
  };

  // The module's raster.
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = W;
  vi.height = H;
  vi.mesh = mesh;
  vi.outputs = 1u << AR_OUTPUT_CURVATURE;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  const ArCamera cam = toArCamera(camera);
  ASSERT_EQ(arSetViewCamera(v, &cam), AR_SUCCESS);
  DeviceImage K = poisoned(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, 4, ready);
  ArOutputImage out{AR_OUTPUT_CURVATURE, outputOf(K)};
  ArRecordInfo ri = AR_RECORD_INFO_INIT;
  ri.outputs = &out;
  ri.outputCount = 1;
  ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
  const std::vector<float> k = readFloat(K, VK_FORMAT_R32G32B32A32_SFLOAT, W, H);
  ASSERT_EQ(k.size(), size_t(4) * W * H);

  // CPU rays through the pixel centres (Vulkan NDC, y down as arPerspective's projection).
  const glm::dmat4 inv = glm::inverse(glm::dmat4(camera.projection) * glm::dmat4(camera.view));
  const glm::dmat4 view = glm::dmat4(camera.view);
  size_t covered = 0, inside = 0;
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      const float* p = &k[(size_t(y) * W + x) * 4];
      for (int ch = 0; ch < 4; ++ch) ASSERT_TRUE(std::isfinite(p[ch])) << "pixel (" << x << ", " << y << ") not written";
      const glm::dvec2 ndc((x + 0.5) / W * 2.0 - 1.0, (y + 0.5) / H * 2.0 - 1.0);
      glm::dvec4 a = inv * glm::dvec4(ndc, 0.0, 1.0), b = inv * glm::dvec4(ndc, 1.0, 1.0);
      const glm::dvec3 o = glm::dvec3(a) / a.w, d = glm::normalize(glm::dvec3(b) / b.w - o);
      const double bq = glm::dot(o, d), disc = bq * bq - (glm::dot(o, o) - R * R);
      // Miss distance of the ray from the sphere's centre, relative to R.
      const double miss = std::sqrt(std::max(0.0, glm::dot(o, o) - bq * bq)) / R;
      const bool m1 = p[3] == 1.0f;
      covered += m1;
      ASSERT_TRUE(p[3] == 0.0f || m1) << "m is 0 or 1";
      if (!m1) {
        ASSERT_EQ(p[0], 0.0f);
        ASSERT_EQ(p[1], 0.0f);
        ASSERT_EQ(p[2], 0.0f);
        ASSERT_GT(miss, 0.95) << "pixel (" << x << ", " << y << ") well inside the sphere is background";
        continue;
      }
      ASSERT_LT(miss, 1.0 + 1e-4) << "pixel (" << x << ", " << y << ") outside the sphere is covered";
      ASSERT_GE(p[0], p[1]) << "k1 >= k2";
      // Right at the silhouette the raster may show a back face (grazing depths): its
      // curvatures are the flipped ones (SPEC section 0), (k1, k2) -> (-k2, -k1).
      const bool back = p[0] < 0.0f && miss > 0.97;
      const float lo = back ? -p[0] : p[1], hi = back ? -p[1] : p[0];
      ASSERT_GE(lo, *kMin - 1e-5) << "at (" << x << ", " << y << "), miss " << miss << ", k1 " << p[0];
      ASSERT_LE(hi, *kMax + 1e-5) << "at (" << x << ", " << y << "), miss " << miss;
      if (miss < 0.9) {  // away from the silhouette the polyhedron's depth is the sphere's
        ++inside;
        const glm::dvec3 hit = o + (-bq - std::sqrt(disc)) * d;
        const double depth = -(view * glm::dvec4(hit, 1.0)).z;
        ASSERT_NEAR(p[2], depth, 0.01 * R) << "depth at (" << x << ", " << y << ")";
      }
    }
  EXPECT_GT(inside, size_t(W) * H / 8);
  EXPECT_GT(covered, inside);

  // A host G-buffer: random covered pixels with arbitrary curvatures, garbage on the background.
  const size_t n = size_t(W) * H;
  std::vector<float> normal(4 * n), curvature(4 * n);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(-3.0f, 3.0f);
  for (size_t i = 0; i < n; ++i) {
    const bool cov = (i * 7919) % 5 != 0;
    const float k1 = uni(rng), k2 = uni(rng);
    normal[4 * i + 0] = cov ? 0.0f : 9.0f;
    normal[4 * i + 1] = 0.0f;
    normal[4 * i + 2] = 1.0f;
    normal[4 * i + 3] = cov ? 1.0f : 0.0f;
    curvature[4 * i + 0] = std::max(k1, k2);
    curvature[4 * i + 1] = std::min(k1, k2);
    curvature[4 * i + 2] = cov ? 1.0f + std::abs(uni(rng)) : 77.0f;
    curvature[4 * i + 3] = normal[4 * i + 3];
  }
  const ExternalState sampled{VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                              VK_ACCESS_2_SHADER_SAMPLED_READ_BIT};
  const VkImageUsageFlags usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  DeviceImage hn = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, usage);
  DeviceImage hk = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, usage);
  AR_ASSERT_OK(uploadImage(ctx(), hn.handle(), VK_FORMAT_R32G32B32A32_SFLOAT, W, H, normal.data(), normal.size() * 4, sampled));
  AR_ASSERT_OK(uploadImage(ctx(), hk.handle(), VK_FORMAT_R32G32B32A32_SFLOAT, W, H, curvature.data(), curvature.size() * 4, sampled));
  auto gbImage = [&](const DeviceImage& img) {
    ArImage a{};
    a.image = img.handle();
    a.view = img.view();
    a.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    a.usage = usage;
    a.width = W;
    a.height = H;
    a.currentLayout = a.finalLayout = sampled.layout;
    a.currentStages = a.finalStages = sampled.stages;
    a.currentAccess = a.finalAccess = sampled.access;
    return a;
  };
  ArDescriptorParams dp;
  arDefaultDescriptorParams(&dp);
  dp.alpha = 1.0f;
  vi.gbufferSource = AR_GBUFFER_HOST;
  vi.mesh = nullptr;
  vi.descriptor = &dp;
  vi.maxFramesInFlight = 2;
  ArView hv = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &hv), AR_SUCCESS) << arGetLastError(c);
  const ArGBuffer gb{gbImage(hn), gbImage(hk)};
  for (uint64_t frame = 0; frame < 2; ++frame) {  // both import descriptor sets
    DeviceImage HK = poisoned(VK_FORMAT_R32G32B32A32_SFLOAT, W, H, 4, ready);
    out = {AR_OUTPUT_CURVATURE, outputOf(HK)};
    ri.frameIndex = frame;
    ri.gbuffer = &gb;
    ASSERT_EQ(recordAndSubmit(hv, ri), AR_SUCCESS) << arGetLastError(c);
    const std::vector<float> hkOut = readFloat(HK, VK_FORMAT_R32G32B32A32_SFLOAT, W, H);
    for (size_t i = 0; i < n; ++i) {
      const bool cov = normal[4 * i + 3] == 1.0f;
      for (int ch = 0; ch < 4; ++ch) {
        const float want = cov ? curvature[4 * i + ch] : 0.0f;
        ASSERT_EQ(std::memcmp(&hkOut[4 * i + ch], &want, 4), 0) << "pixel " << i << " channel " << ch;
      }
    }
  }
  arDestroyContext(c);
}

// Per-pass GPU timings of a recording the host waited for; none for a frame never recorded
// or one whose timestamp range a later recording took over; none after a resize.
TEST_F(CApiViewerTest, PassTimingsOfCompletedRecordings) {
  const uint32_t W = 48, H = 40;
  ArContext c = makeContext();
  ArMesh mesh = makeMesh(c, sphere());
  ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
  vi.width = W;
  vi.height = H;
  vi.mesh = mesh;
  vi.styles = AR_STYLE_CEL_BIT;
  vi.outputs = 1u << AR_OUTPUT_CURVATURE;
  vi.maxFramesInFlight = 2;
  ArView v = nullptr;
  ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
  uint32_t count = 0;
  EXPECT_EQ(arGetViewPassTimings(v, 0, nullptr, &count), AR_ERROR_INVALID_STATE) << "nothing recorded yet";
  EXPECT_EQ(arGetViewPassTimings(v, 0, nullptr, nullptr), AR_ERROR_INVALID_ARGUMENT);
  count = 3;
  EXPECT_EQ(arGetViewPassTimings(v, 0, nullptr, &count), AR_ERROR_INVALID_ARGUMENT) << "capacity without an array";
  EXPECT_EQ(arGetViewPassTimings(nullptr, 0, nullptr, &count), AR_ERROR_INVALID_HANDLE);

  const bool timestamps = ctx().timestampValidBits() > 0;
  ArMemoryInfo mem{};
  mem.structSize = sizeof mem;
  ASSERT_EQ(arGetViewMemory(v, &mem), AR_SUCCESS);
  auto checkFrame = [&](uint64_t frame) {
    SCOPED_TRACE(frame);
    uint32_t n = 0;
    ASSERT_EQ(arGetViewPassTimings(v, frame, nullptr, &n), AR_SUCCESS) << arGetLastError(c);
    ASSERT_EQ(n, mem.passes);
    std::vector<ArPassTiming> t(n + 2, ArPassTiming{nullptr, -1.0});
    uint32_t cap = n + 2;
    ASSERT_EQ(arGetViewPassTimings(v, frame, t.data(), &cap), AR_SUCCESS) << arGetLastError(c);
    ASSERT_EQ(cap, n);
    std::set<std::string> names;
    for (uint32_t i = 0; i < n; ++i) {
      ASSERT_NE(t[i].name, nullptr);
      ASSERT_GT(std::strlen(t[i].name), 0u);
      names.insert(t[i].name);
      EXPECT_TRUE(std::isfinite(t[i].milliseconds));
      EXPECT_GE(t[i].milliseconds, 0.0) << t[i].name;
    }
    EXPECT_EQ(t[n].name, nullptr) << "nothing written past the passes";
    EXPECT_EQ(names.count("Curvature output"), 1u);
    uint32_t two = 2;
    ASSERT_EQ(arGetViewPassTimings(v, frame, t.data(), &two), AR_SUCCESS);
    EXPECT_EQ(two, 2u) << "a smaller capacity gets the first passes";
  };
  for (uint64_t frame = 0; frame < 3; ++frame) {
    ASSERT_EQ(recordAndSubmit(v, [&] {
                ArRecordInfo ri = AR_RECORD_INFO_INIT;
                ri.frameIndex = frame;
                return ri;
              }()),
              AR_SUCCESS)
        << arGetLastError(c);
    if (!timestamps) {
      EXPECT_EQ(arGetViewPassTimings(v, frame, nullptr, &count), AR_ERROR_INVALID_STATE);
      continue;
    }
    checkFrame(frame);
    if (frame >= 1) checkFrame(frame - 1);  // still one of the last maxFramesInFlight
  }
  count = 0;
  EXPECT_EQ(arGetViewPassTimings(v, 0, nullptr, &count), AR_ERROR_INVALID_STATE) << "frame 2 took frame 0's slot";
  EXPECT_EQ(arGetViewPassTimings(v, 4, nullptr, &count), AR_ERROR_INVALID_STATE) << "never recorded";
  EXPECT_EQ(arGetViewPassTimings(v, 1000, nullptr, &count), AR_ERROR_INVALID_STATE) << "never recorded";
  ASSERT_EQ(arResizeView(v, W + 8, H), AR_SUCCESS);
  EXPECT_EQ(arGetViewPassTimings(v, 2, nullptr, &count), AR_ERROR_INVALID_STATE) << "a resize drops the results";
  arDestroyContext(c);
  expectErrors();
}

// A host that switches styles destroys a view and creates another for the same mesh (ar-view
// does this on every style key): the second view renders like a fresh one.
TEST_F(CApiTest, ViewsOfAnotherStyleAfterTheFirstRenderLikeFreshOnes) {
  ArContext c = makeContext();
  ASSERT_NE(c, nullptr);
  const Mesh m = sphere();
  ArMesh mesh = makeMesh(c, m, 6);
  const uint32_t w = 72, h = 56;
  std::vector<float> armTexels(64 * 64, 0.0f);
  for (size_t i = 0; i < armTexels.size(); ++i) armTexels[i] = float(i % 64) / 63.0f;
  DeviceImage out = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, w, h, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  DeviceImage sImg = hostImage(VK_FORMAT_R32G32B32A32_SFLOAT, w, h, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  std::vector<float> first;
  for (int styleI : {0, 1, 2, 0}) {
    ArViewCreateInfo vi = AR_VIEW_CREATE_INFO_INIT;
    vi.width = w;
    vi.height = h;
    vi.mesh = mesh;
    vi.styles = 1u << styleI;
    vi.outputs = (1u << AR_OUTPUT_S) | (1u << styleI);
    vi.maxFramesInFlight = 2;
    ArView v = nullptr;
    ASSERT_EQ(arCreateView(c, &vi, &v), AR_SUCCESS) << arGetLastError(c);
    const ArCamera cam = toArCamera(testCamera());
    ASSERT_EQ(arSetViewCamera(v, &cam), AR_SUCCESS);
    ArTextureData td = AR_TEXTURE_DATA_INIT;
    td.width = td.height = 64;
    td.channels = 1;
    td.pixels = armTexels.data();
    ASSERT_EQ(arSetViewArmData(v, &td), AR_SUCCESS) << arGetLastError(c);
    for (uint64_t f = 0; f < 3; ++f) {
      ArOutputImage outs[2]{{ArOutput(styleI), outputImage(out, VK_FORMAT_R32G32B32A32_SFLOAT, w, h)},
                            {AR_OUTPUT_S, outputImage(sImg, VK_FORMAT_R32G32B32A32_SFLOAT, w, h)}};
      ArRecordInfo ri = AR_RECORD_INFO_INIT;
      ri.frameIndex = f;
      ri.outputs = outs;
      ri.outputCount = 2;
      ASSERT_EQ(recordAndSubmit(v, ri), AR_SUCCESS) << arGetLastError(c);
    }
    const std::vector<float> s = readFloat(sImg, VK_FORMAT_R32G32B32A32_SFLOAT, w, h);
    if (first.empty()) first = s;
    else EXPECT_EQ(s, first) << "S of the view of style " << styleI << " differs from the first view's";
    arDestroyView(v);
  }
  arDestroyMesh(mesh);
  arDestroyContext(c);
}


} // namespace ar::test
