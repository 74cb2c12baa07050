#version 450
// ar-view's animated G-buffer raster: the deformer's vertex stream (position, recomputed unit
// normal, k1, k2; 32 bytes per vertex) drawn with the host's camera.
layout(push_constant) uniform Push { mat4 view; mat4 projection; } pc;
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inCurvature;
layout(location = 0) out vec3 vNormal;
layout(location = 1) out vec2 vCurvature;
layout(location = 2) out float vDepth;
void main() {
  vec4 p = pc.view * vec4(inPosition, 1.0);
  vNormal = mat3(pc.view) * inNormal;  // the view matrix is rigid (ArCamera)
  vCurvature = inCurvature;
  vDepth = -p.z;
  gl_Position = pc.projection * p;
}
