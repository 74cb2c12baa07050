#version 460
// LOD blend of two-channel levels (S, k1s/k2s); see lod_blend.glsl.
#extension GL_GOOGLE_include_directive : require
#define AR_LEVEL_FORMAT rg32f
#include "lod_blend.glsl"
