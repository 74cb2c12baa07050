#include "passes/compute_pass.hpp"

#include <memory>

namespace ar {

PassBuilder addComputePass(RenderGraph& graph, std::string name, const ComputeKernel& kernel,
                           std::vector<KernelBinding> bindings, KernelGrid grid, const void* push, uint32_t pushBytes) {
  PassBuilder pass = graph.addPass(std::move(name), PassType::Compute);
  for (const KernelBinding& b : bindings) {
    if (b.kind == KernelBinding::Kind::ReadImage) pass.read(b.image, Access::StorageReadCompute);
    if (b.kind == KernelBinding::Kind::WriteImage) pass.write(b.image, Access::StorageWriteCompute);
  }
  const ComputeKernel* k = &kernel;
  auto set = std::make_shared<VkDescriptorSet>(VK_NULL_HANDLE);
  pass.onSetup([k, set, bindings](PassResources& res) -> Result<void> {
    auto s = k->allocateSet(res.descriptors());
    if (!s) return s.error();
    *set = *s;
    for (const KernelBinding& b : bindings) {
      if (b.kind == KernelBinding::Kind::UniformBuffer) k->writeBuffer(*set, b.binding, b.buffer);
      else k->writeImage(*set, b.binding, res.view(b.image));
    }
    return {};
  });
  pass.onRecord([k, set, grid, push, pushBytes](PassRecordContext& rc) {
    const VkExtent2D e = rc.extent(grid.extentOf);
    k->dispatch(rc.cmd(), *set, push, pushBytes, groupCount(groupCount(e.width, grid.outputsX), kComputeGroupEdge),
                groupCount(groupCount(e.height, grid.outputsY), kComputeGroupEdge));
  });
  return pass;
}

} // namespace ar
