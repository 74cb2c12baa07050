// ar-dump: the offline frame dumper. A mesh (or the built-in default scene) in, one OpenEXR
// file per frame with the channels of SPEC.md section 11 and one sRGB PNG per style out.
// Every file is written atomically; bad input gets one line on stderr and a non-zero exit.
#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <functional>
#include <future>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/descriptor/params.hpp"
#include "engine/image/image_io.hpp"
#include "engine/mesh/prepare.hpp"
#include "engine/scene/default_scene.hpp"
#include "engine/styles/descriptor_colors.hpp"
#include "engine/styles/textures.hpp"
#include "engine/vk/context.hpp"
#include "renderer/frame_renderer.hpp"
#include "tools/dump_presets.hpp"
#include "engine/anim/coherence.hpp"
#include "engine/image/atomic_write.hpp"
#include "engine/anim/frame_curvature.hpp"
#include "engine/anim/gltf_animation.hpp"
#include "engine/anim/gpu_curvature.hpp"
#include "engine/anim/gpu_deform.hpp"

namespace fs = std::filesystem;
using namespace ar;

namespace {

std::atomic<bool> gInterrupted{false};
void onSignal(int) { gInterrupted = true; }

int fail(const std::string& message, int code = 1) {
  std::fprintf(stderr, "ar-dump: error: %s\n", message.c_str());
  return code;
}

int fail(const Error& e, int code = 1) {
  std::string m = e.message;
  if (e.vkResult != VK_SUCCESS) m += std::string(" (") + vkResultName(e.vkResult) + ")";
  return fail(m, code);
}

Result<std::vector<float>> parseFloats(const std::string& text, size_t count, const char* option) {
  std::vector<float> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stof(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return makeError(ErrorCode::InvalidArgument, std::string(option) + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != count)
    return makeError(ErrorCode::InvalidArgument, std::string(option) + " takes " + std::to_string(count) +
                                                     " comma-separated numbers, got '" + text + "'");
  return v;
}

// Checks that a folder exists (creating it) and accepts files.
Result<void> prepareOutputDir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    return makeError(ErrorCode::IoError, "cannot create output folder '" + dir + "'" + (ec ? ": " + ec.message() : ""));
  const fs::path probe = fs::path(dir) / ".ar-dump-write-test";
  FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) return makeError(ErrorCode::IoError, "output folder '" + dir + "' is not writable");
  std::fclose(f);
  fs::remove(probe, ec);
  return {};
}

// A small text file, written atomically (atomic_write.hpp).
Result<void> writeFileAtomically(const std::string& path, const std::string& text) {
  auto tmp = createTempSibling(path);
  if (!tmp) return tmp.error();
  if (!writeAllBytes(tmp->fd, text.data(), text.size())) {
    discardTempFile(*tmp);
    return makeError(ErrorCode::IoError, "cannot write '" + path + "'");
  }
  ::close(tmp->fd);
  return commitTempFile(*tmp, path);
}

std::string frameName(uint32_t frame, const char* suffix) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "frame_%04u%s", frame, suffix);
  return buf;
}

void progress(bool tty, uint32_t done, uint32_t total, double elapsed, const std::string& last) {
  const double eta = done ? elapsed / done * (total - done) : 0.0;
  if (tty) {
    const int width = 30;
    const int filled = static_cast<int>(width * done / std::max(total, 1u));
    std::fprintf(stderr, "\r[%s%s] %u/%u  %.1fs elapsed  ETA %.1fs ", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, total, elapsed, eta);
    if (done == total) std::fprintf(stderr, "\n");
  } else {
    std::fprintf(stderr, "frame %u/%u done (%s), %.1fs elapsed, ETA %.1fs\n", done, total, last.c_str(), elapsed, eta);
  }
  std::fflush(stderr);
}

// Takes rf's planes (a 1080p frame with every channel holds 240 MB of them, not worth a copy);
// the caller moves them back once the file is written.
ExrFrame exrFrameOf(RenderedFrame& rf, const FrameConfig& cfg, const Camera& cam, uint32_t frame, const double* time) {
  ExrFrame f;
  f.width = rf.width;
  f.height = rf.height;
  f.channels = std::move(rf.channels);
  const DescriptorParams& d = cfg.descriptor;
  f.attributes = {
      {"ar.sigma", d.sigma},
      {"ar.alpha", d.alpha},
      {"ar.alphaL", d.alphaL},
      {"ar.alphaLMode", std::string(d.alphaLMode == AlphaMode::Auto ? "auto" : "fixed")},
      {"ar.alphaLPercentile", d.alphaLPercentile},
      {"ar.gamma", d.gamma},
      {"ar.beta", d.beta},
      {"ar.epsilon", d.epsilon},
      {"ar.B", d.bits},
      {"ar.lod", std::string(lodModeName(d.lod))},
      {"ar.sigmaMin", d.sigmaMin},
      {"ar.sigmaMax", d.sigmaMax},
      {"ar.scales", d.scales},
      {"ar.filter", std::string(filterModeName(d.filter))},
      {"ar.pyramidMinSigma", d.pyramidMinSigma},
      {"ar.arm", cfg.style.arm},
      {"ar.xtoon", cfg.style.xtoon},
      {"ar.light", lightDirection(cfg.style)},
      {"ar.view", cam.view},
      {"ar.projection", cam.projection},
      {"ar.version", std::string("apparent_relief ") + AR_VERSION_STRING},
      {"ar.frame", static_cast<int>(frame)},
  };
  if (time) f.attributes.push_back({"ar.time", static_cast<float>(*time)});
  return f;
}

// --- figure views (docs/FIGURES.md): pictures of intermediate quantities --------------

const ExrChannel* channelOf(const RenderedFrame& rf, const char* name) {
  for (const auto& c : rf.channels)
    if (c.name == name) return &c;
  return nullptr;
}

// The curvedness normalization of SPEC section 6 applied to any squared gradient magnitude.
float unitCurvedness(double lambda, const DescriptorParams& d) {
  const double ln = std::pow(double(d.sigma), 2.0 * d.gamma) * std::max(lambda, 0.0);
  const double l0 = std::tanh(ln * scalingK(d.bits) / d.alphaL);
  return static_cast<float>(l0 / (std::exp(double(d.beta)) * (1.0 - l0) + l0));
}

