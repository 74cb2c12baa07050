#include "passes/compute_pass.hpp"

#include <algorithm>
#include <memory>

namespace ar {

PassBuilder addComputePass(RenderGraph& graph, std::string name, const ComputeKernel& kernel,
                           std::vector<KernelBinding> bindings, KernelGrid grid, const void* push, uint32_t pushBytes,
                           LeanKernel lean) {
  PassBuilder pass = graph.addPass(std::move(name), PassType::Compute);
  for (const KernelBinding& b : bindings) {
    if (b.kind == KernelBinding::Kind::ReadImage) pass.read(b.image, Access::StorageReadCompute);
    if (b.kind == KernelBinding::Kind::WriteImage) pass.write(b.image, Access::StorageWriteCompute);
    if (b.kind == KernelBinding::Kind::ReadWriteImage) pass.write(b.image, Access::StorageReadWriteCompute);
  }
  // The kernel is chosen at setup, when the compiled graph knows what is consumed.
  auto chosen = std::make_shared<const ComputeKernel*>(&kernel);
  auto set = std::make_shared<VkDescriptorSet>(VK_NULL_HANDLE);
  pass.onSetup([chosen, set, bindings, lean = std::move(lean)](PassResources& res) -> Result<void> {
    if (lean.kernel && std::none_of(lean.unwritten.begin(), lean.unwritten.end(),
                                    [&](ImageHandle h) { return res.consumed(h); }))
      *chosen = lean.kernel;
    const ComputeKernel* k = *chosen;
    auto s = k->allocateSet(res.descriptors());
    if (!s) return s.error();
    *set = *s;
    for (const KernelBinding& b : bindings) {
      if (b.kind == KernelBinding::Kind::UniformBuffer) k->writeBuffer(*set, b.binding, b.buffer);
      else k->writeImage(*set, b.binding, res.view(b.image));
    }
    return {};
  });
  pass.onRecord([chosen, set, grid, push, pushBytes](PassRecordContext& rc) {
    const ComputeKernel* k = *chosen;
    const VkExtent2D e = rc.extent(grid.extentOf);
    const uint32_t gx = groupCount(groupCount(e.width, grid.outputsX), kComputeGroupEdge);
    const uint32_t gy = groupCount(groupCount(e.height, grid.outputsY), kComputeGroupEdge);
    if (!grid.region) {
      k->dispatch(rc.cmd(), *set, push, pushBytes, gx, gy);
      return;
    }
    // The groups holding the region's first and last outputs, clipped to the full grid.
    const TexelRect& r = *grid.region;
    const uint32_t x1 = std::min(r.x1, e.width), y1 = std::min(r.y1, e.height);
    if (r.x0 >= x1 || r.y0 >= y1) return;
    const uint32_t ex = grid.outputsX * kComputeGroupEdge, ey = grid.outputsY * kComputeGroupEdge;  // texels per group
    const uint32_t bx = r.x0 / ex, by = r.y0 / ey;
    const uint32_t cx = std::min(gx, groupCount(x1, ex)) - bx, cy = std::min(gy, groupCount(y1, ey)) - by;
    k->dispatch(rc.cmd(), *set, push, pushBytes, cx, cy, 1, bx, by);
  });
  return pass;
}

} // namespace ar
