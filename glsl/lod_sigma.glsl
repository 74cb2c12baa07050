// Body of the per-pixel target scale σ(p) of the LOD blend (SPEC section 8). Output R32F.
// The map variant (AR_SIGMA_MAP defined) reads the user image at binding 1; the other has no
// binding 1 at all, so that nothing pretends to read an image that is not there.
// mode 1 uniform: σ; 2 depth: σ_near + (σ_far − σ_near)·smoothstep(z_near, z_far, z) with a
// non-finite depth read as far; 3 focus: σ_min + (σ_max − σ_min)·smoothstep(0, r, |p − f|);
// 4 map: the user image.

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D uCurvature;  // (k1, k2, depth, m)
#ifdef AR_SIGMA_MAP
layout(set = 0, binding = 1, r32f) uniform readonly image2D uMap;
#endif
layout(set = 0, binding = 2, r32f) uniform writeonly image2D uSigma;
layout(push_constant) uniform Push {
  int mode;
  float sigma;
  float depthNear, depthFar, sigmaNear, sigmaFar;
  float focusX, focusY, focusRadius;
  float sigmaMin, sigmaMax;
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
  imageStore(uSigma, p, vec4(s));
}
