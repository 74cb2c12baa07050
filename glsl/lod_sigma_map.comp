#version 460
// LodSigma for every mode, the σ map included (lod_sigma.comp, lod_sigma.glsl).
#extension GL_GOOGLE_include_directive : require
#define AR_SIGMA_MAP
#include "lod_sigma.glsl"
#include "ar_invocation.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D uSigma;

void main() {
  const ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(p, imageSize(uSigma)))) return;
  imageStore(uSigma, p, vec4(arTargetSigma(p)));
}
