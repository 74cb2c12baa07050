#pragma once
/// @file frame_renderer.hpp
/// The whole frame of the module as one object: G-buffer raster, descriptor chain (with the
/// LOD blend when enabled), relief lookup and the shading styles, compiled into one render
/// graph for a configuration (size, σ or scales, styles, exported channels) and recorded
/// for each frame. Used by the frame dumper and the benchmark harness; hosts with their own
/// frame use the passes directly.
///
/// Exported channels are those of SPEC.md section 11 (`N.X`, `mask`, `k1s`, `S.X`,
/// `cel.R`, ...). Only the images behind requested channels are kept alive and read back;
/// the rest are transient (aliased) or culled.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/descriptor/params.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/image/exr_writer.hpp"
#include "engine/image/image.hpp"
#include "engine/mesh/mesh.hpp"
#include "engine/scene/camera.hpp"
#include "engine/styles/style_params.hpp"
#include "passes/gbuffer_pass.hpp"

namespace ar {

/// Every channel name of SPEC.md section 11 for the given styles, in a stable order.
std::vector<std::string> allChannelNames(const std::vector<Style>& styles);

/// A frame's configuration: what is computed and what is read back.
struct FrameConfig {
  uint32_t width = 1280;
  uint32_t height = 720;
  DescriptorParams descriptor{};
  StyleParams style{};
  std::vector<Style> styles = allStyles();
  std::vector<std::string> channels;  ///< SPEC.md section 11 names to read back; empty = all
  bool poisonImages = false;          ///< NaN-fill graph images before first use (tests)
  bool timestamps = true;
};

/// What one frame gives back.
struct RenderedFrame {
  uint32_t width = 0, height = 0;
  std::vector<ExrChannel> channels;            ///< the requested channels, planar float32
  std::vector<std::pair<Style, Image>> styles; ///< each rendered style as linear RGB
  std::vector<PassTiming> timings;             ///< per pass, GPU time
  double gpuMilliseconds = 0.0;                ///< sum of the pass timings
  double submitMilliseconds = 0.0;             ///< host: record, submit and wait for the graph
  double readbackMilliseconds = 0.0;           ///< host: copying the requested images back and splitting channels
};

class FrameRenderer {
public:
  /// Validates the configuration (parameters, sizes against the device's limits and
  /// memory), uploads the mesh and compiles the frame graph. `sigmaMap` is required for
  /// LodMode::Map (a one-channel image of σ values, resized to the frame when it differs).
  static Result<std::unique_ptr<FrameRenderer>> create(const VulkanContext& ctx, const Mesh& mesh,
                                                       const FrameConfig& config, const Image* sigmaMap = nullptr);
  ~FrameRenderer();

  /// Record-time state.
  void setCamera(const Camera& camera);
  /// Replaces the drawn mesh's vertex data (positions, normals, curvatures, normal levels)
  /// by `mesh`'s, for animation: same vertex count, indices and number of normal levels as
  /// the mesh given to create(), else InvalidArgument. Uploads (standalone: submit and wait);
  /// call only when the GPU has finished the previous frame.
  Result<void> updateMesh(const Mesh& mesh);
  /// Draws `geometry` instead of the uploaded mesh from the next frame on (a per-frame GPU
  /// producer such as GpuCurvature; same index count and at least as many normal levels).
  Result<void> setGeometry(const GBufferGeometry& geometry);
  /// Changes parameters that need no new graph (α, αL, γ, β, ε, focus, light, colours...).
  Result<void> setParams(const DescriptorParams& descriptor, const StyleParams& style);

  /// Records the graph into a command buffer the caller owns (engine use).
  void record(VkCommandBuffer cmd);
  /// Standalone: records (after `before`, when given: e.g. the frame's skinning and curvature
  /// passes), submits, waits and reads the requested channels back. A `recycled` frame (an
  /// earlier result of this renderer the caller is done with) lends its buffers: same-sized
  /// channel and picture buffers are overwritten instead of allocated and zeroed again (at
  /// 1080p with every channel, 375 MB a frame).
  Result<RenderedFrame> render(const std::function<void(VkCommandBuffer)>& before = {}, RenderedFrame recycled = {});

  /// Standalone profiling: submits each pass of the graph on its own and times it on the
  /// host (wall clock, less the time of an empty submission). For devices whose timestamps cannot split the
  /// frame per pass (lavapipe); the frame's results are the same as render()'s.
  Result<std::vector<PassTiming>> profilePasses();

  const FrameConfig& config() const { return config_; }
  const CompiledGraph& graph() const { return *graph_; }

private:
  struct Impl;
  FrameRenderer() = default;
  FrameConfig config_;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<CompiledGraph> graph_;
};

/// Splits `pixels` interleaved `components`-float texels (1 to 4) at `src` into planes:
/// `dst[c]` (when not null; `components` entries) receives component c, and `rgb` (when not
/// null, components ≥ 3) components 0–2 interleaved. Each texel is read once. False when a
/// value copied to a plane is NaN or infinite (render() refuses such a frame), or when
/// `components` is not 1–4.
bool splitComponents(const float* src, size_t components, size_t pixels, float* const* dst, float* rgb = nullptr);

/// splitComponents() into the one plane `dst` for component `component`.
bool copyComponent(const float* src, size_t components, size_t component, size_t pixels, float* dst);

} // namespace ar
