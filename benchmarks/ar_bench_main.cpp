// ar-bench: the benchmark harness. Times whole frames of the module (per-pass GPU time from
// the render graph's timestamps, whole-frame GPU and host time) over a matrix of resolution,
// σ, LOD, mesh and style, next to the OpenCV peer (benchmarks/opencv_peer) on the module's own
// G-buffer, plus the curvature precompute against vertex count. Writes JSON (--json) and
// Markdown (stdout or --markdown).
//
//   ar-bench --quick --json quick.json          # < 2 min on lavapipe
//   ar-bench --json full.json --markdown full.md  # the full matrix (slow on lavapipe at 4K)
//   ar-bench --resolutions 1920x1080 --sigmas 2,4 --lod off --meshes bunny --styles cel,minimal
//
// The micro-benchmarks (Google Benchmark) are the separate executable ar-microbench.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "benchmarks/harness/bench_report.hpp"
#include "benchmarks/harness/bench_run.hpp"
#include "engine/mesh/prepare.hpp"
#include "engine/scene/camera.hpp"
#include "engine/scene/default_scene.hpp"
#include "renderer/frame_renderer.hpp"
#include "engine/vk/context.hpp"
#include "passes/pyramid_taps.hpp"

namespace {

using namespace ar;
using namespace ar::bench;

struct Resolution {
  uint32_t w, h;
};

// A 'lod' entry: 0 = off, M ≥ 2 = LOD with M scales.
Result<int> parseLod(const std::string& s) {
  if (s == "off") return 0;
  try {
    size_t used = 0;
    const int m = std::stoi(s, &used);
    if (used == s.size() && m >= 2 && m <= 8) return m;
  } catch (const std::exception&) {
  }
  return makeError(ErrorCode::InvalidArgument, "--lod: '" + s + "' is neither 'off' nor a scale count in [2, 8]");
}

Result<Resolution> parseResolution(const std::string& s) {
  unsigned w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%ux%u%c", &w, &h, &tail) != 2 || w == 0 || h == 0 || w > 16384 || h > 16384)
    return makeError(ErrorCode::InvalidArgument, "--resolutions: '" + s + "' is not WIDTHxHEIGHT with sides in [1, 16384]");
  return Resolution{w, h};
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void fail(const std::string& message) { std::cerr << "ar-bench: error: " << message << "\n"; }

bool writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  return static_cast<bool>(out);
}


// --start's child: one fresh process's start, timed from main(): the context (with the
// persistent pipeline cache named by AR_BENCH_PIPELINE_CACHE), the default scene's
// preparation and frame graph, then the first frame. Prints one line for the parent.
int startProbe(const std::string& resolution, std::chrono::steady_clock::time_point t0) {
  auto res = parseResolution(resolution);
  if (!res) {
    fail(res.error().message);
    return 2;
  }
  StandaloneOptions so;
  so.validation = false;
  so.pipelineCache = true;
  if (const char* pc = std::getenv("AR_BENCH_PIPELINE_CACHE")) so.pipelineCachePath = pc;
  auto ctx = VulkanContext::createStandalone(so);
  if (!ctx) {
    fail(ctx.error().describe());
    return 3;
  }
  Mesh mesh = defaultSceneGeometry();
  if (auto r = prepareMesh(mesh, PrepareOptions{}); !r) {
    fail(r.error().describe());
    return 3;
  }
  FrameConfig config;
  config.width = res->w;
  config.height = res->h;
  config.descriptor.alphaMode = AlphaMode::Fixed;
  config.descriptor.alpha = mesh.autoAlpha;
  config.styles = {Style::Cel};
  config.channels = {"S.X", "S.Y"};
  auto renderer = FrameRenderer::create(**ctx, mesh, config);
  if (!renderer) {
    fail(renderer.error().describe());
    return 3;
  }
  const glm::vec3 center = 0.5f * (mesh.boundsMin + mesh.boundsMax);
  const float radius = std::max(0.5f * glm::length(mesh.boundsMax - mesh.boundsMin), 1e-6f);
  auto camera = orbitCamera(center, radius, float(res->w) / float(res->h), OrbitParams{});
  if (!camera) {
    fail(camera.error().describe());
    return 3;
  }
  (*renderer)->setCamera(*camera);
  const auto t1 = std::chrono::steady_clock::now();
  auto f = (*renderer)->render();
  if (!f) {
    fail(f.error().describe());
    return 3;
  }
  const auto t2 = std::chrono::steady_clock::now();
  std::printf("ar-bench-start-probe setup_ms=%.3f first_frame_ms=%.3f\n",
              std::chrono::duration<double, std::milli>(t1 - t0).count(),
              std::chrono::duration<double, std::milli>(t2 - t1).count());
  return 0;
}

// A private temporary folder, removed with everything in it when the object goes.
struct TempDir {
  std::filesystem::path path;
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
  static Result<std::unique_ptr<TempDir>> create(const std::string& prefix) {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (!::mkdtemp(tmpl.data())) return makeError(ErrorCode::IoError, "cannot create a temporary folder " + tmpl);
    auto d = std::make_unique<TempDir>();
    d->path = tmpl;
    return d;
  }
};

// Runs `cmd` through the shell; its stdout (and stderr, if the command redirects it) into
// `text`. Returns the exit status as pclose gives it (-1 when it cannot start).
int runCaptured(const std::string& cmd, std::string& text) {
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, pipe)) text += buf;
  return ::pclose(pipe);
}

