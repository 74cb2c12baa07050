// DescriptorH (ScaleDescriptorPass): the horizontal halves of every filter of one scale (SPEC sections
// 5 and 6) in one kernel. Each sample of the G-buffer is loaded once (curvature and normal) for
// the AR_BLOCK outputs it serves, and both intermediates leave from registers:
//   uSmoothH   RGBA32F (Σ m·S_α(k1)·g, Σ m·S_α(k2)·g, Σ m·g, m(p))  as curvature_smooth_h.comp;
//   uGradientH RGBA32F (a1 ⊗ g', a1 ⊗ g, a2 ⊗ g', a2 ⊗ g), a_c = m·n_c, as normal_gradient_h.comp.
// Same sums in the same order as those two kernels, so the results are theirs bit for bit.
// An invocation whose samples meet no covered tile (the coverage tiles at binding 5,
// ar_coverage.glsl) skips them: they are all zero, and it writes the zeros the loop would.
// With AR_LOD_TILES (the LOD blend on) an invocation returns at once, writing nothing, when no
// vertical output within the radius reads its row for this level (the tile mask at binding 6).
#define AR_TAPS_BINDING 2
#include "ar_common.glsl"
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uCurvature;  // (k1, k2, depth, m)
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D uNormal;     // (n.x, n.y, n.z, m)
layout(set = 0, binding = 3, rgba32f) uniform writeonly image2D uSmoothH;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D uGradientH;
layout(set = 0, binding = 5, r32f) uniform readonly image2D uCoverage;
#ifdef AR_LOD_TILES
layout(set = 0, binding = 6, r32f) uniform readonly image2D uTiles;
#endif
#include "ar_lod_tiles.glsl"
#include "ar_coverage.glsl"
#include "ar_invocation.glsl"
layout(push_constant) uniform Push {
  float kOverAlpha;
  int level;  // the LOD level j of this scale (AR_LOD_TILES only)
} pc;

void main() {
  const ivec2 size = imageSize(uCurvature);
  const ivec2 id = arTransposedInvocation();  // ar_invocation.glsl
  const int x0 = id.x * AR_BLOCK;
  const int y = id.y;
  if (x0 >= size.x || y >= size.y) return;
  bool needed = true;
#ifdef AR_LOD_TILES
  // Vertical outputs at rows y − R .. y + R read this row; they lie in tile column x0 / 8.
  needed = false;
  const int tx = x0 / AR_LOD_TILE;
  for (int ty = max(y - AR_RADIUS, 0) / AR_LOD_TILE; ty <= min(y + AR_RADIUS, size.y - 1) / AR_LOD_TILE; ++ty)
    needed = needed || arTileNeedsLevel(ivec2(tx, ty), pc.level);
  if (!needed) return;
#endif
  vec4 smooth_[AR_BLOCK], grad[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    smooth_[o] = vec4(0.0);
    grad[o] = vec4(0.0);
  }
  // `needed` again: on lavapipe the lanes that returned above still run the code below, masked,
  // and only a loop condition stops the loop for them.
  if (needed && arCoverageMeets(ivec2(x0 - AR_RADIUS, y), ivec2(x0 + AR_BLOCK - 1 + AR_RADIUS, y)))
  for (int i = 0; i < AR_SPAN; ++i) {
    const ivec2 p = ivec2(clamp(x0 - AR_RADIUS + i, 0, size.x - 1), y);
    const vec4 c = imageLoad(uCurvature, p);
    const vec4 n = imageLoad(uNormal, p);
    const vec3 f = arCovered(c.w) ? vec3(arScaling(c.x, pc.kOverAlpha), arScaling(c.y, pc.kOverAlpha), 1.0) : vec3(0.0);
    const vec4 a = arCovered(n.w) ? n.xxyy : vec4(0.0);
    float g[AR_BLOCK], d[AR_BLOCK];
    arSmoothingTaps(i, g);
    arDerivativeTaps(i, d);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
      smooth_[o].xyz += f * g[o];
      smooth_[o].w = (i == AR_RADIUS + o) ? f.z : smooth_[o].w;
      grad[o] += a * vec4(d[o], g[o], d[o], g[o]);
    }
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o)
    if (x0 + o < size.x) {
      imageStore(uSmoothH, ivec2(x0 + o, y), smooth_[o]);
      imageStore(uGradientH, ivec2(x0 + o, y), grad[o]);
    }
}
