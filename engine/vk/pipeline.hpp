#pragma once
/// @file pipeline.hpp
/// Compute kernels: an embedded SPIR-V module, its descriptor-set layout (one set, bindings
/// numbered in the order given) and push constants, as one move-only object. Kernels live
/// as long as the pass objects (across graph rebuilds); their descriptor sets come from the
/// compiled graph's DescriptorAllocator and die with it.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/vk/context.hpp"
#include "engine/vk/descriptor_allocator.hpp"

namespace ar {

/// Loads an embedded kernel (glsl/NAME) into a VkShaderModule.
Result<VkShaderModule> createShaderModule(const VulkanContext& ctx, std::string_view name);
/// Creates a VkShaderModule from SPIR-V words.
Result<VkShaderModule> createShaderModule(const VulkanContext& ctx, std::span<const uint32_t> code, std::string_view label);

/// A specialization constant (uint32/int32/float bit pattern).
struct SpecConstant {
  uint32_t id;
  uint32_t value;
};

class ComputeKernel {
public:
  ComputeKernel() = default;
  ComputeKernel(ComputeKernel&& o) noexcept { *this = std::move(o); }
  ComputeKernel& operator=(ComputeKernel&& o) noexcept;
  ComputeKernel(const ComputeKernel&) = delete;
  ComputeKernel& operator=(const ComputeKernel&) = delete;
  ~ComputeKernel() { reset(); }

  /// `bindings[i]` is the descriptor type of binding i of set 0.
  static Result<ComputeKernel> create(const VulkanContext& ctx, std::string_view shader,
                                      std::span<const VkDescriptorType> bindings, uint32_t pushConstantBytes,
                                      std::span<const SpecConstant> spec = {});

  /// Same, from SPIR-V words given directly (`label` names it in errors).
  static Result<ComputeKernel> createFromCode(const VulkanContext& ctx, std::span<const uint32_t> code, std::string_view label,
                                              std::span<const VkDescriptorType> bindings, uint32_t pushConstantBytes,
                                              std::span<const SpecConstant> spec = {});

  /// Allocates a descriptor set of this kernel's layout from `from` (a graph's allocator).
  Result<VkDescriptorSet> allocateSet(DescriptorAllocator& from) const;
  /// Writes an image binding (storage image in GENERAL, or sampled with `sampler`).
  void writeImage(VkDescriptorSet set, uint32_t binding, VkImageView view, VkSampler sampler = VK_NULL_HANDLE) const;
  /// Writes a buffer binding.
  void writeBuffer(VkDescriptorSet set, uint32_t binding, VkBuffer buffer, VkDeviceSize offset = 0,
                   VkDeviceSize range = VK_WHOLE_SIZE) const;

  /// Binds pipeline and set, pushes constants, dispatches groupsX × groupsY × groupsZ groups
  /// whose IDs start at (baseX, baseY) (vkCmdDispatchBase; every compute pipeline is created
  /// with VK_PIPELINE_CREATE_DISPATCH_BASE_BIT, so any kernel can run on a sub-rectangle).
  void dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t pushBytes, uint32_t groupsX,
                uint32_t groupsY, uint32_t groupsZ = 1, uint32_t baseX = 0, uint32_t baseY = 0) const;

  VkPipeline pipeline() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  void reset();

private:
  const VulkanContext* ctx_ = nullptr;
  std::vector<VkDescriptorType> bindings_;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  uint32_t pushBytes_ = 0;
};

/// Description of a raster pipeline for dynamic rendering (viewport and scissor dynamic).
struct GraphicsPipelineInfo {
  std::span<const uint32_t> vertexCode;
  std::span<const uint32_t> fragmentCode;
  std::string_view label;
  std::span<const VkVertexInputBindingDescription> vertexBindings;
  std::span<const VkVertexInputAttributeDescription> vertexAttributes;
  std::span<const VkFormat> colorFormats;
  VkFormat depthFormat = VK_FORMAT_UNDEFINED;
  VkCullModeFlags cullMode = VK_CULL_MODE_NONE;
  VkFrontFace frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  VkCompareOp depthCompare = VK_COMPARE_OP_LESS;
  uint32_t pushConstantBytes = 0;  ///< visible to vertex and fragment stages
  std::span<const VkDescriptorType> fragmentBindings;  ///< set 0, fragment stage
  std::span<const SpecConstant> specialization;        ///< applied to both stages
};

/// A raster pipeline with its layout, move-only.
class GraphicsPipeline {
public:
  GraphicsPipeline() = default;
  GraphicsPipeline(GraphicsPipeline&& o) noexcept { *this = std::move(o); }
  GraphicsPipeline& operator=(GraphicsPipeline&& o) noexcept;
  GraphicsPipeline(const GraphicsPipeline&) = delete;
  GraphicsPipeline& operator=(const GraphicsPipeline&) = delete;
  ~GraphicsPipeline() { reset(); }
  static Result<GraphicsPipeline> create(const VulkanContext& ctx, const GraphicsPipelineInfo& info);
  VkPipeline pipeline() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout setLayout() const { return setLayout_; }
  void reset();

private:
  const VulkanContext* ctx_ = nullptr;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
};

/// A sampler, move-only.
class Sampler {
public:
  Sampler() = default;
  Sampler(Sampler&& o) noexcept { *this = std::move(o); }
  Sampler& operator=(Sampler&& o) noexcept;
  ~Sampler() { reset(); }
  /// Bilinear (or nearest) with clamp-to-edge addressing, no mips.
  static Result<Sampler> create(const VulkanContext& ctx, bool linear);
  VkSampler handle() const { return sampler_; }
  void reset();

private:
  const VulkanContext* ctx_ = nullptr;
  VkSampler sampler_ = VK_NULL_HANDLE;
};

/// Number of groups of size `group` needed to cover `n` items.
inline uint32_t groupCount(uint32_t n, uint32_t group) { return (n + group - 1) / group; }

} // namespace ar
