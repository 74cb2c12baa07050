#version 460
// DescriptorV of one scale; see descriptor_vertical.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "descriptor_vertical.glsl"