// Runs the probe as a child twice with one private cache folder: cold, then warm.
Result<StartResult> measureStart(const std::string& self, const Resolution& res) {
  namespace fs = std::filesystem;
  auto tmp = TempDir::create("ar-bench-start");
  if (!tmp) return tmp.error();
  const fs::path& dir = (*tmp)->path;
  StartResult out;
  out.width = res.w;
  out.height = res.h;
  const std::string size = std::to_string(res.w) + "x" + std::to_string(res.h);
  for (int run = 0; run < 2; ++run) {
    const std::string cmd = "env MESA_SHADER_CACHE_DIR='" + (dir / "mesa").string() + "' AR_BENCH_PIPELINE_CACHE='" +
                            (dir / "pipelines.bin").string() + "' '" + self + "' --start-probe " + size + " 2>&1";
    const auto t0 = std::chrono::steady_clock::now();
    std::string text;
    const int status = runCaptured(cmd, text);
    const double processMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    double setup = 0, first = 0;
    const size_t at = text.find("ar-bench-start-probe ");
    if (status != 0 || at == std::string::npos ||
        std::sscanf(text.c_str() + at, "ar-bench-start-probe setup_ms=%lf first_frame_ms=%lf", &setup, &first) != 2)
      return makeError(ErrorCode::Internal, "the --start probe failed: " + text);
    (run == 0 ? out.coldSetupMs : out.warmSetupMs) = setup;
    (run == 0 ? out.coldFirstFrameMs : out.warmFirstFrameMs) = first;
    (run == 0 ? out.coldProcessMs : out.warmProcessMs) = processMs;
    if (run == 0) {
      std::error_code ec;
      for (const auto& e : fs::recursive_directory_iterator(dir, ec))
        if (e.is_regular_file(ec)) out.shaderCacheBytes += e.file_size(ec);
    }
  }
  return out;
}

