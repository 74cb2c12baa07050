// The C ABI (include/apparent_relief/apparent_relief.h) over the module's C++ objects.
// Every entry point: checks its handles against the live set, checks struct sizes, converts
// POD parameters, runs inside a guard that turns any exception into an ArResult, and reports
// failures through the context's callback and the thread's last-error string.
#include "apparent_relief/apparent_relief.h"

#include <cstddef>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "engine/anim/gpu_curvature.hpp"
#include "engine/mesh/prepare.hpp"
#include "engine/scene/camera.hpp"
#include "engine/vk/context.hpp"
#include "engine/vk/transfer.hpp"
#include "renderer/plugin_view.hpp"

static_assert(AR_VERSION_MAJOR == AR_VERSION_MAJOR_ && AR_VERSION_MINOR == AR_VERSION_MINOR_ &&
                  AR_VERSION_PATCH == AR_VERSION_PATCH_,
              "the C header's version must be the project's (CMakeLists.txt)");
static_assert(static_cast<uint32_t>(AR_OUTPUT_COUNT) == static_cast<uint32_t>(ar::ViewOutput::Count), "ArOutput order");

struct ArContext_T {
  std::unique_ptr<ar::VulkanContext> ctx;
  ArAllocationCallbacks alloc{};
  bool hasAlloc = false;
  VkAllocationCallbacks vkAlloc{};
  ArMessageCallback callback = nullptr;
  void* userData = nullptr;
  unsigned threads = 0;
  // Children still alive, destroyed with the context (views first: they draw meshes).
  std::mutex childMutex;
  std::vector<ArMesh_T*> meshes;
  std::vector<ArView_T*> views;
  std::vector<ArDeformer_T*> deformers;
};

struct ArMesh_T {
  ArContext_T* context = nullptr;
  std::shared_ptr<ar::PluginMesh> mesh;
};

struct ArDeformer_T {
  ArContext_T* context = nullptr;
  std::shared_ptr<ar::PluginMesh> mesh;
  std::unique_ptr<ar::GpuCurvature> curvature;
};

struct ArView_T {
  ArContext_T* context = nullptr;
  std::unique_ptr<ar::PluginView> view;
};

