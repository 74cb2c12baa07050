#version 460
// PyramidDescriptorPass, horizontal half at the pyramid level: the designed coarse kernels
// (passes/pyramid_taps.hpp, in the tap table) along x of the level's five filter inputs:
//   uSmoothH   RGBA32F (Σ m·k̂1·g, Σ m·k̂2·g, Σ m·g, 0);
//   uGradientH RGBA32F (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g), a_c = m·n_c,
// blocked as descriptor_horizontal.comp (AR_BLOCK outputs per invocation); a block whose samples
// are made from no covered G-buffer pixel skips them (all zero: ar_coverage.glsl).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_TAPS_BINDING 2
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uLevelF;  // (m·k̂1, m·k̂2, m, m·n.x)
layout(set = 0, binding = 1, r32f) uniform readonly image2D uLevelG;     // m·n.y
layout(set = 0, binding = 3, rgba32f) uniform writeonly image2D uSmoothH;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D uGradientH;
layout(set = 0, binding = 5, r32f) uniform readonly image2D uCoverage;
layout(push_constant) uniform Push {
  int level;  // the pyramid level l
  int pad;    // its margin: coarse pixel i is stored at i + pad
} pc;
#include "ar_coverage.glsl"
#include "ar_invocation.glsl"

void main() {
  const ivec2 size = imageSize(uLevelF);
  const ivec2 id = arTransposedInvocation();  // ar_invocation.glsl
  const int x0 = id.x * AR_BLOCK;
  const int y = id.y;
  if (x0 >= size.x || y >= size.y) return;
  vec3 smooth_[AR_BLOCK];
  vec4 grad[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    smooth_[o] = vec3(0.0);
    grad[o] = vec4(0.0);
  }
  if (arCoverageMeetsLevel(ivec2(x0 - AR_RADIUS, y), ivec2(x0 + AR_BLOCK - 1 + AR_RADIUS, y), pc.level, pc.pad))
  for (int i = 0; i < AR_SPAN; ++i) {
    const ivec2 p = ivec2(clamp(x0 - AR_RADIUS + i, 0, size.x - 1), y);
    const vec4 f = imageLoad(uLevelF, p);
    const vec4 a = vec4(f.ww, vec2(imageLoad(uLevelG, p).x));
    float g[AR_BLOCK], d[AR_BLOCK];
    arSmoothingTaps(i, g);
    arDerivativeTaps(i, d);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
      smooth_[o] += f.xyz * g[o];
      grad[o] += a * vec4(d[o], g[o], d[o], g[o]);
    }
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o)
    if (x0 + o < size.x) {
      imageStore(uSmoothH, ivec2(x0 + o, y), vec4(smooth_[o], 0.0));
      imageStore(uGradientH, ivec2(x0 + o, y), grad[o]);
    }
}
