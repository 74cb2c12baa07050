// The blocked separable Gaussian of SPEC section 4 as the filter kernels use it.
//
// Each invocation computes AR_BLOCK consecutive outputs along the filter direction from the
// AR_SPAN = 2R + AR_BLOCK input samples they share (each sample is loaded once). The weight of
// sample i (0 ≤ i < AR_SPAN, at offset i − R from the first output) for output o is
// h(t) with t = o + R − i, i.e. the kernel entry t + R = o + 2R − i, zero outside −R..R: the
// host expands this into a table of AR_SPAN rows (passes/gaussian_taps.hpp), so the inner loop
// has no branch and reads AR_BLOCK / 4 vec4 per sample and kernel: row i holds the smoothing
// weights g of outputs 0..AR_BLOCK−1, then the derivative weights g'.
// The including kernel defines AR_TAPS_BINDING first, and AR_BLOCK (8 or 16; default 8).
#ifndef AR_GAUSSIAN_GLSL
#define AR_GAUSSIAN_GLSL

#ifndef AR_BLOCK
#define AR_BLOCK 8
#endif
#define AR_ROW_VEC4 (AR_BLOCK / 2)
// The largest radius, ceil(3 · 64), fixes the size of the table (must match gaussian_taps.hpp).
#define AR_MAX_RADIUS 192
#define AR_MAX_ROWS (2 * AR_MAX_RADIUS + AR_BLOCK)

// Kernel radius R = ceil(3σ), a specialization constant so that the loops have constant bounds.
layout(constant_id = 0) const int AR_RADIUS = 1;
const int AR_SPAN = 2 * AR_RADIUS + AR_BLOCK;

layout(std140, set = 0, binding = AR_TAPS_BINDING) uniform GaussianTaps { vec4 arTaps[AR_ROW_VEC4 * AR_MAX_ROWS]; };

void arSmoothingTaps(int i, out float w[AR_BLOCK]) {
  [[unroll]] for (int q = 0; q < AR_BLOCK / 4; ++q) {
    const vec4 a = arTaps[AR_ROW_VEC4 * i + q];
    w[4 * q] = a.x; w[4 * q + 1] = a.y; w[4 * q + 2] = a.z; w[4 * q + 3] = a.w;
  }
}

void arDerivativeTaps(int i, out float w[AR_BLOCK]) {
  [[unroll]] for (int q = 0; q < AR_BLOCK / 4; ++q) {
    const vec4 a = arTaps[AR_ROW_VEC4 * i + AR_BLOCK / 4 + q];
    w[4 * q] = a.x; w[4 * q + 1] = a.y; w[4 * q + 2] = a.z; w[4 * q + 3] = a.w;
  }
}

#endif
