#version 460
// NormalGradientV, Curvedness and DescriptorCombine in one kernel (SPEC sections 6 and 7), the
// chain's path: the vertical half of the normal gradients (as normal_gradient_v.comp) leaves the
// four derivatives of each output in registers, so λ, L = E_β(S_αL(σ^(2γ)·λ)) and
// S = combine(k̂*, L) follow without the RGBA32F gradients image, the L image being read back,
// or two more dispatches. The same helpers (ar_common.glsl) as the separate kernels, so the
// results are those of the three passes. Outputs λ (R32F), L (R32F), S (RG32F).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_TAPS_BINDING 2
#include "ar_common.glsl"
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uHorizontal;  // NormalGradientH
layout(set = 0, binding = 1, rg32f) uniform readonly image2D uSmoothed;      // (k̂1*, k̂2*)
layout(set = 0, binding = 3, r32f) uniform writeonly image2D uLambda;
layout(set = 0, binding = 4, r32f) uniform writeonly image2D uL;
layout(set = 0, binding = 5, rg32f) uniform writeonly image2D uS;
layout(push_constant) uniform Push {
  float lambdaScale;  // σ^(2γ)·K/αL
  float expBeta;      // exp(β)
  float epsilon;      // ε
} pc;

void main() {
  const ivec2 size = imageSize(uHorizontal);
  const int x = int(gl_GlobalInvocationID.x);
  const int y0 = int(gl_GlobalInvocationID.y) * AR_BLOCK;
  if (x >= size.x || y0 >= size.y) return;
  vec4 acc[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) acc[o] = vec4(0.0);
  for (int i = 0; i < AR_SPAN; ++i) {
    const vec4 v = imageLoad(uHorizontal, ivec2(x, clamp(y0 - AR_RADIUS + i, 0, size.y - 1)));
    float g[AR_BLOCK], d[AR_BLOCK];
    arSmoothingTaps(i, g);
    arDerivativeTaps(i, d);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) acc[o] += v * vec4(g[o], d[o], g[o], d[o]);
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    const ivec2 p = ivec2(x, y0 + o);
    if (p.y >= size.y) break;
    const float lambda = arDiZenzoLambda(acc[o]);
    const float L = arCurvedness(lambda, pc.lambdaScale, pc.expBeta);
    imageStore(uLambda, p, vec4(lambda));
    imageStore(uL, p, vec4(L));
    imageStore(uS, p, vec4(arCombine(imageLoad(uSmoothed, p).xy, L, pc.epsilon), 0.0, 0.0));
  }
}
