#version 450
#extension GL_GOOGLE_include_directive : require
// minimal (SPEC section 10): I = (1 - r)d + r(1 - d); white where I >= 0.5, black elsewhere,
// or smoothstep(0.5 - w/2, 0.5 + w/2, I) with a band w > 0.
layout(local_size_x = 8, local_size_y = 8) in;
#include "ar_style.glsl"
#include "ar_invocation.glsl"
layout(set = 0, binding = 0, r32f) uniform readonly image2D relief;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D gbufferNormal;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D outColor;
void main() {
  const ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(p, imageSize(outColor)))) return;
  const vec4 nm = imageLoad(gbufferNormal, p);
  vec3 c = pc.background.rgb;
  if (nm.w > 0.5) {
    const float d = max(dot(nm.xyz, pc.light.xyz), 0.0);
    const float r = imageLoad(relief, p).x;
    const float I = (1.0 - r) * d + r * (1.0 - d);
    const float w = pc.minimalBand;
    const float v = w > 0.0 ? smoothstep(0.5 - 0.5 * w, 0.5 + 0.5 * w, I) : (I >= 0.5 ? 1.0 : 0.0);
    c = vec3(v);
  }
  imageStore(outColor, p, vec4(c, 1.0));
}
