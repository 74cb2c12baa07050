// One reduction of the pyramid fast mode (passes/pyramid_taps.hpp): coarse pixel i is the
// binomial [1 4 6 4 1]/16 ⊗ [1 4 6 4 1]/16 average of the finer level around its pixel 2i.
// Levels carry a margin of `pad` pixels on each side (stored at i + pad, i from −pad), filled
// the same way from the finer level's margin, so that the image seen by the coarse filters is
// the G-buffer extended by clamp-to-edge, reduced — what SPEC's clamped filters see — and not
// a clamp of the reduced image. The including kernel defines arFetch(q, out vec4 f, out float
// g): the five filter inputs (m·k̂1, m·k̂2, m, m·n.x) and m·n.y at stored pixel q of the finer
// level (clamped to it), and binds its two outputs at bindings 2 (RGBA32F) and 3 (R32F), and
// the G-buffer's coverage tiles at binding 4: a block made from no covered pixel is all zero
// and skips its samples (ar_coverage.glsl).
#ifndef AR_PYRAMID_REDUCE_GLSL
#define AR_PYRAMID_REDUCE_GLSL

// Each invocation makes a block of AR_REDUCE_BLOCK × AR_REDUCE_BLOCK coarse pixels from the
// (2·AR_REDUCE_BLOCK + 3)² finer samples they share: a sample is fetched (and, from the
// G-buffer, S_α evaluated) once per block instead of once per tap: 81 fetches for 9 outputs
// at block 3 against 25 per output (1080p level 1 on lavapipe: 47–48 ms at block 1, 30 at 2,
// 26 at 3, 24–28 at 4; 3 keeps the accumulators few enough for a discrete GPU's registers).
// Each output's sums run in the order of the one-output form (rows j = 0..4, taps
// i = 0..4 within a row), so its result is the same.
#ifndef AR_REDUCE_BLOCK
#define AR_REDUCE_BLOCK 3
#endif
const int kReduceBlock = AR_REDUCE_BLOCK;
const int kReduceSpan = 2 * kReduceBlock + 3;

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D uLevelF;
layout(set = 0, binding = 3, r32f) uniform writeonly image2D uLevelG;
layout(set = 0, binding = 4, r32f) uniform readonly image2D uCoverage;
#include "ar_coverage.glsl"
#include "ar_invocation.glsl"

// Makes level `level` (margin padOut) from the finer one (of inSize, margin padIn).
void arReduce(ivec2 inSize, int padIn, int padOut, int level) {
  const ivec2 o0 = arTransposedInvocation() * kReduceBlock;  // ar_invocation.glsl
  const ivec2 outSize = imageSize(uLevelF);
  if (any(greaterThanEqual(o0, outSize))) return;
  const ivec2 first = 2 * (o0 - padOut) + padIn - 2;  // the finer stored pixel of tap (0, 0) of output o0
  const float b[5] = float[5](1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0);
  vec4 f[kReduceBlock][kReduceBlock];
  float g[kReduceBlock][kReduceBlock];
  [[unroll]] for (int oy = 0; oy < kReduceBlock; ++oy)
    [[unroll]] for (int ox = 0; ox < kReduceBlock; ++ox) {
      f[oy][ox] = vec4(0.0);
      g[oy][ox] = 0.0;
    }
  // A block made from no covered pixel runs no row (its sums stay +0, what they would be). On
  // lavapipe only a loop bound skips work for a whole vector of lanes, so the rows are a loop.
  const int span = arCoverageMeetsLevel(o0, o0 + kReduceBlock - 1, level, padOut) ? kReduceSpan : 0;
  for (int r = 0; r < span; ++r) {
    const int y = clamp(first.y + r, 0, inSize.y - 1);
    vec4 fs[kReduceSpan];
    float gs[kReduceSpan];
    [[unroll]] for (int s = 0; s < kReduceSpan; ++s) arFetch(ivec2(clamp(first.x + s, 0, inSize.x - 1), y), fs[s], gs[s]);
    [[unroll]] for (int ox = 0; ox < kReduceBlock; ++ox) {
      vec4 row = vec4(0.0);
      float rowG = 0.0;
      [[unroll]] for (int i = 0; i < 5; ++i) {
        row += b[i] * fs[2 * ox + i];
        rowG += b[i] * gs[2 * ox + i];
      }
      [[unroll]] for (int oy = 0; oy < kReduceBlock; ++oy) {
        const int j = r - 2 * oy;  // this row's tap in output row oy
        if (j >= 0 && j < 5) {
          f[oy][ox] += b[j] * row;
          g[oy][ox] += b[j] * rowG;
        }
      }
    }
  }
  [[unroll]] for (int oy = 0; oy < kReduceBlock; ++oy)
    [[unroll]] for (int ox = 0; ox < kReduceBlock; ++ox) {
      const ivec2 o = o0 + ivec2(ox, oy);
      if (all(lessThan(o, outSize))) {
        imageStore(uLevelF, o, f[oy][ox]);
        imageStore(uLevelG, o, vec4(g[oy][ox]));
      }
    }
}

#endif
