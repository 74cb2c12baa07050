#version 460
// PyramidExpand of one scale; see pyramid_expand.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "pyramid_expand.glsl"
