#version 450
#extension GL_GOOGLE_include_directive : require
// exaggerated shading (Rusinkiewicz, Burns, DeCarlo 2006) with weights from relief (SPEC
// section 10, docs/STYLES.md): for i < N, l_(i+1) = normalize(l - (l.n_(i+1)) n_(i+1)),
// c_i = clamp(a (n_i . l_(i+1)), -1, 1), k_i = E_(beta_i)(r), beta_i = betaMax (N - i)/N,
// k_b = 1, all weights divided by 1 + sum k_i; I = clamp(ambient + 1/2 (k_b (n_N . l) + sum k_i c_i), 0, 1).
// Levels 0..N are bindings 1..N+1; the host binds level N to the unused bindings up to 17.
layout(local_size_x = 8, local_size_y = 8) in;
#include "ar_style.glsl"
#include "ar_invocation.glsl"
layout(constant_id = 0) const int LEVELS = 6;  // N, the base-coat level (1..16)
layout(set = 0, binding = 0, r32f) uniform readonly image2D relief;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D level0;
layout(set = 0, binding = 2, rgba32f) uniform readonly image2D level1;
layout(set = 0, binding = 3, rgba32f) uniform readonly image2D level2;
layout(set = 0, binding = 4, rgba32f) uniform readonly image2D level3;
layout(set = 0, binding = 5, rgba32f) uniform readonly image2D level4;
layout(set = 0, binding = 6, rgba32f) uniform readonly image2D level5;
layout(set = 0, binding = 7, rgba32f) uniform readonly image2D level6;
layout(set = 0, binding = 8, rgba32f) uniform readonly image2D level7;
layout(set = 0, binding = 9, rgba32f) uniform readonly image2D level8;
layout(set = 0, binding = 10, rgba32f) uniform readonly image2D level9;
layout(set = 0, binding = 11, rgba32f) uniform readonly image2D level10;
layout(set = 0, binding = 12, rgba32f) uniform readonly image2D level11;
layout(set = 0, binding = 13, rgba32f) uniform readonly image2D level12;
layout(set = 0, binding = 14, rgba32f) uniform readonly image2D level13;
layout(set = 0, binding = 15, rgba32f) uniform readonly image2D level14;
layout(set = 0, binding = 16, rgba32f) uniform readonly image2D level15;
layout(set = 0, binding = 17, rgba32f) uniform readonly image2D level16;
layout(set = 0, binding = 18, rgba32f) uniform writeonly image2D outColor;

vec4 loadLevel(int i, ivec2 p) {
  switch (i) {
    case 0: return imageLoad(level0, p);
    case 1: return imageLoad(level1, p);
    case 2: return imageLoad(level2, p);
    case 3: return imageLoad(level3, p);
    case 4: return imageLoad(level4, p);
    case 5: return imageLoad(level5, p);
    case 6: return imageLoad(level6, p);
    case 7: return imageLoad(level7, p);
    case 8: return imageLoad(level8, p);
    case 9: return imageLoad(level9, p);
    case 10: return imageLoad(level10, p);
    case 11: return imageLoad(level11, p);
    case 12: return imageLoad(level12, p);
    case 13: return imageLoad(level13, p);
    case 14: return imageLoad(level14, p);
    case 15: return imageLoad(level15, p);
    case 16: return imageLoad(level16, p);
  }
  return vec4(0.0);
}

void main() {
  const ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(p, imageSize(outColor)))) return;
  const vec4 n0 = loadLevel(0, p);
  vec3 c = pc.background.rgb;
  if (n0.w > 0.5) {
    const vec3 l = pc.light.xyz;
    const float r = imageLoad(relief, p).x;
    // Base coat, weight k_b = 1 before normalization.
    float weightSum = 1.0;
    float detail = 0.0;
    vec3 ni = n0.xyz;
    for (int i = 0; i < LEVELS; ++i) {
      const vec3 next = loadLevel(i + 1, p).xyz;
      const vec3 proj = l - dot(l, next) * next;
      const float len = length(proj);
      // Light (almost) along the coarser normal: no direction to exaggerate, c_i = 0. The
      // threshold is float's resolution of a difference of unit vectors (the double CPU
      // reference uses 1e-12); below it the direction of proj is rounding noise.
      const float ci = len < 1e-6 ? 0.0 : clamp(pc.exaggerationA * dot(ni, proj / len), -1.0, 1.0);
      const float ki = emphasis(r, pc.betaMax * float(LEVELS - i) / float(LEVELS));
      detail += ki * ci;
      weightSum += ki;
      ni = next;
    }
    // ni is now n_N.
    // Clamped to the displayable range (docs/STYLES.md): with ambient < 0.5 the darkest
    // terms would go below black.
    const float I = pc.ambient + 0.5 * (dot(ni, l) + detail) / weightSum;
    c = vec3(clamp(I, 0.0, 1.0));
  }
  imageStore(outColor, p, vec4(c, 1.0));
}
