// Which block of outputs an invocation of a square workgroup computes.
//
// arTransposedInvocation() is gl_GlobalInvocationID.xy with the invocation's place in its
// workgroup transposed: the workgroup covers the same outputs, its invocation (i, j) taking
// those gl_GlobalInvocationID gives invocation (j, i). Lavapipe runs invocations i = 0..7 of a
// row as one 8-lane vector and executes its image stores lane by lane; with the lanes on
// adjacent blocks along x a store instruction writes neighbouring texels, which measured up to
// twice as slow as with the lanes on blocks of different rows (1080p, minima of 11 frames:
// PyramidV's stores alone 4.0 → 1.8 ms at level 2, the pass 10.7 → 6.0 ms at level 1; the
// reductions, expansions and LOD blends 10–25% faster). On a GPU a 32-lane warp then covers
// 4 blocks × 8 rows instead of 8 × 4: for the RGBA32F, RG32F and block-strided texels of the
// kernels that use it about the same number of 32-byte sectors per instruction.
// It declares the 8 × 8 workgroup it assumes (a kernel declaring another size fails to compile;
// gl_WorkGroupSize read before a kernel's own declaration would be 1 × 1).
#ifndef AR_INVOCATION_GLSL
#define AR_INVOCATION_GLSL

layout(local_size_x = 8, local_size_y = 8) in;

ivec2 arTransposedInvocation() {
  return ivec2(gl_WorkGroupID.xy * 8u + gl_LocalInvocationID.yx);
}

#endif
