#pragma once
/// @file relief_pass.hpp
/// The relief lookup of SPEC section 9 as a render-graph pass: r = ARM(S), the first channel
/// of the Apparent Relief Map sampled bilinearly with clamp-to-edge at u = (S.x + 1)/2,
/// v = (1 − S.y)/2 (texel (i, j) centred at ((i + 0.5)/W, (j + 0.5)/H)). Kernel
/// glsl/relief_lookup.comp.

#include <memory>

#include "engine/graph/render_graph.hpp"

namespace ar {

struct StyleResources;

/// Declares the pass "Relief lookup": reads `descriptor` (RG32F, S) and `normal` (the G-buffer
/// normal RGBA32F, for its mask m in .w) as storage images, samples resources->arm, writes
/// `relief` (R32F, same size): r where m = 1, exactly 0 on background (m = 0).
/// The ARM bound is whatever resources->arm holds when the graph is compiled or replaced later
/// (SampledTexture::replace).
void addReliefPass(RenderGraph& graph, ImageHandle descriptor, ImageHandle normal, ImageHandle relief,
                   std::shared_ptr<StyleResources> resources);

} // namespace ar
