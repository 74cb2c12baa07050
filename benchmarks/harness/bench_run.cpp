#include "benchmarks/harness/bench_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <thread>

#include <opencv2/core.hpp>

#include "benchmarks/harness/cpu_time.hpp"
#include "benchmarks/opencv_peer/opencv_peer.hpp"
#include "engine/mesh/curvature.hpp"
#include "engine/anim/gpu_curvature.hpp"
#include "engine/mesh/mesh_io.hpp"
#include "engine/vk/transfer.hpp"
#include "engine/mesh/prepare.hpp"
#include "engine/mesh/subdivide.hpp"
#include "engine/scene/camera.hpp"
#include "engine/scene/default_scene.hpp"
#include "renderer/frame_renderer.hpp"

namespace ar::bench {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  return "unknown";
}

std::string deviceTypeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

// Vendors pack driverVersion differently: NVIDIA 10.8.8.6 bits, everyone else (Mesa
// included) the Vulkan API encoding.
std::string decodeDriverVersion(uint32_t vendor, uint32_t v) {
  char buf[64];
  if (vendor == 0x10DE)
    std::snprintf(buf, sizeof buf, "%u.%u.%u.%u", v >> 22, (v >> 14) & 0xFF, (v >> 6) & 0xFF, v & 0x3F);
  else
    std::snprintf(buf, sizeof buf, "%u.%u.%u", VK_API_VERSION_MAJOR(v), VK_API_VERSION_MINOR(v), VK_API_VERSION_PATCH(v));
  return buf;
}

// Details measured for the named sizes (the default scene has about 47k triangles at
// detail 1, roughly linear in detail); 1M is the 250k scene subdivided once (×4).
struct BuiltIn {
  const char* name;
  float detail;
  int subdivisions;
};
constexpr BuiltIn kBuiltIns[] = {
    {"scene-10k", 0.21f, 0},
    {"scene-60k", 1.3f, 0},
    {"scene-250k", 5.3f, 0},
    {"scene-1m", 5.3f, 1},
};

} // namespace

MachineInfo queryMachine(const VulkanContext& ctx) {
  MachineInfo m;
  m.cpuModel = cpuModel();
  m.cores = std::thread::hardware_concurrency();
  m.opencvThreads = cv::getNumThreads();
  m.opencvVersion = CV_VERSION;
  const VkPhysicalDeviceProperties& p = ctx.properties();
  m.deviceName = p.deviceName;
  m.deviceType = deviceTypeName(p.deviceType);
  m.driverVersionRaw = p.driverVersion;
  m.driverVersion = decodeDriverVersion(p.vendorID, p.driverVersion);
  m.apiVersion = std::to_string(VK_API_VERSION_MAJOR(p.apiVersion)) + "." +
                 std::to_string(VK_API_VERSION_MINOR(p.apiVersion)) + "." +
                 std::to_string(VK_API_VERSION_PATCH(p.apiVersion));
  if (ctx.instanceFunctions().getPhysicalDeviceProperties2) {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &driver;
    ctx.instanceFunctions().getPhysicalDeviceProperties2(ctx.physicalDevice(), &p2);
    m.driverName = driver.driverName;
    m.driverInfo = driver.driverInfo;
  }
  return m;
}

std::vector<std::string> builtInMeshNames() {
  std::vector<std::string> names;
  for (const BuiltIn& b : kBuiltIns) names.emplace_back(b.name);
  names.emplace_back("bunny");
  return names;
}

Result<MeshSpec> parseMeshSpec(const std::string& token, const std::string& dataDir) {
  for (const BuiltIn& b : kBuiltIns)
    if (token == b.name) return MeshSpec{b.name, b.detail, b.subdivisions, {}};
  if (token == "bunny") return MeshSpec{"bunny", 1.0f, 0, (std::filesystem::path(dataDir) / "meshes" / "stanford-bunny.obj").string()};
  std::error_code ec;
  if (std::filesystem::is_regular_file(token, ec)) return MeshSpec{token, 1.0f, 0, token};
  std::string names;
  for (const std::string& n : builtInMeshNames()) names += (names.empty() ? "" : ", ") + n;
  return makeError(ErrorCode::InvalidArgument, "unknown mesh '" + token + "': not a file, nor one of " + names);
}

