// The LOD blend's tile mask (lod_scale_tiles.comp) as the descriptor kernels of one level read
// it: with the blend on, the kernels of level j skip every output that no blend reads, which
// leaves those pixels of the level's images unwritten. The including kernel declares the mask
// image uTiles (r32f) before including this with AR_LOD_TILES defined.
#ifndef AR_LOD_TILES_GLSL
#define AR_LOD_TILES_GLSL

// Tile edge in pixels: the descriptor kernels' block (AR_BLOCK = 8) and workgroup edge, so
// that a vertical block of outputs lies in one tile and a horizontal one in one tile column.
#define AR_LOD_TILE 8

// Whether a tile's mask (the stored float as uint) holds `level`.
bool arMaskHasLevel(uint bits, int level) { return ((bits >> uint(level)) & 1u) != 0u; }

#ifdef AR_LOD_TILES
bool arTileNeedsLevel(ivec2 tile, int level) { return arMaskHasLevel(uint(imageLoad(uTiles, tile).x), level); }
#endif

#endif
