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
  const vec4 d = imageLoad(uGradients, p);
  const float n11 = d.x * d.x + d.z * d.z;
  const float n12 = d.x * d.y + d.z * d.w;
  const float n22 = d.y * d.y + d.w * d.w;
  const float lambda = 0.5 * (n11 + n22) + arHypot(0.5 * (n11 - n22), n12);
  const float L = arEmphasis(arTanh(lambda * pc.lambdaScale), pc.expBeta);
  imageStore(uLambda, p, vec4(lambda));
  imageStore(uL, p, vec4(L));
}
