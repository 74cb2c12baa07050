#include "engine/image/image.hpp"

#include <cassert>

namespace ar {

Image Image::filled(uint32_t width, uint32_t height, uint32_t channels, float fill) {
  Image img;
  img.width = width;
  img.height = height;
  img.channels = channels;
  img.pixels.assign(img.sampleCount(), fill);
  return img;
}

bool Image::valid() const {
  return width > 0 && height > 0 && channels > 0 && pixels.size() == sampleCount();
}

float& Image::at(uint32_t x, uint32_t y, uint32_t c) {
  assert(x < width && y < height && c < channels);
  return pixels[(static_cast<std::size_t>(y) * width + x) * channels + c];
}

float Image::at(uint32_t x, uint32_t y, uint32_t c) const {
  assert(x < width && y < height && c < channels);
  return pixels[(static_cast<std::size_t>(y) * width + x) * channels + c];
}

} // namespace ar
