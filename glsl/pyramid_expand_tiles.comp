#version 460
// PyramidExpand of one LOD level, skipping what the LOD blend does not read (tile mask); see
// pyramid_expand.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#define AR_LOD_TILES
#include "pyramid_expand.glsl"
