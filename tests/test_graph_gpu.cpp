// Render graph on the test device (lavapipe in CI), with validation and synchronization
// validation on: a raster pass feeding a chain of compute passes, aliased transients, an
// imported image left in its promised layout, timestamps, and the adopted-device path.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "engine/graph/compiled_graph.hpp"
#include "engine/vk/pipeline.hpp"
#include "engine/vk/transfer.hpp"
#include "tests/support/gpu_chain.hpp"
#include "tests/support/gpu_fixture.hpp"

namespace ar {
namespace {

using test::GpuTest;
using test::testShader;

constexpr VkDescriptorType kStorage = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
constexpr VkDescriptorType kSampled = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;

// Owns the kernels and samplers the test passes use, so they outlive the compiled graph.
struct TestPasses {
  const VulkanContext* ctx;
  std::vector<std::shared_ptr<ComputeKernel>> kernels;
  std::vector<std::shared_ptr<GraphicsPipeline>> pipelines;
  std::shared_ptr<Sampler> sampler;

  void ramp(RenderGraph& g, const std::string& name, ImageHandle color, ImageHandle depth) {
    auto pipe = std::make_shared<GraphicsPipeline>();
    pipelines.push_back(pipe);
    const VulkanContext* c = ctx;
    g.addPass(name, PassType::Raster)
        .colorAttachment(color)
        .depthAttachment(depth, 1.0f)
        .onSetup([pipe, c, color, depth](PassResources& res) -> Result<void> {
          const VkFormat formats[] = {res.format(color)};
          GraphicsPipelineInfo info;
          info.vertexCode = testShader("test_ramp.vert");
          info.fragmentCode = testShader("test_ramp.frag");
          info.label = "test_ramp";
          info.colorFormats = formats;
          info.depthFormat = res.format(depth);
          auto p = GraphicsPipeline::create(*c, info);
          if (!p) return p.error();
          *pipe = std::move(*p);
          return {};
        })
        .onRecord([pipe](PassRecordContext& rc) {
          rc.vk().vkCmdBindPipeline(rc.cmd(), VK_PIPELINE_BIND_POINT_GRAPHICS, pipe->pipeline());
          rc.vk().vkCmdDraw(rc.cmd(), 3, 1, 0, 0);
        });
  }

