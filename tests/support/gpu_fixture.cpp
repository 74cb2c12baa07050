#include "tests/support/gpu_fixture.hpp"

#include <cstdlib>
#include <memory>

#include "engine/vk/shader_registry.hpp"

namespace ar::detail {
extern const EmbeddedShader kTestShaders[];
}

namespace ar::test {
namespace {
std::unique_ptr<VulkanContext> gContext;
std::string gError;
}

VulkanContext* gpu() {
  if (!gContext && gError.empty()) {
    StandaloneOptions o;
    o.validation = true;
    o.synchronizationValidation = true;
    if (const char* name = std::getenv("AR_TEST_DEVICE")) o.deviceName = name;
    auto ctx = VulkanContext::createStandalone(o);
    if (ctx) gContext = std::move(*ctx);
    else gError = ctx.error().describe();
  }
  return gContext.get();
}

std::span<const uint32_t> testShader(std::string_view name) { return findShaderIn(detail::kTestShaders, name); }

void GpuTest::SetUp() {
  ctx_ = gpu();
  ASSERT_NE(ctx_, nullptr) << "cannot create the validated test device: " << gError;
  messagesBefore_ = ctx_->validationMessageCount();
}

void GpuTest::TearDown() {
  if (!ctx_) return;
  ctx_->vk().vkDeviceWaitIdle(ctx_->device());
  const auto messages = ctx_->validationMessages();
  for (size_t i = messagesBefore_; i < messages.size(); ++i) ADD_FAILURE() << "validation message: " << messages[i];
}

} // namespace ar::test