namespace {

thread_local std::string tLastError;

std::mutex gLiveMutex;
std::unordered_set<const void*>& liveHandles() {
  static std::unordered_set<const void*> live;
  return live;
}
void addLive(const void* h) {
  std::lock_guard<std::mutex> lock(gLiveMutex);
  liveHandles().insert(h);
}
void removeLive(const void* h) {
  std::lock_guard<std::mutex> lock(gLiveMutex);
  liveHandles().erase(h);
}
bool isLive(const void* h) {
  if (!h) return false;
  std::lock_guard<std::mutex> lock(gLiveMutex);
  return liveHandles().count(h) != 0;
}

ArResult toResult(ar::ErrorCode code) {
  using ar::ErrorCode;
  switch (code) {
    case ErrorCode::Ok: return AR_SUCCESS;
    case ErrorCode::InvalidArgument: return AR_ERROR_INVALID_ARGUMENT;
    case ErrorCode::FileNotFound: return AR_ERROR_FILE_NOT_FOUND;
    case ErrorCode::ParseError: return AR_ERROR_PARSE;
    case ErrorCode::InvalidMesh: return AR_ERROR_INVALID_MESH;
    case ErrorCode::UnsupportedDevice: return AR_ERROR_UNSUPPORTED_DEVICE;
    case ErrorCode::UnsupportedFormat: return AR_ERROR_UNSUPPORTED_FORMAT;
    case ErrorCode::VulkanError: return AR_ERROR_VULKAN;
    case ErrorCode::OutOfMemory: return AR_ERROR_OUT_OF_MEMORY;
    case ErrorCode::IoError: return AR_ERROR_FILE_NOT_FOUND;
    case ErrorCode::InvalidGraph:
    case ErrorCode::Internal: return AR_ERROR_INTERNAL;
  }
  return AR_ERROR_INTERNAL;
}

// Reports a failure: the thread's last error and the context's callback (stderr without).
ArResult fail(const ArContext_T* c, ArResult r, const std::string& message) {
  tLastError = std::string(arResultString(r)) + ": " + message;
  if (c && c->callback) c->callback(AR_MESSAGE_SEVERITY_ERROR, tLastError.c_str(), c->userData);
  else std::fprintf(stderr, "[apparent_relief] %s\n", tLastError.c_str());
  return r;
}
ArResult fail(const ArContext_T* c, const ar::Error& e) { return fail(c, toResult(e.code), e.message); }

// Runs `body` (returning ArResult) with every exception turned into a result.
template <typename F>
ArResult guarded(const ArContext_T* c, F&& body) {
  try {
    tLastError.clear();
    return body();
  } catch (const std::bad_alloc&) {
    return fail(c, AR_ERROR_OUT_OF_MEMORY, "host memory exhausted");
  } catch (const std::exception& e) {
    return fail(c, AR_ERROR_INTERNAL, std::string("unexpected exception: ") + e.what());
  } catch (...) {
    return fail(c, AR_ERROR_INTERNAL, "unexpected exception");
  }
}

// Handle objects live in the host's memory when it gave an allocator.
template <typename T>
T* newObject(const ArAllocationCallbacks* a) {
  void* p = a ? a->allocate(a->userData, sizeof(T), alignof(T)) : ::operator new(sizeof(T), std::nothrow);
  if (!p) throw std::bad_alloc();
  return new (p) T();
}
template <typename T>
void deleteObject(const ArAllocationCallbacks* a, T* obj) {
  obj->~T();
  if (a) a->free(a->userData, obj);
  else ::operator delete(obj);
}
const ArAllocationCallbacks* allocatorOf(const ArContext_T* c) { return c->hasAlloc ? &c->alloc : nullptr; }

// VkAllocationCallbacks over the host's ArAllocationCallbacks (scopes are not distinguished).
void* VKAPI_PTR vkAllocate(void* ud, size_t size, size_t alignment, VkSystemAllocationScope) {
  auto* a = static_cast<ArAllocationCallbacks*>(ud);
  return a->allocate(a->userData, size, alignment);
}
void* VKAPI_PTR vkReallocate(void* ud, void* p, size_t size, size_t alignment, VkSystemAllocationScope) {
  auto* a = static_cast<ArAllocationCallbacks*>(ud);
  return a->reallocate(a->userData, p, size, alignment);
}
void VKAPI_PTR vkFree(void* ud, void* p) {
  auto* a = static_cast<ArAllocationCallbacks*>(ud);
  if (p) a->free(a->userData, p);
}

void messageTrampoline(ar::MessageSeverity s, const char* text, void* ud) {
  auto* c = static_cast<ArContext_T*>(ud);
  if (c->callback) c->callback(static_cast<ArMessageSeverity>(static_cast<int>(s)), text, c->userData);
  else if (s >= ar::MessageSeverity::Warning) std::fprintf(stderr, "[apparent_relief] %s\n", text);
}

#define AR_CHECK_CONTEXT(c)                                                                       \
  do {                                                                                            \
    if (!isLive(c)) return fail(nullptr, AR_ERROR_INVALID_HANDLE, "the ArContext is null or destroyed"); \
  } while (0)

template <typename S>
bool sizeOk(const S* s) { return s->structSize >= sizeof(S); }

// The integer a host stored in an enum field. A C host may store any int there, and loading
// one outside the enumerators' range as the C++ enum type is undefined (UBSan's "load of
// value 7, which is not a valid value for type 'ArFilterMode'"), so its bytes are read as an
// int before any check.
template <typename E>
int32_t rawEnum(const E& field) {
  static_assert(sizeof(E) == sizeof(int32_t));
  int32_t v;
  std::memcpy(&v, &field, sizeof v);
  return v;
}

ar::Style styleOfBit(uint32_t bit) { return static_cast<ar::Style>(bit); }

// The size of ArDescriptorParams in 1.0, before `filter` and `pyramidMinSigma`: such a
// struct is accepted and gets their defaults.
constexpr size_t kDescriptorParamsV10 = offsetof(ArDescriptorParams, filter);

ar::Result<ar::DescriptorParams> toDescriptor(const ArDescriptorParams& p, const ar::Mesh* mesh) {
  if (p.structSize < kDescriptorParamsV10)
    return ar::makeError(ar::ErrorCode::InvalidArgument, "ArDescriptorParams::structSize is too small");
  const int32_t lod = rawEnum(p.lod);
  if (lod < AR_LOD_OFF || lod > AR_LOD_FOCUS)
    return ar::makeError(ar::ErrorCode::InvalidArgument, "ArDescriptorParams::lod = " + std::to_string(lod) + " is not an ArLodMode");
  ar::DescriptorParams d;
  d.sigma = p.sigma;
  if (p.alpha == 0.0f) {
    if (!mesh)
      return ar::makeError(ar::ErrorCode::InvalidArgument,
                           "alpha = 0 (automatic) needs the view's mesh; give alpha with a host G-buffer and no mesh");
    d.alphaMode = ar::AlphaMode::Auto;
    d.alpha = mesh->autoAlpha;
  } else {
    d.alphaMode = ar::AlphaMode::Fixed;
    d.alpha = p.alpha;
  }
  d.bits = p.bits;
  d.gamma = p.gamma;
  d.alphaL = p.alphaL;
  d.beta = p.beta;
  d.epsilon = p.epsilon;
  d.lod = static_cast<ar::LodMode>(lod);
  d.scales = p.scales;
  d.sigmaMin = p.sigmaMin;
  d.sigmaMax = p.sigmaMax;
  d.depthNear = p.depthNear;
  d.depthFar = p.depthFar;
  d.sigmaNear = p.sigmaNear;
  d.sigmaFar = p.sigmaFar;
  d.focusX = p.focusX;
  d.focusY = p.focusY;
  d.focusRadius = p.focusRadius;
  if (p.structSize >= sizeof(ArDescriptorParams)) {
    const int32_t filter = rawEnum(p.filter);
    if (filter != AR_FILTER_EXACT && filter != AR_FILTER_PYRAMID)
      return ar::makeError(ar::ErrorCode::InvalidArgument,
                           "ArDescriptorParams::filter = " + std::to_string(filter) + " is not an ArFilterMode");
    d.filter = static_cast<ar::FilterMode>(filter);
    d.pyramidMinSigma = p.pyramidMinSigma;
  }
  AR_TRY(ar::validate(d));
  return d;
}

ar::Result<ar::StyleParams> toStyle(const ArStyleParams& p) {
  if (p.structSize < sizeof(ArStyleParams))
    return ar::makeError(ar::ErrorCode::InvalidArgument, "ArStyleParams::structSize is too small");
  if (!p.arm || !p.xtoon)
    return ar::makeError(ar::ErrorCode::InvalidArgument, "ArStyleParams::arm and ::xtoon must name a texture (not NULL)");
  ar::StyleParams s;
  s.light = glm::make_vec3(p.light);
  s.background = glm::make_vec3(p.background);
  s.baseColor = glm::make_vec3(p.baseColor);
  s.arm = p.arm;
  s.xtoon = p.xtoon;
  s.minimalBand = p.minimalBand;
  s.exaggerationA = p.exaggerationA;
  s.ambient = p.ambient;
  s.betaMax = p.betaMax;
  s.levels = p.levels;
  AR_TRY(ar::validate(s));
  return s;
}

ar::ExternalState stateOf(VkImageLayout layout, VkPipelineStageFlags2 stages, VkAccessFlags2 access) {
  return ar::ExternalState{layout, stages, access};
}

ar::HostImage toHost(const ArImage& i) {
  ar::HostImage h;
  h.image = i.image;
  h.view = i.view;
  h.format = i.format;
  h.usage = i.usage;
  h.width = i.width;
  h.height = i.height;
  h.current = stateOf(i.currentLayout, i.currentStages, i.currentAccess);
  h.final = stateOf(i.finalLayout, i.finalStages, i.finalAccess);
  return h;
}

ArResult finishMesh(ArContext_T* c, ar::Mesh mesh, ArMesh* out) {
  auto pm = std::make_shared<ar::PluginMesh>();
  pm->mesh = std::move(mesh);
  auto gpu = ar::GpuMesh::upload(*c->ctx, pm->mesh);
  if (!gpu) return fail(c, gpu.error());
  pm->gpu = std::move(*gpu);
  ArMesh_T* m = newObject<ArMesh_T>(allocatorOf(c));
  m->context = c;
  m->mesh = std::move(pm);
  {
    std::lock_guard<std::mutex> lock(c->childMutex);
    c->meshes.push_back(m);
  }
  addLive(m);
  *out = m;
  return AR_SUCCESS;
}

} // namespace

