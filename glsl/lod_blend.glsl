// Body of the LOD blend kernels (SPEC section 8): out = (1 − t)·v_j + t·v_{j+1} with the
// per-pixel choice (j, t) of lod_sigma.glsl, computed here. Only the levels with a non-zero
// weight are loaded (v_j where t < 1, v_{j+1} where t > 0), and only those the tile mask holds
// (lod_scale_tiles.glsl): a level's descriptor kernels leave the other pixels unwritten. The
// mask holds both unless the two kernels' float evaluations of σ(p) differ, in their last bits,
// across a level's border, where the weight left out is below that difference (the other
// level then takes weight 1). The including kernel defines AR_LEVEL_FORMAT (the storage format of the
// levels and of the output), and AR_SIGMA_MAP in the σ-map variants. With AR_IN_PLACE the
// output is the last level's image itself (read and written): a tile whose mask holds the last
// level alone already holds the blend (its weight is 1 at every pixel there) and is left as it
// is; LodBlendPass dispatches only where a lower level is read. So is an uncovered tile whose
// mask holds the last level (the coverage tiles at binding 12): there every level's S is 0.
#include "ar_lod_tiles.glsl"
#include "lod_sigma.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
// Bindings 0 and 1: lod_sigma.glsl. Unused level bindings repeat the last level.
layout(set = 0, binding = 2, AR_LEVEL_FORMAT) uniform readonly image2D uLevel0;
layout(set = 0, binding = 3, AR_LEVEL_FORMAT) uniform readonly image2D uLevel1;
layout(set = 0, binding = 4, AR_LEVEL_FORMAT) uniform readonly image2D uLevel2;
layout(set = 0, binding = 5, AR_LEVEL_FORMAT) uniform readonly image2D uLevel3;
layout(set = 0, binding = 6, AR_LEVEL_FORMAT) uniform readonly image2D uLevel4;
layout(set = 0, binding = 7, AR_LEVEL_FORMAT) uniform readonly image2D uLevel5;
layout(set = 0, binding = 8, AR_LEVEL_FORMAT) uniform readonly image2D uLevel6;
layout(set = 0, binding = 9, AR_LEVEL_FORMAT) uniform readonly image2D uLevel7;
#ifdef AR_IN_PLACE
layout(set = 0, binding = 10, AR_LEVEL_FORMAT) uniform image2D uOut;  // = the last level
#else
layout(set = 0, binding = 10, AR_LEVEL_FORMAT) uniform writeonly image2D uOut;
#endif
layout(set = 0, binding = 11, r32f) uniform readonly image2D uTiles;
layout(set = 0, binding = 12, r32f) uniform readonly image2D uCoverage;  // CoverageTilesPass
#include "ar_coverage.glsl"
#include "ar_invocation.glsl"

vec4 arLevel(int j, ivec2 p) {
#ifdef AR_IN_PLACE
  if (j == AR_LEVELS - 1) return imageLoad(uOut, p);
#endif
  switch (j) {
    case 0: return imageLoad(uLevel0, p);
    case 1: return imageLoad(uLevel1, p);
    case 2: return imageLoad(uLevel2, p);
    case 3: return imageLoad(uLevel3, p);
    case 4: return imageLoad(uLevel4, p);
    case 5: return imageLoad(uLevel5, p);
    case 6: return imageLoad(uLevel6, p);
    default: return imageLoad(uLevel7, p);
  }
}

void arBlendPixel(ivec2 p, uint bits) {
  const vec2 c = arLodChoice(p);
  const int j = int(c.x);
  float t = c.y;
  if (!arMaskHasLevel(bits, j)) t = 1.0;
  if (!arMaskHasLevel(bits, j + 1)) t = 0.0;
  vec4 v = vec4(0.0);
  if (t < 1.0) v = arLevel(j, p) * (1.0 - t);
  if (t > 0.0) v += arLevel(j + 1, p) * t;
  imageStore(uOut, p, v);
}

// Each invocation blends a run of AR_BLEND_RUN pixels of one tile row (LodBlendPass dispatches
// one per run). The run is a loop whose bound says what is skipped: on lavapipe a loop stops
// for a whole vector of lanes at once, while code after a return still runs, masked.
#define AR_BLEND_RUN AR_LOD_TILE
void main() {
  const ivec2 id = arTransposedInvocation();  // ar_invocation.glsl
  const ivec2 p0 = ivec2(id.x * AR_BLEND_RUN, id.y);
  const ivec2 size = imageSize(uOut);
  if (any(greaterThanEqual(p0, size))) return;
  const uint bits = uint(imageLoad(uTiles, p0 / AR_LOD_TILE).x);  // the run lies in one tile
  int run = min(AR_BLEND_RUN, size.x - p0.x);
#ifdef AR_IN_PLACE
  // The last level alone: its S is the blend already. An uncovered tile whose mask holds the last
  // level: every level's S is 0 there (S is 0 at every uncovered pixel), the last level wrote its
  // zeros, and the blend of zeros is that +0.
  const uint last = 1u << uint(AR_LEVELS - 1);
  if (bits == last || ((bits & last) != 0u && !arTileCovered(p0))) run = 0;
#endif
  for (int i = 0; i < run; ++i) arBlendPixel(p0 + ivec2(i, 0), bits);
}
