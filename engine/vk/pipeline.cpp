#include "engine/vk/pipeline.hpp"

#include <utility>

#include "engine/vk/shader_registry.hpp"

namespace ar {

Result<VkShaderModule> createShaderModule(const VulkanContext& ctx, std::string_view name) {
  return createShaderModule(ctx, findShader(name), name);
}

Result<VkShaderModule> createShaderModule(const VulkanContext& ctx, std::span<const uint32_t> code, std::string_view name) {
  if (code.empty()) return makeError(ErrorCode::Internal, "no embedded shader named '" + std::string(name) + "'");
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = code.size() * sizeof(uint32_t);
  ci.pCode = code.data();
  VkShaderModule module = VK_NULL_HANDLE;
  AR_VK(ctx.vk().vkCreateShaderModule(ctx.device(), &ci, ctx.allocationCallbacks(), &module));
  return module;
}

ComputeKernel& ComputeKernel::operator=(ComputeKernel&& o) noexcept {
  if (this != &o) {
    reset();
    ctx_ = std::exchange(o.ctx_, nullptr);
    bindings_ = std::move(o.bindings_);
    setLayout_ = std::exchange(o.setLayout_, VK_NULL_HANDLE);
    layout_ = std::exchange(o.layout_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(o.pipeline_, VK_NULL_HANDLE);
    pushBytes_ = o.pushBytes_;
  }
  return *this;
}

void ComputeKernel::reset() {
  if (!ctx_) return;
  const auto& vk = ctx_->vk();
  VkDevice d = ctx_->device();
  if (pipeline_) vk.vkDestroyPipeline(d, pipeline_, ctx_->allocationCallbacks());
  if (layout_) vk.vkDestroyPipelineLayout(d, layout_, ctx_->allocationCallbacks());
  if (setLayout_) vk.vkDestroyDescriptorSetLayout(d, setLayout_, ctx_->allocationCallbacks());
  ctx_ = nullptr;
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  setLayout_ = VK_NULL_HANDLE;
}

Result<ComputeKernel> ComputeKernel::create(const VulkanContext& ctx, std::string_view shader,
                                            std::span<const VkDescriptorType> bindings, uint32_t pushBytes,
                                            std::span<const SpecConstant> spec) {
  return createFromCode(ctx, findShader(shader), shader, bindings, pushBytes, spec);
}

Result<ComputeKernel> ComputeKernel::createFromCode(const VulkanContext& ctx, std::span<const uint32_t> code,
                                                    std::string_view shader, std::span<const VkDescriptorType> bindings,
                                                    uint32_t pushBytes, std::span<const SpecConstant> spec) {
  if (pushBytes > ctx.properties().limits.maxPushConstantsSize)
    return makeError(ErrorCode::UnsupportedDevice, "kernel '" + std::string(shader) + "' needs " + std::to_string(pushBytes) +
                                                       " bytes of push constants");
  ComputeKernel k;
  k.ctx_ = &ctx;
  k.bindings_.assign(bindings.begin(), bindings.end());
  k.pushBytes_ = pushBytes;
  const auto& vk = ctx.vk();
  VkDevice d = ctx.device();

  std::vector<VkDescriptorSetLayoutBinding> lb;
  for (uint32_t i = 0; i < bindings.size(); ++i) {
    lb.push_back({i, bindings[i], 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
  }
  VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  lci.bindingCount = static_cast<uint32_t>(lb.size());
  lci.pBindings = lb.data();
  AR_VK(vk.vkCreateDescriptorSetLayout(d, &lci, ctx.allocationCallbacks(), &k.setLayout_));

  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes};
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &k.setLayout_;
  plci.pushConstantRangeCount = pushBytes ? 1 : 0;
  plci.pPushConstantRanges = pushBytes ? &range : nullptr;
  AR_VK(vk.vkCreatePipelineLayout(d, &plci, ctx.allocationCallbacks(), &k.layout_));

  auto module = createShaderModule(ctx, code, shader);
  if (!module) return module.error();
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<uint32_t> values;
  for (uint32_t i = 0; i < spec.size(); ++i) {
    entries.push_back({spec[i].id, i * 4u, 4});
    values.push_back(spec[i].value);
  }
  VkSpecializationInfo si{static_cast<uint32_t>(entries.size()), entries.data(), values.size() * 4, values.data()};
  VkComputePipelineCreateInfo cpci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cpci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  cpci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cpci.stage.module = *module;
  cpci.stage.pName = "main";
  cpci.stage.pSpecializationInfo = spec.empty() ? nullptr : &si;
  cpci.layout = k.layout_;
  cpci.flags = VK_PIPELINE_CREATE_DISPATCH_BASE_BIT;
  const VkResult r = vk.vkCreateComputePipelines(d, ctx.pipelineCache(), 1, &cpci, ctx.allocationCallbacks(), &k.pipeline_);
  vk.vkDestroyShaderModule(d, *module, ctx.allocationCallbacks());
  AR_VK(r);
  return k;
}

Result<VkDescriptorSet> ComputeKernel::allocateSet(DescriptorAllocator& from) const {
  return from.allocate(setLayout_, bindings_);
}

void ComputeKernel::writeImage(VkDescriptorSet set, uint32_t binding, VkImageView view, VkSampler sampler) const {
  const VkDescriptorType type = bindings_.at(binding);
  VkDescriptorImageInfo ii{sampler, view,
                           type == VK_DESCRIPTOR_TYPE_STORAGE_IMAGE ? VK_IMAGE_LAYOUT_GENERAL
                                                                    : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type;
  w.pImageInfo = &ii;
  ctx_->vk().vkUpdateDescriptorSets(ctx_->device(), 1, &w, 0, nullptr);
}

void ComputeKernel::writeBuffer(VkDescriptorSet set, uint32_t binding, VkBuffer buffer, VkDeviceSize offset,
                                VkDeviceSize range) const {
  VkDescriptorBufferInfo bi{buffer, offset, range};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = set;
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = bindings_.at(binding);
  w.pBufferInfo = &bi;
  ctx_->vk().vkUpdateDescriptorSets(ctx_->device(), 1, &w, 0, nullptr);
}

void ComputeKernel::dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t pushBytes,
                             uint32_t gx, uint32_t gy, uint32_t gz, uint32_t baseX, uint32_t baseY) const {
  const auto& vk = ctx_->vk();
  vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  if (set) vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &set, 0, nullptr);
  if (push && pushBytes) vk.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
  if (baseX || baseY) vk.vkCmdDispatchBase(cmd, baseX, baseY, 0, gx, gy, gz);
  else vk.vkCmdDispatch(cmd, gx, gy, gz);
}

GraphicsPipeline& GraphicsPipeline::operator=(GraphicsPipeline&& o) noexcept {
  if (this != &o) {
    reset();
    ctx_ = std::exchange(o.ctx_, nullptr);
    pipeline_ = std::exchange(o.pipeline_, VK_NULL_HANDLE);
    layout_ = std::exchange(o.layout_, VK_NULL_HANDLE);
    setLayout_ = std::exchange(o.setLayout_, VK_NULL_HANDLE);
  }
  return *this;
}

void GraphicsPipeline::reset() {
  if (!ctx_) return;
  const auto& vk = ctx_->vk();
  if (pipeline_) vk.vkDestroyPipeline(ctx_->device(), pipeline_, ctx_->allocationCallbacks());
  if (layout_) vk.vkDestroyPipelineLayout(ctx_->device(), layout_, ctx_->allocationCallbacks());
  if (setLayout_) vk.vkDestroyDescriptorSetLayout(ctx_->device(), setLayout_, ctx_->allocationCallbacks());
  ctx_ = nullptr;
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  setLayout_ = VK_NULL_HANDLE;
}

Result<GraphicsPipeline> GraphicsPipeline::create(const VulkanContext& ctx, const GraphicsPipelineInfo& info) {
  GraphicsPipeline gp;
  gp.ctx_ = &ctx;
  const auto& vk = ctx.vk();
  VkDevice d = ctx.device();
  std::vector<VkDescriptorSetLayoutBinding> lb;
  for (uint32_t i = 0; i < info.fragmentBindings.size(); ++i)
    lb.push_back({i, info.fragmentBindings[i], 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
  VkDescriptorSetLayoutCreateInfo lci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  lci.bindingCount = static_cast<uint32_t>(lb.size());
  lci.pBindings = lb.data();
  AR_VK(vk.vkCreateDescriptorSetLayout(d, &lci, ctx.allocationCallbacks(), &gp.setLayout_));
  VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, info.pushConstantBytes};
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &gp.setLayout_;
  plci.pushConstantRangeCount = info.pushConstantBytes ? 1 : 0;
  plci.pPushConstantRanges = info.pushConstantBytes ? &range : nullptr;
  AR_VK(vk.vkCreatePipelineLayout(d, &plci, ctx.allocationCallbacks(), &gp.layout_));

  auto vs = createShaderModule(ctx, info.vertexCode, info.label);
  if (!vs) return vs.error();
  auto fs = createShaderModule(ctx, info.fragmentCode, info.label);
  if (!fs) {
    vk.vkDestroyShaderModule(d, *vs, ctx.allocationCallbacks());
    return fs.error();
  }
  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = *vs;
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = *fs;
  stages[1].pName = "main";
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<uint32_t> values;
  for (uint32_t i = 0; i < info.specialization.size(); ++i) {
    entries.push_back({info.specialization[i].id, i * 4u, 4});
    values.push_back(info.specialization[i].value);
  }
  const VkSpecializationInfo si{static_cast<uint32_t>(entries.size()), entries.data(), values.size() * 4, values.data()};
  if (!entries.empty()) stages[0].pSpecializationInfo = stages[1].pSpecializationInfo = &si;
  VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vi.vertexBindingDescriptionCount = static_cast<uint32_t>(info.vertexBindings.size());
  vi.pVertexBindingDescriptions = info.vertexBindings.data();
  vi.vertexAttributeDescriptionCount = static_cast<uint32_t>(info.vertexAttributes.size());
  vi.pVertexAttributeDescriptions = info.vertexAttributes.data();
  VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  vp.viewportCount = 1;
  vp.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = info.cullMode;
  rs.frontFace = info.frontFace;
  rs.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  ds.depthTestEnable = info.depthFormat != VK_FORMAT_UNDEFINED;
  ds.depthWriteEnable = info.depthFormat != VK_FORMAT_UNDEFINED;
  ds.depthCompareOp = info.depthCompare;
  std::vector<VkPipelineColorBlendAttachmentState> blend(info.colorFormats.size());
  for (auto& b : blend) b.colorWriteMask = 0xF;
  VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  cb.attachmentCount = static_cast<uint32_t>(blend.size());
  cb.pAttachments = blend.data();
  const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dy.dynamicStateCount = 2;
  dy.pDynamicStates = dyn;
  VkPipelineRenderingCreateInfo rci{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  rci.colorAttachmentCount = static_cast<uint32_t>(info.colorFormats.size());
  rci.pColorAttachmentFormats = info.colorFormats.data();
  rci.depthAttachmentFormat = info.depthFormat;
  VkGraphicsPipelineCreateInfo gci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  gci.pNext = &rci;
  gci.stageCount = 2;
  gci.pStages = stages;
  gci.pVertexInputState = &vi;
  gci.pInputAssemblyState = &ia;
  gci.pViewportState = &vp;
  gci.pRasterizationState = &rs;
  gci.pMultisampleState = &ms;
  gci.pDepthStencilState = &ds;
  gci.pColorBlendState = &cb;
  gci.pDynamicState = &dy;
  gci.layout = gp.layout_;
  const VkResult r = vk.vkCreateGraphicsPipelines(d, ctx.pipelineCache(), 1, &gci, ctx.allocationCallbacks(), &gp.pipeline_);
  vk.vkDestroyShaderModule(d, *vs, ctx.allocationCallbacks());
  vk.vkDestroyShaderModule(d, *fs, ctx.allocationCallbacks());
  AR_VK(r);
  return gp;
}

Sampler& Sampler::operator=(Sampler&& o) noexcept {
  if (this != &o) {
    reset();
    ctx_ = std::exchange(o.ctx_, nullptr);
    sampler_ = std::exchange(o.sampler_, VK_NULL_HANDLE);
  }
  return *this;
}

void Sampler::reset() {
  if (ctx_ && sampler_) ctx_->vk().vkDestroySampler(ctx_->device(), sampler_, ctx_->allocationCallbacks());
  ctx_ = nullptr;
  sampler_ = VK_NULL_HANDLE;
}

Result<Sampler> Sampler::create(const VulkanContext& ctx, bool linear) {
  Sampler s;
  s.ctx_ = &ctx;
  VkSamplerCreateInfo ci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  ci.magFilter = ci.minFilter = linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
  ci.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  ci.addressModeU = ci.addressModeV = ci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  ci.maxLod = 0.0f;
  AR_VK(ctx.vk().vkCreateSampler(ctx.device(), &ci, ctx.allocationCallbacks(), &s.sampler_));
  return s;
}

} // namespace ar
