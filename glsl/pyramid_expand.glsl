// PyramidDescriptorPass, back at full resolution: the level's linear fields (pyramid_filter_v)
// read at fine pixel p, i.e. at coarse position p / 2^l, by separable quintic Lagrange
// interpolation over coarse offsets −2 .. 3 (passes/pyramid_taps.hpp, whose kernels are fitted
// through it; the level's margin holds the samples beyond the image), then SPEC sections 5–7
// per pixel with the helpers of the exact path (ar_common.glsl), writing what
// descriptor_vertical.comp writes:
//   k̂* RG32F, λ R32F, L R32F, S RG32F.
// The kernels (pyramid_expand.comp, pyramid_expand_tiles.comp) include this body; with
// AR_LOD_TILES (the LOD blend on) a block in a tile that no blend reads at this level returns at
// once, writing nothing (the tile mask at binding 8; PyramidDescriptorPass also dispatches only
// the workgroups of the level's lodLevelRegion()). The lean variant (S alone) skips the level's
// samples for a block whose tile holds no covered pixel (the coverage tiles at binding 7,
// ar_coverage.glsl): S is 0 at every uncovered pixel whatever the sums.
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
  int level;          // the LOD level j of this scale (AR_LOD_TILES only)
} pc;
layout(set = 0, binding = 7, r32f) uniform readonly image2D uCoverage;
#ifdef AR_LOD_TILES
layout(set = 0, binding = 8, r32f) uniform readonly image2D uTiles;
#endif
#include "ar_lod_tiles.glsl"
#include "ar_coverage.glsl"
#include "ar_descriptor_store.glsl"
#include "ar_invocation.glsl"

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

// One invocation per block of kBX × kBY = 4 × 4 fine pixels. The block lies in one coarse cell
// (l ≥ 2) or in 2 × 2 cells (l = 1), so its pixels share a 6 × 6 (7 × 7) coarse neighbourhood,
// loaded once: 4.5–6 texel loads per pixel instead of 72 (18 with 2 × 2 blocks). Rows are
// taken one at a time: each column's row sum, then each pixel's accumulation with its y
// weight; every pixel's sums run in the order of the one-pixel form. Measured at 1080p,
// expansion alone (2026-12-21, builds alternating): level 2 (σ = 8) 30–45 ms with 2 × 2 blocks
// (36 in another pair), 30–41 with 4 × 2, 26–33 with 4 × 4; level 1 (σ = 4) 35–51, 32–41, 37–41.
const int kBX = 4, kBY = 4;
const int kCols = kTaps + ((kBX - 1) >> AR_LEVEL);  // the neighbourhood's columns
const int kRows = kTaps + ((kBY - 1) >> AR_LEVEL);
void arFinish(ivec2 p, vec4 fields, vec4 grad) {
  arStoreDescriptor(p, arCovered(imageLoad(uCurvature, p).w), fields.xyz, grad);
}

void main() {
  const ivec2 size = imageSize(uS);
  const ivec2 p0 = arTransposedInvocation() * ivec2(kBX, kBY);  // ar_invocation.glsl
  if (any(greaterThanEqual(p0, size))) return;
  bool needed = true;
#ifdef AR_LOD_TILES
  needed = arTileNeedsLevel(p0 / AR_LOD_TILE, pc.level);  // a 4 × 4 block lies in one tile
  if (!needed) return;
#endif
  const ivec2 coarse = imageSize(uFields);
  const int phaseMask = (1 << AR_LEVEL) - 1;
  const float cellInv = 1.0 / float(1 << AR_LEVEL);
  float wx[kBX][kTaps], wy[kBY][kTaps];
  [[unroll]] for (int o = 0; o < kBX; ++o) arInterpolationWeights(float((p0.x + o) & phaseMask) * cellInv, wx[o]);
  [[unroll]] for (int o = 0; o < kBY; ++o) arInterpolationWeights(float((p0.y + o) & phaseMask) * cellInv, wy[o]);
  const ivec2 base = (p0 >> AR_LEVEL) + pc.pad;
  vec4 f[kBY][kBX], g[kBY][kBX];
  [[unroll]] for (int oy = 0; oy < kBY; ++oy)
    [[unroll]] for (int ox = 0; ox < kBX; ++ox) {
      f[oy][ox] = vec4(0.0);
      g[oy][ox] = vec4(0.0);
    }
  // S alone: a block of an uncovered tile needs no sums (S is 0 at each of its pixels), so it
  // skips the loop and stores what the zero sums give. `needed` again: on lavapipe the lanes
  // that returned above still run the code below, masked, and only a loop bound stops them.
  const int rows = needed && (AR_ALL_CHANNELS || arTileCovered(p0)) ? kRows : 0;
  for (int j = 0; j < rows; ++j) {
    vec4 rf[kBX], rg[kBX];
    [[unroll]] for (int ox = 0; ox < kBX; ++ox) {
      rf[ox] = vec4(0.0);
      rg[ox] = vec4(0.0);
    }
    [[unroll]] for (int i = 0; i < kCols; ++i) {
      const ivec2 q = clamp(base + ivec2(i - 2, j - 2), ivec2(0), coarse - 1);
      const vec4 fv = imageLoad(uFields, q), gv = imageLoad(uGradients, q);
      [[unroll]] for (int ox = 0; ox < kBX; ++ox) {
        const int k = i - (ox >> AR_LEVEL);  // this sample's tap for column ox (its cell's offset)
        if (k >= 0 && k < kTaps) {
          rf[ox] += wx[ox][k] * fv;
          rg[ox] += wx[ox][k] * gv;
        }
      }
    }
    [[unroll]] for (int oy = 0; oy < kBY; ++oy)
      [[unroll]] for (int ox = 0; ox < kBX; ++ox) {
        const int k = j - (oy >> AR_LEVEL);
        if (k >= 0 && k < kTaps) {
          f[oy][ox] += wy[oy][k] * rf[ox];
          g[oy][ox] += wy[oy][k] * rg[ox];
        }
      }
  }
  [[unroll]] for (int oy = 0; oy < kBY; ++oy)
    [[unroll]] for (int ox = 0; ox < kBX; ++ox) {
      const ivec2 p = p0 + ivec2(ox, oy);
      if (all(lessThan(p, size))) arFinish(p, f[oy][ox], g[oy][ox]);
    }
}
