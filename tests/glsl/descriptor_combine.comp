#version 460
// Combining (SPEC section 7): D = K*/κ, L' = mix(κ, L, smoothstep(0, ε, κ)), S = D·L', 0 where
// κ = 0. k̂* is already 0 wherever m = 0 (section 5), so κ = 0 there and the mask is not read.
// Inputs (k̂1*, k̂2*) RG32F and L R32F; output S RG32F.
#extension GL_GOOGLE_include_directive : require
#include "ar_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rg32f) uniform readonly image2D uSmoothed;
layout(set = 0, binding = 1, r32f) uniform readonly image2D uL;
layout(set = 0, binding = 2, rg32f) uniform writeonly image2D uS;
layout(push_constant) uniform Push { float epsilon; } pc;

void main() {
  const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(uS)))) return;
  const vec2 S = arCombine(imageLoad(uSmoothed, p).xy, imageLoad(uL, p).x, pc.epsilon);
  imageStore(uS, p, vec4(S, 0.0, 0.0));
}
