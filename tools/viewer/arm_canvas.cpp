#include "tools/viewer/arm_canvas.hpp"

#include <algorithm>
#include <cmath>

#include "engine/image/image.hpp"
#include "engine/image/image_io.hpp"
#include "engine/styles/textures.hpp"

namespace arview {
namespace {

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

} // namespace

ar::Result<ArmCanvas> ArmCanvas::load(const std::string& nameOrPath) {
  auto img = ar::loadArm(nameOrPath);
  if (!img) return img.error();
  ArmCanvas c;
  c.width_ = img->width;
  c.height_ = img->height;
  c.channels_ = img->channels;
  c.pixels_ = std::move(img->pixels);
  return c;
}

ar::Result<ArmCanvas> ArmCanvas::blank(uint32_t width, uint32_t height, uint32_t channels, float fill) {
  if (width < 2 || height < 2 || width > 8192 || height > 8192 || channels < 1 || channels > 4 || !std::isfinite(fill))
    return ar::makeError(ar::ErrorCode::InvalidArgument,
                         "ArmCanvas::blank: " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                             std::to_string(channels) + " is not 2..8192 per side with 1-4 channels and a finite fill");
  ArmCanvas c;
  c.width_ = width;
  c.height_ = height;
  c.channels_ = channels;
  c.pixels_.assign(static_cast<size_t>(width) * height * channels, std::clamp(fill, 0.0f, 1.0f));
  return c;
}

float ArmCanvas::relief(double u, double v) const {
  if (pixels_.empty()) return 0.0f;
  const double x = u * width_ - 0.5, y = v * height_ - 0.5;
  const double fx0 = std::floor(x), fy0 = std::floor(y);
  const double tx = x - fx0, ty = y - fy0;
  auto clampi = [](double i, uint32_t n) {
    return static_cast<uint32_t>(std::clamp(i, 0.0, static_cast<double>(n - 1)));
  };
  const uint32_t x0 = clampi(fx0, width_), x1 = clampi(fx0 + 1.0, width_);
  const uint32_t y0 = clampi(fy0, height_), y1 = clampi(fy0 + 1.0, height_);
  auto at = [&](uint32_t i, uint32_t j) -> double {
    return pixels_[(static_cast<size_t>(j) * width_ + i) * channels_];
  };
  const double top = at(x0, y0) + tx * (at(x1, y0) - at(x0, y0));
  const double bottom = at(x0, y1) + tx * (at(x1, y1) - at(x0, y1));
  return static_cast<float>(top + ty * (bottom - top));
}

void ArmCanvas::descriptorToUv(float sx, float sy, double& u, double& v) {
  u = (static_cast<double>(sx) + 1.0) / 2.0;
  v = (1.0 - static_cast<double>(sy)) / 2.0;
}

void ArmCanvas::beginStroke() {
  if (inStroke_) endStroke();
  inStroke_ = true;
  hasLast_ = false;
  strokeChanged_ = false;
  base_ = pixels_;
  weight_.assign(static_cast<size_t>(width_) * height_, 0.0f);
  touched_.clear();
}

void ArmCanvas::stamp(double cx, double cy, double radius, double inner, float value) {
  const int64_t i0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor(cx - radius - 0.5)));
  const int64_t i1 = std::min<int64_t>(width_ - 1, static_cast<int64_t>(std::ceil(cx + radius - 0.5)));
  const int64_t j0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor(cy - radius - 0.5)));
  const int64_t j1 = std::min<int64_t>(height_ - 1, static_cast<int64_t>(std::ceil(cy + radius - 0.5)));
  bool changed = false;
  for (int64_t j = j0; j <= j1; ++j)
    for (int64_t i = i0; i <= i1; ++i) {
      const double dx = (static_cast<double>(i) + 0.5) - cx, dy = (static_cast<double>(j) + 0.5) - cy;
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d >= radius) continue;
      const double w = d <= inner ? 1.0 : 1.0 - smoothstep(inner, radius, d);
      const size_t t = static_cast<size_t>(j) * width_ + static_cast<size_t>(i);
      if (!(static_cast<float>(w) > weight_[t])) continue;
      if (weight_[t] == 0.0f) touched_.push_back(static_cast<uint32_t>(t));
      weight_[t] = static_cast<float>(w);
      for (uint32_t c = 0; c < channels_; ++c) {
        const size_t k = t * channels_ + c;
        const float b = base_[k];
        const float nv = static_cast<float>(b + w * (static_cast<double>(value) - b));
        if (nv != pixels_[k]) {
          pixels_[k] = nv;
          changed = true;
        }
      }
    }
  if (changed) {
    strokeChanged_ = true;
    ++revision_;
  }
}

