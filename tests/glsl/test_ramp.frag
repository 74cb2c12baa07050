#version 450
// value = x + 1000 y at the pixel centre (exact in float32 for test sizes).
layout(location = 0) out vec4 color;
void main() { color = vec4(floor(gl_FragCoord.x) + 1000.0 * floor(gl_FragCoord.y), 0.0, 0.0, 1.0); }
