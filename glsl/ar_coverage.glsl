// The G-buffer's coverage tiles (coverage_tiles.comp) as the exact descriptor kernels read
// them: a kernel whose input window meets no covered tile skips its sample loop, since every
// filter input in the window is exactly zero (a_c = m·n_c and m·S_α(k) are zero where m ≤ 0.5)
// and so every sum it would make is +0, what its accumulators start with: the outputs are
// those of the full loop to the bit. The including kernel declares uCoverage (r32f) first.
#ifndef AR_COVERAGE_GLSL
#define AR_COVERAGE_GLSL

#include "ar_lod_tiles.glsl"  // AR_LOD_TILE

// Whether a covered tile meets the pixels [lo, hi] (inclusive; clamped to the image, as the
// kernels clamp their samples).
bool arCoverageMeets(ivec2 lo, ivec2 hi) {
  const ivec2 last = imageSize(uCoverage) - 1;
  const ivec2 t0 = max(lo, ivec2(0)) / AR_LOD_TILE, t1 = min(max(hi, ivec2(0)) / AR_LOD_TILE, last);
  for (int ty = t0.y; ty <= t1.y; ++ty)
    for (int tx = t0.x; tx <= t1.x; ++tx)
      if (imageLoad(uCoverage, ivec2(tx, ty)).x != 0.0) return true;
  return false;
}

#endif
