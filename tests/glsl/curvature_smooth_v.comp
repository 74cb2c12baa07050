#version 460
// Curvature smoothing, vertical half and mask normalization (SPEC section 5):
// k̂i* = [g ⊗ (m·k̂i)] / [g ⊗ m] where m(p) = 1 and the denominator > 1e−6, else 0.
// Input: the horizontal half (RGBA32F); output RG32F (k̂1*, k̂2*).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_TAPS_BINDING 2
#include "ar_common.glsl"
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uHorizontal;
layout(set = 0, binding = 1, rg32f) uniform writeonly image2D uOut;

void main() {
  const ivec2 size = imageSize(uHorizontal);
  const int x = int(gl_GlobalInvocationID.x);
  const int y0 = int(gl_GlobalInvocationID.y) * AR_BLOCK;
  if (x >= size.x || y0 >= size.y) return;
  vec3 acc[AR_BLOCK];
  float centre[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    acc[o] = vec3(0.0);
    centre[o] = 0.0;
  }
  for (int i = 0; i < AR_SPAN; ++i) {
    const vec4 v = imageLoad(uHorizontal, ivec2(x, clamp(y0 - AR_RADIUS + i, 0, size.y - 1)));
    float g[AR_BLOCK];
    arSmoothingTaps(i, g);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
      acc[o] += v.xyz * g[o];
      centre[o] = (i == AR_RADIUS + o) ? v.w : centre[o];
    }
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    const float den = acc[o].z;
    const bool defined = arCovered(centre[o]) && den > 1e-6;
    if (y0 + o < size.y) imageStore(uOut, ivec2(x, y0 + o), vec4(defined ? acc[o].xy / den : vec2(0.0), 0.0, 0.0));
  }
}
