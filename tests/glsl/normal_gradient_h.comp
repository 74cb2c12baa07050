#version 460
// Normal gradients, horizontal half (SPEC section 6): a_c = m·n_c, c ∈ {1, 2}, filtered along
// x with g' and g. Output RGBA32F (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_TAPS_BINDING 2
#include "ar_common.glsl"
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uNormal;  // (n.x, n.y, n.z, m)
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D uOut;

void main() {
  const ivec2 size = imageSize(uNormal);
  const int x0 = int(gl_GlobalInvocationID.x) * AR_BLOCK;
  const int y = int(gl_GlobalInvocationID.y);
  if (x0 >= size.x || y >= size.y) return;
  vec4 acc[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) acc[o] = vec4(0.0);
  for (int i = 0; i < AR_SPAN; ++i) {
    const vec4 n = imageLoad(uNormal, ivec2(clamp(x0 - AR_RADIUS + i, 0, size.x - 1), y));
    const vec4 a = arCovered(n.w) ? n.xxyy : vec4(0.0);
    float g[AR_BLOCK], d[AR_BLOCK];
    arSmoothingTaps(i, g);
    arDerivativeTaps(i, d);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) acc[o] += a * vec4(d[o], g[o], d[o], g[o]);
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o)
    if (x0 + o < size.x) imageStore(uOut, ivec2(x0 + o, y), acc[o]);
}
