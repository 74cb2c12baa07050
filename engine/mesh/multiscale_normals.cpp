#include "engine/mesh/multiscale_normals.hpp"

#include <cmath>
#include <new>
#include <system_error>

#include "engine/mesh/curvature.hpp"
#include "engine/mesh/mesh_repair.hpp"
#include "engine/mesh/parallel.hpp"

namespace ar {

Result<void> computeMultiScaleNormals(Mesh& mesh, int levels, unsigned threads) {
  if (levels < 1 || levels > 16)
    return makeError(ErrorCode::InvalidArgument,
                     "multi-scale normal levels = " + std::to_string(levels) + " is outside [1, 16]");
  try {
    if (!(mesh.featureSize > 0.0f) || mesh.k1.size() != mesh.positions.size()) {
      CurvatureOptions co;
      co.threads = threads;
      AR_TRY(computeCurvatures(mesh, co));
    }
    auto built = buildWeldedMesh(mesh);
    if (!built) return built.error();
    const WeldedMesh& w = *built;
    const size_t nv = w.vertexCount();

    // Vertex areas: the mixed Voronoi shares of the incident faces (same as the curvature fit).
    std::vector<double> area(nv, 0.0);
    for (size_t f = 0; f < w.triangleCount(); ++f) {
      const uint32_t* t = &w.triangles[3 * f];
      glm::dvec3 a = mixedVoronoiAreas(w.positions[t[0]], w.positions[t[1]], w.positions[t[2]]);
      for (int k = 0; k < 3; ++k)
        if (std::isfinite(a[k])) area[t[k]] += a[k];
    }

    mesh.normalLevels.assign(size_t(levels) + 1, {});
    mesh.normalLevelWidths.assign(size_t(levels) + 1, 0.0f);
    mesh.normalLevels[0] = mesh.normals;
    std::vector<glm::dvec3> smoothed(nv);
    unsigned tc = detail::resolveThreadCount(threads, nv, 64);
    double s = 0.4 * double(mesh.featureSize);
    for (int level = 1; level <= levels; ++level, s *= std::sqrt(2.0)) {
      const double inv2 = 1.0 / (s * s), reach2 = 6.25 * s * s;  // (2.5 s)²
      // parallelRanges: one stamp array per thread, not per chunk.
      detail::parallelRanges(nv, tc, [&](unsigned, size_t begin, size_t end) {
        std::vector<uint32_t> stamp(nv, UINT32_MAX), queue;
        for (size_t p = begin; p < end; ++p) {
          const glm::dvec3 pp = w.positions[p], np = w.normals[p];
          glm::dvec3 sum(0.0);
          queue.clear();
          queue.push_back(uint32_t(p));
          stamp[p] = uint32_t(p);
          for (size_t head = 0; head < queue.size(); ++head) {
            uint32_t q = queue[head];
            glm::dvec3 d = w.positions[q] - pp;
            double d2 = glm::dot(d, d);
            double facing = glm::dot(np, w.normals[q]);
            if (facing > 0.0) {
              double fall = 1.0 - 0.16 * d2 * inv2;
              sum += (fall * fall) * facing * area[q] * w.normals[q];
            }
            for (uint32_t k = w.neighbourOffsets[q]; k < w.neighbourOffsets[q + 1]; ++k) {
              uint32_t r = w.neighbours[k];
              if (stamp[r] == uint32_t(p)) continue;
              glm::dvec3 dr = w.positions[r] - pp;
              if (glm::dot(dr, dr) >= reach2) continue;
              stamp[r] = uint32_t(p);
              queue.push_back(r);
            }
          }
          double len = glm::length(sum);
          smoothed[p] = (len > 0.0 && std::isfinite(len)) ? sum / len : np;
        }
      });
      auto& out = mesh.normalLevels[size_t(level)];
      out.resize(mesh.positions.size());
      for (size_t v = 0; v < out.size(); ++v)
        out[v] = glm::normalize(glm::vec3(smoothed[w.vertexOf[v]]));
      mesh.normalLevelWidths[size_t(level)] = float(s);
    }
    return {};
  } catch (const std::bad_alloc&) {
    return makeError(ErrorCode::OutOfMemory, "out of memory while smoothing normals");
  } catch (const std::system_error& e) {
    return makeError(ErrorCode::Internal, std::string("could not start worker threads: ") + e.what());
  }
}

} // namespace ar