// |∇(m·n_z)|² with the Gaussian derivative kernels of SPEC section 4 (clamp-to-edge): the
// gradient of surface slant that Figure 4(a) compares with the Di Zenzo curvedness.
std::vector<double> slantGradient(const std::vector<float>& nz, const std::vector<float>& mask, uint32_t w, uint32_t h,
                                  float sigma) {
  const std::vector<float> g = gaussianWeights(sigma), dg = gaussianDerivativeWeights(sigma);
  const int r = gaussianRadius(sigma);
  std::vector<double> a(nz.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = mask[i] > 0.5f ? nz[i] : 0.0;
  auto at = [&](const std::vector<double>& img, int x, int y) {
    x = std::clamp(x, 0, int(w) - 1);
    y = std::clamp(y, 0, int(h) - 1);
    return img[size_t(y) * w + x];
  };
  // Horizontal passes: derivative and smoothing along x; then the vertical ones.
  std::vector<double> dx(a.size()), sx(a.size()), out(a.size());
  for (int y = 0; y < int(h); ++y)
    for (int x = 0; x < int(w); ++x) {
      double d = 0.0, s = 0.0;
      for (int t = -r; t <= r; ++t) {
        const double v = at(a, x - t, y);
        d += v * dg[size_t(t + r)];
        s += v * g[size_t(t + r)];
      }
      dx[size_t(y) * w + x] = d;
      sx[size_t(y) * w + x] = s;
    }
  for (int y = 0; y < int(h); ++y)
    for (int x = 0; x < int(w); ++x) {
      double gx = 0.0, gy = 0.0;
      for (int t = -r; t <= r; ++t) {
        gx += at(dx, x, y - t) * g[size_t(t + r)];
        gy += at(sx, x, y - t) * dg[size_t(t + r)];
      }
      out[size_t(y) * w + x] = gx * gx + gy * gy;
    }
  return out;
}

// Writes the requested views of one frame: `convexity` (the Figure 2(a) colour of the
// object-space K* = (k1s, k2s)), `curvedness` (L as ink, 1 − L) and `slant` (the slant
// gradient normalized like L, as ink). Background takes the style background.
Result<std::vector<std::string>> writeViews(const RenderedFrame& rf, const FrameConfig& cfg,
                                            const std::vector<std::string>& views, const std::string& dir,
                                            uint32_t frame) {
  std::vector<std::string> written;
  const uint32_t w = rf.width, h = rf.height;
  const ExrChannel* mask = channelOf(rf, "mask");
  if (!mask) return makeError(ErrorCode::Internal, "views need the mask channel");
  for (const std::string& v : views) {
    Image img = Image::filled(w, h, 3);
    std::vector<double> slant;
    const ExrChannel *k1 = channelOf(rf, "k1s"), *k2 = channelOf(rf, "k2s"), *L = channelOf(rf, "L"),
                     *nz = channelOf(rf, "N.Z");
    if (v == "slant") {
      if (!nz) return makeError(ErrorCode::Internal, "the slant view needs N.Z");
      slant = slantGradient(nz->data, mask->data, w, h, cfg.descriptor.sigma);
    }
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const size_t i = size_t(y) * w + x;
        glm::vec3 c = cfg.style.background;
        if (mask->data[i] > 0.5f) {
          if (v == "convexity" && k1 && k2) c = descriptorColor({k1->data[i], k2->data[i]});
          if (v == "curvedness" && L) c = glm::vec3(1.0f - L->data[i]);
          if (v == "slant") c = glm::vec3(1.0f - unitCurvedness(slant[i], cfg.descriptor));
        }
        for (int k = 0; k < 3; ++k) img.at(x, y, k) = c[k];
      }
    const std::string png = (fs::path(dir) / frameName(frame, ("_" + v + ".png").c_str())).string();
    AR_TRY(writePng8(png, img, /*srgbEncode=*/true));
    written.push_back(png);
  }
  return written;
}

// Figure 2: the shape domain (column k1 from −1 to +1, row k2 from +1 to −1, SPEC section 9)
// in the Figure 2(a) colours, and the ARM as cel shows it; outside the unit disc light gray.
Result<std::vector<std::string>> writeDomain(const std::string& dir, uint32_t w, uint32_t h, const std::string& armName) {
  auto arm = loadArm(armName);
  if (!arm) return arm.error();
  Image colours = Image::filled(w, h, 3), cel = Image::filled(w, h, 3);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const glm::vec2 S(2.0f * (x + 0.5f) / w - 1.0f, 1.0f - 2.0f * (y + 0.5f) / h);
      glm::vec3 c(0.85f), e(0.85f);
      if (glm::length(S) <= 1.0f) {
        c = descriptorColor(S);
        const float u = (S.x + 1.0f) * 0.5f * arm->width - 0.5f, vv = (1.0f - S.y) * 0.5f * arm->height - 0.5f;
        const uint32_t ix = uint32_t(std::clamp(int(std::lround(u)), 0, int(arm->width) - 1));
        const uint32_t iy = uint32_t(std::clamp(int(std::lround(vv)), 0, int(arm->height) - 1));
        e = arm->channels <= 2 ? glm::vec3(1.0f - arm->at(ix, iy, 0))
                               : glm::vec3(arm->at(ix, iy, 0), arm->at(ix, iy, 1), arm->at(ix, iy, 2));
      }
      for (int k = 0; k < 3; ++k) {
        colours.at(x, y, k) = c[k];
        cel.at(x, y, k) = e[k];
      }
    }
  const std::string a = (fs::path(dir) / "domain_descriptor.png").string(), b = (fs::path(dir) / "domain_cel.png").string();
  AR_TRY(writePng8(a, colours, true));
  AR_TRY(writePng8(b, cel, true));
  return std::vector<std::string>{a, b};
}

// Finds `--NAME VALUE` or `--NAME=VALUE` in argv (the last one wins, like every option).
std::string scanOption(int argc, char** argv, const std::string& name) {
  std::string value;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == name && i + 1 < argc) value = argv[++i];
    else if (a.rfind(name + "=", 0) == 0) value = a.substr(name.size() + 1);
  }
  return value;
}

} // namespace

