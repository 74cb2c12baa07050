// One reduction of the pyramid fast mode (passes/pyramid_taps.hpp): coarse pixel i is the
// binomial [1 4 6 4 1]/16 ⊗ [1 4 6 4 1]/16 average of the finer level around its pixel 2i.
// Levels carry a margin of `pad` pixels on each side (stored at i + pad, i from −pad), filled
// the same way from the finer level's margin, so that the image seen by the coarse filters is
// the G-buffer extended by clamp-to-edge, reduced — what SPEC's clamped filters see — and not
// a clamp of the reduced image. The including kernel defines arFetch(q, out vec4 f, out float
// g): the five filter inputs (m·k̂1, m·k̂2, m, m·n.x) and m·n.y at stored pixel q of the finer
// level (clamped to it), and binds its two outputs at bindings 2 (RGBA32F) and 3 (R32F).
#ifndef AR_PYRAMID_REDUCE_GLSL
#define AR_PYRAMID_REDUCE_GLSL

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D uLevelF;
layout(set = 0, binding = 3, r32f) uniform writeonly image2D uLevelG;

void arReduce(ivec2 inSize, int padIn, int padOut) {
  const ivec2 o = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(o, imageSize(uLevelF)))) return;
  const ivec2 centre = 2 * (o - padOut) + padIn;  // the finer level's stored pixel 2i
  const float b[5] = float[5](1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0);
  vec4 f = vec4(0.0);
  float g = 0.0;
  for (int j = 0; j < 5; ++j) {
    vec4 row = vec4(0.0);
    float rowG = 0.0;
    for (int i = 0; i < 5; ++i) {
      vec4 fi;
      float gi;
      arFetch(clamp(centre + ivec2(i - 2, j - 2), ivec2(0), inSize - 1), fi, gi);
      row += b[i] * fi;
      rowG += b[i] * gi;
    }
    f += b[j] * row;
    g += b[j] * rowG;
  }
  imageStore(uLevelF, o, f);
  imageStore(uLevelG, o, vec4(g));
}

#endif
