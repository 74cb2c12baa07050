#version 460
// Curvature smoothing, horizontal half (SPEC section 5): per sample (m·S_α(k1), m·S_α(k2), m),
// filtered along x with g. Output RGBA32F (Σ m·k̂1·g, Σ m·k̂2·g, Σ m·g, m(p)): the centre mask
// rides along in w so that the vertical half needs no second image.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_TAPS_BINDING 2
#include "ar_common.glsl"
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uCurvature;  // (k1, k2, depth, m)
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D uOut;
layout(push_constant) uniform Push { float kOverAlpha; } pc;

void main() {
  const ivec2 size = imageSize(uCurvature);
  const int x0 = int(gl_GlobalInvocationID.x) * AR_BLOCK;
  const int y = int(gl_GlobalInvocationID.y);
  if (x0 >= size.x || y >= size.y) return;
  vec4 acc[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) acc[o] = vec4(0.0);
  for (int i = 0; i < AR_SPAN; ++i) {
    const vec4 c = imageLoad(uCurvature, ivec2(clamp(x0 - AR_RADIUS + i, 0, size.x - 1), y));
    const bool covered = arCovered(c.w);
    const vec3 f = covered ? vec3(arScaling(c.x, pc.kOverAlpha), arScaling(c.y, pc.kOverAlpha), 1.0) : vec3(0.0);
    float g[AR_BLOCK];
    arSmoothingTaps(i, g);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
      acc[o].xyz += f * g[o];
      acc[o].w = (i == AR_RADIUS + o) ? f.z : acc[o].w;
    }
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o)
    if (x0 + o < size.x) imageStore(uOut, ivec2(x0 + o, y), acc[o]);
}
