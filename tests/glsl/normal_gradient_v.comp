#version 460
// Normal gradients, vertical half (SPEC section 6): from (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g)
// along x, filters along y to ∂x a1 = (a1 ⊗ g'_x) ⊗ g_y, ∂y a1 = (a1 ⊗ g_x) ⊗ g'_y, and the same
// for a2. Output RGBA32F (∂x a1, ∂y a1, ∂x a2, ∂y a2).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_TAPS_BINDING 2
#include "ar_common.glsl"
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uHorizontal;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D uOut;

void main() {
  const ivec2 size = imageSize(uHorizontal);
  const int x = int(gl_GlobalInvocationID.x);
  const int y0 = int(gl_GlobalInvocationID.y) * AR_BLOCK;
  if (x >= size.x || y0 >= size.y) return;
  vec4 acc[AR_BLOCK];
  for (int o = 0; o < AR_BLOCK; ++o) acc[o] = vec4(0.0);
  for (int i = 0; i < AR_SPAN; ++i) {
    const vec4 v = imageLoad(uHorizontal, ivec2(x, clamp(y0 - AR_RADIUS + i, 0, size.y - 1)));
    float g[AR_BLOCK], d[AR_BLOCK];
    arSmoothingTaps(i, g);
    arDerivativeTaps(i, d);
    for (int o = 0; o < AR_BLOCK; ++o) acc[o] += v * vec4(g[o], d[o], g[o], d[o]);
  }
  for (int o = 0; o < AR_BLOCK; ++o)
    if (y0 + o < size.y) imageStore(uOut, ivec2(x, y0 + o), acc[o]);
}