  // Generic compute pass over `inputs` (storage or sampled) writing `dst`.
  void compute(RenderGraph& g, const std::string& name, const char* shader, std::vector<ImageHandle> inputs,
               bool sampled, ImageHandle dst, std::vector<float> push = {}) {
    auto kernel = std::make_shared<ComputeKernel>();
    auto set = std::make_shared<VkDescriptorSet>(VK_NULL_HANDLE);
    kernels.push_back(kernel);
    if (sampled && !sampler) {
      auto s = Sampler::create(*ctx, false);
      EXPECT_TRUE(s.ok());
      sampler = std::make_shared<Sampler>(std::move(*s));
    }
    auto smp = sampler;
    const VulkanContext* c = ctx;
    PassBuilder b = g.addPass(name, PassType::Compute);
    for (ImageHandle in : inputs) b.read(in, sampled ? Access::SampledReadCompute : Access::StorageReadCompute);
    b.write(dst, Access::StorageWriteCompute);
    b.onSetup([=](PassResources& res) -> Result<void> {
       std::vector<VkDescriptorType> types(inputs.size(), sampled ? kSampled : kStorage);
       types.push_back(kStorage);
       auto k = ComputeKernel::createFromCode(*c, testShader(shader), shader, types,
                                              static_cast<uint32_t>(push.size() * sizeof(float)));
       if (!k) return k.error();
       *kernel = std::move(*k);
       auto s = kernel->allocateSet(res.descriptors());
       if (!s) return s.error();
       *set = *s;
       for (uint32_t i = 0; i < inputs.size(); ++i)
         kernel->writeImage(*set, i, res.view(inputs[i]), sampled ? smp->handle() : VK_NULL_HANDLE);
       kernel->writeImage(*set, static_cast<uint32_t>(inputs.size()), res.view(dst));
       return {};
     }).onRecord([=](PassRecordContext& rc) {
      const VkExtent2D e = rc.extent(dst);
      kernel->dispatch(rc.cmd(), *set, push.data(), static_cast<uint32_t>(push.size() * sizeof(float)),
                       groupCount(e.width, 8), groupCount(e.height, 8));
    });
  }
};

// Every GPU graph test poisons graph-created images so that an unwritten pixel reads NaN.
using test::kPoison;
using test::readOutput;

float ramp(uint32_t x, uint32_t y) { return static_cast<float>(x) + 1000.0f * static_cast<float>(y); }

TEST_F(GpuTest, RasterThenThreeComputePassesMatchCpu) {
  const uint32_t W = 37, H = 23;  // odd sizes: partial workgroups at the borders
  RenderGraph g(W, H);
  TestPasses tp{&ctx()};
  auto a = g.createImage("ramp", {VK_FORMAT_R32_SFLOAT});
  auto depth = g.createImage("depth", {VK_FORMAT_D32_SFLOAT});
  auto b = g.createImage("b", {});
  auto c = g.createImage("c", {});
  auto d = g.createImage("d", {});
  tp.ramp(g, "Raster", a, depth);
  tp.compute(g, "Affine", "test_affine.comp", {a}, false, b, {2.0f, 1.0f});  // b = 2a + 1
  tp.compute(g, "Add", "test_add.comp", {a, b}, false, c);                   // c = 3a + 1
  tp.compute(g, "Sample", "test_sample.comp", {c}, true, d);                 // d = 9a + 3
  g.markOutput(d);
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  ASSERT_EQ((*cg)->plan().order.size(), 4u);

  // Record twice in two submissions: the second recording must also be hazard-free.
  for (int frame = 0; frame < 2; ++frame) {
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
    auto out = readOutput(**cg, d);
    AR_ASSERT_OK(out);
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x)
        ASSERT_EQ((*out)[y * W + x], 9.0f * ramp(x, y) + 3.0f) << "pixel " << x << "," << y << " frame " << frame;
  }
  auto timings = (*cg)->timings();
  AR_ASSERT_OK(timings);
  ASSERT_EQ(timings->size(), 4u);
  // Pass by pass, one submission each (what host-side profiling does): same result, and the
  // barriers still order everything across submissions.
  for (uint32_t slot = 0; slot < (*cg)->slotCount(); ++slot)
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) {
      (*cg)->recordSlots(cmd, slot, slot + 1, slot + 1 == (*cg)->slotCount());
    }));
  EXPECT_EQ((*cg)->slotName(0), "Raster");
  auto sliced = readOutput(**cg, d);
  AR_ASSERT_OK(sliced);
  for (uint32_t i = 0; i < W * H; ++i) ASSERT_EQ((*sliced)[i], 9.0f * ramp(i % W, i / W) + 3.0f) << i;
  EXPECT_EQ((*timings)[0].name, "Raster");
  EXPECT_EQ((*timings)[3].name, "Sample");
  for (const auto& t : *timings) {
    EXPECT_GE(t.milliseconds, 0.0);
    EXPECT_LT(t.milliseconds, 10000.0);
  }
}

TEST_F(GpuTest, AliasedTransientsShareMemoryAndStayCorrect) {
  const uint32_t W = 64, H = 48;
  RenderGraph g(W, H);
  TestPasses tp{&ctx()};
  auto t1 = g.createImage("t1", {});
  auto depth = g.createImage("depth", {VK_FORMAT_D32_SFLOAT});
  auto t2 = g.createImage("t2", {});
  auto t3 = g.createImage("t3", {});
  auto t4 = g.createImage("t4", {});
  auto out = g.createImage("out", {});
  tp.ramp(g, "Raster", t1, depth);
  tp.compute(g, "A1", "test_affine.comp", {t1}, false, t2, {1.0f, 5.0f});   // t2 = r + 5
  tp.compute(g, "A2", "test_affine.comp", {t2}, false, t3, {2.0f, 0.0f});   // t3 = 2r + 10
  tp.compute(g, "A3", "test_affine.comp", {t3}, false, t4, {1.0f, -1.0f});  // t4 = 2r + 9
  tp.compute(g, "Sum", "test_add.comp", {t3, t4}, false, out);              // out = 4r + 19
  g.markOutput(out);
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  const GraphPlan& plan = (*cg)->plan();
  ASSERT_TRUE(plan.aliases(t1.index, t3.index) || plan.aliases(t1.index, t4.index) || plan.aliases(t2.index, t4.index))
      << "two transients with disjoint lifetimes should share memory";
  EXPECT_LT(plan.transientBytes, plan.unaliasedBytes);
  for (int frame = 0; frame < 2; ++frame) {
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
    auto o = readOutput(**cg, out);
    AR_ASSERT_OK(o);
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x) ASSERT_EQ((*o)[y * W + x], 4.0f * ramp(x, y) + 19.0f) << x << "," << y;
  }
}

