#include "orbit_camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "apparent_relief/apparent_relief.h"

namespace arview {

void OrbitCamera::frame(const glm::vec3& center, float sphereRadius, float aspect) {
  target = center;
  radius = std::max(sphereRadius, 1e-6f);
  azimuth = 0.5236f;
  elevation = 0.3491f;
  // The sphere subtends 90% of the narrower field of view.
  const float halfY = 0.5f * fovY;
  const float halfX = std::atan(std::tan(halfY) * std::max(aspect, 1e-3f));
  const float half = std::min(halfX, halfY) * 0.9f;
  distance = radius / std::sin(half);
}

void OrbitCamera::orbit(float dx, float dy) {
  azimuth -= dx * 0.008f;
  elevation = std::clamp(elevation + dy * 0.008f, -1.553f, 1.553f);
}

void OrbitCamera::pan(float dx, float dy, float viewHeight) {
  const glm::mat4 v = view();
  const glm::vec3 right(v[0][0], v[1][0], v[2][0]);
  const glm::vec3 up(v[0][1], v[1][1], v[2][1]);
  // One pixel at the target's depth.
  const float perPixel = 2.0f * distance * std::tan(0.5f * fovY) / std::max(viewHeight, 1.0f);
  target += (-dx * right + dy * up) * perPixel;
}

void OrbitCamera::zoom(float steps) {
  distance = std::clamp(distance * std::pow(0.88f, steps), radius * 0.05f, radius * 200.0f);
}

glm::vec3 OrbitCamera::eye() const {
  const glm::vec3 dir(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                      std::cos(elevation) * std::cos(azimuth));
  return target + dir * distance;
}

glm::mat4 OrbitCamera::view() const { return glm::lookAt(eye(), target, glm::vec3(0.0f, 1.0f, 0.0f)); }

glm::mat4 OrbitCamera::projection(float aspect) const {
  const float nearPlane = std::max(distance - 1.5f * radius, distance * 0.01f);
  const float farPlane = distance + 1.5f * radius;
  glm::mat4 p;
  arPerspective(fovY, aspect, nearPlane, farPlane, &p[0][0]);
  return p;
}

}  // namespace arview
