#version 460
// Curvedness (SPEC section 6), per pixel: the Di Zenzo tensor N of the normal gradients, its
// largest eigenvalue λ = (N11 + N22)/2 + hypot((N11 − N22)/2, N12) (both terms ≥ 0, nothing
// cancels; the scaled hypot keeps tiny tensors from underflowing), then
// L = E_β(S_αL(σ^(2γ)·λ)). Outputs λ (R32F) and L (R32F).
#extension GL_GOOGLE_include_directive : require
#include "ar_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uGradients;  // (∂x a1, ∂y a1, ∂x a2, ∂y a2)
layout(set = 0, binding = 1, r32f) uniform writeonly image2D uLambda;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D uL;
layout(push_constant) uniform Push {
  float lambdaScale;  // σ^(2γ)·K/αL
  float expBeta;      // exp(β)
} pc;

void main() {
  const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(uGradients)))) return;
  const float lambda = arDiZenzoLambda(imageLoad(uGradients, p));
  const float L = arCurvedness(lambda, pc.lambdaScale, pc.expBeta);
  imageStore(uLambda, p, vec4(lambda));
  imageStore(uL, p, vec4(L));
}
