// Body of the LOD blend kernels (SPEC section 8): with σ clamped to [σ_0, σ_{M−1}], the largest
// j ≤ M − 2 with σ_j ≤ σ and t = log(σ/σ_j)/log(σ_{j+1}/σ_j), out = (1 − t)·v_j + t·v_{j+1}.
// Only the two levels with a non-zero weight are loaded. The including kernel defines
// AR_LEVEL_FORMAT (the storage format of the levels and of the output).

layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 0) const int AR_LEVELS = 4;  // M, 2..8; unused bindings repeat the last level
layout(set = 0, binding = 0, r32f) uniform readonly image2D uSigma;
layout(set = 0, binding = 1, AR_LEVEL_FORMAT) uniform readonly image2D uLevel0;
layout(set = 0, binding = 2, AR_LEVEL_FORMAT) uniform readonly image2D uLevel1;
layout(set = 0, binding = 3, AR_LEVEL_FORMAT) uniform readonly image2D uLevel2;
layout(set = 0, binding = 4, AR_LEVEL_FORMAT) uniform readonly image2D uLevel3;
layout(set = 0, binding = 5, AR_LEVEL_FORMAT) uniform readonly image2D uLevel4;
layout(set = 0, binding = 6, AR_LEVEL_FORMAT) uniform readonly image2D uLevel5;
layout(set = 0, binding = 7, AR_LEVEL_FORMAT) uniform readonly image2D uLevel6;
layout(set = 0, binding = 8, AR_LEVEL_FORMAT) uniform readonly image2D uLevel7;
layout(set = 0, binding = 9, AR_LEVEL_FORMAT) uniform writeonly image2D uOut;
layout(push_constant) uniform Push { float logScale[8]; } pc;  // log σ_j

vec4 arLevel(int j, ivec2 p) {
  switch (j) {
    case 0: return imageLoad(uLevel0, p);
    case 1: return imageLoad(uLevel1, p);
    case 2: return imageLoad(uLevel2, p);
    case 3: return imageLoad(uLevel3, p);
    case 4: return imageLoad(uLevel4, p);
    case 5: return imageLoad(uLevel5, p);
    case 6: return imageLoad(uLevel6, p);
    default: return imageLoad(uLevel7, p);
  }
}

void main() {
  const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(uOut)))) return;
  const float ls = clamp(log(imageLoad(uSigma, p).x), pc.logScale[0], pc.logScale[AR_LEVELS - 1]);
  int j = 0;
  for (int k = 1; k + 1 < AR_LEVELS; ++k) j = (pc.logScale[k] <= ls) ? k : j;
  const float t = clamp((ls - pc.logScale[j]) / (pc.logScale[j + 1] - pc.logScale[j]), 0.0, 1.0);
  vec4 v = arLevel(j, p) * (1.0 - t);
  if (t > 0.0) v += arLevel(j + 1, p) * t;
  imageStore(uOut, p, v);
}
