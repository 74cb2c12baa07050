// The G-buffer's coverage tiles (coverage_tiles.comp) as the descriptor kernels read them. Two
// uses, both leaving every output the same to the bit:
//  - a kernel whose input window meets no covered tile skips its sample loop: every filter
//    input in the window is exactly zero (a_c = m·n_c and m·S_α(k) are zero where m ≤ 0.5, and
//    so is every pyramid level value made from such pixels only), so every sum it would make is
//    +0, what its accumulators start with;
//  - a kernel that stores S alone (the lean DescriptorV and PyramidExpand) skips the samples of
//    a block in an uncovered tile: S is +0 wherever m ≤ 0.5 (k̂* = 0 there, and combine(0, L) = 0
//    for any L).
// Every skip is a loop bound: on lavapipe the lanes of a vector that skip still run the code
// that follows, masked, and only a loop condition stops them (docs/DESCRIPTOR.md).
// The including kernel declares uCoverage (r32f) first.
#ifndef AR_COVERAGE_GLSL
#define AR_COVERAGE_GLSL

#include "ar_lod_tiles.glsl"  // AR_LOD_TILE

// Whether a covered tile meets the G-buffer pixels [lo, hi] (inclusive; both ends clamped to
// the image, as the kernels clamp their samples and the pyramid's margins extend the edges).
bool arCoverageMeets(ivec2 lo, ivec2 hi) {
  const ivec2 last = imageSize(uCoverage) - 1;
  const ivec2 t0 = clamp(lo / AR_LOD_TILE, ivec2(0), last), t1 = clamp(hi / AR_LOD_TILE, ivec2(0), last);
  for (int ty = t0.y; ty <= t1.y; ++ty)
    for (int tx = t0.x; tx <= t1.x; ++tx)
      if (imageLoad(uCoverage, ivec2(tx, ty)).x != 0.0) return true;
  return false;
}

// Whether the tile of G-buffer pixel p is covered.
bool arTileCovered(ivec2 p) { return imageLoad(uCoverage, p / AR_LOD_TILE).x != 0.0; }

// Whether a covered tile meets the G-buffer pixels that the stored pixels [c0, c1] of pyramid
// level `level` (margin `pad`: coarse pixel i stored at i + pad) are made from: coarse pixel i
// is the binomial reduction, level by level, of the fine pixels within 2·(2^level − 1) of
// 2^level·i.
bool arCoverageMeetsLevel(ivec2 c0, ivec2 c1, int level, int pad) {
  const int scale = 1 << level, reach = 2 * (scale - 1);
  return arCoverageMeets((c0 - pad) * scale - reach, (c1 - pad) * scale + reach);
}

#endif
