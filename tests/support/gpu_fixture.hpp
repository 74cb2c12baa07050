#pragma once
// Shared device for GPU tests: a standalone context on the test device (lavapipe in CI) with
// the Khronos validation layer and synchronization validation on. Every GPU test derives
// from GpuTest, which fails the test if any validation message arrives while it runs.

#include <gtest/gtest.h>

#include <span>
#include <string_view>

#include "engine/vk/context.hpp"

namespace ar::test {

/// The process-wide validated context (created on first use; a failure to create it fails the test).
VulkanContext* gpu();

/// SPIR-V of a test-only kernel from tests/glsl.
std::span<const uint32_t> testShader(std::string_view name);

class GpuTest : public ::testing::Test {
protected:
  void SetUp() override;
  void TearDown() override;
  VulkanContext& ctx() { return *ctx_; }
  VulkanContext* ctx_ = nullptr;
  uint32_t messagesBefore_ = 0;
};

/// Fails the current test if `r` is an error, printing its message.
#define AR_ASSERT_OK(expr)                                                   \
  do {                                                                      \
    auto&& ar_r_ = (expr);                                                  \
    ASSERT_TRUE(ar_r_.ok()) << #expr << ": " << ar_r_.error().describe();   \
  } while (0)

} // namespace ar::test
