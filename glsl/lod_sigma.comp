#version 460
// σ(p) for the uniform, depth and focus modes; see lod_sigma.glsl.
#extension GL_GOOGLE_include_directive : require
#include "lod_sigma.glsl"