// --dump: ar-dump (beside this binary in the build tree: ../tools/ar-dump, or $AR_DUMP) on
// the default scene with every style and channel, into a temporary folder; its summary lines
// give the per-frame stages.
Result<DumpResult> measureDump(const std::string& self, const Resolution& res, uint32_t frames) {
  namespace fs = std::filesystem;
  std::string tool = std::getenv("AR_DUMP") ? std::getenv("AR_DUMP")
                                            : (fs::path(self).parent_path() / ".." / "tools" / "ar-dump").string();
  if (!fs::exists(tool)) return makeError(ErrorCode::FileNotFound, "ar-dump not found at " + tool + " (set AR_DUMP)");
  auto tmp = TempDir::create("ar-bench-dump");
  if (!tmp) return tmp.error();
  const std::string cmd = "'" + tool + "' --width " + std::to_string(res.w) + " --height " + std::to_string(res.h) +
                          " --frames " + std::to_string(frames) + " -o '" + (*tmp)->path.string() + "' 2>&1";
  std::string text;
  const int status = runCaptured(cmd, text);
  DumpResult d;
  d.width = res.w;
  d.height = res.h;
  d.frames = frames;
  const size_t a = text.find("ms per frame (graph timestamps"), b = text.find("ar-dump: per frame: render ");
  if (status != 0 || a == std::string::npos || b == std::string::npos)
    return makeError(ErrorCode::Internal, "ar-dump failed: " + text);
  const size_t lineStart = text.rfind("ar-dump: ", a);
  if (std::sscanf(text.c_str() + lineStart, "ar-dump: %lf ms per frame (graph timestamps %lf ms)", &d.wallMs, &d.graphGpuMs) != 2 ||
      std::sscanf(text.c_str() + b,
                  "ar-dump: per frame: render %lf ms, readback %lf ms, waiting for the writer %lf ms; writer thread: PNG %lf "
                  "ms, EXR %lf ms",
                  &d.renderMs, &d.readbackMs, &d.waitMs, &d.pngMs, &d.exrMs) != 5)
    return makeError(ErrorCode::Internal, "cannot read ar-dump's summary: " + text);
  if (const size_t c = text.find("ar-dump: steady state, frames 2-"); c != std::string::npos) {
    unsigned last = 0;
    if (std::sscanf(text.c_str() + c, "ar-dump: steady state, frames 2-%u: %lf ms per frame (graph timestamps %lf ms)", &last,
                    &d.steadyWallMs, &d.steadyGpuMs) != 3)
      return makeError(ErrorCode::Internal, "cannot read ar-dump's steady-state line: " + text);
  }
  return d;
}

} // namespace