Result<Mesh> buildGeometry(const MeshSpec& spec) {
  if (!spec.path.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(spec.path, ec))
      return makeError(ErrorCode::FileNotFound, "mesh file not found: " + spec.path);
    return loadMesh(spec.path);
  }
  Mesh m = defaultSceneGeometry(spec.detail);
  if (spec.subdivisions > 0) m = subdivideMidpoint(m, spec.subdivisions);
  m.name = spec.name;
  return m;
}

Result<CurvatureResult> benchCurvature(const std::string& name, const Mesh& geometry, int repeats) {
  CurvatureResult r;
  r.mesh = name;
  r.vertices = geometry.vertexCount();
  r.triangles = geometry.triangleCount();
  // The thread counts alternate (1, 2, 2, 1, 1, 2, ...), so that the machine's drift between
  // minutes falls on both alike.
  const unsigned counts[2] = {1u, 2u};
  std::vector<double> ms[2], user[2], kernel[2];
  for (int i = 0; i < std::max(1, repeats); ++i)
    for (int k = 0; k < 2; ++k) {
      const int which = i % 2 == 0 ? k : 1 - k;
      Mesh m = geometry;  // the copy is not timed
      const CpuTimes cpu0 = processCpuTimes();
      const auto t0 = Clock::now();
      AR_TRY(computeCurvatures(m, CurvatureOptions{counts[which], {}}));
      ms[which].push_back(msSince(t0));
      const CpuTimes spent = processCpuTimes() - cpu0;
      user[which].push_back(spent.userMs);
      kernel[which].push_back(spent.kernelMs);
    }
  for (int k = 0; k < 2; ++k) {
    r.threads.push_back(counts[k]);
    r.ms.push_back(summarize(ms[k]));
    r.userMs.push_back(summarize(user[k]));
    r.kernelMs.push_back(summarize(kernel[k]));
  }
  return r;
}

Result<void> benchGpuCurvature(const VulkanContext& ctx, const Mesh& geometry, int repeats, CurvatureResult& r) {
  Mesh rest = geometry;
  AR_TRY(computeCurvatures(rest, CurvatureOptions{0, {}}));  // repaired and welded: the topology
  auto gc = GpuCurvature::create(ctx, rest, {});
  if (!gc) return gc.error();
  auto src = createBufferWithData(ctx, rest.positions.data(), rest.positions.size() * sizeof(glm::vec3),
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
  if (!src) return src.error();
  const PositionSource source{src->handle(), 0, sizeof(glm::vec3)};
  double overhead = 1e30;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = Clock::now();
    AR_TRY(ctx.submitAndWait([](VkCommandBuffer) {}));
    overhead = std::min(overhead, msSince(t0));
  }
  Result<void> rec;
  std::vector<double> ms;
  for (int i = -1; i < std::max(1, repeats); ++i) {
    const auto t0 = Clock::now();
    AR_TRY(ctx.submitAndWait([&](VkCommandBuffer cmd) { rec = (*gc)->record(cmd, source); }));
    AR_TRY(rec);
    if (i >= 0) ms.push_back(std::max(0.0, msSince(t0) - overhead));
  }
  r.gpu = true;
  r.gpuMs = summarize(ms);
  return {};
}

std::string FrameCase::scalesLabel() const {
  char buf[64];
  if (params.lod == LodMode::Off)
    std::snprintf(buf, sizeof buf, "σ = %g", static_cast<double>(params.sigma));
  else
    std::snprintf(buf, sizeof buf, "LOD %d (%g–%g, %s)", params.scales, static_cast<double>(params.sigmaMin),
                  static_cast<double>(params.sigmaMax), lodModeName(params.lod));
  std::string label(buf);
  if (params.filter != FilterMode::Exact) label.append(", ").append(filterModeName(params.filter));
  return label;
}