TEST_F(GpuTest, ImportedImagesAreLeftInThePromisedLayout) {
  const uint32_t W = 20, H = 12;
  // Host-owned input (filled by the host, left in GENERAL after a copy) and a host-owned
  // output poisoned with NaN so that an unwritten pixel fails.
  auto in = DeviceImage::create(ctx(), {VK_FORMAT_R32_SFLOAT, W, H, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                                                VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT});
  auto outImg = DeviceImage::create(ctx(), {VK_FORMAT_R32_SFLOAT, W, H, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                                                    VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT});
  AR_ASSERT_OK(in);
  AR_ASSERT_OK(outImg);
  std::vector<float> src(W * H), poison(W * H, std::numeric_limits<float>::quiet_NaN());
  for (uint32_t i = 0; i < W * H; ++i) src[i] = static_cast<float>(i) * 0.25f;
  const ExternalState afterCopy{VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT};
  AR_ASSERT_OK(uploadImage(ctx(), in->handle(), VK_FORMAT_R32_SFLOAT, W, H, src.data(), src.size() * 4, afterCopy));
  AR_ASSERT_OK(uploadImage(ctx(), outImg->handle(), VK_FORMAT_R32_SFLOAT, W, H, poison.data(), poison.size() * 4, afterCopy));

  RenderGraph g(W, H);
  TestPasses tp{&ctx()};
  ImportedImageDesc hi{in->handle(), in->view(), VK_FORMAT_R32_SFLOAT, W, H, in->info().usage, afterCopy,
                       externalStateOf(Access::SampledReadFragment)};
  ImportedImageDesc ho{outImg->handle(), outImg->view(), VK_FORMAT_R32_SFLOAT, W, H, outImg->info().usage, afterCopy,
                       externalStateOf(Access::SampledReadCompute)};
  auto hin = g.importImage("host.in", hi);
  auto hout = g.importImage("host.out", ho);
  auto mid = g.createImage("mid", {});
  tp.compute(g, "Scale", "test_affine.comp", {hin}, false, mid, {4.0f, 0.0f});  // mid = i
  tp.compute(g, "Triple", "test_sample.comp", {mid}, true, hout);              // out = 3i
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  // Reading back with the promised layouts: a wrong layout is a validation error, which fails the test.
  auto o = readbackImageFloat(ctx(), outImg->handle(), VK_FORMAT_R32_SFLOAT, W, H, externalStateOf(Access::SampledReadCompute));
  AR_ASSERT_OK(o);
  for (uint32_t i = 0; i < W * H; ++i) ASSERT_EQ((*o)[i], 3.0f * static_cast<float>(i)) << i;
  auto back = readbackImageFloat(ctx(), in->handle(), VK_FORMAT_R32_SFLOAT, W, H, externalStateOf(Access::SampledReadFragment));
  AR_ASSERT_OK(back);
  EXPECT_EQ(*back, src);
}

TEST_F(GpuTest, PoisonRevealsPixelsNoPassWrites) {
  const uint32_t W = 9, H = 7;
  RenderGraph g(W, H);
  auto out = g.createImage("out", {});
  // Declares the write but dispatches nothing: the output must come back as NaN, which is
  // what makes "every output pixel equals the reference" a test that can fail.
  g.addPass("Lazy", PassType::Compute).write(out, Access::StorageWriteCompute).onRecord([](PassRecordContext&) {});
  g.markOutput(out);
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  auto o = readOutput(**cg, out);
  AR_ASSERT_OK(o);
  for (float v : *o) ASSERT_TRUE(std::isnan(v));
}

