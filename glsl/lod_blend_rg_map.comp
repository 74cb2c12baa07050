#version 460
// LodBlend, the σ-map variant of lod_blend_rg.comp.
#extension GL_GOOGLE_include_directive : require
#define AR_SIGMA_MAP
#define AR_LEVEL_FORMAT rg32f
#include "lod_blend.glsl"
