#version 450
#extension GL_GOOGLE_include_directive : require
// cel (SPEC section 10, docs/STYLES.md "cel display mapping"): a gray ARM (1 or 2 source
// channels; the host sets light.w = 1) is relief shown as ink on white paper, colour = 1 - r,
// so selected cues read dark on a light ground; a colour ARM (3 or 4 channels, light.w = 0)
// shows its RGB as painted.
layout(local_size_x = 8, local_size_y = 8) in;
#include "ar_style.glsl"
#include "ar_invocation.glsl"
layout(set = 0, binding = 0, rg32f) uniform readonly image2D descriptorS;
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D gbufferNormal;
layout(set = 0, binding = 2) uniform sampler2D arm;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image2D outColor;
void main() {
  const ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (any(greaterThanEqual(p, imageSize(outColor)))) return;
  vec3 c = pc.background.rgb;
  if (imageLoad(gbufferNormal, p).w > 0.5) {
    const vec4 t = textureLod(arm, armCoord(imageLoad(descriptorS, p).xy), 0.0);
    c = pc.light.w > 0.5 ? vec3(1.0 - t.r) : t.rgb;
  }
  imageStore(outColor, p, vec4(c, 1.0));
}
