#version 460
// LodScaleTiles: which levels of the LOD blend each tile of AR_LOD_TILE × AR_LOD_TILE pixels
// reads. From the blend's per-pixel choice (j, t) (lod_sigma.glsl), bit j is set where t < 1 and
// bit j + 1 where t > 0: exactly the loads of lod_blend.glsl. The mask is stored as a small
// exact integer in R32F (at most 8 levels: < 256). The descriptor kernels of level j skip the
// tiles (and, horizontally, the rows) that no set bit asks for (ar_lod_tiles.glsl).
#extension GL_GOOGLE_include_directive : require
#include "ar_lod_tiles.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rg32f) uniform readonly image2D uChoice;
layout(set = 0, binding = 1, r32f) uniform writeonly image2D uTiles;

void main() {
  const ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(tile, imageSize(uTiles)))) return;
  const ivec2 size = imageSize(uChoice);
  uint bits = 0u;
  for (int y = 0; y < AR_LOD_TILE; ++y)
    for (int x = 0; x < AR_LOD_TILE; ++x) {
      const ivec2 p = tile * AR_LOD_TILE + ivec2(x, y);
      if (p.x >= size.x || p.y >= size.y) continue;
      const vec2 c = imageLoad(uChoice, p).xy;
      const int j = int(c.x);
      if (c.y < 1.0) bits |= 1u << j;
      if (c.y > 0.0) bits |= 1u << (j + 1);
    }
  imageStore(uTiles, tile, vec4(float(bits)));
}