namespace {

// The renderer of a benchmark frame: the channels the peer reads, the mesh framed by the
// default orbit camera.
Result<std::unique_ptr<FrameRenderer>> makeRenderer(const VulkanContext& ctx, const Mesh& mesh, const FrameCase& c) {
  FrameConfig config;
  config.width = c.width;
  config.height = c.height;
  config.descriptor = c.params;
  config.styles = {c.style};
  config.channels = {"N.X", "N.Y", "mask", "k1", "k2", "S.X", "S.Y"};
  config.timestamps = true;
  auto renderer = FrameRenderer::create(ctx, mesh, config);
  if (!renderer) return renderer.error();
  const glm::vec3 center = 0.5f * (mesh.boundsMin + mesh.boundsMax);
  const float radius = std::max(0.5f * glm::length(mesh.boundsMax - mesh.boundsMin), 1e-6f);
  auto camera = orbitCamera(center, radius, static_cast<float>(c.width) / static_cast<float>(c.height), OrbitParams{});
  if (!camera) return camera.error();
  (*renderer)->setCamera(*camera);
  return renderer;
}

// One timed frame: the rendered frame, its passes' times and their sum.
struct TimedFrame {
  RenderedFrame frame;
  std::vector<PassTiming> passes;
  double wallMs = 0.0, frameMs = 0.0;
};

Result<TimedFrame> timeFrame(const VulkanContext& ctx, FrameRenderer& renderer) {
  const bool hostProfile = ctx.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  TimedFrame t;
  const auto t0 = Clock::now();
  auto f = renderer.render();
  t.wallMs = msSince(t0);
  if (!f) return f.error();
  t.frame = std::move(*f);
  // lavapipe's timestamps attribute compute work to later passes, so on a CPU device each
  // pass is timed on the host, submitted on its own (docs/PERFORMANCE.md).
  t.passes = t.frame.timings;
  if (hostProfile) {
    auto prof = renderer.profilePasses();
    if (!prof) return prof.error();
    t.passes = std::move(*prof);
  }
  // On lavapipe the timestamps also undercount the frame (about half of one submission's
  // host time), so there the frame figure is the sum of the host-timed passes.
  t.frameMs = t.frame.gpuMilliseconds;
  if (hostProfile) {
    t.frameMs = 0.0;
    for (const PassTiming& p : t.passes) t.frameMs += p.milliseconds;
  }
  return t;
}

double descriptorMs(const std::vector<PassTiming>& passes) {
  double ms = 0.0;
  for (const PassTiming& p : passes) {
    const Stage s = classifyPass(p.name);
    if (s == Stage::Descriptor || s == Stage::Lod) ms += p.milliseconds;
  }
  return ms;
}

} // namespace

