#version 450
// Back faces (decided by the triangle, never by the interpolated normal): n is flipped and
// (k1, k2) -> (-k2, -k1), so convexity is as the viewer sees it and k1 >= k2 still holds.
layout(location = 0) in vec3 vNormal;
layout(location = 1) in vec2 vCurvature;
layout(location = 2) in float vDepth;
layout(location = 0) out vec4 outNormal;     // (n.x, n.y, n.z, m)
layout(location = 1) out vec4 outCurvature;  // (k1, k2, depth, m)
void main() {
  float len = length(vNormal);
  vec3 n = len > 1e-20 ? vNormal / len : vec3(0.0, 0.0, 1.0);
  vec2 k = vCurvature;
  if (!gl_FrontFacing) {
    n = -n;
    k = vec2(-k.y, -k.x);
  }
  outNormal = vec4(n, 1.0);
  outCurvature = vec4(k, vDepth, 1.0);
}
