#pragma once
/// @file exr_writer.hpp
/// One multi-channel float32 OpenEXR frame: the exchange format of SPEC section 11 (channels
/// `N.X`, `S.Y`, `cel.R`, ...; header attributes `ar.sigma`, ..., view/projection matrices,
/// version), and a reader returning everything back for tests and tools.

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "engine/core/result.hpp"

namespace ar {

/// One named float plane of width·height samples, row 0 = top row.
struct ExrChannel {
  std::string name;
  std::vector<float> data;
};

/// Value of a header attribute. Stored in the file as the OpenEXR types `string`, `float`,
/// `int`, `v3f` and `m44f`. A glm::mat4 `m` (column-major, m[c][r]) is stored as the Imath
/// M44f `x` with x[i][j] = m[i][j]: the same 16 floats in the same order, which for Imath's
/// row-vector convention is the same transform (translation in x[3][0..2]).
using ExrAttributeValue = std::variant<std::string, float, int, glm::vec3, glm::mat4>;

/// A named header attribute.
struct ExrAttribute {
  std::string name;
  ExrAttributeValue value;
};

/// The lossless OpenEXR compressions a frame may be written with (the lossy PXR24, B44 and
/// DWA would change the float32 data of the exchange format).
enum class ExrCompression : uint8_t { None, Rle, Zips, Zip, Piz };

/// "none", "rle", "zips", "zip", "piz"; InvalidArgument naming the choices otherwise.
Result<ExrCompression> parseExrCompression(std::string_view name);
const char* exrCompressionName(ExrCompression c);

/// Threads that compress the chunks of a frame in parallel: for ZIP and ZIPS the module's own
/// (exr_zip_chunk.hpp; 0 and 1 = the calling thread alone), for the other compressions OpenEXR's
/// global pool (0 = the calling thread alone). Process-wide. The file does not depend on the count.
void setExrWriterThreads(int threads);

/// A whole frame: shape, channels and header attributes.
struct ExrFrame {
  uint32_t width = 0;
  uint32_t height = 0;
  ExrCompression compression = ExrCompression::Zip;  ///< on write; on read, the file's (if lossless)
  int zipLevel = -1;  ///< on write, zip/zips: deflate level 1 (fastest: the module's RunDeflater) to 9
                      ///< (2–9: libdeflate's), −1 = 6 (zlib's default)
  std::vector<ExrChannel> channels;     ///< on read: in the file's order (OpenEXR sorts by name)
  std::vector<ExrAttribute> attributes; ///< on read: every attribute of the five types above,
                                        ///< including standard ones (e.g. pixelAspectRatio)

  /// The channel of that name, or nullptr.
  const ExrChannel* channel(std::string_view name) const;
  /// The attribute of that name, or nullptr.
  const ExrAttribute* attribute(std::string_view name) const;
};

/// Writes `frame` as a scanline OpenEXR file, every channel FLOAT (32 bit), `frame.compression`
/// (lossless; ZIP by default), data window (0,0)–(width−1,height−1). Atomic (atomic_write.hpp).
/// ZIP and ZIPS: OpenEXR's core library writes the container and the chunks are deflated with
/// libdeflate (the standard format; the files also carry the standard `type` attribute,
/// "scanlineimage"); the other compressions go through OpenEXR's C++ writer.
/// Errors: InvalidArgument (empty shape, a channel of the wrong size, an empty, duplicate or
/// reserved name — `channels`, `compression`, `dataWindow`, `displayWindow`, `lineOrder`,
/// `pixelAspectRatio`, `screenWindowCenter`, `screenWindowWidth`, `tiles`, `type`, `name`,
/// `version`, `chunkCount` — or no channel at all), IoError (unwritable destination).
Result<void> writeExrFrame(const std::string& path, const ExrFrame& frame);

/// Reads every channel of an OpenEXR file (converted to float) and every header attribute of
/// type string, float, int, v3f or m44f. Errors: FileNotFound, ParseError.
Result<ExrFrame> readExrFrame(const std::string& path);

} // namespace ar
