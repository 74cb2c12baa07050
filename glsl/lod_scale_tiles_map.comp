#version 460
// LodScaleTiles, the σ-map variant: lod_scale_tiles.glsl.
#extension GL_GOOGLE_include_directive : require
#define AR_SIGMA_MAP
#include "lod_scale_tiles.glsl"

void main() { arScaleTiles(); }
