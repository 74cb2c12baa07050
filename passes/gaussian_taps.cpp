#include "passes/gaussian_taps.hpp"

#include <cstdio>

#include "engine/descriptor/params.hpp"
#include "engine/graph/compiled_graph.hpp"
#include "engine/vk/transfer.hpp"
#include "passes/compute_pass.hpp"

namespace ar {

std::vector<float> expandTapTable(const std::vector<float>& g, const std::vector<float>& d, int block) {
  const int r = static_cast<int>(g.size() / 2);
  const int rows = 2 * kFilterMaxRadius + block;
  const size_t row = 2 * static_cast<size_t>(block);  // floats per row: g then g'
  std::vector<float> table(static_cast<size_t>(rows) * row, 0.0f);
  for (int i = 0; i < 2 * r + block; ++i)
    for (int o = 0; o < block; ++o) {
      const int k = o + 2 * r - i;
      if (k < 0 || k > 2 * r) continue;
      const size_t base = static_cast<size_t>(i) * row + static_cast<size_t>(o);
      table[base] = g[static_cast<size_t>(k)];
      table[base + static_cast<size_t>(block)] = d[static_cast<size_t>(k)];
    }
  return table;
}

std::vector<float> gaussianTapTable(float sigma, int block) {
  return expandTapTable(gaussianWeights(sigma), gaussianDerivativeWeights(sigma), block);
}

Result<std::shared_ptr<GaussianTaps>> GaussianTaps::create(const VulkanContext& ctx, float sigma) {
  if (!(sigma >= kSigmaLowest && sigma <= kSigmaHighest))
    return makeError(ErrorCode::InvalidArgument, "Gaussian scale sigma = " + sigmaLabel(sigma) + " is outside [0.5, 64]");
  return createFromKernels(ctx, sigma, gaussianWeights(sigma), gaussianDerivativeWeights(sigma));
}

Result<std::shared_ptr<GaussianTaps>> GaussianTaps::createFromKernels(const VulkanContext& ctx, float sigma,
                                                                      const std::vector<float>& g,
                                                                      const std::vector<float>& d) {
  const int r = static_cast<int>(g.size() / 2);
  if (g.size() % 2 != 1 || d.size() != g.size() || r > kFilterMaxRadius)
    return makeError(ErrorCode::InvalidArgument, "filter kernels must have the same odd length, radius at most 192");
  const std::vector<float> table = expandTapTable(g, d);
  auto buffer = createBufferWithData(ctx, table.data(), table.size() * sizeof(float), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
  if (!buffer) return buffer.error();
  auto taps = std::make_shared<GaussianTaps>();
  taps->sigma_ = sigma;
  taps->radius_ = r;
  taps->buffer_ = std::move(*buffer);
  return taps;
}

std::string sigmaLabel(float sigma) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(sigma));
  return buf;
}

std::string scaledName(const char* base, float sigma) {
  // Built by appending: GCC 12's -Wrestrict misfires on `"literal" + std::string`.
  std::string name(base);
  name.append(1, '[').append(sigmaLabel(sigma)).append(1, ']');
  return name;
}

void addFilterPass(RenderGraph& graph, const std::string& name, ComputeKernel& kernel, const GaussianTaps& taps,
                   FilterAxis axis, ImageHandle src, ImageHandle dst, const void* push,
                   uint32_t pushBytes) {
  const bool h = axis == FilterAxis::Horizontal;
  addComputePass(graph, name, kernel,
                 {KernelBinding::reads(0, src), KernelBinding::writes(1, dst), KernelBinding::uniform(2, taps.buffer())},
                 {dst, h ? uint32_t(kFilterBlock) : 1u, h ? 1u : uint32_t(kFilterBlock)}, push, pushBytes);
}

} // namespace ar
