#version 460
// LodBlend of S in place into the last level's image; see lod_blend.glsl.
#extension GL_GOOGLE_include_directive : require
#define AR_IN_PLACE
#define AR_LEVEL_FORMAT rg32f
#include "lod_blend.glsl"
