#include "engine/scene/camera.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

namespace ar {

glm::mat4 perspectiveVulkan(float fovY, float aspect, float zNear, float zFar) {
  glm::mat4 p = glm::perspectiveRH_ZO(fovY, aspect, zNear, zFar);
  p[1][1] *= -1.0f;  // camera +Y is up, Vulkan framebuffer y grows downwards
  return p;
}

Result<Camera> orbitCamera(const glm::vec3& center, float radius, float aspect, const OrbitParams& o) {
  if (!(radius > 0.0f) || !std::isfinite(radius))
    return makeError(ErrorCode::InvalidMesh, "cannot frame a mesh whose bounding radius is " + std::to_string(radius));
  if (!(o.fovYDeg > 1.0f && o.fovYDeg < 170.0f))
    return makeError(ErrorCode::InvalidArgument, "fov = " + std::to_string(o.fovYDeg) + " is outside (1, 170) degrees");
  if (!(o.elevationDeg > -90.0f && o.elevationDeg < 90.0f))
    return makeError(ErrorCode::InvalidArgument, "elevation = " + std::to_string(o.elevationDeg) + " is outside (-90, 90) degrees");
  if (!std::isfinite(o.azimuthDeg))
    return makeError(ErrorCode::InvalidArgument, "azimuth must be finite");
  if (!(o.distance >= 0.0f) || !std::isfinite(o.distance))
    return makeError(ErrorCode::InvalidArgument, "distance = " + std::to_string(o.distance) + " must be >= 0 (0 = automatic)");
  if (!(aspect > 0.0f) || !std::isfinite(aspect)) return makeError(ErrorCode::InvalidArgument, "aspect must be positive");
  const float fovY = glm::radians(o.fovYDeg);
  // The sphere fits the narrower field of view with a 10% margin.
  const float halfFov = 0.5f * std::min(fovY, 2.0f * std::atan(std::tan(0.5f * fovY) * aspect));
  float distance = o.distance > 0.0f ? o.distance : radius / std::sin(halfFov) / 0.9f;
  distance = std::max(distance, radius * 1.001f);
  const float az = glm::radians(o.azimuthDeg), el = glm::radians(o.elevationDeg);
  const glm::vec3 dir(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  Camera c;
  c.fovY = fovY;
  c.view = glm::lookAtRH(center + dir * distance, center, glm::vec3(0.0f, 1.0f, 0.0f));
  c.zNear = std::max(distance - radius * 1.05f, distance * 1e-3f);
  c.zFar = distance + radius * 1.05f;
  c.projection = perspectiveVulkan(fovY, aspect, c.zNear, c.zFar);
  return c;
}

} // namespace ar
