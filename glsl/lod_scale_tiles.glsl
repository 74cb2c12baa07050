// Body of LodScaleTiles (lod_scale_tiles.comp, lod_scale_tiles_map.comp): which levels of the
// LOD blend each tile of AR_LOD_TILE × AR_LOD_TILE pixels reads, as the bit mask of the
// levels j (stored as a small exact integer in R32F: at most 8 levels, < 256): bit j where
// t < 1 and bit j + 1 where t > 0 for the blend's choice (j, t) (lod_sigma.glsl) of a pixel of
// the tile. The descriptor kernels of level j skip the tiles (and, horizontally, the rows)
// without bit j (ar_lod_tiles.glsl) and leave those texels unwritten; the blends read only
// the levels the mask holds (lod_blend.glsl). In focus mode σ grows with the distance to the
// focus point, so the levels of a tile are those of the σ interval between its nearest point
// and its farthest pixel (two evaluations instead of one per pixel; at most a level more at
// a tile on a level's border); in uniform mode the host's choice; depth and map per pixel.
#include "ar_lod_tiles.glsl"
#include "lod_sigma.glsl"
#include "ar_invocation.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D uTiles;

// The levels read for a choice from `lo` to `hi` (the choice grows with σ).
uint arReadBits(vec2 lo, vec2 hi) {
  const int from = lo.y < 1.0 ? int(lo.x) : int(lo.x) + 1;
  const int to = hi.y > 0.0 ? int(hi.x) + 1 : int(hi.x);
  uint bits = 0u;
  for (int k = from; k <= to; ++k) bits |= 1u << k;
  return bits;
}

void arScaleTiles() {
  const ivec2 tile = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(tile, imageSize(uTiles)))) return;
  const ivec2 size = imageSize(uCurvature);
  const ivec2 first = tile * AR_LOD_TILE, last = min(first + AR_LOD_TILE - 1, size - 1);
  uint bits = 0u;
  if (pc.mode == 1) {
    const vec2 c = vec2(pc.uniformJ, pc.uniformT);
    bits = arReadBits(c, c);
  } else if (pc.mode == 3) {
    const vec2 f = vec2(pc.focusX, pc.focusY);
    const vec2 nearest = clamp(f, vec2(first), vec2(last));
    const vec2 farthest = vec2(2.0 * f.x < float(first.x + last.x) ? last.x : first.x,
                               2.0 * f.y < float(first.y + last.y) ? last.y : first.y);
    bits = arReadBits(arLodChoiceOfSigma(arFocusSigma(length(nearest - f))),
                      arLodChoiceOfSigma(arFocusSigma(length(farthest - f))));
  } else {
    for (int y = first.y; y <= last.y; ++y)
      for (int x = first.x; x <= last.x; ++x) {
        const vec2 c = arLodChoice(ivec2(x, y));
        bits |= arReadBits(c, c);
      }
  }
  imageStore(uTiles, tile, vec4(float(bits)));
}
