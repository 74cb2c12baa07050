#pragma once
/// @file image_io.hpp
/// Reading textures (PNG, OpenEXR) into ar::Image and writing PNG outputs.
///
/// Transfer functions: PNG samples are loaded as their STORED code values divided by the
/// maximum code (255 or 65535). No sRGB or gAMA decoding is applied, ever: an Apparent Relief
/// Map holds relief values (data, not colour) and an X-Toon texture is used the same way, so a
/// texel stored as 32768/65535 reads back as 0.500008 whatever chunks the file carries. EXR
/// samples are taken as they are (float, linear by convention). On output `srgbEncode`
/// selects whether colour channels are encoded with the IEC 61966-2-1 curve first (for
/// display images) or written as data (for textures, relief, masks); alpha is never encoded.
///
/// Every write is atomic (see atomic_write.hpp): a failed write leaves neither a partial
/// destination nor a temporary file.

#include <string>

#include "engine/core/result.hpp"
#include "engine/image/image.hpp"

namespace ar {

/// Loads a PNG or OpenEXR image, detected by the file's signature (not its extension).
///
/// PNG: 1, 2, 4, 8 or 16 bit; gray, gray + alpha, RGB, RGBA or palette (palette and tRNS are
/// expanded to RGB / RGBA, low bit depths to 8 bit); values in [0, 1]; interlaced files are
/// de-interlaced. EXR (OpenEXR 3.1, scanline or tiled, any compression): the channels `R`,
/// `G`, `B` (missing ones of the three read as 0 when at least G or B exists), else `R`
/// alone, else `Y`; plus `A` when present. Result channel count 1 (gray), 2 (gray + alpha),
/// 3 (RGB) or 4 (RGBA); row 0 is the top row of the data window.
///
/// Errors: FileNotFound (missing or unreadable path), ParseError (empty, truncated or corrupt
/// file, neither PNG nor EXR, EXR without any R/G/B/Y channel), OutOfMemory (a header
/// announcing more than 2^28 samples).
Result<Image> loadImage(const std::string& path);

/// Size limits a caller puts on an image before it is decoded.
struct ImageLimits {
  uint32_t maxSide = 0;           ///< largest width or height allowed; 0 = no per-side limit
  const char* what = "image";     ///< what the image is, for the message ("ARM")
};

/// As loadImage, but the header (PNG IHDR, EXR dataWindow) is read first and an image
/// wider or taller than `limits.maxSide` is refused before any pixel is decoded or
/// allocated: InvalidArgument naming the file, its size and the limit.
Result<Image> loadImage(const std::string& path, const ImageLimits& limits);

/// Writes `image` (1–4 channels, values clamped to [0, 1]) as a 16-bit PNG of the matching
/// colour type. With `srgbEncode` the colour channels (not alpha) are passed through
/// ar::srgbEncode before quantization. Quantization rounds to nearest: the reloaded value of
/// a sample v in [0, 1] differs from it by at most 0.5/65535.
/// `zlibLevel` 0 (store) to 9 (smallest), −1 = zlib's default (6); the data are the same. Level 1
/// is the module's own deflate (run matches, the Sub filter: the fastest, files about as small as
/// zlib's level 1); the others are libpng's with zlib.
/// Errors: InvalidArgument (bad shape or level), IoError (folder missing or unwritable, disk full).
Result<void> writePng16(const std::string& path, const Image& image, bool srgbEncode, int zlibLevel = -1);

/// As writePng16, 8 bits per sample (error at most 0.5/255).
Result<void> writePng8(const std::string& path, const Image& image, bool srgbEncode, int zlibLevel = -1);

/// The sRGB encoding curve of IEC 61966-2-1 applied to a linear value: 12.92·x below
/// 0.0031308, 1.055·x^(1/2.4) − 0.055 above; input clamped to [0, 1].
float srgbEncode(float linear);

/// The inverse of srgbEncode (provided for viewers and tests; never applied on load).
float srgbDecode(float encoded);

} // namespace ar
