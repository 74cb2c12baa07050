// Body of the per-pixel target scale σ(p) of the LOD blend (SPEC section 8). Output R32F.
// The map variant (AR_SIGMA_MAP defined) reads the user image at binding 1; the other has no
// binding 1 at all, so that nothing pretends to read an image that is not there.
// mode 1 uniform: σ; 2 depth: σ_near + (σ_far − σ_near)·smoothstep(z_near, z_far, z) with a
// non-finite depth read as far; 3 focus: σ_min + (σ_max − σ_min)·smoothstep(0, r, |p − f|);
// 4 map: the user image.
// With AR_LOD_CHOICE defined (every variant used with the LOD blend on) it also writes the
// blend's choice at binding 3, RG32F (j, t): σ clamped to [σ_0, σ_{M−1}], the largest
// j ≤ M − 2 with σ_j ≤ σ and t = log(σ/σ_j)/log(σ_{j+1}/σ_j). Computed once here and read by
// the blends and by the tile mask (lod_scale_tiles.comp), so that the levels a blend reads
// are exactly the levels the mask asks for.

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uCurvature;  // (k1, k2, depth, m)
#ifdef AR_SIGMA_MAP
layout(set = 0, binding = 1, r32f) uniform readonly image2D uMap;
#endif
layout(set = 0, binding = 2, r32f) uniform writeonly image2D uSigma;
#ifdef AR_LOD_CHOICE
layout(set = 0, binding = 3, rg32f) uniform writeonly image2D uChoice;
layout(constant_id = 0) const int AR_LEVELS = 4;  // M, 2..8
// False in the lean variant (nothing consumes σ(p) itself, only the choice).
layout(constant_id = 1) const bool AR_STORE_SIGMA = true;
#endif
layout(push_constant) uniform Push {
  int mode;
  float sigma;
  float depthNear, depthFar, sigmaNear, sigmaFar;
  float focusX, focusY, focusRadius;
  float sigmaMin, sigmaMax;
  float logScale[8];  // log σ_j (AR_LOD_CHOICE only)
} pc;

void main() {
  const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(uSigma)))) return;
  float s = pc.sigma;
  if (pc.mode == 2) {
    float z = imageLoad(uCurvature, p).z;
    z = (isnan(z) || isinf(z)) ? pc.depthFar : z;
    s = pc.sigmaNear + (pc.sigmaFar - pc.sigmaNear) * smoothstep(pc.depthNear, pc.depthFar, z);
  } else if (pc.mode == 3) {
    const float dist = length(vec2(p) - vec2(pc.focusX, pc.focusY));
    s = pc.sigmaMin + (pc.sigmaMax - pc.sigmaMin) * smoothstep(0.0, pc.focusRadius, dist);
  }
#ifdef AR_SIGMA_MAP
  if (pc.mode == 4) s = imageLoad(uMap, p).x;
#endif
#ifdef AR_LOD_CHOICE
  if (AR_STORE_SIGMA) imageStore(uSigma, p, vec4(s));
#else
  imageStore(uSigma, p, vec4(s));
#endif
#ifdef AR_LOD_CHOICE
  const float ls = clamp(log(s), pc.logScale[0], pc.logScale[AR_LEVELS - 1]);
  int j = 0;
  for (int k = 1; k + 1 < AR_LEVELS; ++k) j = (pc.logScale[k] <= ls) ? k : j;
  const float t = clamp((ls - pc.logScale[j]) / (pc.logScale[j + 1] - pc.logScale[j]), 0.0, 1.0);
  imageStore(uChoice, p, vec4(float(j), t, 0.0, 0.0));
#endif
}
