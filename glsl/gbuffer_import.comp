#version 450
// Import of a host's G-buffer (include/apparent_relief/ar_gbuffer.glsl layout, 32- or
// 16-bit float) into the module's RGBA32F G-buffer images: background (m < 0.5) becomes
// exactly 0 in every channel, m becomes exactly 0 or 1, and 16-bit normals are renormalized
// (half precision leaves |n| up to ~1e-3 off unit length). 32-bit values pass unchanged,
// so a host G-buffer written with ar_gbuffer.glsl gives the module's own raster bit for bit.
#extension GL_GOOGLE_include_directive : require
#include "ar_invocation.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform sampler2D hostNormal;
layout(set = 0, binding = 1) uniform sampler2D hostCurvature;
layout(set = 0, binding = 2, rgba32f) writeonly uniform image2D outNormal;
layout(set = 0, binding = 3, rgba32f) writeonly uniform image2D outCurvature;
layout(push_constant) uniform Push { ivec2 size; uint renormalize; uint pad; } pc;
void main() {
  ivec2 p = arTransposedInvocation();  // ar_invocation.glsl
  if (p.x >= pc.size.x || p.y >= pc.size.y) return;
  vec4 n = texelFetch(hostNormal, p, 0);
  vec4 k = texelFetch(hostCurvature, p, 0);
  if (!(n.w >= 0.5)) {
    imageStore(outNormal, p, vec4(0.0));
    imageStore(outCurvature, p, vec4(0.0));
    return;
  }
  vec3 nn = n.xyz;
  if (pc.renormalize != 0u) {
    float len = length(nn);
    nn = len > 1e-20 ? nn / len : vec3(0.0, 0.0, 1.0);
  }
  imageStore(outNormal, p, vec4(nn, 1.0));
  imageStore(outCurvature, p, vec4(k.xyz, 1.0));
}
