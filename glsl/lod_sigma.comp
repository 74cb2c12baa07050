#version 460
// σ(p) alone, for a graph without the LOD blend (σ is still exportable); see lod_sigma.glsl.
#extension GL_GOOGLE_include_directive : require
#include "lod_sigma.glsl"
