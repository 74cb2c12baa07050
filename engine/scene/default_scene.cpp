#include "engine/scene/default_scene.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace ar {
namespace {

constexpr float kPi = 3.14159265358979f;

float gauss2(float dx, float dz, float s) { return std::exp(-(dx * dx + dz * dz) / (2.0f * s * s)); }

// Height of the terrain tile: every feature is smooth and well separated from the others.
float terrainHeight(float x, float z) {
  float h = 0.0f;
  h += 0.45f * gauss2(x + 1.0f, z + 1.0f, 0.32f);  // hill: cap
  h -= 0.45f * gauss2(x - 1.0f, z + 1.0f, 0.32f);  // pit: cup
  const float along = std::exp(-std::pow(z - 1.0f, 2.0f) / (2.0f * 0.45f * 0.45f));  // soft ends
  h += 0.30f * std::exp(-std::pow(x + 1.0f, 2.0f) / (2.0f * 0.14f * 0.14f)) * along;  // ridge
  h -= 0.30f * std::exp(-std::pow(x - 1.0f, 2.0f) / (2.0f * 0.14f * 0.14f)) * along;  // groove: valley
  // Saddle: two humps along z with a dip between them.
  h += 0.25f * (gauss2(x, z - 0.35f, 0.22f) + gauss2(x, z + 0.35f, 0.22f));
  return h;
}

// A (u, v) grid of quads split into triangles. With `poles`, the first and last rows are
// points (a sphere's poles), so their degenerate half of each quad is left out.
void appendGrid(Mesh& m, int nu, int nv, bool wrapU, bool wrapV,
                const std::function<glm::vec3(float, float)>& surface, bool poles = false) {
  const uint32_t base = static_cast<uint32_t>(m.positions.size());
  const int cu = wrapU ? nu : nu + 1, cv = wrapV ? nv : nv + 1;
  for (int j = 0; j < cv; ++j)
    for (int i = 0; i < cu; ++i) m.positions.push_back(surface(float(i) / nu, float(j) / nv));
  auto id = [&](int i, int j) { return base + static_cast<uint32_t>((j % cv) * cu + (i % cu)); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (!(poles && j == 0)) m.indices.insert(m.indices.end(), {a, b, c});
      if (!(poles && j == nv - 1)) m.indices.insert(m.indices.end(), {a, c, d});
    }
}

} // namespace

Mesh defaultSceneGeometry(float detail) {
  detail = std::clamp(detail, 0.1f, 8.0f);
  Mesh m;
  m.name = "default-scene";
  const int tile = std::max(8, static_cast<int>(140 * std::sqrt(detail)));
  // Terrain: u along +x, v along -z so that faces are counter-clockwise seen from above.
  appendGrid(m, tile, tile, false, false, [](float u, float v) {
    const float x = -2.0f + 4.0f * u, z = 2.0f - 4.0f * v;
    return glm::vec3(x, terrainHeight(x, z), z);
  });
  // Sphere resting on the flat front-right part of the tile.
  const int seg = std::max(8, static_cast<int>(64 * std::sqrt(detail)));
  const glm::vec3 sc(1.05f, 0.42f, 1.1f);
  const float sr = 0.42f;
  appendGrid(m, seg, seg / 2, true, false, [&](float u, float v) {
    // v from the north pole (0) to the south pole (1); the poles are degenerate rings that
    // the curvature stage welds.
    const float th = kPi * v, ph = 2.0f * kPi * u;
    return sc + sr * glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
  }, /*poles=*/true);
  // Torus standing upright behind the tile's centre, its hole facing the camera.
  const glm::vec3 tc(0.0f, 0.95f, -1.4f);
  const float R = 0.6f, r = 0.22f;
  appendGrid(m, seg, seg / 2, true, true, [&](float u, float v) {
    const float ph = 2.0f * kPi * u, th = 2.0f * kPi * v;
    const glm::vec3 n(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th));
    return tc + glm::vec3(R * std::cos(ph), R * std::sin(ph), 0.0f) + r * n;
  });
  return m;
}

} // namespace ar
