#version 460
// PyramidReducePass, level 0 → 1: the filter inputs of SPEC sections 5–6 from the G-buffer,
// m·S_α(k1), m·S_α(k2), m, m·n.x and m·n.y (background zero, selected, never multiplied, so
// that garbage on the background cannot leak), reduced once (pyramid_reduce.glsl).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "ar_common.glsl"

layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uCurvature;  // (k1, k2, depth, m)
layout(set = 0, binding = 1, rgba32f) uniform readonly image2D uNormal;     // (n.x, n.y, n.z, m)
layout(push_constant) uniform Push {
  float kOverAlpha;  // K/α
  int padOut;        // the margin of level 1
} pc;

void arFetch(ivec2 q, out vec4 f, out float g) {
  const vec4 c = imageLoad(uCurvature, q);
  const vec4 n = imageLoad(uNormal, q);
  f = arCovered(c.w) ? vec4(arScaling(c.x, pc.kOverAlpha), arScaling(c.y, pc.kOverAlpha), 1.0, 0.0) : vec4(0.0);
  f.w = arCovered(n.w) ? n.x : 0.0;
  g = arCovered(n.w) ? n.y : 0.0;
}

#include "pyramid_reduce.glsl"

void main() { arReduce(imageSize(uCurvature), 0, pc.padOut, 1); }
