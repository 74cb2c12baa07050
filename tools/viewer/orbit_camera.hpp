#pragma once
/// @file orbit_camera.hpp
/// The viewer's camera: an orbit about a target (azimuth about +Y, elevation), a distance,
/// and a pan of the target in the image plane. Matrices follow the module's conventions
/// (camera looks down −Z, +Y up, Vulkan clip space through arPerspective).

#include <glm/glm.hpp>

namespace arview {

struct OrbitCamera {
  glm::vec3 target{0.0f};
  float azimuth = 0.5236f;    ///< radians about +Y
  float elevation = 0.5236f;  ///< radians above the equator, clamped to ±89°
  float distance = 3.0f;
  float radius = 1.0f;        ///< of the framed bounding sphere: sets near/far and pan speed
  float fovY = 0.6981f;       ///< 40°

  /// Looks at the sphere from the default direction, at the distance where it fills ~90% of
  /// the smaller image side.
  void frame(const glm::vec3& center, float sphereRadius, float aspect);
  /// Mouse drags in pixels of a window of the given height.
  void orbit(float dxPixels, float dyPixels);
  void pan(float dxPixels, float dyPixels, float viewHeight);
  /// Wheel steps: each step moves 12% closer (positive) or farther (negative).
  void zoom(float steps);

  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;
  glm::vec3 eye() const;
};

}  // namespace arview