void ArmCanvas::strokeTo(double u, double v, const Brush& brush) {
  if (!std::isfinite(u) || !std::isfinite(v) || pixels_.empty()) return;
  if (!inStroke_) beginStroke();
  const float value = std::isfinite(brush.value) ? std::clamp(brush.value, 0.0f, 1.0f) : 0.0f;
  const double radius = std::isfinite(brush.radius) ? static_cast<double>(brush.radius) * width_ : 0.0;
  const double hardness = std::isfinite(brush.hardness) ? std::clamp(static_cast<double>(brush.hardness), 0.0, 1.0) : 0.5;
  const double x = u * width_, y = v * height_;
  if (radius <= 0.0) {
    lastX_ = x, lastY_ = y, hasLast_ = true;
    return;
  }
  const double inner = hardness * radius;
  if (!hasLast_) {
    stamp(x, y, radius, inner, value);
  } else {
    const double len = std::hypot(x - lastX_, y - lastY_);
    const double spacing = radius / 4.0;
    const int64_t n = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(len / spacing)));
    for (int64_t s = 1; s <= n; ++s) {
      const double t = static_cast<double>(s) / static_cast<double>(n);
      stamp(lastX_ + t * (x - lastX_), lastY_ + t * (y - lastY_), radius, inner, value);
    }
  }
  lastX_ = x;
  lastY_ = y;
  hasLast_ = true;
}

void ArmCanvas::endStroke() {
  if (!inStroke_) return;
  inStroke_ = false;
  Step step;
  std::sort(touched_.begin(), touched_.end());
  for (uint32_t t : touched_) {
    const size_t k = static_cast<size_t>(t) * channels_;
    if (!std::equal(pixels_.begin() + k, pixels_.begin() + k + channels_, base_.begin() + k)) {
      step.texels.push_back(t);
      step.before.insert(step.before.end(), base_.begin() + k, base_.begin() + k + channels_);
      step.after.insert(step.after.end(), pixels_.begin() + k, pixels_.begin() + k + channels_);
    }
  }
  strokeChanged_ = false;
  base_.clear();
  base_.shrink_to_fit();
  weight_.clear();
  weight_.shrink_to_fit();
  touched_.clear();
  if (step.texels.empty()) return;
  undo_.push_back(std::move(step));
  while (undo_.size() > kUndoDepth) undo_.pop_front();
  redo_.clear();
}

void ArmCanvas::apply(const Step& step, bool forward) {
  const std::vector<float>& src = forward ? step.after : step.before;
  for (size_t n = 0; n < step.texels.size(); ++n)
    std::copy_n(src.begin() + n * channels_, channels_, pixels_.begin() + static_cast<size_t>(step.texels[n]) * channels_);
  ++revision_;
}

bool ArmCanvas::undo() {
  endStroke();
  if (undo_.empty()) return false;
  apply(undo_.back(), false);
  redo_.push_back(std::move(undo_.back()));
  undo_.pop_back();
  return true;
}

bool ArmCanvas::redo() {
  endStroke();
  if (redo_.empty()) return false;
  apply(redo_.back(), true);
  undo_.push_back(std::move(redo_.back()));
  redo_.pop_back();
  return true;
}

ar::Result<void> ArmCanvas::savePng16(const std::string& path) const {
  ar::Image img;
  img.width = width_;
  img.height = height_;
  img.channels = channels_;
  img.pixels = pixels_;
  return ar::writePng16(path, img, /*srgbEncode=*/false);  // atomic (engine/image/atomic_write.hpp)
}

} // namespace arview
