#version 450
#extension GL_GOOGLE_include_directive : require
// cartoon / X-Toon (SPEC section 10): texel = XToon(d, r) with the bottom row r = 0, i.e.
// sampled at (d, 1 - r); out = mix(baseColor, texel.rgb, texel.a).
layout(local_size_x = 8, local_size_y = 8) in;
#include "ar_style.glsl"
#include "ar_invocation.glsl"
layout(set = 0, binding = 0, r32f) uniform readonly image2D relief;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D gbufferNormal;
layout(set = 0, binding = 2) uniform sampler2D xtoon;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image2D outColor;
void main() {
  const ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(p, imageSize(outColor)))) return;
  const vec4 nm = imageLoad(gbufferNormal, p);
  vec3 c = pc.background.rgb;
  if (nm.w > 0.5) {
    const float d = max(dot(nm.xyz, pc.light.xyz), 0.0);
    const float r = imageLoad(relief, p).x;
    const vec4 t = textureLod(xtoon, vec2(d, 1.0 - r), 0.0);
    c = mix(pc.baseColor.rgb, t.rgb, t.a);
  }
  imageStore(outColor, p, vec4(c, 1.0));
}
