#version 460
// DescriptorH of one scale, skipping what the LOD blend does not read (tile mask); see descriptor_horizontal.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_LOD_TILES
#include "descriptor_horizontal.glsl"
