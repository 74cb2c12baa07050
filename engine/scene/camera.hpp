#pragma once
/// @file camera.hpp
/// Cameras in the module's conventions (SPEC.md section 0): camera space is right-handed,
/// the camera looks down −Z with +X right and +Y up; image row 0 is the top row. The
/// projection maps to Vulkan clip space (depth 0..1, y down), so that no viewport flip is
/// needed and image rows follow the convention.

#include <vector>

#include <glm/glm.hpp>

#include "engine/core/result.hpp"

namespace ar {

struct Camera {
  glm::mat4 view{1.0f};        ///< world (mesh) space -> camera space, rigid
  glm::mat4 projection{1.0f};  ///< camera space -> Vulkan clip space
  float fovY = 0.8f;           ///< vertical field of view, radians
  float zNear = 0.1f;
  float zFar = 100.0f;
};

/// A perspective projection to Vulkan clip space (y flipped, depth in [0, 1]).
glm::mat4 perspectiveVulkan(float fovY, float aspect, float zNear, float zFar);

/// Where the orbit camera sits around a bounding sphere.
struct OrbitParams {
  float azimuthDeg = 30.0f;    ///< rotation about +Y, 0 = looking along −Z from +Z
  float elevationDeg = 30.0f;  ///< above the equator, in (−90, 90)
  float distance = 0.0f;       ///< from the centre in mesh units; 0 = frame the sphere (fills ~90% of the view)
  float fovYDeg = 40.0f;       ///< vertical field of view in (1, 170)
};

/// Frames a set of points (a mesh's vertices): looks at the centre of their bounding box from
/// the orbit direction, at the smallest distance at which every point lies inside 95% of the
/// view (unless params.distance is given). Near and far planes hug the points.
Result<Camera> orbitCameraFit(const std::vector<glm::vec3>& points, float aspect, const OrbitParams& params);

/// Frames a bounding sphere (centre, radius) for an image of the given aspect; near and far
/// planes hug the sphere. Refuses out-of-range angles and a non-positive radius.
Result<Camera> orbitCamera(const glm::vec3& center, float radius, float aspect, const OrbitParams& params);

} // namespace ar