extern "C" {

const char* arResultString(ArResult r) {
  switch (r) {
    case AR_SUCCESS: return "AR_SUCCESS";
    case AR_ERROR_INVALID_ARGUMENT: return "AR_ERROR_INVALID_ARGUMENT";
    case AR_ERROR_INVALID_HANDLE: return "AR_ERROR_INVALID_HANDLE";
    case AR_ERROR_STRUCT_SIZE: return "AR_ERROR_STRUCT_SIZE";
    case AR_ERROR_FILE_NOT_FOUND: return "AR_ERROR_FILE_NOT_FOUND";
    case AR_ERROR_PARSE: return "AR_ERROR_PARSE";
    case AR_ERROR_INVALID_MESH: return "AR_ERROR_INVALID_MESH";
    case AR_ERROR_UNSUPPORTED_DEVICE: return "AR_ERROR_UNSUPPORTED_DEVICE";
    case AR_ERROR_UNSUPPORTED_FORMAT: return "AR_ERROR_UNSUPPORTED_FORMAT";
    case AR_ERROR_VULKAN: return "AR_ERROR_VULKAN";
    case AR_ERROR_OUT_OF_MEMORY: return "AR_ERROR_OUT_OF_MEMORY";
    case AR_ERROR_INVALID_STATE: return "AR_ERROR_INVALID_STATE";
    case AR_ERROR_INTERNAL: return "AR_ERROR_INTERNAL";
  }
  return "AR_ERROR_UNKNOWN";
}

uint32_t arGetVersion(void) { return AR_VERSION; }

const char* arGetLastError(ArContext) { return tLastError.c_str(); }

ArResult arCreateContext(const ArContextCreateInfo* info, ArContext* out) {
  return guarded(nullptr, [&]() -> ArResult {
    if (!out) return fail(nullptr, AR_ERROR_INVALID_ARGUMENT, "arCreateContext: the output pointer is NULL");
    *out = nullptr;
    if (!info) return fail(nullptr, AR_ERROR_INVALID_ARGUMENT, "arCreateContext: info is NULL");
    if (!sizeOk(info)) return fail(nullptr, AR_ERROR_STRUCT_SIZE, "ArContextCreateInfo::structSize is too small");
    if (info->allocator && (!info->allocator->allocate || !info->allocator->reallocate || !info->allocator->free))
      return fail(nullptr, AR_ERROR_INVALID_ARGUMENT, "ArAllocationCallbacks needs all three functions");
    if (info->deviceMemory && (!info->deviceMemory->allocate || !info->deviceMemory->free))
      return fail(nullptr, AR_ERROR_INVALID_ARGUMENT, "ArDeviceMemoryCallbacks needs both functions");
    ArContext_T* c = newObject<ArContext_T>(info->allocator);
    c->callback = info->messageCallback;
    c->userData = info->messageUserData;
    c->threads = info->threadCount;
    if (info->allocator) {
      c->alloc = *info->allocator;
      c->hasAlloc = true;
      c->vkAlloc = {&c->alloc, vkAllocate, vkReallocate, vkFree, nullptr, nullptr};
    }
    ar::AdoptOptions o;
    o.instance = info->instance;
    o.physicalDevice = info->physicalDevice;
    o.device = info->device;
    o.queueFamilyIndex = info->queueFamilyIndex;
    o.getInstanceProcAddr = info->getInstanceProcAddr;
    o.getDeviceProcAddr = info->getDeviceProcAddr;
    o.callback = messageTrampoline;
    o.userData = c;
    if (info->deviceMemory) o.memory = {info->deviceMemory->userData, info->deviceMemory->allocate, info->deviceMemory->free};
    o.allocator = c->hasAlloc ? &c->vkAlloc : nullptr;
    o.recordUploads = true;
    auto ctx = ar::VulkanContext::adopt(o);
    if (!ctx) {
      const ar::Error e = ctx.error();
      const ArResult r = fail(c, e);
      deleteObject(info->allocator, c);
      return r;
    }
    c->ctx = std::move(*ctx);
    addLive(c);
    *out = c;
    return AR_SUCCESS;
  });
}

void arDestroyContext(ArContext c) {
  if (!isLive(c)) return;
  while (true) {  // views first: they keep meshes' data referenced
    ArView_T* v = nullptr;
    {
      std::lock_guard<std::mutex> lock(c->childMutex);
      if (!c->views.empty()) v = c->views.back();
    }
    if (!v) break;
    arDestroyView(v);
  }
  while (true) {
    ArDeformer_T* d = nullptr;
    {
      std::lock_guard<std::mutex> lock(c->childMutex);
      if (!c->deformers.empty()) d = c->deformers.back();
    }
    if (!d) break;
    arDestroyDeformer(d);
  }
  while (true) {
    ArMesh_T* m = nullptr;
    {
      std::lock_guard<std::mutex> lock(c->childMutex);
      if (!c->meshes.empty()) m = c->meshes.back();
    }
    if (!m) break;
    arDestroyMesh(m);
  }
  removeLive(c);
  const ArAllocationCallbacks* a = allocatorOf(c);
  const ArAllocationCallbacks copy = c->alloc;
  c->ctx.reset();
  deleteObject(a ? &copy : nullptr, c);
}

ArResult arRecordUploads(ArContext c, VkCommandBuffer cmd) {
  AR_CHECK_CONTEXT(c);
  return guarded(c, [&]() -> ArResult {
    if (!cmd) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arRecordUploads: the command buffer is NULL");
    c->ctx->recordPendingUploads(cmd);
    return AR_SUCCESS;
  });
}

ArResult arReleaseStaging(ArContext c) {
  AR_CHECK_CONTEXT(c);
  return guarded(c, [&]() -> ArResult {
    c->ctx->releaseStaging();
    return AR_SUCCESS;
  });
}

ArResult arCreateMesh(ArContext c, const ArMeshCreateInfo* info, ArMesh* out) {
  AR_CHECK_CONTEXT(c);
  return guarded(c, [&]() -> ArResult {
    if (!out) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMesh: the output pointer is NULL");
    *out = nullptr;
    if (!info) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMesh: info is NULL");
    if (!sizeOk(info)) return fail(c, AR_ERROR_STRUCT_SIZE, "ArMeshCreateInfo::structSize is too small");
    if (!info->positions || info->vertexCount == 0)
      return fail(c, AR_ERROR_INVALID_MESH, "arCreateMesh: no vertices (positions NULL or vertexCount 0)");
    if (!info->indices || info->indexCount == 0 || info->indexCount % 3 != 0)
      return fail(c, AR_ERROR_INVALID_MESH, "arCreateMesh: indexCount = " + std::to_string(info->indexCount) +
                                                " is not a positive multiple of 3 (or indices is NULL)");
    const uint32_t ps = info->positionStride ? info->positionStride : 12u;
    const uint32_t ns = info->normalStride ? info->normalStride : 12u;
    if (ps < 12 || ps % 4 || ns < 12 || ns % 4)
      return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMesh: strides must be multiples of 4 and at least 12 bytes");
    if (info->multiScaleLevels > 16)
      return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMesh: multiScaleLevels = " +
                                                    std::to_string(info->multiScaleLevels) + " is outside [0, 16]");
    ar::Mesh m;
    m.name = info->name ? info->name : "host mesh";
    m.positions.resize(info->vertexCount);
    const auto* pb = reinterpret_cast<const unsigned char*>(info->positions);
    for (uint32_t i = 0; i < info->vertexCount; ++i) std::memcpy(&m.positions[i], pb + static_cast<size_t>(i) * ps, 12);
    if (info->normals) {
      m.normals.resize(info->vertexCount);
      const auto* nb = reinterpret_cast<const unsigned char*>(info->normals);
      for (uint32_t i = 0; i < info->vertexCount; ++i) std::memcpy(&m.normals[i], nb + static_cast<size_t>(i) * ns, 12);
    }
    m.indices.assign(info->indices, info->indices + info->indexCount);
    ar::PrepareOptions po;
    po.threads = c->threads;
    po.multiScaleLevels = static_cast<int>(info->multiScaleLevels);
    if (auto r = ar::prepareMesh(m, po); !r) return fail(c, r.error());
    if (m.positions.size() != info->vertexCount)
      return fail(c, AR_ERROR_INTERNAL, "mesh preparation changed the vertex count");
    for (const auto& w : m.report.warnings) c->ctx->message(ar::MessageSeverity::Warning, m.name + ": " + w);
    return finishMesh(c, std::move(m), out);
  });
}

