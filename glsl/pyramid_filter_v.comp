#version 460
// PyramidDescriptorPass, vertical half at the pyramid level: the designed coarse kernels along
// y of pyramid_filter_h.comp's outputs, written as the linear fields the expansion reads:
//   uFields    RGBA32F (g ⊗ m·k̂1, g ⊗ m·k̂2, g ⊗ m, 0);
//   uGradients RGBA32F (∂x a1, ∂y a1, ∂x a2, ∂y a2), per fine pixel (the kernels' ramp response).
// A block whose window of horizontal outputs is made from no covered G-buffer pixel skips it
// (all zero: ar_coverage.glsl): rows y0 − R .. y0 + 7 + R of the level and, the horizontal
// blocks computing 8 outputs from 2R + 8 samples, the columns of the block of x widened by R.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_TAPS_BINDING 2
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uSmoothH;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D uGradientH;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image2D uFields;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D uGradients;
layout(set = 0, binding = 5, r32f) uniform readonly image2D uCoverage;
layout(push_constant) uniform Push {
  int level;  // the pyramid level l
  int pad;    // its margin: coarse pixel i is stored at i + pad
} pc;
#include "ar_coverage.glsl"
#include "ar_invocation.glsl"

void main() {
  const ivec2 size = imageSize(uSmoothH);
  const ivec2 id = arTransposedInvocation();  // ar_invocation.glsl
  const int x = id.x;
  const int y0 = id.y * AR_BLOCK;
  if (x >= size.x || y0 >= size.y) return;
  vec3 smooth_[AR_BLOCK];
  vec4 grad[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    smooth_[o] = vec3(0.0);
    grad[o] = vec4(0.0);
  }
  const int bx = x / AR_BLOCK * AR_BLOCK;
  if (arCoverageMeetsLevel(ivec2(bx - AR_RADIUS, y0 - AR_RADIUS), ivec2(bx + AR_BLOCK - 1 + AR_RADIUS, y0 + AR_BLOCK - 1 + AR_RADIUS),
                           pc.level, pc.pad))
  for (int i = 0; i < AR_SPAN; ++i) {
    const ivec2 p = ivec2(x, clamp(y0 - AR_RADIUS + i, 0, size.y - 1));
    const vec3 s = imageLoad(uSmoothH, p).xyz;
    const vec4 v = imageLoad(uGradientH, p);
    float g[AR_BLOCK], d[AR_BLOCK];
    arSmoothingTaps(i, g);
    arDerivativeTaps(i, d);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
      smooth_[o] += s * g[o];
      grad[o] += v * vec4(g[o], d[o], g[o], d[o]);
    }
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    const ivec2 p = ivec2(x, y0 + o);
    if (p.y >= size.y) break;
    imageStore(uFields, p, vec4(smooth_[o], 0.0));
    imageStore(uGradients, p, grad[o]);
  }
}