int main(int argc, char** argv) {
#ifdef __GLIBC__
  // Every frame allocates the same channel and picture buffers (8–25 MB each at 1080p) and the
  // writer thread frees them: keep freed memory in the heap instead of returning it to the
  // kernel (trimmed, or mmapped per allocation above the threshold), which zero-filled every
  // page again each frame (70 ms of a 1080p frame's read-back, measured).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
  CLI::App app{"ar-dump: renders Apparent Relief frames (OpenEXR channels of SPEC.md section 11 and one PNG per style)"};
  app.set_version_flag("--version", std::string("ar-dump ") + AR_VERSION_STRING);
  // Every option may be given twice (a preset's value, then the user's): the last one wins.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);

  // --- presets: their options go before the user's, so the user's override them --------
  const std::string presetName = scanOption(argc, argv, "--preset");
  std::string dataDir = scanOption(argc, argv, "--data");
  if (dataDir.empty()) dataDir = "../shared/data";
  std::vector<std::string> expanded{argv[0]};
  if (!presetName.empty()) {
    const dump::Preset* preset = dump::findPreset(presetName);
    if (!preset) return fail("unknown preset '" + presetName + "' (known: " + dump::presetNames() + ")", 2);
    if (preset->mesh[0] != '\0') {
      const std::string meshPath = (fs::path(dataDir) / preset->mesh).string();
      if (!fs::exists(meshPath))
        return fail("preset '" + presetName + "' needs " + meshPath + " (the shared data folder; see --data)", 2);
      expanded.insert(expanded.end(), {"--mesh", meshPath, "--width", "512", "--height", "512"});
    }
    expanded.insert(expanded.end(), preset->options.begin(), preset->options.end());
  }
  for (int i = 1; i < argc; ++i) expanded.emplace_back(argv[i]);
  std::vector<char*> expandedArgv;
  for (auto& a : expanded) expandedArgv.push_back(a.data());

  FrameConfig cfg;
  DescriptorParams& d = cfg.descriptor;
  StyleParams& s = cfg.style;
  std::string mesh, out = "out", alpha = "auto", lod = "off", filter = "exact", depthRange, focus, sigmaMap, light, styles = "all";
  std::string channels, device, camera = "auto", alphaL = "auto", views, presetOption, dataOption;
  float zoom = 1.0f;
  bool domain = false, listPresets = false;
  OrbitParams orbit;
  uint32_t frames = 1;
  float turntable = 360.0f;
  double fps = 24.0;
  std::string animationSel, frameRange, coherenceCsv;
  bool resume = false, noPipelineCache = false;
  std::string curvatureDevice = "gpu", pipelineCachePath;
  bool exportTextures = false, validation = false;
  std::string exrCompressionName = "zip";
  int exrZipLevel = 1;  // fastest: the module's RunDeflater, files about as large as libdeflate's level 1 (docs/PERFORMANCE.md)
  int pngLevel = 1;     // fastest: the module's deflate, 7% under zlib's level 1 on the default scene (docs/PERFORMANCE.md)
  int writerThreads = std::max(1, int(std::thread::hardware_concurrency()));
  const float kMaxSize = 16384.0f;

  app.add_option("mesh,--mesh", mesh, "mesh file (glTF/GLB, OBJ, PLY, OFF, STL); none = the built-in default scene");
  app.add_option("-o,--output", out, "output folder (created if missing)")->capture_default_str();
  app.add_option("--width", cfg.width, "image width in pixels [16, 16384]")->capture_default_str();
  app.add_option("--height", cfg.height, "image height in pixels [16, 16384]")->capture_default_str();
  app.add_option("--sigma", d.sigma, "scale σ in pixels [0.5, 64]")->capture_default_str();
  app.add_option("--alpha", alpha, "curvature scaling α > 0 in 1/mesh units, or 'auto' (90th percentile of |k|)")->capture_default_str();
  app.add_option("--alpha-l", alphaL,
                 "curvedness scaling αL > 0, or 'auto' (a percentile of λ_n over the covered pixels of the first "
                 "frame, held for the whole sequence)")
      ->capture_default_str();
  app.add_option("--alpha-l-percentile", d.alphaLPercentile, "percentile (0, 100] that --alpha-l auto takes")
      ->capture_default_str();
  app.add_option("--gamma", d.gamma, "scale normalization γ [0, 2]")->capture_default_str();
  app.add_option("--beta", d.beta, "emphasis β [-10, 10] (0 = identity)")->capture_default_str();
  app.add_option("--epsilon", d.epsilon, "transition width ε (0, 1]")->capture_default_str();
  app.add_option("--lod", lod, "LOD blend: off|uniform|depth|focus|map")->capture_default_str();
  app.add_option("--scales", d.scales, "number of LOD scales [2, 8]")->capture_default_str();
  app.add_option("--sigma-min", d.sigmaMin, "smallest LOD scale [0.5, 64]")->capture_default_str();
  app.add_option("--sigma-max", d.sigmaMax, "largest LOD scale [0.5, 64]")->capture_default_str();
  app.add_option("--depth-range", depthRange, "depth LOD: NEAR,FAR in mesh units (σ_min at NEAR, σ_max at FAR)");
  app.add_option("--focus", focus, "focus LOD: X,Y focus point in pixels (default: image centre)");
  app.add_option("--focus-radius", d.focusRadius, "focus LOD: radius r > 0 in pixels")->capture_default_str();
  app.add_option("--sigma-map", sigmaMap, "map LOD: PNG/EXR image of σ values (first channel)");
  app.add_option("--filter", filter, "filtering: exact (SPEC) or pyramid (fast mode for σ >= 2 x --pyramid-min-sigma)")
      ->capture_default_str();
  app.add_option("--pyramid-min-sigma", d.pyramidMinSigma, "pyramid: smallest σ at a reduced level [2, 64]")
      ->capture_default_str();
  app.add_option("--arm", s.arm, "ARM: a built-in name (" + [] {
    std::string n;
    for (auto& a : builtinArmNames()) n += (n.empty() ? "" : "|") + a;
    return n;
  }() + ") or a PNG/EXR file")->capture_default_str();
  app.add_option("--xtoon", s.xtoon, "X-Toon texture: a built-in name or a PNG/EXR file")->capture_default_str();
  app.add_option("--light", light, "light direction X,Y,Z in camera space (towards the light)");
  app.add_option("--minimal-band", s.minimalBand, "minimal: antialiasing band w [0, 1] (0 = hard threshold)")
      ->capture_default_str();
  app.add_option("--exaggeration-a", s.exaggerationA, "exaggerated: clamping coefficient a (0, 1000]")
      ->capture_default_str();
  app.add_option("--ambient", s.ambient, "exaggerated: ambient term [0, 1]")->capture_default_str();
  app.add_option("--beta-max", s.betaMax, "exaggerated: β_max of the per-level emphasis [0, 30]")->capture_default_str();
  app.add_option("--levels", s.levels, "exaggerated: number N of smoothed normal levels [1, 16]")->capture_default_str();
  app.add_option("--style", styles, "styles: cel,cartoon,minimal,exaggerated,descriptor or all")->capture_default_str();
  app.add_option("--channels", channels, "comma-separated EXR channels (SPEC.md section 11 names); default all");
  app.add_option("--azimuth", orbit.azimuthDeg, "camera azimuth in degrees")->capture_default_str();
  app.add_option("--elevation", orbit.elevationDeg, "camera elevation in degrees (-90, 90)")->capture_default_str();
  app.add_option("--distance", orbit.distance, "camera distance from the bounding-box centre; 0 = frame the mesh")->capture_default_str();
  app.add_option("--fov", orbit.fovYDeg, "vertical field of view in degrees (1, 170)")->capture_default_str();
  app.add_option("--camera", camera, "auto (the glTF camera when the file has one, else orbit) | orbit | gltf")->capture_default_str();
  app.add_option("--frames", frames, "number of frames [1, 100000]")->capture_default_str();
  auto* turntableOpt = app.add_option("--turntable", turntable, "degrees of azimuth covered by the frames (default 360; animated glTF: 0)")
                          ->capture_default_str();
  app.add_option("--fps", fps, "animated glTF: frames per second; frame i is at time i / fps (0, 1000]")->capture_default_str();
  auto* animationOpt = app.add_option("--animation", animationSel, "animated glTF: the animation, by name or index (default 0)");
  app.add_option("--frame-range", frameRange, "render only the absolute frames A-B of the --frames sequence (render farms)");
  app.add_option("--curvature-device", curvatureDevice, "animated glTF: per-frame skinning and curvature on the gpu (default) or the cpu")
      ->check(CLI::IsMember({"gpu", "cpu"}));
  app.add_flag("--no-pipeline-cache", noPipelineCache, "do not read or write the persistent pipeline cache");
  app.add_option("--pipeline-cache", pipelineCachePath, "pipeline cache file (default: under $XDG_CACHE_HOME/apparent_relief)");
  app.add_flag("--resume", resume, "skip frames whose files all exist; remove stale temporaries first");
  app.add_option("--coherence", coherenceCsv, "write the frame-to-frame change of S and the mesh motion to this CSV file");
  app.add_option("--zoom", zoom, "orbit camera: distance as a multiple of the framing distance (0, 100]")
      ->capture_default_str();
  app.add_option("--views", views,
                 "extra PNGs per frame: convexity (colour of K*), curvedness (L as ink), slant (slant gradient as ink)");
  app.add_flag("--domain", domain, "write the shape domain in the Figure 2(a) colours and the ARM as cel shows it, and exit");
  app.add_option("--preset", presetOption, "a figure of the paper (docs/FIGURES.md): " + dump::presetNames());
  app.add_option("--data", dataOption, "the shared data folder that presets read meshes from")->default_str(dataDir);
  app.add_flag("--list-presets", listPresets, "print every preset with the options it stands for, and exit");
  app.add_option("--exr-compression", exrCompressionName, "EXR compression, lossless: none|rle|zips|zip|piz")
      ->capture_default_str();
  app.add_option("--exr-zip-level", exrZipLevel, "EXR zip/zips: deflate level 1 (fastest, the module's own) to 9 (smallest)")->capture_default_str();
  app.add_option("--png-compression", pngLevel, "PNG level 0 (store) to 9 (smallest); 1, the fastest, is the module's own deflate")->capture_default_str();
  app.add_option("--threads", writerThreads, "threads that compress an EXR frame's chunks (0 = the writing thread alone)")
      ->capture_default_str();
  app.add_option("--device", device, "Vulkan device name substring");
  app.add_flag("--validation", validation, "enable the Khronos validation layer");
  app.add_flag("--export-textures", exportTextures, "write the built-in ARMs and X-Toon textures as 16-bit PNGs to -o DIR and exit");
  try {
    app.parse(static_cast<int>(expandedArgv.size()), expandedArgv.data());
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(std::string(e.what()) + " (see --help)", 2);
  }
  auto exrCompression = parseExrCompression(exrCompressionName);
  if (!exrCompression) return fail(exrCompression.error().message + " (--exr-compression)", 2);
  if (exrZipLevel < 1 || exrZipLevel > 9) return fail("--exr-zip-level " + std::to_string(exrZipLevel) + " is outside 1..9", 2);
  if (pngLevel < 0 || pngLevel > 9) return fail("--png-compression " + std::to_string(pngLevel) + " is outside 0..9", 2);
  if (writerThreads < 0 || writerThreads > 256) return fail("--threads " + std::to_string(writerThreads) + " is outside 0..256", 2);
  setExrWriterThreads(writerThreads);

  if (listPresets) {
    for (const auto& p : dump::presets()) {
      std::printf("%-12s Figure %s\n             ", p.name, p.figure);
      if (p.mesh[0] != '\0') std::printf(" --mesh %s/%s --width 512 --height 512", dataDir.c_str(), p.mesh);
      for (const auto& o : p.options) std::printf(" %s", o.c_str());
      std::printf("\n");
    }
    return 0;
  }
  if (exportTextures) {
    auto r = exportBuiltinTextures(out);
    if (!r) return fail(r.error().message);
    std::printf("wrote the built-in textures to %s\n", out.c_str());
    return 0;
  }

  // --- parameters -------------------------------------------------------------------
  if (cfg.width < 16 || cfg.height < 16 || cfg.width > kMaxSize || cfg.height > kMaxSize)
    return fail("resolution " + std::to_string(cfg.width) + "x" + std::to_string(cfg.height) + " is outside [16, 16384] per side", 2);
  if (frames < 1 || frames > 100000) return fail("--frames must be in [1, 100000]", 2);
  if (!std::isfinite(turntable)) return fail("--turntable must be finite", 2);
  if (!(fps > 0.0 && fps <= 1000.0)) return fail("--fps must be in (0, 1000]", 2);
  uint32_t firstFrame = 0, lastFrame = frames - 1;
  if (!frameRange.empty()) {
    unsigned a = 0, b = 0;
    char tail = 0;
    if (std::sscanf(frameRange.c_str(), "%u-%u%c", &a, &b, &tail) != 2 || a > b || b >= frames)
      return fail("--frame-range must be A-B with 0 <= A <= B < --frames (" + std::to_string(frames) + "), got '" + frameRange + "'", 2);
    firstFrame = a;
    lastFrame = b;
  }
  if (alpha == "auto") {
    d.alphaMode = AlphaMode::Auto;
  } else {
    auto v = parseFloats(alpha, 1, "--alpha");
    if (!v) return fail(v.error().message + " (or 'auto')", 2);
    d.alphaMode = AlphaMode::Fixed;
    d.alpha = (*v)[0];
  }
  if (alphaL == "auto") {
    d.alphaLMode = AlphaMode::Auto;
  } else {
    auto v = parseFloats(alphaL, 1, "--alpha-l");
    if (!v) return fail(v.error().message + " (or 'auto')", 2);
    d.alphaLMode = AlphaMode::Fixed;
    d.alphaL = (*v)[0];
  }
  if (!(zoom > 0.0f && zoom <= 100.0f)) return fail("--zoom must be in (0, 100]", 2);
  std::vector<std::string> viewList;
  if (!views.empty()) {
    std::stringstream ss(views);
    std::string v;
    while (std::getline(ss, v, ',')) {
      if (v != "convexity" && v != "curvedness" && v != "slant")
        return fail("unknown view '" + v + "' (known: convexity, curvedness, slant)", 2);
      viewList.push_back(v);
    }
  }
  auto lodMode = parseLodMode(lod);
  if (!lodMode) return fail(lodMode.error().message, 2);
  d.lod = *lodMode;
  auto filterMode = parseFilterMode(filter);
  if (!filterMode) return fail(filterMode.error().message, 2);
  d.filter = *filterMode;
  if (!depthRange.empty()) {
    auto v = parseFloats(depthRange, 2, "--depth-range");
    if (!v) return fail(v.error().message, 2);
    d.depthNear = (*v)[0];
    d.depthFar = (*v)[1];
  }
  d.focusX = cfg.width * 0.5f;
  d.focusY = cfg.height * 0.5f;
  if (!focus.empty()) {
    auto v = parseFloats(focus, 2, "--focus");
    if (!v) return fail(v.error().message, 2);
    d.focusX = (*v)[0];
    d.focusY = (*v)[1];
  }
  if (!light.empty()) {
    auto v = parseFloats(light, 3, "--light");
    if (!v) return fail(v.error().message, 2);
    s.light = glm::vec3((*v)[0], (*v)[1], (*v)[2]);
  }
  auto styleList = parseStyleList(styles);
  if (!styleList) return fail(styleList.error().message, 2);
  cfg.styles = *styleList;
  if (auto r = validate(d); !r) return fail(r.error().message, 2);
  if (auto r = validate(s); !r) return fail(r.error().message, 2);
  if (d.lod == LodMode::Map && sigmaMap.empty()) return fail("--lod map needs --sigma-map FILE", 2);
  if (d.lod != LodMode::Map && !sigmaMap.empty()) return fail("--sigma-map is only used with --lod map", 2);
  if (camera != "auto" && camera != "orbit" && camera != "gltf") return fail("--camera must be auto, orbit or gltf", 2);
  const std::vector<std::string> known = allChannelNames(cfg.styles);
  if (!channels.empty()) {
    std::stringstream ss(channels);
    std::string c;
    while (std::getline(ss, c, ',')) {
      if (std::find(known.begin(), known.end(), c) == known.end())
        return fail("unknown channel '" + c + "' (a SPEC.md section 11 name of an enabled style)", 2);
      cfg.channels.push_back(c);
    }
  }
  // Textures are checked before any heavy work.
  if (auto a = loadArm(s.arm); !a) return fail("--arm: " + a.error().message, 2);
  if (auto x = loadXToon(s.xtoon); !x) return fail("--xtoon: " + x.error().message, 2);
  Image sigmaImage;
  if (!sigmaMap.empty()) {
    auto img = loadImage(sigmaMap);
    if (!img) return fail("--sigma-map: " + img.error().message, 2);
    sigmaImage = std::move(*img);
  }
  // Views read channels back: make sure the ones they need are there.
  if (!viewList.empty() && !cfg.channels.empty())
    for (const char* c : {"mask", "k1s", "k2s", "L", "N.Z"})
      if (std::find(cfg.channels.begin(), cfg.channels.end(), c) == cfg.channels.end()) cfg.channels.push_back(c);
  if (auto r = prepareOutputDir(out); !r) return fail(r.error().message);
  if (domain) {
    auto w = writeDomain(out, cfg.width, cfg.height, s.arm);
    if (!w) return fail(w.error().message);
    std::printf("ar-dump: the shape domain (%ux%u) in %s\n", cfg.width, cfg.height, fs::absolute(out).c_str());
    return 0;
  }

  // --- device: before the mesh work, so that a missing driver fails in milliseconds -----
  StandaloneOptions so;
  so.deviceName = device;
  so.validation = validation;
  so.pipelineCache = !noPipelineCache;
  so.pipelineCachePath = pipelineCachePath;
  auto ctx = VulkanContext::createStandalone(so);
  if (!ctx) return fail(ctx.error());

  // --- mesh -------------------------------------------------------------------------
  const auto t0 = std::chrono::steady_clock::now();
  const bool exaggerated = std::find(cfg.styles.begin(), cfg.styles.end(), Style::Exaggerated) != cfg.styles.end();
  Mesh m;
  PrepareOptions po;
  po.multiScaleLevels = exaggerated ? static_cast<int>(s.levels) : 0;
  // Animated glTF: played when the file has an animation and several frames (or --animation)
  // are asked for. Topology, welding and α come from the rest pose (the animation's first
  // key); each frame's mesh is the pose at t = i / fps, its curvatures recomputed.
  std::optional<AnimatedAsset> anim;
  int animIndex = -1;
  if (!mesh.empty() && isGltfPath(mesh) && (frames > 1 || animationOpt->count() > 0)) {
    auto a = loadAnimatedGltf(mesh);
    if (!a) return fail(mesh + ": " + a.error().message);
    if (!a->animations().empty() || animationOpt->count() > 0) {
      auto which = a->findAnimation(animationSel);
      if (!which) return fail(which.error().message, 2);
      animIndex = *which;
      anim = std::move(*a);
    }
  }
  // The CPU path of a frame: the rest topology at the frame's positions (frame_curvature.hpp).
  auto meshAtFrame = [&](uint32_t f) -> Result<Mesh> {
    auto pose = anim->pose(animIndex, double(f) / fps);
    if (!pose) return pose.error();
    auto fm = meshAtPositions(m, deformPositions(anim->deformation(), *pose), po.multiScaleLevels);
    if (!fm) return Error{fm.error().code, "frame " + std::to_string(f) + ": " + fm.error().message};
    return fm;
  };
  if (anim && turntableOpt->count() == 0) turntable = 0.0f;  // the camera stays put under animation
  if (mesh.empty()) {
    m = defaultSceneGeometry();
    if (auto r = prepareMesh(m, po); !r) return fail("default scene: " + r.error().message);
  } else if (anim) {
    auto rest = anim->meshAt(animIndex, animIndex >= 0 ? anim->animations()[size_t(animIndex)].start : 0.0);
    if (!rest) return fail(mesh + ": " + rest.error().message);
    if (auto r = prepareMesh(*rest, po); !r) return fail(mesh + ": rest pose: " + r.error().message);
    m = std::move(*rest);
  } else {
    auto pm = prepareMesh(mesh, po);
    if (!pm) return fail(mesh + ": " + pm.error().message);
    m = std::move(*pm);
  }
  if (!mesh.empty())
    for (const auto& w : m.report.warnings) std::fprintf(stderr, "ar-dump: warning: %s\n", w.c_str());
  if (d.alphaMode == AlphaMode::Auto) d.alpha = m.autoAlpha;
  if (!(d.alpha > 0.0f) || !std::isfinite(d.alpha)) return fail("automatic alpha is not positive for this mesh; pass --alpha");
  if (camera == "gltf" && !m.camera) return fail("--camera gltf: the input has no camera");
  const bool useGltfCamera = m.camera && camera != "orbit";

  const float aspect = float(cfg.width) / float(cfg.height);
  // The points the orbit camera frames: the mesh, or under animation the corners of its
  // bounds over every frame of the sequence (so that every frame range frames it alike).
  std::vector<glm::vec3> framed = m.positions;
  if (anim) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (uint32_t f = 0; f < frames; ++f) {
      auto pose = anim->pose(animIndex, double(f) / fps);
      if (!pose) return fail(pose.error().message);
      for (const auto& q : deformPositions(anim->deformation(), *pose)) {
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
      }
    }
    framed.clear();
    for (int c = 0; c < 8; ++c) framed.push_back({c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z});
  }
  auto cameraFor = [&](uint32_t f) -> Result<Camera> {
    Camera cam;
    if (useGltfCamera) {
      cam.view = m.camera->view;
      cam.fovY = m.camera->yfov;
      cam.zNear = m.camera->znear;
      cam.zFar = m.camera->zfar > 0.0f ? m.camera->zfar : 1000.0f * m.camera->znear;
      cam.projection = perspectiveVulkan(cam.fovY, aspect, cam.zNear, cam.zFar);
      return cam;
    }
    OrbitParams o = orbit;
    if (frames > 1) o.azimuthDeg += turntable * float(f) / float(frames);
    if (zoom != 1.0f && o.distance == 0.0f) {
      // The framing distance, from the fitted camera's eye to the bounding-box centre.
      auto fit = orbitCameraFit(framed, aspect, o);
      if (!fit) return fit.error();
      glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
      for (const auto& q : framed) {
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
      }
      const glm::vec3 eye(glm::inverse(fit->view)[3]);
      o.distance = zoom * glm::length(eye - 0.5f * (lo + hi));
    }
    return orbitCameraFit(framed, aspect, o);
  };

  // --- graph ---------------------------------------------------------------------
  if (d.alphaLMode == AlphaMode::Auto) {
    // Automatic αL (SPEC section 6): one single-scale render of the first frame at σ, its λ
    // over the covered pixels, held for the whole sequence (no breathing under animation).
    FrameConfig probeCfg = cfg;
    probeCfg.descriptor.lod = LodMode::Off;
    probeCfg.styles = {Style::Descriptor};
    probeCfg.channels = {"lambda", "mask"};
    probeCfg.timestamps = false;
    auto probe = FrameRenderer::create(**ctx, m, probeCfg);
    if (!probe) return fail(probe.error());
    auto cam0 = cameraFor(0);
    if (!cam0) return fail(cam0.error().message, 2);
    (*probe)->setCamera(*cam0);
    if (anim) {  // absolute frame 0, whatever --frame-range says
      auto m0 = meshAtFrame(0);
      if (!m0) return fail(m0.error());
      if (auto r = (*probe)->updateMesh(*m0); !r) return fail(r.error());
    }
    auto pf = (*probe)->render();
    if (!pf) return fail(pf.error());
    const ExrChannel *lam = channelOf(*pf, "lambda"), *mk = channelOf(*pf, "mask");
    if (!lam || !mk) return fail("automatic alphaL: the probe frame lacks lambda or mask");
    auto a = autoAlphaL(lam->data, mk->data, d.sigma, d.gamma, d.alphaLPercentile);
    if (!a) return fail(a.error().message);
    d.alphaL = *a;
  }
  auto renderer = FrameRenderer::create(**ctx, m, cfg, sigmaMap.empty() ? nullptr : &sigmaImage);
  if (!renderer) return fail(renderer.error());
  // GPU path of an animation: skinning/morphing and Rusinkiewicz curvature recorded before the
  // frame graph in the same submission; the G-buffer raster draws the recomputed vertices.
  std::unique_ptr<GpuDeform> gpuDeform;
  std::unique_ptr<GpuCurvature> gpuCurvature;
  if (anim && curvatureDevice == "gpu") {
    auto gd = GpuDeform::create(**ctx, anim->deformation(), GpuDeformOptions{1});
    if (!gd) return fail(gd.error());
    gpuDeform = std::move(*gd);
    GpuCurvatureOptions co;
    co.framesInFlight = 1;
    co.normalLevels = po.multiScaleLevels;
    co.featureSize = m.featureSize;
    auto gc = GpuCurvature::create(**ctx, m, co);
    if (!gc) return fail(gc.error());
    gpuCurvature = std::move(*gc);
    const GBufferGeometry g{gpuCurvature->vertices().handle(), gpuCurvature->indices().handle(),
                            gpuCurvature->normalLevels().handle(), gpuCurvature->indexCount(), gpuCurvature->levelCount()};
    if (auto r = (*renderer)->setGeometry(g); !r) return fail(r.error());
  }

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  // A file-size limit (ulimit -f) must fail a write with EFBIG, reported like a full disk,
  // not kill the process with SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  const bool tty = isatty(fileno(stderr));
  std::vector<std::string> written;

  // The files of a frame: its EXR and one PNG per style (views are extras, not checked).
  auto frameFiles = [&](uint32_t f) {
    std::vector<std::string> files{(fs::path(out) / frameName(f, ".exr")).string()};
    for (Style st : cfg.styles)
      files.push_back((fs::path(out) / frameName(f, (std::string("_") + styleName(st) + ".png").c_str())).string());
    return files;
  };
  {
    // Stale temporaries of this tool's own naming (an interrupted run) are removed; frames of
    // another run in the folder are named, since a rerun overwrites only colliding names.
    std::error_code ec;
    size_t stale = 0, others = 0;
    for (const auto& e : fs::directory_iterator(out, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("frame_", 0) != 0) continue;
      if (n.find(".tmp-") != std::string::npos || (n.size() > 5 && n.compare(n.size() - 5, 5, ".part") == 0)) {
        fs::remove(e.path(), ec);
        ++stale;
      } else {
        unsigned num = 0;
        if (std::sscanf(n.c_str(), "frame_%u", &num) == 1 && (num < firstFrame || num > lastFrame || !resume)) ++others;
      }
    }
    if (stale) std::fprintf(stderr, "ar-dump: removed %zu stale temporary file%s of an interrupted run\n", stale, stale == 1 ? "" : "s");
    if (others && !resume)
      std::fprintf(stderr, "ar-dump: warning: %s already holds %zu frame file%s; files of the same name are replaced "
                           "(use --resume to complete a run, or an empty folder)\n", out.c_str(), others, others == 1 ? "" : "s");
  }
  // Coherence needs S and the mask of consecutive frames.
  const bool wantCoherence = frames > 1;
  if (wantCoherence && !cfg.channels.empty() && !coherenceCsv.empty())
    for (const char* c : {"S.X", "S.Y", "mask"})
      if (std::find(cfg.channels.begin(), cfg.channels.end(), c) == cfg.channels.end()) {
        return fail(std::string("--coherence needs the channel ") + c + " in --channels", 2);
      }
  std::vector<std::pair<uint32_t, FrameCoherence>> coherence;
  std::vector<float> prevSx, prevSy, prevMask;
  std::vector<glm::vec3> prevPositions;
  bool havePrev = false;

  const auto tStart = std::chrono::steady_clock::now();
  double gpuMs = 0.0;
  struct {
    double submit = 0, readback = 0, png = 0, exr = 0, wait = 0;
  } stages;  // summed over the rendered frames, ms
  uint32_t rendered = 0, skipped = 0;
  // When each rendered frame was handed to the writer (s since tStart) and each frame's graph
  // time, for the steady-state rate: the first frame also pays lavapipe's shader compilation and
  // has no frame to overlap with, and the last frame's files are written with nothing beside
  // them. From one hand-off to the next is one frame's render, read-back and wait for the
  // writer: what each further frame costs a long run.
  std::vector<double> handedAt, frameGpuMs;
  const uint32_t todo = lastFrame - firstFrame + 1;
  // Frame N's files are written on a second thread while frame N+1 renders (the device, or
  // lavapipe's threads, and the encoders overlap). At most one frame is in flight: its result
  // is collected before the next one is handed over, and before the run ends; a failing run
  // still waits for it (the future's destructor), so no frame is cut short by our own exit.
  struct WriteJob {
    RenderedFrame rf;
    Camera cam;
    uint32_t f = 0;
    double time = 0.0;
    bool animated = false;
    bool alone = false;  // the run's last frame: nothing renders beside its files
  };
  // Gives the frame back when its files are written: the next render() reuses its buffers.
  auto writeFrame = [&](WriteJob job) -> Result<RenderedFrame> {
    // A frame's files appear together: each is written (atomically) under a `.part` name,
    // then all are renamed to their final names, the EXR last. A frame is complete when its
    // EXR exists; --resume and the start-up scan remove `.part` files of an interrupted run.
    std::vector<std::pair<std::string, std::string>> staged;  // (part, final)
    auto discardStaged = [&] {
      std::error_code ec;
      for (const auto& [part, fin] : staged) fs::remove(part, ec);
    };
    // The PNGs, staged into `into`; how long they took into `ms`.
    auto writePngs = [&](std::vector<std::pair<std::string, std::string>>& into, double& ms) -> Result<void> {
      const auto t = std::chrono::steady_clock::now();
      for (const auto& [style, img] : job.rf.styles) {
        const std::string png = (fs::path(out) / frameName(job.f, (std::string("_") + styleName(style) + ".png").c_str())).string();
        auto r = writePng8(png + ".part", img, /*srgbEncode=*/true, pngLevel);
        into.emplace_back(png + ".part", png);  // a failed write may leave its part: discarded with the rest
        if (!r) return r.error();
      }
      ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
      return {};
    };
    // Every frame but the run's last writes its PNGs, then its EXR, beside the next frame's
    // render (on two cores both stages already compete with it). The last frame runs alone:
    // its PNGs go on a thread of their own beside the EXR, whose chunk encoders leave a core
    // idle part of the time.
    std::vector<std::pair<std::string, std::string>> pngStaged;
    double pngMs = 0.0;
    std::future<Result<void>> pngs;
    if (job.alone) pngs = std::async(std::launch::async, [&] { return writePngs(pngStaged, pngMs); });
    else if (auto r = writePngs(pngStaged, pngMs); !r) {
      staged = std::move(pngStaged);
      discardStaged();
      return r.error();
    }
    const std::string exr = (fs::path(out) / frameName(job.f, ".exr")).string();
    const auto tExr0 = std::chrono::steady_clock::now();
    ExrFrame exrFrame = exrFrameOf(job.rf, cfg, job.cam, job.f, job.animated ? &job.time : nullptr);
    exrFrame.compression = *exrCompression;
    exrFrame.zipLevel = exrZipLevel;
    auto exrWritten = writeExrFrame(exr + ".part", exrFrame);
    job.rf.channels = std::move(exrFrame.channels);
    const auto tExr = std::chrono::steady_clock::now();
    const Result<void> pngWritten = pngs.valid() ? pngs.get() : Result<void>{};
    staged = std::move(pngStaged);
    staged.emplace_back(exr + ".part", exr);
    if (!pngWritten) {
      discardStaged();
      return pngWritten.error();
    }
    if (!exrWritten) {
      discardStaged();
      return exrWritten.error();
    }
    stages.png += pngMs;
    stages.exr += std::chrono::duration<double, std::milli>(tExr - tExr0).count();
    for (const auto& [part, fin] : staged) {
      std::error_code ec;
      fs::rename(part, fin, ec);
      if (ec) {
        discardStaged();
        return makeError(ErrorCode::IoError, "cannot rename " + part + " to " + fin + ": " + ec.message());
      }
      written.push_back(fin);
    }
    if (!viewList.empty()) {
      auto v = writeViews(job.rf, cfg, viewList, out, job.f);
      if (!v) return v.error();
      written.insert(written.end(), v->begin(), v->end());
    }
    return std::move(job.rf);
  };
  std::future<Result<RenderedFrame>> pending;
  uint32_t pendingFrame = 0;
  RenderedFrame spare;  // a written frame whose buffers the next render() reuses
  auto collect = [&]() -> Result<void> {
    if (!pending.valid()) return {};
    const auto t = std::chrono::steady_clock::now();
    Result<RenderedFrame> r = pending.get();
    stages.wait += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
    if (!r) return r.error();
    spare = std::move(*r);
    ++rendered;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - tStart).count();
    progress(tty, rendered + skipped, todo, elapsed, frameName(pendingFrame, ""));
    return {};
  };
  for (uint32_t f = firstFrame; f <= lastFrame; ++f) {
    if (gInterrupted) {
      (void)collect();
      return fail("interrupted after " + std::to_string(rendered) + " complete frames");
    }
    if (resume) {
      const auto files = frameFiles(f);
      if (std::all_of(files.begin(), files.end(), [](const std::string& p) { return fs::exists(p); })) {
        ++skipped;
        havePrev = false;
        continue;
      }
    }
    auto cam = cameraFor(f);
    if (!cam) return fail(cam.error().message, 2);
    (*renderer)->setCamera(*cam);
    std::vector<glm::vec3> positions;
    double time = 0.0;
    std::function<void(VkCommandBuffer)> before;
    PoseFrame pose;
    Error recordError;
    if (anim) {
      time = double(f) / fps;
      auto p = anim->pose(animIndex, time);
      if (!p) return fail(p.error());
      pose = std::move(*p);
      positions = deformPositions(anim->deformation(), pose);
      if (gpuCurvature) {
        before = [&](VkCommandBuffer cmd) {
          auto r = gpuDeform->record(cmd, pose);
          if (r) r = gpuCurvature->record(cmd, PositionSource{gpuDeform->positions().handle(), 0, GpuDeform::kPositionStride});
          if (!r) recordError = r.error();
        };
      } else {
        auto fm = meshAtFrame(f);
        if (!fm) return fail(fm.error());
        if (auto r = (*renderer)->updateMesh(*fm); !r) return fail(r.error());
      }
    }
    auto rf = (*renderer)->render(before, std::move(spare));
    spare = RenderedFrame{};
    if (!recordError.message.empty()) return fail(recordError);
    if (!rf) return fail(rf.error());
    gpuMs += rf->gpuMilliseconds;
    frameGpuMs.push_back(rf->gpuMilliseconds);
    stages.submit += rf->submitMilliseconds;
    stages.readback += rf->readbackMilliseconds;
    if (wantCoherence) {
      const ExrChannel *sx = channelOf(*rf, "S.X"), *sy = channelOf(*rf, "S.Y"), *mk = channelOf(*rf, "mask");
      if (sx && sy && mk) {
        if (havePrev) {
          FrameCoherence c = descriptorChange(prevSx, prevSy, prevMask, sx->data, sy->data, mk->data);
          if (anim) addMotion(c, prevPositions, positions);
          coherence.emplace_back(f, c);
        }
        prevSx = sx->data;
        prevSy = sy->data;
        prevMask = mk->data;
        prevPositions = std::move(positions);
        havePrev = true;
      }
    }
    if (auto r = collect(); !r) return fail(r.error().message);
    pending = std::async(std::launch::async, writeFrame, WriteJob{std::move(*rf), *cam, f, time, anim.has_value(), f == lastFrame});
    pendingFrame = f;
    handedAt.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - tStart).count());
  }
  if (auto r = collect(); !r) return fail(r.error().message);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - tStart).count();
  const double prep = std::chrono::duration<double>(tStart - t0).count();
  std::printf("ar-dump: %u frame%s of %ux%u (%s), %zu files in %s\n", rendered, rendered == 1 ? "" : "s", cfg.width, cfg.height,
              mesh.empty() ? "default scene" : mesh.c_str(), written.size(), fs::absolute(out).c_str());
  if (skipped) std::printf("ar-dump: %u complete frame%s skipped (--resume)\n", skipped, skipped == 1 ? "" : "s");
  if (anim)
    std::printf("ar-dump: animation %d '%s', frames %u-%u at %g fps (t = %.4g..%.4g s)\n", animIndex,
                anim->animations()[size_t(animIndex)].name.c_str(), firstFrame, lastFrame, fps, firstFrame / fps, lastFrame / fps);
  if (!coherence.empty()) {
    double meanSum = 0.0, maxS = 0.0, motionSum = 0.0, maxMotion = 0.0;
    for (const auto& [f, c] : coherence) {
      meanSum += c.meanDeltaS;
      maxS = std::max(maxS, c.maxDeltaS);
      motionSum += c.meanMotion;
      maxMotion = std::max(maxMotion, c.maxMotion);
    }
    const double n = double(coherence.size());
    std::printf("ar-dump: coherence over %zu frame pairs: mean |dS| %.4g, max |dS| %.4g; mesh motion mean %.4g, max %.4g per frame\n",
                coherence.size(), meanSum / n, maxS, motionSum / n, maxMotion);
    if (!coherenceCsv.empty()) {
      std::string csv = "frame,pixels,mean_dS,max_dS,mean_motion,max_motion\n";
      char line[256];
      for (const auto& [f, c] : coherence) {
        std::snprintf(line, sizeof line, "%u,%zu,%.9g,%.9g,%.9g,%.9g\n", f, c.pixels, c.meanDeltaS, c.maxDeltaS, c.meanMotion, c.maxMotion);
        csv += line;
      }
      if (auto r = writeFileAtomically(coherenceCsv, csv); !r) return fail(r.error().message);
    }
  }
  if (rendered) {
    const double n = rendered, wall = 1000.0 * total / n;
    std::printf("ar-dump: %.1f ms per frame (graph timestamps %.1f ms), setup %.2f s\n", wall, gpuMs / n, prep);
    if (rendered >= 2 && handedAt.size() == rendered && frameGpuMs.size() == rendered) {
      const double m = rendered - 1;
      std::printf("ar-dump: steady state, frames 2-%u: %.1f ms per frame (graph timestamps %.1f ms)\n", rendered,
                  1000.0 * (handedAt.back() - handedAt.front()) / m, (gpuMs - frameGpuMs.front()) / m);
    }
    // Where a frame's time goes (host clock). Main thread: the graph's submission until it
    // completes, the read-back of the requested channels, and the wait for the writer thread
    // (the previous frame's files). Writer thread, beside the next frame's render: PNG and EXR.
    std::printf("ar-dump: per frame: render %.1f ms, readback %.1f ms, waiting for the writer %.1f ms; "
                "writer thread: PNG %.1f ms, EXR %.1f ms (%s, %d thread%s)\n",
                stages.submit / n, stages.readback / n, stages.wait / n, stages.png / n, stages.exr / n,
                exrCompressionName.c_str(), writerThreads, writerThreads == 1 ? "" : "s");
  }
  return 0;
}
