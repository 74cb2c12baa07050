#pragma once
/// @file bench_run.hpp
/// The measurements of ar-bench: the machine, the benchmark meshes, the curvature precompute
/// against vertex count, and whole frames of the module (per-pass GPU time from the graph's
/// timestamps) next to the OpenCV peer on the same G-buffer.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "benchmarks/harness/stats.hpp"
#include "engine/core/result.hpp"
#include "engine/descriptor/params.hpp"
#include "engine/mesh/mesh.hpp"
#include "engine/styles/style_params.hpp"
#include "engine/vk/context.hpp"

namespace ar::bench {

/// Where the numbers were measured.
struct MachineInfo {
  std::string cpuModel;       ///< /proc/cpuinfo "model name" (or "unknown")
  unsigned cores = 0;         ///< std::thread::hardware_concurrency()
  int opencvThreads = 0;      ///< cv::getNumThreads(): the peer's stripes
  std::string opencvVersion;
  std::string deviceName, deviceType;
  std::string driverName, driverInfo;  ///< VkPhysicalDeviceDriverProperties ("llvmpipe", "Mesa 22.3.6 ...")
  std::string driverVersion;           ///< decoded VkPhysicalDeviceProperties::driverVersion
  uint32_t driverVersionRaw = 0;
  std::string apiVersion;
};
MachineInfo queryMachine(const VulkanContext& ctx);

/// A benchmark mesh: a built-in tessellation of the default scene (optionally subdivided
/// for the largest sizes) or a file.
struct MeshSpec {
  std::string name;      ///< as reported ("scene-60k", "bunny", or the file's path)
  float detail = 1.0f;   ///< defaultSceneGeometry(detail)
  int subdivisions = 0;  ///< subdivideMidpoint levels applied to the scene
  std::string path;      ///< non-empty: load this file instead
};

/// The built-in names: scene-10k, scene-60k, scene-250k, scene-1m (the default scene at
/// about that many triangles) and bunny (meshes/stanford-bunny.obj under the data folder).
std::vector<std::string> builtInMeshNames();

/// A built-in name or a path to a mesh file. InvalidArgument for a token that is neither a
/// built-in name nor an existing file (a path the user typed must exist); the built-in
/// `bunny` is resolved under `dataDir` without checking, so that a missing data folder skips
/// that row instead of failing the run.
Result<MeshSpec> parseMeshSpec(const std::string& token, const std::string& dataDir);

/// The geometry of a mesh spec, before curvatures (FileNotFound naming the path when a
/// file is missing).
Result<Mesh> buildGeometry(const MeshSpec& spec);

/// Curvature precompute time of one mesh at 1 and 2 threads, the two alternating repeat by repeat.
struct CurvatureResult {
  std::string mesh;
  size_t vertices = 0, triangles = 0;
  std::vector<unsigned> threads;    ///< thread counts measured
  std::vector<Summary> ms;          ///< one per thread count
  /// CPU time of the process during each call, every thread (getrusage), per thread count:
  /// user (the precompute's own work) and kernel (mostly first-touch page faults).
  std::vector<Summary> userMs, kernelMs;
  bool gpu = false;                 ///< gpuMs measured
  Summary gpuMs;                    ///< per-frame GPU curvature (GpuCurvature::record, host wall clock)
};
Result<CurvatureResult> benchCurvature(const std::string& name, const Mesh& geometry, int repeats);
/// Adds the per-frame GPU curvature time (engine/anim/gpu_curvature.hpp: the passes of an
/// animated mesh, on the mesh's own positions) to `r`: one untimed frame, then `repeats`
/// submissions timed on the host, less the cost of an empty submission.
Result<void> benchGpuCurvature(const VulkanContext& ctx, const Mesh& geometry, int repeats, CurvatureResult& r);

/// Repetition settings of a measurement.
struct RunSettings {
  int warmup = 1;    ///< untimed frames first: lavapipe compiles shaders at the first dispatch
  int repeats = 3;   ///< timed frames
  bool peer = true;  ///< also time the OpenCV peer on the frame's G-buffer
};

/// One frame configuration.
struct FrameCase {
  std::string mesh;
  uint32_t width = 1280, height = 720;
  DescriptorParams params{};  ///< α resolved (fixed) by the caller
  Style style = Style::Cel;
  /// "σ = 2" or "LOD 4 (1–8)", with ", pyramid" in the fast mode: how the row is labelled.
  std::string scalesLabel() const;
};

/// Per-pass statistics over the repeats.
struct PassResult {
  std::string name;
  Stage stage = Stage::Style;
  Summary ms;
};

/// Everything measured for one frame configuration.
struct FrameResult {
  FrameCase config;
  size_t triangles = 0;
  Summary gpu;    ///< sum of every pass's timestamp time, per frame
  Summary wall;   ///< FrameRenderer::render() on the host: record, submit, wait, read back
  std::array<Summary, kStageCount> stages{};  ///< per-frame sums of each stage's passes
  Summary moduleDescriptor;  ///< stages Descriptor + Lod: what the peer computes
  std::vector<PassResult> passes;
  bool peerRan = false;
  Summary peer;              ///< OpenCvPeer::run() wall time (PeerOptions::skipBackground on)
  Summary peerEveryPixel;    ///< the same with skipBackground off: every pixel filtered
  double maxAbsDiffS = 0.0;  ///< max |S_peer − S_module| over the frame, both components
  double peerRatio = 0.0;    ///< peer median / moduleDescriptor median
};

/// Builds a FrameRenderer for `c` (no validation layer assumed on `ctx`), frames the mesh
/// with the default orbit camera, renders warm-up then timed frames, then (settings.peer)
/// runs the peer on the last frame's G-buffer channels and compares its S with the module's.
Result<FrameResult> benchFrame(const VulkanContext& ctx, const Mesh& mesh, const FrameCase& c,
                               const RunSettings& settings);

/// Two frame configurations measured in alternation (ar-bench --paired): the ratios
/// (σ = 8 fast ÷ σ = 2, LOD ÷ σ = 2) from frames rendered seconds apart, not minutes, so
/// that the machine's drift (up to 2× within minutes on a shared 2-core host) cancels. Frame
/// i renders base then other when i is even, other then base when odd; each ratio is the
/// other frame over the base frame of the same i.
struct PairedResult {
  FrameCase base, other;
  Summary baseFrame, otherFrame;            ///< frame GPU, ms (as FrameResult::gpu)
  Summary baseDescriptor, otherDescriptor;  ///< stages Descriptor + Lod, ms
  Summary frameRatio, descriptorRatio;      ///< per pair: other ÷ base
};

/// Builds both renderers on `mesh`, renders settings.warmup untimed frames of each, then
/// settings.repeats alternating pairs (no peer).
Result<PairedResult> benchPaired(const VulkanContext& ctx, const Mesh& mesh, const FrameCase& base, const FrameCase& other,
                                 const RunSettings& settings);

} // namespace ar::bench
