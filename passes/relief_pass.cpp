#include "passes/relief_pass.hpp"

#include "passes/style_textures.hpp"

namespace ar {

void addReliefPass(RenderGraph& graph, ImageHandle descriptor, ImageHandle normal, ImageHandle relief,
                   std::shared_ptr<StyleResources> resources) {
  StyleKernelPass pass;
  pass.name = "Relief lookup";
  pass.shader = "relief_lookup.comp";
  pass.storageInputs = {descriptor, normal};
  pass.texture = StyleTextureSlot::Arm;
  pass.output = relief;
  addStyleKernelPass(graph, pass, std::move(resources));
}

} // namespace ar
