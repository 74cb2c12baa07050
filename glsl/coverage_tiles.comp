#version 460
// CoverageTiles (CoverageTilesPass): per tile of AR_LOD_TILE × AR_LOD_TILE G-buffer pixels,
// 1.0 where one of its pixels is covered (m > 0.5), else 0.0. m is read from the curvature
// image: the G-buffer contract (passes/gbuffer_layout.hpp) puts the same m in both images, as
// the raster and the host import write it. The descriptor kernels skip the samples of a
// window that meets no covered tile (ar_coverage.glsl): every filter input there is exactly
// zero, and so is every sum.
#extension GL_GOOGLE_include_directive : require
#include "ar_common.glsl"
#include "ar_lod_tiles.glsl"
#include "ar_invocation.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uCurvature;
layout(set = 0, binding = 1, r32f) uniform writeonly image2D uCoverage;

void main() {
  const ivec2 tile = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(tile, imageSize(uCoverage)))) return;
  const ivec2 first = tile * AR_LOD_TILE, end = min(first + AR_LOD_TILE, imageSize(uCurvature));
  bool covered = false;
  for (int y = first.y; y < end.y && !covered; ++y)
    for (int x = first.x; x < end.x && !covered; ++x)
      covered = arCovered(imageLoad(uCurvature, ivec2(x, y)).w);
  imageStore(uCoverage, tile, vec4(covered ? 1.0 : 0.0));
}
