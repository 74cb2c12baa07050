#version 450
// G-buffer raster (SPEC.md section 2): camera-space normal, raw curvatures, linear depth.
// Model transforms are baked into positions at import, so the view matrix is rigid and its
// upper 3x3 is the normal matrix.
layout(push_constant) uniform Push { mat4 view; mat4 projection; } pc;
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inCurvature;
layout(location = 0) out vec3 vNormal;
layout(location = 1) out vec2 vCurvature;
layout(location = 2) out float vDepth;
// Identical position math in gbuffer.vert and normal_levels.vert gives identical coverage
// (checked by the G-buffer tests); `invariant` is avoided because Mesa warns about it.
void main() {
  vec4 p = pc.view * vec4(inPosition, 1.0);
  vNormal = mat3(pc.view) * inNormal;
  vCurvature = inCurvature;
  vDepth = -p.z;
  gl_Position = pc.projection * p;
}
