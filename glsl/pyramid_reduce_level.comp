#version 460
// PyramidReducePass, level l → l + 1 (pyramid_reduce.glsl) of the five filter inputs.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require

layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uFinerF;  // (m·k̂1, m·k̂2, m, m·n.x)
layout(set = 0, binding = 1, r32f) uniform readonly image2D uFinerG;     // m·n.y
layout(push_constant) uniform Push {
  int padIn;   // the finer level's margin
  int padOut;  // this level's
  int level;   // this level's number l (the finer one is l − 1)
} pc;

void arFetch(ivec2 q, out vec4 f, out float g) {
  f = imageLoad(uFinerF, q);
  g = imageLoad(uFinerG, q).x;
}

#include "pyramid_reduce.glsl"

void main() { arReduce(imageSize(uFinerF), pc.padIn, pc.padOut, pc.level); }
