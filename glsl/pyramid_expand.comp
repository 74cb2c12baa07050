#version 460
// PyramidDescriptorPass, back at full resolution: the level's linear fields (pyramid_filter_v)
// read at fine pixel p, i.e. at coarse position p / 2^l, by separable quintic Lagrange
// interpolation over coarse offsets −2 .. 3 (passes/pyramid_taps.hpp, whose kernels are fitted
// through it; the level's margin holds the samples beyond the image), then SPEC sections 5–7
// per pixel with the helpers of the exact path (ar_common.glsl), writing what
// descriptor_vertical.comp writes:
//   k̂* RG32F, λ R32F, L R32F, S RG32F.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "ar_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 1) const int AR_LEVEL = 1;
// False in the lean variant (nothing consumes k̂*, λ and L): only S is stored.
layout(constant_id = 2) const bool AR_ALL_CHANNELS = true;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uFields;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D uGradients;
layout(set = 0, binding = 2, rgba32f) uniform readonly image2D uCurvature;  // (k1, k2, depth, m): m(p)
layout(set = 0, binding = 3, rg32f) uniform writeonly image2D uSmoothed;
layout(set = 0, binding = 4, r32f) uniform writeonly image2D uLambda;
layout(set = 0, binding = 5, r32f) uniform writeonly image2D uL;
layout(set = 0, binding = 6, rg32f) uniform writeonly image2D uS;
layout(push_constant) uniform Push {
  float lambdaScale;  // σ^(2γ)·K/αL
  float expBeta;      // exp(β)
  float epsilon;      // ε
  int pad;            // the level's margin: coarse pixel i is stored at i + pad
} pc;

// Quintic Lagrange weights of the samples at offsets −2 .. 3 for a position t ∈ [0, 1)
// (pyramidInterpolationWeights()).
const int kTaps = 6;
void arInterpolationWeights(float t, out float w[kTaps]) {
  [[unroll]] for (int q = 0; q < kTaps; ++q) {
    float v = 1.0;
    [[unroll]] for (int m = 0; m < kTaps; ++m)
      if (m != q) v *= (t - float(m - 2)) / float(q - m);
    w[q] = v;
  }
}

// One invocation per 2×2 block of fine pixels: the block lies in one coarse cell (cells are
// 2^l ≥ 2 pixels wide), so its four pixels share the 6×6 coarse neighbourhood, loaded once
// (18 texel loads per pixel instead of 72). Rows are taken one at a time: the two x phases'
// row sums, then each pixel's accumulation with its y weight.
void arFinish(ivec2 p, vec4 fields, vec4 grad) {
  const float m = imageLoad(uCurvature, p).w;
  const vec2 k = arCovered(m) && fields.z > 1e-6 ? fields.xy / fields.z : vec2(0.0);
  const float lambda = arDiZenzoLambda(grad);
  const float L = arCurvedness(lambda, pc.lambdaScale, pc.expBeta);
  if (AR_ALL_CHANNELS) {
    imageStore(uSmoothed, p, vec4(k, 0.0, 0.0));
    imageStore(uLambda, p, vec4(lambda));
    imageStore(uL, p, vec4(L));
  }
  imageStore(uS, p, vec4(arCombine(k, L, pc.epsilon), 0.0, 0.0));
}

void main() {
  const ivec2 size = imageSize(uS);
  const ivec2 p0 = 2 * ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p0, size))) return;
  const ivec2 coarse = imageSize(uFields);
  const ivec2 cell = p0 >> AR_LEVEL;
  const vec2 t0 = vec2(p0 - (cell << AR_LEVEL)) / float(1 << AR_LEVEL);
  const float step = 1.0 / float(1 << AR_LEVEL);
  float wx0[kTaps], wx1[kTaps], wy0[kTaps], wy1[kTaps];
  arInterpolationWeights(t0.x, wx0);
  arInterpolationWeights(t0.x + step, wx1);
  arInterpolationWeights(t0.y, wy0);
  arInterpolationWeights(t0.y + step, wy1);
  const ivec2 base = cell + pc.pad;
  vec4 f00 = vec4(0.0), f10 = vec4(0.0), f01 = vec4(0.0), f11 = vec4(0.0);
  vec4 g00 = vec4(0.0), g10 = vec4(0.0), g01 = vec4(0.0), g11 = vec4(0.0);
  for (int j = 0; j < kTaps; ++j) {
    vec4 rf0 = vec4(0.0), rf1 = vec4(0.0), rg0 = vec4(0.0), rg1 = vec4(0.0);
    for (int i = 0; i < kTaps; ++i) {
      const ivec2 q = clamp(base + ivec2(i - 2, j - 2), ivec2(0), coarse - 1);
      const vec4 f = imageLoad(uFields, q), g = imageLoad(uGradients, q);
      rf0 += wx0[i] * f;
      rf1 += wx1[i] * f;
      rg0 += wx0[i] * g;
      rg1 += wx1[i] * g;
    }
    f00 += wy0[j] * rf0;
    f10 += wy0[j] * rf1;
    f01 += wy1[j] * rf0;
    f11 += wy1[j] * rf1;
    g00 += wy0[j] * rg0;
    g10 += wy0[j] * rg1;
    g01 += wy1[j] * rg0;
    g11 += wy1[j] * rg1;
  }
  arFinish(p0, f00, g00);
  if (p0.x + 1 < size.x) arFinish(p0 + ivec2(1, 0), f10, g10);
  if (p0.y + 1 < size.y) arFinish(p0 + ivec2(0, 1), f01, g01);
  if (p0.x + 1 < size.x && p0.y + 1 < size.y) arFinish(p0 + ivec2(1, 1), f11, g11);
}
