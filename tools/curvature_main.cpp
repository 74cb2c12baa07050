// ar-curvature: per-vertex principal curvatures of a mesh to a PLY file (SPEC.md section 11).
//
//   ar-curvature MESH -o OUT.ply [--directions] [--threads N] [--estimator rusinkiewicz|quadric]
//   ar-curvature ANIM.glb --time T [--animation NAME|N] [--device cpu|gpu] -o OUT.ply
//
// With --time (or --animation), a glTF file is evaluated at time T (seconds) of the chosen
// animation (engine/anim/gltf_animation.hpp: skins, morph targets, node animation) and the
// deformed mesh is written in world space, with normals recomputed from its positions, on
// the rest pose's topology (engine/anim/frame_curvature.hpp). --device gpu computes the
// curvatures with the per-frame GPU passes (engine/anim/gpu_curvature.hpp, float32) instead of
// the double CPU estimator; it gives no principal directions.
//
// --estimator picks the CPU estimator (engine/mesh/curvature.hpp): rusinkiewicz (default, the
// per-face tensors of Rusinkiewicz 2004, as the GPU passes) or quadric (a per-vertex cubic jet
// fit over an adaptive 2-ring, more accurate on irregular triangulations); quadric is refused
// with --time, --animation or --device gpu, whose per-frame estimators are Rusinkiewicz's.
//
// Prints a summary (counts, repairs, curvature statistics, auto alpha, feature size, time).
// On any failure: one line on stderr, exit status 1, and no output file.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/anim/frame_curvature.hpp"
#include "engine/anim/gltf_animation.hpp"
#include "engine/anim/gpu_curvature.hpp"
#include "engine/scene/gpu_mesh.hpp"
#include "engine/vk/transfer.hpp"
#include "engine/mesh/curvature.hpp"
#include "engine/mesh/mesh_io.hpp"
#include "engine/mesh/prepare.hpp"