int main(int argc, char** argv) {
  const auto processStart = std::chrono::steady_clock::now();
  CLI::App app{"ar-bench: times the Apparent Relief module against an OpenCV CPU peer"};
  bool quick = false, noPeer = false, noCurvature = false;
  std::string jsonPath, markdownPath, device;
  std::string dataDir = std::string(AR_SOURCE_DIR) + "/../shared/data";
  int repeats = -1, warmup = -1, curvatureRepeats = -1;
  std::vector<std::string> resolutions, lods, meshes, styles, filters;
  std::vector<float> sigmas;
  float pyramidMinSigma = DescriptorParams{}.pyramidMinSigma;
  app.add_flag("--quick", quick, "Small matrix: 1280x720 and 1920x1080, sigma 1,2,4,8, LOD off/4, one mesh, one style, 3 repeats");
  app.add_option("--json", jsonPath, "Write every figure as JSON to this file");
  app.add_option("--markdown", markdownPath, "Write the Markdown tables to this file instead of stdout");
  app.add_option("--data", dataDir, "Shared data folder (meshes/stanford-bunny.obj for 'bunny')");
  app.add_option("--device", device, "Substring of the Vulkan device name to use");
  app.add_option("--repeats", repeats, "Timed frames per configuration")->check(CLI::Range(1, 1000));
  app.add_option("--warmup", warmup, "Untimed frames first (shader compilation)")->check(CLI::Range(0, 100));
  app.add_option("--curvature-repeats", curvatureRepeats, "Repeats of the curvature precompute")->check(CLI::Range(1, 1000));
  app.add_option("--resolutions", resolutions, "WIDTHxHEIGHT list")->delimiter(',');
  app.add_option("--sigmas", sigmas, "sigma list (pixels), each in [0.5, 64]")->delimiter(',')->check(CLI::Range(0.5f, 64.0f));
  app.add_option("--lod", lods, "'off' and/or LOD scale counts (focus mode, sigma 1..8)")->delimiter(',');
  app.add_option("--filters", filters,
                 "exact and/or pyramid (the fast mode; rows where it changes no scale are skipped); default both")
      ->delimiter(',');
  app.add_option("--pyramid-min-sigma", pyramidMinSigma, "The fast mode's pyramidMinSigma [2, 64] (default 2)")
      ->check(CLI::Range(2.0f, 64.0f));
  app.add_option("--meshes", meshes, "Mesh list: scene-10k, scene-60k, scene-250k, scene-1m, bunny, or file paths")->delimiter(',');
  app.add_option("--styles", styles, "Style list: cel, cartoon, minimal, exaggerated, descriptor")->delimiter(',');
  app.add_flag("--no-peer", noPeer, "Do not run the OpenCV peer");
  app.add_flag("--no-curvature", noCurvature, "Do not time the curvature precompute");
  bool start = false, dump = false, paired = false;
  app.add_flag("--paired", paired, "Measure the issue's ratios (sigma 8 pyramid / sigma 2, LOD 4 pyramid / sigma 2) from alternating frames of the two configurations, on the first mesh, style and each resolution (on by default with --quick and the full preset)");
  app.add_flag("--dump", dump, "Time the frame dumper's stages at 1920x1080, every style and channel (on by default with --quick and the full preset; --resolutions picks the size)");
  std::string startProbeSize;
  app.add_flag("--start", start, "Time a fresh process's start and first frame, cold and warm caches (on by default with --quick and the full preset)");
  app.add_option("--start-probe", startProbeSize, "(internal) the child process of --start")->group("");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fail(e.what());
    return 2;
  }

  if (!startProbeSize.empty()) return startProbe(startProbeSize, processStart);
  const bool custom = !resolutions.empty() || !sigmas.empty() || !lods.empty() || !meshes.empty() || !styles.empty() ||
                      !filters.empty();
  const std::string preset = custom ? "custom" : (quick ? "quick" : "full");
  RunSettings settings;
  settings.warmup = warmup >= 0 ? warmup : (quick ? 1 : 2);
  settings.repeats = repeats > 0 ? repeats : (quick ? 3 : 5);
  settings.peer = !noPeer;
  const int curvReps = curvatureRepeats > 0 ? curvatureRepeats : settings.repeats;

  // --- The matrix ------------------------------------------------------------------------
  struct Axis {
    std::vector<Resolution> res;
    std::vector<float> sigmas;
    std::vector<int> lods;
    std::vector<std::string> meshes;
    std::vector<Style> styles;
    std::vector<FilterMode> filters;
  };
  auto parseAxis = [&](Axis& a) -> Result<void> {
    for (const std::string& r : resolutions) {
      auto p = parseResolution(r);
      if (!p) return p.error();
      a.res.push_back(*p);
    }
    if (!sigmas.empty()) a.sigmas = sigmas;
    for (const std::string& l : lods) {
      auto p = parseLod(l);
      if (!p) return p.error();
      a.lods.push_back(*p);
    }
    if (!meshes.empty()) a.meshes = meshes;
    for (const std::string& s : styles) {
      auto p = parseStyle(s);
      if (!p) return makeError(ErrorCode::InvalidArgument, "--styles: " + p.error().message);
      a.styles.push_back(*p);
    }
    for (const std::string& f : filters) {
      auto p = parseFilterMode(f);
      if (!p) return makeError(ErrorCode::InvalidArgument, "--filters: " + p.error().message);
      a.filters.push_back(*p);
    }
    return {};
  };
  // Quick defaults are also the defaults of the axes a custom run leaves out.
  const std::vector<FilterMode> bothFilters{FilterMode::Exact, FilterMode::Pyramid}, exactOnly{FilterMode::Exact};
  const Axis quickAxis{{{1280, 720}, {1920, 1080}}, {1, 2, 4, 8}, {0, 4}, {"scene-60k"}, {Style::Cel}, bothFilters};
  std::vector<Axis> sweeps;
  if (custom) {
    Axis a;
    if (auto r = parseAxis(a); !r) {
      fail(r.error().message);
      return 2;
    }
    if (a.res.empty()) a.res = quickAxis.res;
    if (a.sigmas.empty()) a.sigmas = quickAxis.sigmas;
    if (a.lods.empty()) a.lods = quickAxis.lods;
    if (a.meshes.empty()) a.meshes = quickAxis.meshes;
    if (a.styles.empty()) a.styles = quickAxis.styles;
    if (a.filters.empty()) a.filters = quickAxis.filters;
    sweeps.push_back(a);
  } else if (quick) {
    sweeps.push_back(quickAxis);
  } else {
    // Full: every resolution × σ × LOD on the 60k scene; every mesh and every style at
    // 1920×1080, σ = 2.
    sweeps.push_back({{{1280, 720}, {1920, 1080}, {3840, 2160}}, {1, 2, 4, 8, 16}, {0, 4}, {"scene-60k"}, {Style::Cel},
                      bothFilters});
    sweeps.push_back({{{1920, 1080}}, {2}, {0}, {"scene-10k", "scene-250k", "scene-1m", "bunny"}, {Style::Cel}, exactOnly});
    sweeps.push_back({{{1920, 1080}}, {2}, {0}, {"scene-60k"}, {Style::Cartoon, Style::Minimal, Style::Exaggerated, Style::Descriptor},
                      exactOnly});
  }

  // Meshes, in first-use order, validated before anything runs.
  std::vector<MeshSpec> meshSpecs;
  for (const Axis& a : sweeps)
    for (const std::string& name : a.meshes) {
      auto spec = parseMeshSpec(name, dataDir);
      if (!spec) {
        fail(spec.error().message);
        return 2;
      }
      bool seen = false;
      for (const MeshSpec& s : meshSpecs) seen = seen || s.name == spec->name;
      if (!seen) meshSpecs.push_back(*spec);
    }

  std::ostringstream cmd;
  for (int i = 0; i < argc; ++i) cmd << (i ? " " : "") << argv[i];
  BenchReport report;
  report.command = cmd.str();
  report.date = utcNow();
  report.preset = preset;
  report.settings = settings;
  const auto startTime = std::chrono::steady_clock::now();

  // Timing runs without the validation layer: it would dominate every figure.
  StandaloneOptions so;
  so.validation = false;
  so.deviceName = device;
  auto ctx = VulkanContext::createStandalone(so);
  if (!ctx) {
    fail(ctx.error().describe());
    return 3;
  }
  report.machine = queryMachine(**ctx);
  std::cerr << "ar-bench: " << preset << " on " << report.machine.deviceName << " (" << report.machine.driverInfo
            << "), CPU " << report.machine.cpuModel << "\n";

  // One frame configuration of the sweeps (and of --paired).
  auto makeCase = [&](const std::string& meshName, const Resolution& res, Style style, int lod, float sigma,
                      FilterMode filter, float alpha) {
    FrameCase c;
    c.mesh = meshName;
    c.width = res.w;
    c.height = res.h;
    c.style = style;
    c.params.alphaMode = AlphaMode::Fixed;
    c.params.alpha = alpha;  // SPEC's `auto`, resolved once per mesh
    if (lod == 0) {
      c.params.sigma = sigma;
    } else {
      // Figure 5's use: fine scale at a focus point (the image centre), coarse at half the
      // image height from it.
      c.params.lod = LodMode::Focus;
      c.params.scales = lod;
      c.params.sigmaMin = 1.0f;
      c.params.sigmaMax = 8.0f;
      c.params.focusX = 0.5f * static_cast<float>(res.w);
      c.params.focusY = 0.5f * static_cast<float>(res.h);
      c.params.focusRadius = 0.5f * static_cast<float>(res.h);
    }
    c.params.filter = filter;
    c.params.pyramidMinSigma = pyramidMinSigma;
    return c;
  };

  int failures = 0;
  for (const MeshSpec& spec : meshSpecs) {
    auto geometry = buildGeometry(spec);
    if (!geometry) {
      std::cerr << "ar-bench: skipping mesh '" << spec.name << "': " << geometry.error().message << "\n";
      report.skipped.push_back({"mesh " + spec.name, geometry.error().message});
      continue;
    }
    if (!noCurvature) {
      std::cerr << "ar-bench: curvature of " << spec.name << " (" << geometry->vertexCount() << " vertices)\n";
      auto c = benchCurvature(spec.name, *geometry, curvReps);
      if (c) {
        if (auto g = benchGpuCurvature(**ctx, *geometry, curvReps, *c); !g)
          report.skipped.push_back({"GPU curvature of " + spec.name, g.error().describe()});
        report.curvature.push_back(std::move(*c));
      }
      else {
        report.skipped.push_back({"curvature of " + spec.name, c.error().describe()});
        ++failures;
      }
    }
    bool exaggerated = false;
    for (const Axis& a : sweeps)
      for (Style s : a.styles) exaggerated = exaggerated || s == Style::Exaggerated;
    Mesh mesh = std::move(*geometry);
    PrepareOptions po;
    po.multiScaleLevels = exaggerated ? static_cast<int>(StyleParams{}.levels) : 0;
    if (auto r = prepareMesh(mesh, po); !r) {
      std::cerr << "ar-bench: skipping mesh '" << spec.name << "': " << r.error().describe() << "\n";
      report.skipped.push_back({"mesh " + spec.name, r.error().describe()});
      ++failures;
      continue;
    }

    for (const Axis& a : sweeps) {
      bool uses = false;
      for (const std::string& n : a.meshes) uses = uses || n == spec.name;
      if (!uses) continue;
      for (Style style : a.styles)
        for (const Resolution& res : a.res)
          for (int lod : a.lods)
            for (size_t si = 0; si < (lod == 0 ? a.sigmas.size() : 1); ++si)
              for (FilterMode filter : a.filters) {
                FrameCase c = makeCase(spec.name, res, style, lod, lod == 0 ? a.sigmas[si] : 0.0f, filter, mesh.autoAlpha);
                if (filter == FilterMode::Pyramid) {
                  // A row of the fast mode only where it changes a scale (else it is the exact row).
                  bool changes = false;
                  for (float sc : pipelineScales(c.params)) changes = changes || pyramidLevel(sc, c.params.pyramidMinSigma) > 0;
                  if (!changes) continue;
                }
                std::cerr << "ar-bench: " << spec.name << " " << res.w << "x" << res.h << " " << c.scalesLabel() << " "
                          << styleName(style) << "\n";
                auto f = benchFrame(**ctx, mesh, c, settings);
                if (!f) {
                  const std::string what = spec.name + " " + std::to_string(res.w) + "x" + std::to_string(res.h) + " " +
                                           c.scalesLabel() + " " + styleName(style);
                  std::cerr << "ar-bench: failed: " << what << ": " << f.error().describe() << "\n";
                  report.skipped.push_back({what, f.error().describe()});
                  ++failures;
                  continue;
                }
                report.frames.push_back(std::move(*f));
              }
    }
    if ((paired || !custom) && spec.name == sweeps.front().meshes.front()) {
      const Style style = sweeps.front().styles.front();
      for (const Resolution& res : sweeps.front().res) {
        const FrameCase base = makeCase(spec.name, res, style, 0, 2.0f, FilterMode::Exact, mesh.autoAlpha);
        for (const FrameCase& other : {makeCase(spec.name, res, style, 0, 8.0f, FilterMode::Pyramid, mesh.autoAlpha),
                                       makeCase(spec.name, res, style, 4, 0.0f, FilterMode::Pyramid, mesh.autoAlpha)}) {
          std::cerr << "ar-bench: paired " << spec.name << " " << res.w << "x" << res.h << " " << other.scalesLabel()
                    << " / " << base.scalesLabel() << "\n";
          auto pr = benchPaired(**ctx, mesh, base, other, settings);
          if (!pr) {
            report.skipped.push_back({"paired " + other.scalesLabel() + " / " + base.scalesLabel(), pr.error().describe()});
            ++failures;
            continue;
          }
          report.paired.push_back(std::move(*pr));
        }
      }
    }
  }
  if (start || !custom) {
    std::cerr << "ar-bench: start of a fresh process, cold and warm caches\n";
    auto st = measureStart(argv[0], Resolution{1280, 720});
    if (st) report.start.push_back(*st);
    else {
      report.skipped.push_back({"start (cold/warm)", st.error().describe()});
      ++failures;
    }
  }
  if (dump || !custom) {
    const Resolution size = !custom || resolutions.empty() ? Resolution{1920, 1080} : *parseResolution(resolutions.front());
    std::cerr << "ar-bench: frame dumper at " << size.w << "x" << size.h << "\n";
    auto d = measureDump(argv[0], size, 6);
    if (d) report.dump.push_back(*d);
    else {
      report.skipped.push_back({"frame dumper", d.error().describe()});
      ++failures;
    }
  }
  report.totalSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - startTime).count();

  const std::string md = toMarkdown(report);
  if (!markdownPath.empty()) {
    if (!writeFile(markdownPath, md)) {
      fail("cannot write " + markdownPath);
      return 4;
    }
  } else {
    std::cout << md;
  }
  if (!jsonPath.empty() && !writeFile(jsonPath, toJson(report))) {
    fail("cannot write " + jsonPath);
    return 4;
  }
  std::cerr << "ar-bench: done in " << report.totalSeconds << " s"
            << (failures ? ", " + std::to_string(failures) + " failed row(s)" : std::string()) << "\n";
  return failures ? 1 : 0;
}
