// Object-space curvature estimation throughput (engine/mesh/curvature.hpp): the Stanford
// bunny (35,947 vertices) and the bunny subdivided to ≥ 1M vertices, at 1 and 2 threads.
// Data: ../shared/data relative to the working directory (run from the repository root), or
// the folder named by the environment variable AR_SHARED_DATA.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "benchmarks/harness/cpu_time.hpp"
#include "engine/mesh/curvature.hpp"
#include "engine/mesh/mesh_io.hpp"
#include "engine/mesh/subdivide.hpp"

namespace {

std::string bunnyPath() {
  std::string rel = "../shared/data/meshes/stanford-bunny.obj";
  if (std::filesystem::exists(rel)) return rel;
  if (const char* env = std::getenv("AR_SHARED_DATA")) {
    std::string p = std::string(env) + "/meshes/stanford-bunny.obj";
    if (std::filesystem::exists(p)) return p;
  }
  return {};
}

// Loaded once per process; level 0 = the bunny, level 3 = 1-to-64 midpoint subdivision.
const ar::Mesh* bunny(int levels, std::string& error) {
  static std::unique_ptr<ar::Mesh> base, big;
  if (!base) {
    std::string path = bunnyPath();
    if (path.empty()) {
      error = "stanford-bunny.obj not found in ../shared/data or $AR_SHARED_DATA";
      return nullptr;
    }
    auto m = ar::loadMesh(path);
    if (!m) {
      error = m.error().describe();
      return nullptr;
    }
    base = std::make_unique<ar::Mesh>(std::move(*m));
  }
  if (levels == 0) return base.get();
  if (!big) {
    ar::Mesh sub = ar::subdivideMidpoint(*base, 3);
    sub.normals.clear();  // computed, as for a mesh read without normals
    big = std::make_unique<ar::Mesh>(std::move(sub));
  }
  return big.get();
}

void BM_Curvature(benchmark::State& state) {
  std::string error;
  const ar::Mesh* source = bunny(int(state.range(0)), error);
  if (!source) {
    state.SkipWithError(error.c_str());
    return;
  }
  ar::CurvatureOptions options;
  options.threads = unsigned(state.range(1));
  ar::bench::CpuTimes cpu;  // of the timed calls, summed
  unsigned long long steal = 0, ticks = 0;  // the machine's, during the timed calls
  for (auto _ : state) {
    state.PauseTiming();
    ar::Mesh mesh = *source;
    const ar::bench::CpuTimes before = ar::bench::processCpuTimes();
    const ar::bench::MachineTicks ticksBefore = ar::bench::machineTicks();
    state.ResumeTiming();
    auto r = ar::computeCurvatures(mesh, options);
    state.PauseTiming();
    const ar::bench::CpuTimes spent = ar::bench::processCpuTimes() - before;
    const ar::bench::MachineTicks ticksAfter = ar::bench::machineTicks();
    cpu.userMs += spent.userMs;
    cpu.kernelMs += spent.kernelMs;
    if (ticksAfter.total > ticksBefore.total) {
      steal += ticksAfter.steal - ticksBefore.steal;
      ticks += ticksAfter.total - ticksBefore.total;
    }
    state.ResumeTiming();
    if (!r) {
      state.SkipWithError(r.error().describe().c_str());
      return;
    }
    benchmark::DoNotOptimize(mesh.k1.data());
  }
  // CPU time per call, every thread: user (the estimator's own work) and kernel (mostly the
  // zeroing of fresh pages on first touch).
  state.counters["user_ms"] = benchmark::Counter(cpu.userMs, benchmark::Counter::kAvgIterations);
  state.counters["kernel_ms"] = benchmark::Counter(cpu.kernelMs, benchmark::Counter::kAvgIterations);
  // The share of the machine's CPU time the hypervisor took (steal, every vCPU) while the calls
  // ran: in minutes where it is large, 2 threads are worth less than 2 cores.
  if (ticks) state.counters["steal_pct"] = 100.0 * double(steal) / double(ticks);
  state.counters["vertices"] = double(source->vertexCount());
  state.counters["vertices/s"] =
      benchmark::Counter(double(source->vertexCount()), benchmark::Counter::kIsIterationInvariantRate);
}

} // namespace

// Args: {subdivision levels of the bunny (0 or 3), threads}. Includes repairMesh (welding,
// face checks, normals), the fit, featureSize and autoAlpha: the whole computeCurvatures call.
BENCHMARK(BM_Curvature)->Args({0, 1})->Args({0, 2})->Args({3, 1})->Args({3, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
