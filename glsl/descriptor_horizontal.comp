#version 460
// DescriptorH of one scale; see descriptor_horizontal.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "descriptor_horizontal.glsl"
