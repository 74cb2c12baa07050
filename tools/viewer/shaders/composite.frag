#version 450
// ar-view's display of one module output: a style's colours as they are, or an intermediate
// channel mapped to colours (signed: blue - white - red; unsigned: black - white; S: R, G).
layout(set = 0, binding = 0) uniform sampler2D image;
layout(push_constant) uniform Push {
  int mode;       // 0 colour, 1 signed scalar, 2 unsigned scalar, 3 two-vector in [-range, range]
  int channel;    // 0..3
  float range;    // the value shown at full saturation
  int coverage;   // 1: alpha holds coverage m; uncovered pixels show the background
  vec4 background;
} pc;
layout(location = 0) out vec4 outColor;

void main() {
  ivec2 size = textureSize(image, 0);
  ivec2 p = ivec2(gl_FragCoord.xy);
  if (p.x >= size.x || p.y >= size.y) { outColor = pc.background; return; }
  vec4 t = texelFetch(image, p, 0);
  vec3 c;
  if (pc.mode == 0) {
    c = t.rgb;
  } else if (pc.mode == 1) {
    float v = clamp(t[pc.channel] / pc.range, -1.0, 1.0);
    c = v >= 0.0 ? mix(vec3(1.0), vec3(0.85, 0.1, 0.05), v) : mix(vec3(1.0), vec3(0.05, 0.2, 0.85), -v);
  } else if (pc.mode == 2) {
    c = vec3(clamp(t[pc.channel] / pc.range, 0.0, 1.0));
  } else {
    c = vec3(clamp(0.5 + 0.5 * t.xy / pc.range, 0.0, 1.0), 0.5);
  }
  if (pc.coverage == 1 && t.a < 0.5) c = pc.background.rgb;
  if (any(isnan(c))) c = vec3(1.0, 0.0, 1.0);  // never silently: magenta marks a NaN
  outColor = vec4(c, 1.0);
}
