#version 450
layout(constant_id = 0) const int kLevels = 6;
layout(location = 0) in vec3 vLevel[6];
layout(location = 0) out vec4 outLevel[6];  // (n_i.xyz, m)
void main() {
  for (int i = 0; i < kLevels; ++i) {
    float len = length(vLevel[i]);
    vec3 n = len > 1e-20 ? vLevel[i] / len : vec3(0.0, 0.0, 1.0);
    outLevel[i] = vec4(gl_FrontFacing ? n : -n, 1.0);
  }
}
