// Shared helpers of the descriptor kernels (SPEC.md sections 0, 3, 6, 7).
#ifndef AR_COMMON_GLSL
#define AR_COMMON_GLSL

// A pixel is covered when its mask exceeds one half (the mask is 0 or 1); background values of
// the other channels never enter a result, whatever they hold (selects, never m·x, so that a
// NaN on the background cannot leak).
bool arCovered(float m) { return m > 0.5; }

// tanh without overflow and without the cancellation of (e^2x − 1)/(e^2x + 1) near 0: an odd
// Taylor polynomial below |x| = 1/8 (truncation < 2e-10 relative), sign(x)(1 − e)/(1 + e) with
// e = exp(−2|x|) ≤ 0.78 above (about 1e-6 relative). Branch-free.
float arTanh(float x) {
  const float ax = abs(x);
  const float e = exp(-2.0 * ax);
  const float big = (1.0 - e) / (1.0 + e);
  const float x2 = ax * ax;
  const float small = ax * (1.0 + x2 * (-1.0 / 3.0 + x2 * (2.0 / 15.0 + x2 * (-17.0 / 315.0))));
  return sign(x) * (ax < 0.125 ? small : big);
}

// S_α(x) = tanh(x·K/α) (SPEC section 3); the host passes K/α.
float arScaling(float x, float kOverAlpha) { return arTanh(x * kOverAlpha); }

// E_β(x) = x / (exp(β)(1 − x) + x) (SPEC section 6); the host passes exp(β).
float arEmphasis(float x, float expBeta) { return x / (expBeta * (1.0 - x) + x); }

// sqrt(a² + b²) scaled by max(|a|, |b|), so that the squares neither underflow nor overflow.
float arHypot(float a, float b) {
  const float s = max(abs(a), abs(b));
  const float inv = s > 0.0 ? 1.0 / s : 0.0;
  const float u = a * inv, v = b * inv;
  return s * sqrt(u * u + v * v);
}

// λ, the largest eigenvalue of the Di Zenzo tensor N of d = (∂x a1, ∂y a1, ∂x a2, ∂y a2)
// (SPEC section 6): (N11 + N22)/2 + hypot((N11 − N22)/2, N12); both terms ≥ 0, nothing
// cancels, and the scaled hypot keeps tiny tensors from underflowing.
float arDiZenzoLambda(vec4 d) {
  const float n11 = d.x * d.x + d.z * d.z;
  const float n12 = d.x * d.y + d.z * d.w;
  const float n22 = d.y * d.y + d.w * d.w;
  return 0.5 * (n11 + n22) + arHypot(0.5 * (n11 - n22), n12);
}

// L = E_β(S_αL(σ^(2γ)·λ)) (SPEC section 6); the host passes σ^(2γ)·K/αL and exp(β).
float arCurvedness(float lambda, float lambdaScale, float expBeta) {
  return arEmphasis(arTanh(lambda * lambdaScale), expBeta);
}

// S = D·L' with D = K*/κ, L' = mix(κ, L, smoothstep(0, ε, κ)), 0 where κ = 0 (SPEC section 7).
vec2 arCombine(vec2 k, float L, float epsilon) {
  const float kappa = arHypot(k.x, k.y);
  const float Lp = mix(kappa, L, smoothstep(0.0, epsilon, kappa));
  return kappa > 0.0 ? k * (Lp / kappa) : vec2(0.0);
}

#endif