// The way a host engine does it: its own instance and device (validation on through its own
// messenger), its own command buffer and submission; the module only records.
struct HostMessages {
  std::vector<std::string> messages;
  static VKAPI_ATTR VkBool32 VKAPI_CALL callback(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                                 const VkDebugUtilsMessengerCallbackDataEXT* d, void* user) {
    static_cast<HostMessages*>(user)->messages.push_back(d->pMessage ? d->pMessage : "");
    return VK_FALSE;
  }
};

TEST(AdoptedDevice, HostCreatedDeviceRecordsIntoHostCommandBuffer) {
  ASSERT_EQ(volkInitialize(), VK_SUCCESS);
  HostMessages host;
  VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT;
  mci.pfnUserCallback = &HostMessages::callback;
  mci.pUserData = &host;
  VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT vf{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  vf.enabledValidationFeatureCount = 1;
  vf.pEnabledValidationFeatures = enables;
  mci.pNext = &vf;
  const char* layers[] = {"VK_LAYER_KHRONOS_validation"};
  const char* exts[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME};
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.apiVersion = VK_API_VERSION_1_3;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pNext = &mci;
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = 1;
  ici.ppEnabledLayerNames = layers;
  ici.enabledExtensionCount = 2;
  ici.ppEnabledExtensionNames = exts;
  VkInstance instance = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateInstance(&ici, nullptr, &instance), VK_SUCCESS);
  volkLoadInstanceOnly(instance);
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  mci.pNext = nullptr;
  ASSERT_EQ(vkCreateDebugUtilsMessengerEXT(instance, &mci, nullptr, &messenger), VK_SUCCESS);
  uint32_t count = 1;
  VkPhysicalDevice pd = VK_NULL_HANDLE;
  ASSERT_GE(vkEnumeratePhysicalDevices(instance, &count, &pd), 0);
  ASSERT_EQ(count, 1u);
  uint32_t family = 0;
  float prio = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = family;
  qci.queueCount = 1;
  qci.pQueuePriorities = &prio;
  VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  f13.synchronization2 = f13.dynamicRendering = f13.maintenance4 = VK_TRUE;
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.pNext = &f13;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  VkDevice device = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateDevice(pd, &dci, nullptr, &device), VK_SUCCESS);
  VolkDeviceTable hostTable;
  volkLoadDeviceTable(&hostTable, device);
  VkQueue queue = VK_NULL_HANDLE;
  hostTable.vkGetDeviceQueue(device, family, 0, &queue);

  {
    AdoptOptions ao;
    ao.instance = instance;
    ao.physicalDevice = pd;
    ao.device = device;
    ao.queueFamilyIndex = family;
    ao.queue = queue;
    ao.getInstanceProcAddr = vkGetInstanceProcAddr;
    ao.getDeviceProcAddr = vkGetDeviceProcAddr;
    auto ctx = VulkanContext::adopt(ao);
    AR_ASSERT_OK(ctx);
    EXPECT_FALSE((*ctx)->ownsDevice());

    const uint32_t W = 16, H = 16;
    RenderGraph g(W, H);
    TestPasses tp{ctx->get()};
    auto a = g.createImage("a", {});
    auto depth = g.createImage("depth", {VK_FORMAT_D32_SFLOAT});
    auto b = g.createImage("b", {});
    tp.ramp(g, "Raster", a, depth);
    tp.compute(g, "Affine", "test_affine.comp", {a}, false, b, {-1.0f, 2.0f});
    g.markOutput(b);
    auto cg = CompiledGraph::compile(**ctx, std::move(g), kPoison);
    AR_ASSERT_OK(cg);

    // The host's own command pool, command buffer, submission and fence.
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.queueFamilyIndex = family;
    VkCommandPool pool = VK_NULL_HANDLE;
    ASSERT_EQ(hostTable.vkCreateCommandPool(device, &pci, nullptr, &pool), VK_SUCCESS);
    VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cai.commandPool = pool;
    cai.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    ASSERT_EQ(hostTable.vkAllocateCommandBuffers(device, &cai, &cmd), VK_SUCCESS);
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    hostTable.vkBeginCommandBuffer(cmd, &bi);
    (*cg)->record(cmd);
    hostTable.vkEndCommandBuffer(cmd);
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    ASSERT_EQ(hostTable.vkQueueSubmit(queue, 1, &si, VK_NULL_HANDLE), VK_SUCCESS);
    hostTable.vkQueueWaitIdle(queue);

    auto o = readOutput(**cg, b);
    AR_ASSERT_OK(o);
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x) ASSERT_EQ((*o)[y * W + x], 2.0f - ramp(x, y));
    hostTable.vkDestroyCommandPool(device, pool, nullptr);
  }
  hostTable.vkDestroyDevice(device, nullptr);
  vkDestroyDebugUtilsMessengerEXT(instance, messenger, nullptr);
  vkDestroyInstance(instance, nullptr);
  for (const auto& m : host.messages) ADD_FAILURE() << "validation message: " << m;
}