namespace {

// Nearest-rank percentile of a sorted sample.
float percentile(const std::vector<float>& sorted, double p) {
  if (sorted.empty()) return 0.0f;
  size_t rank = size_t(std::ceil(p * double(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

void printStats(const char* name, std::vector<float> values) {
  std::sort(values.begin(), values.end());
  std::printf("  %s: min %.6g  p5 %.6g  p50 %.6g  p95 %.6g  max %.6g\n", name, values.front(),
              percentile(values, 0.05), percentile(values, 0.50), percentile(values, 0.95), values.back());
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Per-vertex principal curvatures (Rusinkiewicz 2004) of a mesh, to a binary PLY file"};
  std::string input, output;
  bool directions = false;
  unsigned threads = 0;
  double time = 0.0;
  std::string animation, device = "cpu", estimator = "rusinkiewicz";
  app.add_option("mesh", input, "input mesh (.gltf .glb .obj .ply .off .stl)")->required();
  app.add_option("-o,--output", output, "output PLY file")->required();
  app.add_flag("--directions", directions, "also write the principal directions d1, d2");
  app.add_option("--threads", threads, "worker threads (0 = all cores)")->check(CLI::Range(0u, 1024u));
  auto* timeOpt = app.add_option("--time", time, "glTF: evaluate the animation at this time (seconds)")
                      ->check(CLI::Range(-1e6, 1e6));
  auto* animOpt = app.add_option("--animation", animation, "glTF: the animation, by name or index (default 0)");
  app.add_option("--device", device, "where the curvatures are computed: cpu (double, default) or gpu (the per-frame passes)")
      ->check(CLI::IsMember({"cpu", "gpu"}));
  app.add_option("--estimator", estimator, "CPU curvature estimator: rusinkiewicz (default) or quadric (jet fit)")
      ->check(CLI::IsMember({"rusinkiewicz", "quadric"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ar-curvature: %s\n", e.what());
    return 2;
  }

  auto start = std::chrono::steady_clock::now();
  auto fail = [](const ar::Error& e) {
    std::fprintf(stderr, "ar-curvature: %s\n", e.describe().c_str());
    return 1;
  };
  const bool animated = timeOpt->count() > 0 || animOpt->count() > 0;
  if (device == "gpu" && directions)
    return fail(ar::makeError(ar::ErrorCode::InvalidArgument, "--directions needs --device cpu (the GPU passes give k1, k2 only)"));
  const bool quadric = estimator == "quadric";
  if (quadric && (animated || device == "gpu"))
    return fail(ar::makeError(ar::ErrorCode::InvalidArgument,
                              "--estimator quadric needs a static mesh and --device cpu (the per-frame estimators are Rusinkiewicz's)"));
  ar::Result<ar::Mesh> mesh = ar::makeError(ar::ErrorCode::Internal, "no mesh");
  std::vector<glm::vec3> positions;  // the frame's positions, on `mesh`'s (rest) topology
  if (animated) {
    if (!ar::isGltfPath(input))
      return fail(ar::makeError(ar::ErrorCode::InvalidArgument, "--time and --animation need a glTF file (.gltf, .glb)"));
    auto asset = ar::loadAnimatedGltf(input);
    if (!asset) return fail(asset.error());
    auto which = asset->findAnimation(animation);
    if (!which) return fail(which.error());
    const double restTime = *which >= 0 ? asset->animations()[size_t(*which)].start : 0.0;
    mesh = asset->meshAt(*which, restTime);
    if (!mesh) return fail(mesh.error());
    ar::CurvatureOptions options;
    options.threads = threads;
    if (auto r = ar::computeCurvatures(*mesh, options); !r) return fail(r.error());
    auto pose = asset->pose(*which, time);
    if (!pose) return fail(pose.error());
    positions = ar::deformPositions(asset->deformation(), *pose);
  } else {
    mesh = ar::loadMesh(input);
    if (!mesh) return fail(mesh.error());
    ar::CurvatureOptions options;
    options.threads = threads;
    if (quadric) options.estimator = ar::CurvatureEstimator::Quadric;
    if (auto r = ar::computeCurvatures(*mesh, options); !r) return fail(r.error());
    positions = mesh->positions;
  }
  if (device == "cpu") {
    if (animated) {
      auto frame = ar::meshAtPositions(*mesh, positions, 0, threads);
      if (!frame) return fail(frame.error());
      mesh = std::move(*frame);
    }
  } else {
    // The GPU passes on a standalone device, read back per vertex.
    auto ctx = ar::VulkanContext::createStandalone({});
    if (!ctx) return fail(ctx.error());
    auto gc = ar::GpuCurvature::create(**ctx, *mesh, {});
    if (!gc) return fail(gc.error());
    const size_t n = positions.size();
    auto src = ar::createBufferWithData(**ctx, positions.data(), n * sizeof(glm::vec3), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    if (!src) return fail(src.error());
    ar::Result<void> rec;
    auto sub = (*ctx)->submitAndWait([&](VkCommandBuffer cmd) {
      rec = (*gc)->record(cmd, ar::PositionSource{src->handle(), 0, sizeof(glm::vec3)});
    });
    if (!sub) return fail(sub.error());
    if (!rec) return fail(rec.error());
    auto bytes = ar::readbackBuffer(**ctx, (*gc)->vertices().handle(), n * sizeof(ar::GBufferVertex));
    if (!bytes) return fail(bytes.error());
    std::vector<ar::GBufferVertex> verts(n);
    std::memcpy(verts.data(), bytes->data(), n * sizeof(ar::GBufferVertex));
    for (size_t v = 0; v < n; ++v) {
      mesh->positions[v] = glm::vec3(verts[v].position[0], verts[v].position[1], verts[v].position[2]);
      mesh->normals[v] = glm::vec3(verts[v].normal[0], verts[v].normal[1], verts[v].normal[2]);
      mesh->k1[v] = verts[v].k1;
      mesh->k2[v] = verts[v].k2;
    }
  }
  if (auto r = ar::validateMesh(*mesh); !r) return fail(r.error());
  auto computed = std::chrono::steady_clock::now();
  if (auto r = ar::saveCurvaturePly(*mesh, output, directions); !r) return fail(r.error());
  auto written = std::chrono::steady_clock::now();

  const ar::MeshReport& rep = mesh->report;
  if (animated) std::printf("%s at t = %.6g s -> %s\n", input.c_str(), time, output.c_str());
  else std::printf("%s -> %s\n", input.c_str(), output.c_str());
  std::printf("  vertices %zu (welded away %u), faces %zu\n", mesh->vertexCount(), rep.weldedVertices,
              mesh->triangleCount());
  std::printf("  repairs: degenerate %u, duplicate %u, invalid %u faces dropped; %u non-finite, %u unreferenced vertices\n",
              rep.droppedDegenerateFaces, rep.droppedDuplicateFaces, rep.droppedInvalidFaces,
              rep.nonFiniteVertices, rep.unreferencedVertices);
  std::printf("  topology: %u boundary edges, %u non-manifold edges, %u non-manifold vertices; normals %s\n",
              rep.boundaryEdges, rep.nonManifoldEdges, rep.nonManifoldVertices,
              rep.computedNormals ? "computed (angle-weighted)" : "from the file");
  for (const auto& w : rep.warnings) std::printf("  warning: %s\n", w.c_str());
  std::printf("  estimator: %s\n", quadric ? "quadric (circle-corrected cubic jet fit, adaptive 2-ring)" : "rusinkiewicz (per-face tensors)");
  printStats("k1", mesh->k1);
  printStats("k2", mesh->k2);
  std::printf("  auto alpha %.6g, feature size %.6g\n", mesh->autoAlpha, mesh->featureSize);
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::printf("  time: load + curvature %.1f ms, write %.1f ms\n", ms(start, computed), ms(computed, written));
  return 0;
}