ArResult arCreateMeshFromFile(ArContext c, const ArMeshFileInfo* info, ArMesh* out) {
  AR_CHECK_CONTEXT(c);
  return guarded(c, [&]() -> ArResult {
    if (!out) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMeshFromFile: the output pointer is NULL");
    *out = nullptr;
    if (!info) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMeshFromFile: info is NULL");
    if (!sizeOk(info)) return fail(c, AR_ERROR_STRUCT_SIZE, "ArMeshFileInfo::structSize is too small");
    if (!info->path || !*info->path) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMeshFromFile: the path is empty");
    if (info->multiScaleLevels > 16)
      return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateMeshFromFile: multiScaleLevels is outside [0, 16]");
    ar::PrepareOptions po;
    po.threads = c->threads;
    po.multiScaleLevels = static_cast<int>(info->multiScaleLevels);
    auto m = ar::prepareMesh(info->path, po);
    if (!m) return fail(c, m.error());
    for (const auto& w : m->report.warnings) c->ctx->message(ar::MessageSeverity::Warning, m->name + ": " + w);
    return finishMesh(c, std::move(*m), out);
  });
}

void arDestroyMesh(ArMesh m) {
  if (!isLive(m)) return;
  removeLive(m);
  {
    std::lock_guard<std::mutex> lock(m->context->childMutex);
    std::erase(m->context->meshes, m);
  }
  deleteObject(allocatorOf(m->context), m);  // views that draw it keep its data alive
}