// A host's device-memory hooks receive every allocation the module makes, and every one is
// given back.
struct MemoryLedger {
  int allocations = 0, frees = 0;
  VkDevice device = VK_NULL_HANDLE;
  PFN_vkAllocateMemory allocate = nullptr;
  PFN_vkFreeMemory release = nullptr;
};

TEST(StandaloneDevice, HostMemoryCallbacksSeeEveryAllocation) {
  MemoryLedger ledger;
  StandaloneOptions o;
  o.validation = true;
  o.memory.userData = &ledger;
  o.memory.allocate = [](void* user, const VkMemoryAllocateInfo* info, VkDeviceMemory* out) {
    auto* l = static_cast<MemoryLedger*>(user);
    ++l->allocations;
    return l->allocate(l->device, info, nullptr, out);
  };
  o.memory.free = [](void* user, VkDeviceMemory m) {
    auto* l = static_cast<MemoryLedger*>(user);
    ++l->frees;
    l->release(l->device, m, nullptr);
  };
  auto ctx = VulkanContext::createStandalone(o);
  AR_ASSERT_OK(ctx);
  ledger.device = (*ctx)->device();
  ledger.allocate = (*ctx)->vk().vkAllocateMemory;
  ledger.release = (*ctx)->vk().vkFreeMemory;
  {
    RenderGraph g(16, 16);
    TestPasses tp{ctx->get()};
    auto a = g.createImage("a", {});
    auto depth = g.createImage("depth", {VK_FORMAT_D32_SFLOAT});
    auto b = g.createImage("b", {});
    tp.ramp(g, "Raster", a, depth);
    tp.compute(g, "Affine", "test_affine.comp", {a}, false, b, {1.0f, 1.0f});
    g.markOutput(b);
    auto cg = CompiledGraph::compile(**ctx, std::move(g), kPoison);
    AR_ASSERT_OK(cg);
    AR_ASSERT_OK((*ctx)->submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
    auto out = readOutput(**cg, b);  // staging buffers are allocated through the hooks too
    AR_ASSERT_OK(out);
    EXPECT_EQ((*out)[17], ramp(1, 1) + 1.0f);
    EXPECT_GE(ledger.allocations, 3) << "the transient block, the output and the readback staging buffer";
  }
  EXPECT_EQ(ledger.allocations, ledger.frees);
  EXPECT_EQ((*ctx)->validationMessageCount(), 0u);
}

TEST(AdoptedDevice, RejectsMissingHandles) {
  AdoptOptions ao;
  auto ctx = VulkanContext::adopt(ao);
  ASSERT_FALSE(ctx.ok());
  EXPECT_EQ(ctx.error().code, ErrorCode::InvalidArgument);
}

TEST(StandaloneDevice, UnknownDeviceNameIsAClearError) {
  StandaloneOptions o;
  o.deviceName = "no-such-gpu-xyz";
  auto ctx = VulkanContext::createStandalone(o);
  ASSERT_FALSE(ctx.ok());
  EXPECT_EQ(ctx.error().code, ErrorCode::UnsupportedDevice);
}

} // namespace
} // namespace ar
