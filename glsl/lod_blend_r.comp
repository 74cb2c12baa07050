#version 460
// LOD blend of one-channel levels (lambda, L); see lod_blend.glsl.
#extension GL_GOOGLE_include_directive : require
#define AR_LEVEL_FORMAT r32f
#include "lod_blend.glsl"
