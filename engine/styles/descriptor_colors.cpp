#include "engine/styles/descriptor_colors.hpp"

#include <algorithm>
#include <cmath>

namespace ar {

const std::array<glm::vec3, 5>& descriptorAnchors() {
  static const std::array<glm::vec3, 5> kAnchors = {
      glm::vec3(1.00f, 0.90f, 0.00f), // cap: yellow
      glm::vec3(0.10f, 0.75f, 0.10f), // ridge: green
      glm::vec3(0.10f, 0.30f, 1.00f), // saddle: blue
      glm::vec3(0.90f, 0.10f, 0.10f), // valley: red
      glm::vec3(1.00f, 0.45f, 0.80f), // cup: pink
  };
  return kAnchors;
}

float descriptorAngleDegrees(glm::vec2 S) {
  if (S.x == 0.0f && S.y == 0.0f) return 45.0f;
  float theta = std::atan2(S.y, S.x) * (180.0f / 3.14159265358979f);
  if (theta > 45.0f || theta < -135.0f) {
    theta = 90.0f - theta;
    if (theta > 180.0f) theta -= 360.0f;
  }
  return std::clamp(theta, -135.0f, 45.0f);
}

glm::vec3 descriptorColor(glm::vec2 S) {
  const auto& a = descriptorAnchors();
  const float t = (45.0f - descriptorAngleDegrees(S)) / 45.0f;
  const int i = std::min(static_cast<int>(std::floor(t)), 3);
  const glm::vec3 hue = glm::mix(a[i], a[i + 1], t - static_cast<float>(i));
  const float m = std::clamp(std::sqrt(S.x * S.x + S.y * S.y), 0.0f, 1.0f);
  return glm::mix(glm::vec3(1.0f), hue, m);
}

} // namespace ar
