#version 450
// Multi-scale normals for exaggerated shading: up to 6 levels per pass, same geometry and
// position math as gbuffer.vert, so visibility matches the G-buffer exactly.
layout(push_constant) uniform Push { mat4 view; mat4 projection; } pc;
layout(constant_id = 0) const int kLevels = 6;
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inLevel[6];
layout(location = 0) out vec3 vLevel[6];
// Identical position math in gbuffer.vert and normal_levels.vert gives identical coverage
// (checked by the G-buffer tests); `invariant` is avoided because Mesa warns about it.
void main() {
  vec4 p = pc.view * vec4(inPosition, 1.0);
  for (int i = 0; i < kLevels; ++i) vLevel[i] = mat3(pc.view) * inLevel[i];
  gl_Position = pc.projection * p;
}
