#version 460
// σ(p) for every mode, the map included; see lod_sigma.glsl.
#extension GL_GOOGLE_include_directive : require
#define AR_SIGMA_MAP
#include "lod_sigma.glsl"