ArResult arGetMeshInfo(ArMesh m, ArMeshInfo* info) {
  if (!isLive(m)) return fail(nullptr, AR_ERROR_INVALID_HANDLE, "the ArMesh is null or destroyed");
  return guarded(m->context, [&]() -> ArResult {
    if (!info) return fail(m->context, AR_ERROR_INVALID_ARGUMENT, "arGetMeshInfo: info is NULL");
    if (!sizeOk(info)) return fail(m->context, AR_ERROR_STRUCT_SIZE, "ArMeshInfo::structSize is too small");
    const ar::Mesh& mesh = m->mesh->mesh;
    info->vertexCount = static_cast<uint32_t>(mesh.vertexCount());
    info->triangleCount = static_cast<uint32_t>(mesh.triangleCount());
    info->multiScaleLevels = mesh.normalLevels.empty() ? 0u : static_cast<uint32_t>(mesh.normalLevels.size() - 1);
    info->autoAlpha = mesh.autoAlpha;
    info->featureSize = mesh.featureSize;
    for (int i = 0; i < 3; ++i) {
      info->boundsMin[i] = mesh.boundsMin[i];
      info->boundsMax[i] = mesh.boundsMax[i];
    }
    return AR_SUCCESS;
  });
}

ArResult arGetMeshCurvatures(ArMesh m, float* k1k2, uint32_t vertexCount) {
  if (!isLive(m)) return fail(nullptr, AR_ERROR_INVALID_HANDLE, "the ArMesh is null or destroyed");
  return guarded(m->context, [&]() -> ArResult {
    const ar::Mesh& mesh = m->mesh->mesh;
    if (!k1k2) return fail(m->context, AR_ERROR_INVALID_ARGUMENT, "arGetMeshCurvatures: k1k2 is NULL");
    if (vertexCount != mesh.vertexCount())
      return fail(m->context, AR_ERROR_INVALID_ARGUMENT, "arGetMeshCurvatures: vertexCount = " + std::to_string(vertexCount) +
                                                             ", the mesh has " + std::to_string(mesh.vertexCount()));
    for (size_t i = 0; i < mesh.vertexCount(); ++i) {
      k1k2[2 * i] = mesh.k1[i];
      k1k2[2 * i + 1] = mesh.k2[i];
    }
    return AR_SUCCESS;
  });
}

ArResult arGetMeshGeometry(ArMesh m, float* positions, float* normals, uint32_t vertexCount, uint32_t* indices,
                           uint32_t indexCount) {
  if (!isLive(m)) return fail(nullptr, AR_ERROR_INVALID_HANDLE, "the ArMesh is null or destroyed");
  return guarded(m->context, [&]() -> ArResult {
    const ar::Mesh& mesh = m->mesh->mesh;
    if ((positions || normals) && vertexCount != mesh.vertexCount())
      return fail(m->context, AR_ERROR_INVALID_ARGUMENT, "arGetMeshGeometry: vertexCount does not match the mesh");
    if (indices && indexCount != mesh.indices.size())
      return fail(m->context, AR_ERROR_INVALID_ARGUMENT, "arGetMeshGeometry: indexCount does not match the mesh");
    if (positions) std::memcpy(positions, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
    if (normals) std::memcpy(normals, mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3));
    if (indices) std::memcpy(indices, mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t));
    return AR_SUCCESS;
  });
}

void arDefaultDescriptorParams(ArDescriptorParams* p) {
  if (!p) return;
  const ar::DescriptorParams d{};
  *p = ArDescriptorParams{};
  p->structSize = sizeof(ArDescriptorParams);
  p->sigma = d.sigma;
  p->alpha = 0.0f;  // automatic: the mesh's α
  p->bits = d.bits;
  p->gamma = d.gamma;
  p->alphaL = d.alphaL;
  p->beta = d.beta;
  p->epsilon = d.epsilon;
  p->lod = static_cast<ArLodMode>(static_cast<int>(d.lod));
  p->scales = d.scales;
  p->sigmaMin = d.sigmaMin;
  p->sigmaMax = d.sigmaMax;
  p->depthNear = d.depthNear;
  p->depthFar = d.depthFar;
  p->sigmaNear = d.sigmaNear;
  p->sigmaFar = d.sigmaFar;
  p->focusX = d.focusX;
  p->focusY = d.focusY;
  p->focusRadius = d.focusRadius;
  p->filter = static_cast<ArFilterMode>(static_cast<int>(d.filter));
  p->pyramidMinSigma = d.pyramidMinSigma;
}

