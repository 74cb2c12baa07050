#version 460
// σ(p) and the blend's choice for every mode, the map included; see lod_sigma.glsl.
#extension GL_GOOGLE_include_directive : require
#define AR_SIGMA_MAP
#define AR_LOD_CHOICE
#include "lod_sigma.glsl"
