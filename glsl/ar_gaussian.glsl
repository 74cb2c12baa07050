// The blocked separable Gaussian of SPEC section 4 as the filter kernels use it.
//
// Each invocation computes AR_BLOCK consecutive outputs along the filter direction from the
// AR_SPAN = 2R + AR_BLOCK input samples they share (each sample is loaded once). The weight of
// sample i (0 ≤ i < AR_SPAN, at offset i − R from the first output) for output o is
// h(t) with t = o + R − i, i.e. the kernel entry t + R = o + 2R − i, zero outside −R..R: the
// host expands this into a table of AR_SPAN rows (passes/gaussian_taps.hpp), so the inner loop
// has no branch and reads two vec4 per sample and kernel:
//   arTaps[4i + 0], arTaps[4i + 1]: smoothing g, outputs 0-3 and 4-7;
//   arTaps[4i + 2], arTaps[4i + 3]: derivative g', outputs 0-3 and 4-7.
// The including kernel defines AR_TAPS_BINDING first.
#ifndef AR_GAUSSIAN_GLSL
#define AR_GAUSSIAN_GLSL

#define AR_BLOCK 8
// The largest radius, ceil(3 · 64), fixes the size of the table (must match gaussian_taps.hpp).
#define AR_MAX_RADIUS 192
#define AR_MAX_ROWS (2 * AR_MAX_RADIUS + AR_BLOCK)

// Kernel radius R = ceil(3σ), a specialization constant so that the loops have constant bounds.
layout(constant_id = 0) const int AR_RADIUS = 1;
const int AR_SPAN = 2 * AR_RADIUS + AR_BLOCK;

layout(std140, set = 0, binding = AR_TAPS_BINDING) uniform GaussianTaps { vec4 arTaps[4 * AR_MAX_ROWS]; };

void arSmoothingTaps(int i, out float w[AR_BLOCK]) {
  const vec4 a = arTaps[4 * i], b = arTaps[4 * i + 1];
  w = float[AR_BLOCK](a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w);
}

void arDerivativeTaps(int i, out float w[AR_BLOCK]) {
  const vec4 a = arTaps[4 * i + 2], b = arTaps[4 * i + 3];
  w = float[AR_BLOCK](a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w);
}

#endif
