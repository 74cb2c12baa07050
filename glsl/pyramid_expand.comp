#version 460
// PyramidDescriptorPass, back at full resolution: the level's linear fields (pyramid_filter_v)
// read at fine pixel p, i.e. at coarse position p / 2^l, by separable Catmull-Rom
// interpolation (the level's margin holds the samples beyond the image), then SPEC sections 5–7 per pixel with the helpers of the exact
// path (ar_common.glsl), writing what descriptor_vertical.comp writes:
//   k̂* RG32F, λ R32F, L R32F, S RG32F.
#extension GL_GOOGLE_include_directive : require
#include "ar_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 1) const int AR_LEVEL = 1;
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

// Catmull-Rom weights of the samples at offsets −1, 0, 1, 2 for a position t ∈ [0, 1).
vec4 arCatmullRom(float t) {
  const float t2 = t * t, t3 = t2 * t;
  return 0.5 * vec4(-t + 2.0 * t2 - t3, 2.0 - 5.0 * t2 + 3.0 * t3, t + 4.0 * t2 - 3.0 * t3, t3 - t2);
}

void main() {
  const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(uS)))) return;
  const ivec2 coarse = imageSize(uFields);
  const ivec2 cell = p >> AR_LEVEL;
  const vec2 t = vec2(p - (cell << AR_LEVEL)) / float(1 << AR_LEVEL);
  const ivec2 base = cell + pc.pad;
  const vec4 wx = arCatmullRom(t.x), wy = arCatmullRom(t.y);
  vec4 fields = vec4(0.0), grad = vec4(0.0);
  for (int j = 0; j < 4; ++j) {
    vec4 rowF = vec4(0.0), rowG = vec4(0.0);
    for (int i = 0; i < 4; ++i) {
      const ivec2 q = clamp(base + ivec2(i - 1, j - 1), ivec2(0), coarse - 1);
      rowF += wx[i] * imageLoad(uFields, q);
      rowG += wx[i] * imageLoad(uGradients, q);
    }
    fields += wy[j] * rowF;
    grad += wy[j] * rowG;
  }
  const float m = imageLoad(uCurvature, p).w;
  const vec2 k = arCovered(m) && fields.z > 1e-6 ? fields.xy / fields.z : vec2(0.0);
  const float lambda = arDiZenzoLambda(grad);
  const float L = arCurvedness(lambda, pc.lambdaScale, pc.expBeta);
  imageStore(uSmoothed, p, vec4(k, 0.0, 0.0));
  imageStore(uLambda, p, vec4(lambda));
  imageStore(uL, p, vec4(L));
  imageStore(uS, p, vec4(arCombine(k, L, pc.epsilon), 0.0, 0.0));
}
