#pragma once
/// @file arm_canvas.hpp
/// A CPU Apparent Relief Map (SPEC section 9) that a viewer paints on: brush strokes with a
/// soft falloff, stroke-wise undo/redo, the relief lookup the GPU does, and a 16-bit PNG save
/// that ar::loadArm (and `ar-dump --arm FILE`) reads back.
///
/// Layout: the ArTextureData layout of the C API (arSetViewArmData): row-major, top row first,
/// `channels()` floats per texel, values in [0, 1]. Orientation (SPEC section 9): u (columns,
/// left to right) ↔ k1 from −1 to +1, v (rows, top to bottom) ↔ k2 from +1 to −1; texel (i, j)
/// has its centre at ((i + 0.5)/W, (j + 0.5)/H).
///
/// Brush geometry: a stroke point (u, v) sits at texel-space (u·W, v·H); the brush radius is
/// Brush::radius·W texels, measured in texel units on both axes (a circle of texels, also on a
/// non-square ARM). A texel's distance is that of its centre. Weight w(d) = 1 for
/// d ≤ hardness·radius, then 1 − smoothstep(hardness·radius, radius, d), 0 from the radius on.
/// Within one stroke a texel keeps the largest weight any stamp gave it (and that stamp's
/// value): texel = mix(texel at stroke start, value, max weight), in every channel. Stamps
/// along a segment are at most radius/4 apart.
///
/// Undo: each stroke that changed texels is one step (a diff of the changed texels, old and
/// new values); kUndoDepth steps are kept, the oldest dropped first. A new stroke clears redo.

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "engine/core/result.hpp"

namespace arview {

struct Brush {
  float value = 1.0f;    ///< the value painted, clamped to [0, 1]
  float radius = 0.06f;  ///< fraction of the ARM width
  float hardness = 0.5f; ///< 0 soft .. 1 hard edge (clamped to [0, 1])
};

class ArmCanvas {
public:
  /// Undo steps kept (strokes).
  static constexpr size_t kUndoDepth = 128;

  /// From a built-in ARM name or a PNG/EXR path, via ar::loadArm (engine/styles/textures.hpp).
  static ar::Result<ArmCanvas> load(const std::string& nameOrPath);
  /// A canvas of the given shape filled with `fill` (2..8192 per side, 1–4 channels).
  static ar::Result<ArmCanvas> blank(uint32_t width, uint32_t height, uint32_t channels, float fill);

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint32_t channels() const { return channels_; }
  /// Row-major, top row first (ArTextureData layout).
  const std::vector<float>& pixels() const { return pixels_; }

  /// The first channel at (u, v): bilinear between texel centres (i + 0.5)/W, clamp-to-edge
  /// (SPEC section 9), computed in double.
  float relief(double u, double v) const;
  /// SPEC section 9: u = (S.x + 1)/2, v = (1 − S.y)/2.
  static void descriptorToUv(float sx, float sy, double& u, double& v);

  /// Starts a stroke (one undo step). strokeTo without it starts one implicitly.
  void beginStroke();
  /// Paints from the stroke's previous point (none for the first: one stamp) to (u, v), in
  /// [0, 1] ARM coordinates (u right = k1, v down). Non-finite coordinates are ignored.
  void strokeTo(double u, double v, const Brush& brush);
  /// Ends the stroke: its changes become one undo step (none when nothing changed).
  void endStroke();

  bool undo();
  bool redo();
  bool canUndo() const { return !undo_.empty() || strokeChanged_; }
  bool canRedo() const { return !redo_.empty(); }
  /// Changes whenever pixels change (painting, undo, redo).
  uint64_t revision() const { return revision_; }

  /// 16-bit PNG (gray for 1 channel, gray + alpha for 2, else RGB/RGBA), values as data (no
  /// sRGB), written atomically. ar::loadArm of the file gives pixels() within 0.5/65535 (a
  /// three- or four-channel canvas whose colour channels are all equal comes back as the
  /// gray ARM it is: loadArm's ar::collapseGrayArm).
  ar::Result<void> savePng16(const std::string& path) const;

private:
  struct Step {
    std::vector<uint32_t> texels;  // changed texel indices
    std::vector<float> before, after;  // channels() values per changed texel
  };
  void stamp(double cx, double cy, double radius, double inner, float value);
  void apply(const Step& step, bool forward);

  uint32_t width_ = 0, height_ = 0, channels_ = 0;
  std::vector<float> pixels_;
  uint64_t revision_ = 0;
  std::deque<Step> undo_, redo_;
  // The stroke in progress.
  bool inStroke_ = false;
  bool hasLast_ = false;
  bool strokeChanged_ = false;
  double lastX_ = 0.0, lastY_ = 0.0;  // texel space
  std::vector<float> base_;           // pixels at the stroke's start (touched texels only are read)
  std::vector<float> weight_;         // per texel, the stroke's largest weight so far (0 = untouched)
  std::vector<uint32_t> touched_;     // texels with weight_ > 0
};

} // namespace arview