void arDefaultStyleParams(ArStyleParams* p) {
  if (!p) return;
  static const ar::StyleParams d{};  // its strings back the returned pointers
  *p = ArStyleParams{};
  p->structSize = sizeof(ArStyleParams);
  for (int i = 0; i < 3; ++i) {
    p->light[i] = d.light[i];
    p->background[i] = d.background[i];
    p->baseColor[i] = d.baseColor[i];
  }
  p->arm = d.arm.c_str();
  p->xtoon = d.xtoon.c_str();
  p->minimalBand = d.minimalBand;
  p->exaggerationA = d.exaggerationA;
  p->ambient = d.ambient;
  p->betaMax = d.betaMax;
  p->levels = d.levels;
}

ArResult arCreateView(ArContext c, const ArViewCreateInfo* info, ArView* out) {
  AR_CHECK_CONTEXT(c);
  return guarded(c, [&]() -> ArResult {
    if (!out) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateView: the output pointer is NULL");
    *out = nullptr;
    if (!info) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateView: info is NULL");
    if (!sizeOk(info)) return fail(c, AR_ERROR_STRUCT_SIZE, "ArViewCreateInfo::structSize is too small");
    const int32_t source = rawEnum(info->gbufferSource);
    if (source != AR_GBUFFER_MESH && source != AR_GBUFFER_HOST)
      return fail(c, AR_ERROR_INVALID_ARGUMENT, "ArViewCreateInfo::gbufferSource is not an ArGBufferSource");
    if (info->mesh && (!isLive(info->mesh) || info->mesh->context != c))
      return fail(c, AR_ERROR_INVALID_HANDLE, "ArViewCreateInfo::mesh is destroyed or belongs to another context");
    if (info->styles >> 5)
      return fail(c, AR_ERROR_INVALID_ARGUMENT, "ArViewCreateInfo::styles holds unknown bits");
    ar::PluginViewConfig cfg;
    cfg.width = info->width;
    cfg.height = info->height;
    cfg.hostGBuffer = source == AR_GBUFFER_HOST;
    if (info->mesh) cfg.mesh = info->mesh->mesh;
    for (uint32_t b = 0; b < 5; ++b)
      if (info->styles >> b & 1u) cfg.styles.push_back(styleOfBit(b));
    cfg.outputs = info->outputs;
    cfg.framesInFlight = info->maxFramesInFlight;
    ArDescriptorParams dp;
    arDefaultDescriptorParams(&dp);
    auto d = toDescriptor(info->descriptor ? *info->descriptor : dp, cfg.mesh ? &cfg.mesh->mesh : nullptr);
    if (!d) return fail(c, d.error());
    cfg.descriptor = *d;
    ArStyleParams sp;
    arDefaultStyleParams(&sp);
    auto s = toStyle(info->style ? *info->style : sp);
    if (!s) return fail(c, s.error());
    cfg.style = *s;
    auto v = ar::PluginView::create(*c->ctx, std::move(cfg));
    if (!v) return fail(c, v.error());
    ArView_T* view = newObject<ArView_T>(allocatorOf(c));
    view->context = c;
    view->view = std::move(*v);
    {
      std::lock_guard<std::mutex> lock(c->childMutex);
      c->views.push_back(view);
    }
    addLive(view);
    *out = view;
    return AR_SUCCESS;
  });
}

void arDestroyView(ArView v) {
  if (!isLive(v)) return;
  removeLive(v);
  {
    std::lock_guard<std::mutex> lock(v->context->childMutex);
    std::erase(v->context->views, v);
  }
  deleteObject(allocatorOf(v->context), v);
}

#define AR_CHECK_VIEW(v)                                                                              \
  do {                                                                                                \
    if (!isLive(v)) return fail(nullptr, AR_ERROR_INVALID_HANDLE, "the ArView is null or destroyed"); \
  } while (0)

ArResult arResizeView(ArView v, uint32_t width, uint32_t height) {
  AR_CHECK_VIEW(v);
  return guarded(v->context, [&]() -> ArResult {
    if (auto r = v->view->resize(width, height); !r) return fail(v->context, r.error());
    return AR_SUCCESS;
  });
}

ArResult arSetViewCamera(ArView v, const ArCamera* camera) {
  AR_CHECK_VIEW(v);
  return guarded(v->context, [&]() -> ArResult {
    if (!camera) return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arSetViewCamera: camera is NULL");
    if (!sizeOk(camera)) return fail(v->context, AR_ERROR_STRUCT_SIZE, "ArCamera::structSize is too small");
    for (int i = 0; i < 16; ++i)
      if (!std::isfinite(camera->view[i]) || !std::isfinite(camera->projection[i]))
        return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arSetViewCamera: a matrix holds a non-finite value");
    ar::Camera cam;
    cam.view = glm::make_mat4(camera->view);
    cam.projection = glm::make_mat4(camera->projection);
    v->view->setCamera(cam);
    return AR_SUCCESS;
  });
}

void arPerspective(float fovY, float aspect, float zNear, float zFar, float projection[16]) {
  if (!projection) return;
  const glm::mat4 p = ar::perspectiveVulkan(fovY, aspect, zNear, zFar);
  std::memcpy(projection, glm::value_ptr(p), 16 * sizeof(float));
}

ArResult arSetViewParams(ArView v, const ArDescriptorParams* descriptor, const ArStyleParams* style) {
  AR_CHECK_VIEW(v);
  return guarded(v->context, [&]() -> ArResult {
    const auto& mesh = v->view->config().mesh;
    std::optional<ar::DescriptorParams> d;
    std::optional<ar::StyleParams> s;
    if (descriptor) {
      auto r = toDescriptor(*descriptor, mesh ? &mesh->mesh : nullptr);
      if (!r) return fail(v->context, r.error());
      d = *r;
    }
    if (style) {
      auto r = toStyle(*style);
      if (!r) return fail(v->context, r.error());
      s = *r;
    }
    if (auto r = v->view->setParams(d ? &*d : nullptr, s ? &*s : nullptr); !r) return fail(v->context, r.error());
    return AR_SUCCESS;
  });
}

