#pragma once
/// @file descriptor_colors.hpp
/// The colour code of the paper's Figure 2(a), used by the `descriptor` style (SPEC section 10)
/// to visualize the Apparent Relief descriptor S.
///
/// Formula (kept to operations that port one-to-one to GLSL; docs/STYLES.md repeats it):
///   1. θ = atan2(S.y, S.x) in degrees. Shapes with k2 > k1 (θ > 45° or θ < −135°, never
///      produced by the pipeline) are mirrored across the diagonal: θ ← 90° − θ, wrapped to
///      (−180°, 180°]. Now θ ∈ [−135°, 45°].
///   2. t = (45° − θ) / 45° ∈ [0, 4]; anchors A0..A4 = cap (45°) yellow, ridge (0°) green,
///      saddle (−45°) blue, valley (−90°) red, cup (−135°) pink;
///      hue = mix(A_i, A_{i+1}, t − i) with i = min(floor(t), 3).
///   3. colour = mix(white, hue, clamp(|S|, 0, 1)); S = (0, 0) gives white.
/// Colours are linear RGB in [0, 1].

#include <array>

#include <glm/glm.hpp>

namespace ar {

/// The five hue anchors, in order cap, ridge, saddle, valley, cup (θ = 45°, 0°, −45°, −90°,
/// −135°).
const std::array<glm::vec3, 5>& descriptorAnchors();

/// Shape-domain angle of S in degrees, folded into [−135°, 45°] (step 1 above); 45° for
/// S = (0, 0) (any value would do there since |S| = 0 gives white).
float descriptorAngleDegrees(glm::vec2 S);

/// The Figure 2(a) colour of the descriptor S (|S| ≤ 1 expected; larger is clamped).
glm::vec3 descriptorColor(glm::vec2 S);

} // namespace ar
