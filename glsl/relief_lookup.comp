#version 450
#extension GL_GOOGLE_include_directive : require
// Relief lookup (SPEC section 9): r = ARM(S).x, bilinear, clamp-to-edge; 0 on background.
layout(local_size_x = 8, local_size_y = 8) in;
#include "ar_style.glsl"
#include "ar_invocation.glsl"
layout(set = 0, binding = 0, rg32f) uniform readonly image2D descriptorS;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D gbufferNormal;
layout(set = 0, binding = 2) uniform sampler2D arm;
layout(set = 0, binding = 3, r32f) uniform writeonly image2D relief;
void main() {
  const ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(p, imageSize(relief)))) return;
  const float m = imageLoad(gbufferNormal, p).w;
  float r = 0.0;
  if (m > 0.5) r = textureLod(arm, armCoord(imageLoad(descriptorS, p).xy), 0.0).x;
  imageStore(relief, p, vec4(r));
}
