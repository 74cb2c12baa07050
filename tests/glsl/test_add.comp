#version 450
// dst = a + b (test kernel for render graph chains).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, r32f) uniform readonly image2D a;
layout(set = 0, binding = 1, r32f) uniform readonly image2D b;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D dst;
void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(dst)))) return;
  imageStore(dst, p, vec4(imageLoad(a, p).x + imageLoad(b, p).x));
}
