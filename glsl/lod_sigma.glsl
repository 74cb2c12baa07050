// σ(p), the per-pixel target scale of the LOD blend (SPEC section 8), and the blend's choice
// (j, t) at a pixel, for the kernels that need them: LodSigma (lod_sigma.comp, which stores σ),
// LodScaleTiles and the blends, which compute them where they use them instead of reading a
// stored copy (a full-resolution image store costs on lavapipe about what this arithmetic does).
// Bindings 0 (the curvature image, for its depth) and 1 (the user's σ map, AR_SIGMA_MAP
// variants only: the others have no binding 1, so that nothing pretends to read an image that
// is not there), and the push constants of LodBlendPass.
// Modes: 1 uniform: σ; 2 depth: σ_near + (σ_far − σ_near)·smoothstep(z_near, z_far, z) with a
// non-finite depth read as far; 3 focus: σ_min + (σ_max − σ_min)·smoothstep(0, r, |p − f|);
// 4 map: the user image.
// The choice: σ clamped to [σ_0, σ_{M−1}], the largest j ≤ M − 2 with σ_j ≤ σ and
// t = log(σ/σ_j)/log(σ_{j+1}/σ_j). In uniform mode it is the host's (j, t) from the push
// constants, the same value in every kernel by construction. The ends are exact: where the
// smoothstep of the depth and focus modes saturates, σ is σ_far (σ_max) itself, and σ at or
// beyond the last scale is (M − 2, 1), at or below the first (0, 0), without a log whose last
// bit could differ from the host's log σ_j: so beyond the focus radius only the last level is
// read, which lodLevelRegion() relies on.
#ifndef AR_LOD_SIGMA_GLSL
#define AR_LOD_SIGMA_GLSL

layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uCurvature;  // (k1, k2, depth, m)
#ifdef AR_SIGMA_MAP
layout(set = 0, binding = 1, r32f) uniform readonly image2D uMap;
#endif
layout(constant_id = 0) const int AR_LEVELS = 4;  // M, 2..8
layout(push_constant) uniform Push {
  int mode;
  float sigma;
  float depthNear, depthFar, sigmaNear, sigmaFar;
  float focusX, focusY, focusRadius;
  float sigmaMin, sigmaMax;
  float uniformJ, uniformT;  // the choice in uniform mode
  float firstScale, lastScale;  // σ_0, σ_{M−1}
  float logScale[8];         // log σ_j
} pc;

// a + (b − a)·w, exactly b where w = 1.
float arSaturating(float a, float b, float w) { return w >= 1.0 ? b : a + (b - a) * w; }

// Focus mode: σ at distance `dist` from the focus point (grows with the distance).
float arFocusSigma(float dist) { return arSaturating(pc.sigmaMin, pc.sigmaMax, smoothstep(0.0, pc.focusRadius, dist)); }

float arTargetSigma(ivec2 p) {
  float s = pc.sigma;
  if (pc.mode == 2) {
    float z = imageLoad(uCurvature, p).z;
    z = (isnan(z) || isinf(z)) ? pc.depthFar : z;
    s = arSaturating(pc.sigmaNear, pc.sigmaFar, smoothstep(pc.depthNear, pc.depthFar, z));
  } else if (pc.mode == 3) {
    s = arFocusSigma(length(vec2(p) - vec2(pc.focusX, pc.focusY)));
  }
#ifdef AR_SIGMA_MAP
  if (pc.mode == 4) s = imageLoad(uMap, p).x;
#endif
  return s;
}

// (j, t) for σ = s.
vec2 arLodChoiceOfSigma(float s) {
  if (s >= pc.lastScale) return vec2(float(AR_LEVELS - 2), 1.0);
  if (s <= pc.firstScale) return vec2(0.0);
  const float ls = clamp(log(s), pc.logScale[0], pc.logScale[AR_LEVELS - 1]);
  int j = 0;
  for (int k = 1; k + 1 < AR_LEVELS; ++k) j = (pc.logScale[k] <= ls) ? k : j;
  const float t = clamp((ls - pc.logScale[j]) / (pc.logScale[j + 1] - pc.logScale[j]), 0.0, 1.0);
  return vec2(float(j), t);
}

// The blend's choice at pixel p.
vec2 arLodChoice(ivec2 p) {
  if (pc.mode == 1) return vec2(pc.uniformJ, pc.uniformT);
  return arLodChoiceOfSigma(arTargetSigma(p));
}

#endif
