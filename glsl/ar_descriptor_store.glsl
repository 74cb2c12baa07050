// SPEC sections 5–7 at pixel p from the filtered sums of section 5 (Σ m·k̂1·g, Σ m·k̂2·g, Σ m·g)
// and the normal gradients (∂x a1, ∂y a1, ∂x a2, ∂y a2), stored as every descriptor kernel
// (descriptor_vertical.glsl, pyramid_expand.glsl) stores them: k̂* = num/den where the pixel is
// covered and den > 1e-6 (else 0), λ, L = E_β(S_αL(σ^(2γ)·λ)) and S = combine(k̂*, L); S alone
// when AR_ALL_CHANNELS is false (the lean kernels). The including kernel declares uSmoothed,
// uLambda, uL, uS, AR_ALL_CHANNELS and the push constants pc.lambdaScale, pc.expBeta and
// pc.epsilon, and includes ar_common.glsl first.
#ifndef AR_DESCRIPTOR_STORE_GLSL
#define AR_DESCRIPTOR_STORE_GLSL

void arStoreDescriptor(ivec2 p, bool covered, vec3 sums, vec4 grad) {
  const vec2 k = covered && sums.z > 1e-6 ? sums.xy / sums.z : vec2(0.0);
  const float lambda = arDiZenzoLambda(grad);
  const float L = arCurvedness(lambda, pc.lambdaScale, pc.expBeta);
  if (AR_ALL_CHANNELS) {
    imageStore(uSmoothed, p, vec4(k, 0.0, 0.0));
    imageStore(uLambda, p, vec4(lambda));
    imageStore(uL, p, vec4(L));
  }
  imageStore(uS, p, vec4(arCombine(k, L, pc.epsilon), 0.0, 0.0));
}

#endif
