#pragma once
/// @file image.hpp
/// A CPU image of linear float samples: the common currency of texture loading (ARMs, X-Toon
/// maps, σ maps) and of every image the module writes.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ar {

/// A 2-D image of `channels` interleaved float samples per pixel.
///
/// Row 0 is the TOP row (SPEC section 0 image space), pixels are stored row by row, left to
/// right, channels interleaved: sample (x, y, c) lives at `pixels[(y·width + x)·channels + c]`.
/// Values are whatever the producer stored: for textures loaded from PNG they are the stored
/// code values normalized to [0, 1] (no transfer function is undone, see image_io.hpp).
/// Channel meaning by count: 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA.
struct Image {
  uint32_t width = 0;
  uint32_t height = 0;
  uint32_t channels = 0;
  std::vector<float> pixels;

  /// An image of the given shape with every sample set to `fill`.
  static Image filled(uint32_t width, uint32_t height, uint32_t channels, float fill = 0.0f);

  /// True when the shape is non-empty and `pixels` holds exactly width·height·channels samples.
  bool valid() const;

  /// Number of samples, width·height·channels.
  std::size_t sampleCount() const {
    return static_cast<std::size_t>(width) * height * channels;
  }

  /// Sample (x, y, c); no bounds check beyond a debug assertion.
  float& at(uint32_t x, uint32_t y, uint32_t c = 0);
  /// Sample (x, y, c); no bounds check beyond a debug assertion.
  float at(uint32_t x, uint32_t y, uint32_t c = 0) const;
};

} // namespace ar
