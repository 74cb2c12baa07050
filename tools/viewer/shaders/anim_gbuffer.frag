#version 450
#extension GL_GOOGLE_include_directive : require
// The G-buffer written through the module's public contract (back-face rule included).
#include "apparent_relief/ar_gbuffer.glsl"
layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec2 vCurvature;
layout(location = 2) in float vDepth;
layout(location = 0) out vec4 outNormal;     // (n.x, n.y, n.z, m)
layout(location = 1) out vec4 outCurvature;  // (k1, k2, depth, m)
void main() { arGBufferWrite(vNormal, vCurvature, vDepth, gl_FrontFacing, outNormal, outCurvature); }