ArResult arRecordView(ArView v, VkCommandBuffer cmd, const ArRecordInfo* info) {
  AR_CHECK_VIEW(v);
  return guarded(v->context, [&]() -> ArResult {
    if (!info) return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arRecordView: info is NULL");
    if (!sizeOk(info)) return fail(v->context, AR_ERROR_STRUCT_SIZE, "ArRecordInfo::structSize is too small");
    if (info->outputCount && !info->outputs)
      return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arRecordView: outputCount > 0 with outputs NULL");
    if (info->outputCount > 64) return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arRecordView: more than 64 outputs");
    ar::HostImage n, k;
    if (info->gbuffer) {
      n = toHost(info->gbuffer->normal);
      k = toHost(info->gbuffer->curvature);
    }
    std::vector<std::pair<ar::ViewOutput, ar::HostImage>> outs;
    for (uint32_t i = 0; i < info->outputCount; ++i) {
      const uint32_t o = static_cast<uint32_t>(rawEnum(info->outputs[i].output));
      if (o >= static_cast<uint32_t>(AR_OUTPUT_COUNT))
        return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arRecordView: outputs[" + std::to_string(i) + "] is not an ArOutput");
      outs.emplace_back(static_cast<ar::ViewOutput>(o), toHost(info->outputs[i].image));
    }
    auto r = v->view->record(cmd, info->frameIndex, info->gbuffer ? &n : nullptr, info->gbuffer ? &k : nullptr, outs);
    if (!r) return fail(v->context, r.error());
    return AR_SUCCESS;
  });
}

ArResult arCreateDeformer(ArContext c, const ArDeformerCreateInfo* info, ArDeformer* out) {
  AR_CHECK_CONTEXT(c);
  return guarded(c, [&]() -> ArResult {
    if (!out) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateDeformer: the output pointer is NULL");
    *out = nullptr;
    if (!info) return fail(c, AR_ERROR_INVALID_ARGUMENT, "arCreateDeformer: info is NULL");
    if (!sizeOk(info)) return fail(c, AR_ERROR_STRUCT_SIZE, "ArDeformerCreateInfo::structSize is too small");
    if (!isLive(info->mesh) || info->mesh->context != c)
      return fail(c, AR_ERROR_INVALID_HANDLE, "ArDeformerCreateInfo::mesh is null, destroyed or of another context");
    if (info->maxFramesInFlight > 8)
      return fail(c, AR_ERROR_INVALID_ARGUMENT, "maxFramesInFlight = " + std::to_string(info->maxFramesInFlight) +
                                                    " is outside [1, 8]");
    ar::GpuCurvatureOptions o;
    o.framesInFlight = info->maxFramesInFlight ? info->maxFramesInFlight : 3;
    o.curvatureBuffer = true;
    o.featureSize = info->mesh->mesh->mesh.featureSize;
    auto gc = ar::GpuCurvature::create(*c->ctx, info->mesh->mesh->mesh, o);
    if (!gc) return fail(c, gc.error());
    ArDeformer_T* d = newObject<ArDeformer_T>(allocatorOf(c));
    d->context = c;
    d->mesh = info->mesh->mesh;
    d->curvature = std::move(*gc);
    {
      std::lock_guard<std::mutex> lock(c->childMutex);
      c->deformers.push_back(d);
    }
    addLive(d);
    *out = d;
    return AR_SUCCESS;
  });
}

void arDestroyDeformer(ArDeformer d) {
  if (!isLive(d)) return;
  removeLive(d);
  {
    std::lock_guard<std::mutex> lock(d->context->childMutex);
    std::erase(d->context->deformers, d);
  }
  deleteObject(allocatorOf(d->context), d);
}

