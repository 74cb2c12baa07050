#pragma once
/// @file compute_pass.hpp
/// One helper that declares a compute pass from its kernel's bindings (after kajiya's
/// SimpleRenderPass and Granite's add_pass): the binding list says, once, which image or
/// buffer each binding of set 0 holds and whether the kernel reads or writes it, and from it
/// the helper derives the graph declaration (read()/write() with the matching access), the
/// descriptor writes at setup and the dispatch size at every recording. The pass classes
/// keep only what is theirs: the kernel, its push constants and its images.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/graph/compiled_graph.hpp"
#include "engine/graph/render_graph.hpp"
#include "engine/vk/pipeline.hpp"

namespace ar {

/// What one binding of a kernel's set 0 holds.
struct KernelBinding {
  enum class Kind : uint8_t { ReadImage, WriteImage, ReadWriteImage, UniformBuffer };
  uint32_t binding = 0;
  Kind kind = Kind::ReadImage;
  ImageHandle image{};               ///< ReadImage / WriteImage / ReadWriteImage: a storage image (GENERAL)
  VkBuffer buffer = VK_NULL_HANDLE;  ///< UniformBuffer: bound whole

  static KernelBinding reads(uint32_t binding, ImageHandle image) { return {binding, Kind::ReadImage, image, VK_NULL_HANDLE}; }
  static KernelBinding writes(uint32_t binding, ImageHandle image) { return {binding, Kind::WriteImage, image, VK_NULL_HANDLE}; }
  /// imageLoad() and imageStore() of the same texels (an in-place update: StorageReadWriteCompute).
  static KernelBinding readsWrites(uint32_t binding, ImageHandle image) {
    return {binding, Kind::ReadWriteImage, image, VK_NULL_HANDLE};
  }
  static KernelBinding uniform(uint32_t binding, VkBuffer buffer) { return {binding, Kind::UniformBuffer, {}, buffer}; }
};

/// A rectangle of texels [x0, x1) × [y0, y1); the default covers any image.
struct TexelRect {
  uint32_t x0 = 0, y0 = 0;
  uint32_t x1 = UINT32_MAX, y1 = UINT32_MAX;
};

/// The dispatch: one invocation per `outputsX` × `outputsY` texels of `extentOf`, in
/// workgroups of kComputeGroupEdge × kComputeGroupEdge (local_size 8 × 8 in every kernel).
/// With `region` (read at every recording, owned by the pass), only the workgroups whose
/// outputs meet that rectangle of `extentOf` run (vkCmdDispatchBase; gl_GlobalInvocationID
/// keeps its full-image meaning); an empty rectangle dispatches nothing.
struct KernelGrid {
  ImageHandle extentOf{};
  uint32_t outputsX = 1;
  uint32_t outputsY = 1;
  const TexelRect* region = nullptr;
};

inline constexpr uint32_t kComputeGroupEdge = 8;

/// A second kernel of the same bindings that leaves some outputs unwritten; the pass runs it
/// instead when the compiled graph consumes none of `unwritten` (PassResources::consumed),
/// e.g. a descriptor scale whose k̂*, λ and L nobody reads.
struct LeanKernel {
  const ComputeKernel* kernel = nullptr;
  std::vector<ImageHandle> unwritten;
};

/// Declares pass `name` running `kernel` over `grid`. `push` (may be null) is read at every
/// recording, so a pass object can change its parameters between recordings; `kernel` and
/// `push` must outlive the compiled graph. The descriptor set comes from the compiled graph's
/// allocator and is owned by the pass's closures, so a rebuilt graph leaves nothing behind.
PassBuilder addComputePass(RenderGraph& graph, std::string name, const ComputeKernel& kernel,
                           std::vector<KernelBinding> bindings, KernelGrid grid, const void* push = nullptr,
                           uint32_t pushBytes = 0, LeanKernel lean = {});

} // namespace ar
