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

#endif
