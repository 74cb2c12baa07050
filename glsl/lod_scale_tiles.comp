#version 460
// LodScaleTiles: lod_scale_tiles.glsl.
#extension GL_GOOGLE_include_directive : require
#include "lod_scale_tiles.glsl"

void main() { arScaleTiles(); }