ArResult arRecordDeformer(ArDeformer d, VkCommandBuffer cmd, const ArVertexPositions* p) {
  if (!isLive(d)) return fail(nullptr, AR_ERROR_INVALID_HANDLE, "the ArDeformer is null or destroyed");
  return guarded(d->context, [&]() -> ArResult {
    if (!cmd) return fail(d->context, AR_ERROR_INVALID_ARGUMENT, "arRecordDeformer: the command buffer is NULL");
    if (!p || !p->buffer) return fail(d->context, AR_ERROR_INVALID_ARGUMENT, "arRecordDeformer: no position buffer");
    if (p->format != VK_FORMAT_R32G32B32_SFLOAT)
      return fail(d->context, AR_ERROR_UNSUPPORTED_FORMAT, "arRecordDeformer: positions must be VK_FORMAT_R32G32B32_SFLOAT");
    if (!(p->usage & VK_BUFFER_USAGE_STORAGE_BUFFER_BIT))
      return fail(d->context, AR_ERROR_UNSUPPORTED_FORMAT,
                  "arRecordDeformer: the position buffer was not created with VK_BUFFER_USAGE_STORAGE_BUFFER_BIT");
    if (p->stride < 12 || p->stride % 4 || p->offset % 4)
      return fail(d->context, AR_ERROR_INVALID_ARGUMENT, "arRecordDeformer: offset and stride must be multiples of 4, stride >= 12");
    const ar::VulkanContext& ctx = *d->context->ctx;
    ctx.recordPendingUploads(cmd);
    // The host's last write of its positions, before the module's compute reads them.
    ar::memoryBarrier(ctx, cmd, p->currentStages ? p->currentStages : VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, p->currentAccess,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
    auto r = d->curvature->record(cmd, ar::PositionSource{p->buffer, p->offset, p->stride, p->format});
    if (!r) return fail(d->context, r.error());
    return AR_SUCCESS;
  });
}

ArResult arGetDeformerOutputs(ArDeformer d, ArDeformerOutputs* o) {
  if (!isLive(d)) return fail(nullptr, AR_ERROR_INVALID_HANDLE, "the ArDeformer is null or destroyed");
  return guarded(d->context, [&]() -> ArResult {
    if (!o) return fail(d->context, AR_ERROR_INVALID_ARGUMENT, "arGetDeformerOutputs: outputs is NULL");
    if (!sizeOk(o)) return fail(d->context, AR_ERROR_STRUCT_SIZE, "ArDeformerOutputs::structSize is too small");
    o->curvatures = d->curvature->curvatures().handle();
    o->curvatureStride = 8;
    o->vertices = d->curvature->vertices().handle();
    o->vertexStride = 32;
    o->vertexCount = d->curvature->vertexCount();
    return AR_SUCCESS;
  });
}

ArResult arSetViewArmData(ArView v, const ArTextureData* arm) {
  AR_CHECK_VIEW(v);
  return guarded(v->context, [&]() -> ArResult {
    if (!arm) return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arSetViewArmData: arm is NULL");
    if (!sizeOk(arm)) return fail(v->context, AR_ERROR_STRUCT_SIZE, "ArTextureData::structSize is too small");
    if (arm->width < 2 || arm->width > 8192 || arm->height < 2 || arm->height > 8192)
      return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arSetViewArmData: size " + std::to_string(arm->width) + "x" +
                                                             std::to_string(arm->height) + " is outside [2, 8192] per side");
    if (arm->channels < 1 || arm->channels > 4)
      return fail(v->context, AR_ERROR_INVALID_ARGUMENT,
                  "arSetViewArmData: channels = " + std::to_string(arm->channels) + " is outside 1..4");
    if (!arm->pixels) return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arSetViewArmData: pixels is NULL");
    ar::Image img;
    img.width = arm->width;
    img.height = arm->height;
    img.channels = arm->channels;
    img.pixels.resize(img.sampleCount());
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      const float x = arm->pixels[i];
      if (!std::isfinite(x)) {
        const size_t texel = i / arm->channels;
        return fail(v->context, AR_ERROR_INVALID_ARGUMENT,
                    "arSetViewArmData: texel (" + std::to_string(texel % arm->width) + ", " +
                        std::to_string(texel / arm->width) + ") channel " + std::to_string(i % arm->channels) +
                        " is not finite");
      }
      img.pixels[i] = std::clamp(x, 0.0f, 1.0f);
    }
    if (auto r = v->view->setArmData(img); !r) return fail(v->context, r.error());
    return AR_SUCCESS;
  });
}

ArResult arGetViewPassTimings(ArView v, uint64_t frameIndex, ArPassTiming* timings, uint32_t* count) {
  AR_CHECK_VIEW(v);
  return guarded(v->context, [&]() -> ArResult {
    if (!count) return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arGetViewPassTimings: count is NULL");
    if (*count > 0 && !timings)
      return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arGetViewPassTimings: *count > 0 with timings NULL");
    using Missing = ar::PluginView::TimingsMissing;
    Missing missing = Missing::None;
    const std::vector<ar::PassTiming> t = v->view->passTimings(frameIndex, missing);
    switch (missing) {
      case Missing::None: break;
      case Missing::NoTimestamps:
        return fail(v->context, AR_ERROR_INVALID_STATE, "arGetViewPassTimings: the device's queue family has no timestamps");
      case Missing::NotRecorded:
        return fail(v->context, AR_ERROR_INVALID_STATE,
                    "arGetViewPassTimings: frame " + std::to_string(frameIndex) +
                        " is not among the view's last maxFramesInFlight recordings (since its last resize)");
      case Missing::NotAvailable:
        return fail(v->context, AR_ERROR_INVALID_STATE,
                    "arGetViewPassTimings: the GPU has not finished frame " + std::to_string(frameIndex) +
                        " (its timestamps are not available)");
    }
    const uint32_t n = static_cast<uint32_t>(t.size());
    if (!timings) {
      *count = n;
      return AR_SUCCESS;
    }
    const uint32_t written = std::min(*count, n);
    const ar::CompiledGraph* g = v->view->graph();
    for (uint32_t i = 0; i < written; ++i) {
      timings[i].name = g->slotName(i).c_str();  // owned by the graph: valid until a resize
      timings[i].milliseconds = t[i].milliseconds;
    }
    *count = written;
    return AR_SUCCESS;
  });
}

ArResult arGetViewMemory(ArView v, ArMemoryInfo* info) {
  AR_CHECK_VIEW(v);
  return guarded(v->context, [&]() -> ArResult {
    if (!info) return fail(v->context, AR_ERROR_INVALID_ARGUMENT, "arGetViewMemory: info is NULL");
    if (!sizeOk(info)) return fail(v->context, AR_ERROR_STRUCT_SIZE, "ArMemoryInfo::structSize is too small");
    const ar::ViewMemory m = v->view->memory();
    info->persistentBytes = m.persistentBytes;
    info->transientBytes = m.transientBytes;
    info->unaliasedTransientBytes = m.unaliasedTransientBytes;
    info->descriptorSets = m.descriptorSets;
    info->descriptorPools = m.descriptorPools;
    info->passes = m.passes;
    return AR_SUCCESS;
  });
}

} // extern "C"
