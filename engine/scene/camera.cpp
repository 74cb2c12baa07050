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

Result<Camera> orbitCameraFit(const std::vector<glm::vec3>& points, float aspect, const OrbitParams& o) {
  if (points.empty()) return makeError(ErrorCode::InvalidMesh, "cannot frame an empty mesh");
  glm::vec3 lo(points[0]), hi(points[0]);
  for (const glm::vec3& p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 center = 0.5f * (lo + hi);
  const float radius = 0.5f * glm::length(hi - lo);
  auto cam = orbitCamera(center, radius, aspect, o);
  if (!cam || o.distance > 0.0f) return cam;
  // Camera basis from the sphere framing; solve the distance per point.
  const glm::mat3 rot(cam->view);
  const glm::vec3 right(rot[0][0], rot[1][0], rot[2][0]);
  const glm::vec3 up(rot[0][1], rot[1][1], rot[2][1]);
  const glm::vec3 back(rot[0][2], rot[1][2], rot[2][2]);  // from the centre towards the camera
  const float tanY = std::tan(0.5f * cam->fovY) * 0.95f, tanX = tanY * aspect;
  const size_t stride = std::max<size_t>(1, points.size() / 200000);
  float distance = 0.0f, nearest = 1e30f, farthest = 0.0f;
  for (size_t i = 0; i < points.size(); i += stride) {
    const glm::vec3 q = points[i] - center;
    distance = std::max(distance, glm::dot(q, back) + std::max(std::abs(glm::dot(q, right)) / tanX,
                                                                std::abs(glm::dot(q, up)) / tanY));
  }
  if (!(distance > 0.0f)) return cam;
  for (size_t i = 0; i < points.size(); i += stride) {
    const float depth = distance - glm::dot(points[i] - center, back);
    nearest = std::min(nearest, depth);
    farthest = std::max(farthest, depth);
  }
  OrbitParams fit = o;
  fit.distance = distance;
  auto c = orbitCamera(center, radius, aspect, fit);
  if (!c) return c;
  c->zNear = std::max(nearest * 0.9f, distance * 1e-3f);
  c->zFar = farthest * 1.1f + 1e-6f;
  c->projection = perspectiveVulkan(c->fovY, aspect, c->zNear, c->zFar);
  return c;
}

} // namespace ar
