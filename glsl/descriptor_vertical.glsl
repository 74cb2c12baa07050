// DescriptorV (ScaleDescriptorPass): the vertical halves of every filter of one scale and everything per
// pixel after them (SPEC sections 5–7) in one kernel: from the two horizontal intermediates of
// descriptor_horizontal.glsl it filters AR_BLOCK outputs along y and writes, from registers,
//   k̂* RG32F   (Σ m·k̂i·g) / (Σ m·g) where m(p) = 1 and the denominator > 1e−6, else 0;
//   λ  R32F    the largest eigenvalue of the Di Zenzo tensor of the four derivatives;
//   L  R32F    E_β(S_αL(σ^(2γ)·λ));
//   S  RG32F   combine(k̂*, L).
// Same sums in the same order and the same helpers (ar_common.glsl) as curvature_smooth_v.comp
// and normal_gradient_v_fused.comp, so the results are theirs bit for bit.
// An invocation whose inputs are all zero skips them (the coverage tiles at binding 7,
// ar_coverage.glsl): DescriptorH's outputs in this block's window come from the G-buffer rows
// y0 − R .. y0 + 7 + R and, the horizontal blocks computing 8 outputs from 2R + 8 samples, the
// columns of the block of x widened by R; with no covered tile there they are all +0. The lean
// variant also skips a block whose own tile is uncovered (its S is 0 there whatever the sums).
// With AR_LOD_TILES (the LOD blend on) an invocation whose block lies in a tile that no blend
// reads at this level returns at once, writing nothing (the tile mask at binding 8).
#define AR_TAPS_BINDING 2
#include "ar_common.glsl"
#include "ar_gaussian.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uSmoothH;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D uGradientH;
layout(set = 0, binding = 3, rg32f) uniform writeonly image2D uSmoothed;
layout(set = 0, binding = 4, r32f) uniform writeonly image2D uLambda;
layout(set = 0, binding = 5, r32f) uniform writeonly image2D uL;
layout(set = 0, binding = 6, rg32f) uniform writeonly image2D uS;
layout(set = 0, binding = 7, r32f) uniform readonly image2D uCoverage;
#ifdef AR_LOD_TILES
layout(set = 0, binding = 8, r32f) uniform readonly image2D uTiles;
#endif
#include "ar_lod_tiles.glsl"
#include "ar_coverage.glsl"
// False in the lean variant (ScaleDescriptorPass, when nothing consumes k̂*, λ and L): only S
// is stored (every value is still computed; S needs them).
layout(constant_id = 2) const bool AR_ALL_CHANNELS = true;
layout(push_constant) uniform Push {
  float lambdaScale;  // σ^(2γ)·K/αL
  float expBeta;      // exp(β)
  float epsilon;      // ε
  int level;          // the LOD level j of this scale (AR_LOD_TILES only)
} pc;
#include "ar_descriptor_store.glsl"

void main() {
  const ivec2 size = imageSize(uSmoothH);
  const int x = int(gl_GlobalInvocationID.x);
  const int y0 = int(gl_GlobalInvocationID.y) * AR_BLOCK;
  if (x >= size.x || y0 >= size.y) return;
  bool needed = true;
#ifdef AR_LOD_TILES
  needed = arTileNeedsLevel(ivec2(x, y0) / AR_LOD_TILE, pc.level);
  if (!needed) return;
#endif
  vec3 smooth_[AR_BLOCK];
  float centre[AR_BLOCK];
  vec4 grad[AR_BLOCK];
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    smooth_[o] = vec3(0.0);
    centre[o] = 0.0;
    grad[o] = vec4(0.0);
  }
  const int bx = x / AR_BLOCK * AR_BLOCK;  // the horizontal block of x (kernels' AR_BLOCK)
  // S alone: the block's own tile decides (S is 0 at every uncovered pixel); every channel:
  // the window.
  const bool inputs = AR_ALL_CHANNELS ? arCoverageMeets(ivec2(bx - AR_RADIUS, y0 - AR_RADIUS),
                                                        ivec2(bx + AR_BLOCK - 1 + AR_RADIUS, y0 + AR_BLOCK - 1 + AR_RADIUS))
                                      : arTileCovered(ivec2(x, y0));
  // `needed` again: on lavapipe the lanes that returned above still run the code below, masked,
  // and only a loop condition stops the loop for them.
  if (needed && inputs)
  for (int i = 0; i < AR_SPAN; ++i) {
    const ivec2 p = ivec2(x, clamp(y0 - AR_RADIUS + i, 0, size.y - 1));
    const vec4 s = imageLoad(uSmoothH, p);
    const vec4 v = imageLoad(uGradientH, p);
    float g[AR_BLOCK], d[AR_BLOCK];
    arSmoothingTaps(i, g);
    arDerivativeTaps(i, d);
    [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
      smooth_[o] += s.xyz * g[o];
      centre[o] = (i == AR_RADIUS + o) ? s.w : centre[o];
      grad[o] += v * vec4(g[o], d[o], g[o], d[o]);
    }
  }
  [[unroll]] for (int o = 0; o < AR_BLOCK; ++o) {
    const ivec2 p = ivec2(x, y0 + o);
    if (p.y >= size.y) break;
    arStoreDescriptor(p, arCovered(centre[o]), smooth_[o], grad[o]);
  }
}
