#pragma once
/// @file composite.hpp
/// Draws one module output image over the whole framebuffer inside the swapchain's render
/// pass (before the UI): a style's colours as they are, or an intermediate channel through a
/// colour map (shaders/composite.frag).

#include <vulkan/vulkan.h>

#include "viewer_vk.hpp"

namespace arview {

struct CompositeParams {
  int mode = 0;        ///< 0 colour, 1 signed scalar, 2 unsigned scalar, 3 two-vector
  int channel = 0;
  float range = 1.0f;
  int coverage = 0;    ///< alpha is coverage
  float background[4] = {0.0f, 0.0f, 0.0f, 1.0f};
};

class Composite {
public:
  Composite(VulkanHost& host, VkRenderPass renderPass);
  ~Composite();
  Composite(const Composite&) = delete;
  Composite& operator=(const Composite&) = delete;
  /// Points the descriptor at a new image (the GPU must be done with the old one).
  void setImage(VkImageView view);
  void record(VkCommandBuffer cmd, VkExtent2D extent, const CompositeParams& params) const;

private:
  VulkanHost& host_;
  VkSampler sampler_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace arview
