#version 450
#extension GL_GOOGLE_include_directive : require
// descriptor (SPEC section 10): the Figure 2(a) colour of S.
layout(local_size_x = 8, local_size_y = 8) in;
#include "ar_style.glsl"
#include "ar_invocation.glsl"
layout(set = 0, binding = 0, rg32f) uniform readonly image2D descriptorS;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D gbufferNormal;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D outColor;
void main() {
  const ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(p, imageSize(outColor)))) return;
  vec3 c = pc.background.rgb;
  if (imageLoad(gbufferNormal, p).w > 0.5) c = descriptorColor(imageLoad(descriptorS, p).xy);
  imageStore(outColor, p, vec4(c, 1.0));
}