Result<FrameResult> benchFrame(const VulkanContext& ctx, const Mesh& mesh, const FrameCase& c,
                               const RunSettings& settings) {
  auto renderer = makeRenderer(ctx, mesh, c);
  if (!renderer) return renderer.error();
  for (int i = 0; i < settings.warmup; ++i) {
    auto f = (*renderer)->render();
    if (!f) return f.error();
  }
  FrameResult out;
  out.config = c;
  out.triangles = mesh.triangleCount();
  std::vector<double> gpu, wall, descriptor;
  std::array<std::vector<double>, kStageCount> stages;
  std::vector<std::string> order;  // pass names in graph order
  std::map<std::string, std::vector<double>> perPass;
  RenderedFrame last;
  for (int i = 0; i < settings.repeats; ++i) {
    auto t = timeFrame(ctx, **renderer);
    if (!t) return t.error();
    wall.push_back(t->wallMs);
    gpu.push_back(t->frameMs);
    std::array<double, kStageCount> sum{};
    for (const PassTiming& p : t->passes) {
      sum[static_cast<size_t>(classifyPass(p.name))] += p.milliseconds;
      if (!perPass.count(p.name)) order.push_back(p.name);
      perPass[p.name].push_back(p.milliseconds);
    }
    for (int s = 0; s < kStageCount; ++s) stages[static_cast<size_t>(s)].push_back(sum[static_cast<size_t>(s)]);
    descriptor.push_back(descriptorMs(t->passes));
    if (i + 1 == settings.repeats) last = std::move(t->frame);
  }
  out.gpu = summarize(gpu);
  out.wall = summarize(wall);
  out.moduleDescriptor = summarize(descriptor);
  for (int s = 0; s < kStageCount; ++s) out.stages[static_cast<size_t>(s)] = summarize(stages[static_cast<size_t>(s)]);
  for (const std::string& n : order) out.passes.push_back({n, classifyPass(n), summarize(perPass[n])});

  if (!settings.peer || last.channels.empty()) return out;
  auto channel = [&](const char* name) -> cv::Mat {
    for (ExrChannel& ch : last.channels)
      if (ch.name == name) return cv::Mat(static_cast<int>(last.height), static_cast<int>(last.width), CV_32F, ch.data.data());
    return {};
  };
  peer::PeerGBuffer in{channel("N.X"), channel("N.Y"), channel("mask"), channel("k1"), channel("k2"), {}};
  const cv::Mat moduleSx = channel("S.X"), moduleSy = channel("S.Y");
  peer::PeerOptions peerOptions;
  peerOptions.sOnly = true;  // S is what is compared, and what the module's lean kernels store
  auto p = peer::OpenCvPeer::create(c.params, peerOptions);
  if (!p) return p.error();
  // The same peer filtering every pixel, its runs alternating with the first's: what the
  // background skip saves on this frame's coverage (both give the same S to the bit).
  peerOptions.skipBackground = false;
  auto pAll = peer::OpenCvPeer::create(c.params, peerOptions);
  if (!pAll) return pAll.error();
  peer::PeerOutput po, poAll;
  std::vector<double> peerMs, peerAllMs;
  for (int i = 0; i < settings.warmup + settings.repeats; ++i) {
    auto t0 = Clock::now();
    AR_TRY(p->run(in, po));
    if (i >= settings.warmup) peerMs.push_back(msSince(t0));
    t0 = Clock::now();
    AR_TRY(pAll->run(in, poAll));
    if (i >= settings.warmup) peerAllMs.push_back(msSince(t0));
  }
  if (cv::norm(po.Sx, poAll.Sx, cv::NORM_INF) != 0.0 || cv::norm(po.Sy, poAll.Sy, cv::NORM_INF) != 0.0)
    return makeError(ErrorCode::Internal, "the peer's S differs with and without its background skip");
  out.peerRan = true;
  out.peer = summarize(peerMs);
  out.peerEveryPixel = summarize(peerAllMs);
  out.maxAbsDiffS = std::max(cv::norm(po.Sx, moduleSx, cv::NORM_INF), cv::norm(po.Sy, moduleSy, cv::NORM_INF));
  out.peerRatio = out.moduleDescriptor.median > 0.0 ? out.peer.median / out.moduleDescriptor.median : 0.0;
  return out;
}

Result<PairedResult> benchPaired(const VulkanContext& ctx, const Mesh& mesh, const FrameCase& base, const FrameCase& other,
                                 const RunSettings& settings) {
  auto a = makeRenderer(ctx, mesh, base);
  if (!a) return a.error();
  auto b = makeRenderer(ctx, mesh, other);
  if (!b) return b.error();
  for (int i = 0; i < settings.warmup; ++i) {
    if (auto f = (*a)->render(); !f) return f.error();
    if (auto f = (*b)->render(); !f) return f.error();
  }
  std::vector<double> af, bf, ad, bd, fr, dr;
  for (int i = 0; i < settings.repeats; ++i) {
    Result<TimedFrame> ta = makeError(ErrorCode::Internal, "unset"), tb = makeError(ErrorCode::Internal, "unset");
    if (i % 2 == 0) {
      ta = timeFrame(ctx, **a);
      tb = timeFrame(ctx, **b);
    } else {
      tb = timeFrame(ctx, **b);
      ta = timeFrame(ctx, **a);
    }
    if (!ta) return ta.error();
    if (!tb) return tb.error();
    af.push_back(ta->frameMs);
    bf.push_back(tb->frameMs);
    ad.push_back(descriptorMs(ta->passes));
    bd.push_back(descriptorMs(tb->passes));
    fr.push_back(af.back() > 0.0 ? bf.back() / af.back() : 0.0);
    dr.push_back(ad.back() > 0.0 ? bd.back() / ad.back() : 0.0);
  }
  PairedResult r;
  r.base = base;
  r.other = other;
  r.baseFrame = summarize(af);
  r.otherFrame = summarize(bf);
  r.baseDescriptor = summarize(ad);
  r.otherDescriptor = summarize(bd);
  r.frameRatio = summarize(fr);
  r.descriptorRatio = summarize(dr);
  return r;
}

} // namespace ar::bench
