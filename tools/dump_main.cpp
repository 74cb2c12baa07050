// ar-dump: the offline frame dumper. A mesh (or the built-in default scene) in, one OpenEXR
// file per frame with the channels of SPEC.md section 11 and one sRGB PNG per style out.
// Every file is written atomically; bad input gets one line on stderr and a non-zero exit.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/image/image_io.hpp"
#include "engine/mesh/prepare.hpp"
#include "engine/scene/default_scene.hpp"
#include "engine/styles/textures.hpp"
#include "engine/vk/context.hpp"
#include "renderer/frame_renderer.hpp"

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

ExrFrame exrFrameOf(const RenderedFrame& rf, const FrameConfig& cfg, const Camera& cam) {
  ExrFrame f;
  f.width = rf.width;
  f.height = rf.height;
  f.channels = rf.channels;
  const DescriptorParams& d = cfg.descriptor;
  f.attributes = {
      {"ar.sigma", d.sigma},
      {"ar.alpha", d.alpha},
      {"ar.alphaL", d.alphaL},
      {"ar.gamma", d.gamma},
      {"ar.beta", d.beta},
      {"ar.epsilon", d.epsilon},
      {"ar.B", d.bits},
      {"ar.lod", std::string(lodModeName(d.lod))},
      {"ar.sigmaMin", d.sigmaMin},
      {"ar.sigmaMax", d.sigmaMax},
      {"ar.scales", d.scales},
      {"ar.arm", cfg.style.arm},
      {"ar.xtoon", cfg.style.xtoon},
      {"ar.light", lightDirection(cfg.style)},
      {"ar.view", cam.view},
      {"ar.projection", cam.projection},
      {"ar.version", std::string("apparent_relief ") + AR_VERSION_STRING},
  };
  return f;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"ar-dump: renders Apparent Relief frames (OpenEXR channels of SPEC.md section 11 and one PNG per style)"};
  app.set_version_flag("--version", std::string("ar-dump ") + AR_VERSION_STRING);

  FrameConfig cfg;
  DescriptorParams& d = cfg.descriptor;
  StyleParams& s = cfg.style;
  std::string mesh, out = "out", alpha = "auto", lod = "off", depthRange, focus, sigmaMap, light, styles = "all";
  std::string channels, device, camera = "auto";
  OrbitParams orbit;
  uint32_t frames = 1;
  float turntable = 360.0f;
  bool exportTextures = false, validation = false;
  const float kMaxSize = 16384.0f;

  app.add_option("mesh", mesh, "mesh file (glTF/GLB, OBJ, PLY, OFF, STL); none = the built-in default scene");
  app.add_option("-o,--output", out, "output folder (created if missing)")->capture_default_str();
  app.add_option("--width", cfg.width, "image width in pixels [16, 16384]")->capture_default_str();
  app.add_option("--height", cfg.height, "image height in pixels [16, 16384]")->capture_default_str();
  app.add_option("--sigma", d.sigma, "scale σ in pixels [0.5, 64]")->capture_default_str();
  app.add_option("--alpha", alpha, "curvature scaling α > 0 in 1/mesh units, or 'auto' (90th percentile of |k|)")->capture_default_str();
  app.add_option("--alpha-l", d.alphaL, "curvedness scaling αL > 0")->capture_default_str();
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
  app.add_option("--arm", s.arm, "ARM: a built-in name (" + [] {
    std::string n;
    for (auto& a : builtinArmNames()) n += (n.empty() ? "" : "|") + a;
    return n;
  }() + ") or a PNG/EXR file")->capture_default_str();
  app.add_option("--xtoon", s.xtoon, "X-Toon texture: a built-in name or a PNG/EXR file")->capture_default_str();
  app.add_option("--light", light, "light direction X,Y,Z in camera space (towards the light)");
  app.add_option("--style", styles, "styles: cel,cartoon,minimal,exaggerated,descriptor or all")->capture_default_str();
  app.add_option("--channels", channels, "comma-separated EXR channels (SPEC.md section 11 names); default all");
  app.add_option("--azimuth", orbit.azimuthDeg, "camera azimuth in degrees")->capture_default_str();
  app.add_option("--elevation", orbit.elevationDeg, "camera elevation in degrees (-90, 90)")->capture_default_str();
  app.add_option("--distance", orbit.distance, "camera distance from the bounding-box centre; 0 = frame the mesh")->capture_default_str();
  app.add_option("--fov", orbit.fovYDeg, "vertical field of view in degrees (1, 170)")->capture_default_str();
  app.add_option("--camera", camera, "auto (the glTF camera when the file has one, else orbit) | orbit | gltf")->capture_default_str();
  app.add_option("--frames", frames, "number of frames [1, 100000]")->capture_default_str();
  app.add_option("--turntable", turntable, "degrees of azimuth covered by the frames")->capture_default_str();
  app.add_option("--device", device, "Vulkan device name substring");
  app.add_flag("--validation", validation, "enable the Khronos validation layer");
  app.add_flag("--export-textures", exportTextures, "write the built-in ARMs and X-Toon textures as 16-bit PNGs to -o DIR and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return fail(std::string(e.what()) + " (see --help)", 2);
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
  if (alpha == "auto") {
    d.alphaMode = AlphaMode::Auto;
  } else {
    auto v = parseFloats(alpha, 1, "--alpha");
    if (!v) return fail(v.error().message + " (or 'auto')", 2);
    d.alphaMode = AlphaMode::Fixed;
    d.alpha = (*v)[0];
  }
  auto lodMode = parseLodMode(lod);
  if (!lodMode) return fail(lodMode.error().message, 2);
  d.lod = *lodMode;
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
  if (auto r = prepareOutputDir(out); !r) return fail(r.error().message);

  // --- mesh -------------------------------------------------------------------------
  const auto t0 = std::chrono::steady_clock::now();
  const bool exaggerated = std::find(cfg.styles.begin(), cfg.styles.end(), Style::Exaggerated) != cfg.styles.end();
  Mesh m;
  PrepareOptions po;
  po.multiScaleLevels = exaggerated ? static_cast<int>(s.levels) : 0;
  if (mesh.empty()) {
    m = defaultSceneGeometry();
    if (auto r = prepareMesh(m, po); !r) return fail("default scene: " + r.error().message);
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

  // --- device and graph -------------------------------------------------------------
  StandaloneOptions so;
  so.deviceName = device;
  so.validation = validation;
  auto ctx = VulkanContext::createStandalone(so);
  if (!ctx) return fail(ctx.error());
  auto renderer = FrameRenderer::create(**ctx, m, cfg, sigmaMap.empty() ? nullptr : &sigmaImage);
  if (!renderer) return fail(renderer.error());

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const bool tty = isatty(fileno(stderr));
  const float aspect = float(cfg.width) / float(cfg.height);
  std::vector<std::string> written;
  const auto tStart = std::chrono::steady_clock::now();
  double gpuMs = 0.0;
  for (uint32_t f = 0; f < frames; ++f) {
    if (gInterrupted) return fail("interrupted after " + std::to_string(f) + " complete frames");
    Camera cam;
    if (useGltfCamera) {
      cam.view = m.camera->view;
      cam.fovY = m.camera->yfov;
      cam.zNear = m.camera->znear;
      cam.zFar = m.camera->zfar > 0.0f ? m.camera->zfar : 1000.0f * m.camera->znear;
      cam.projection = perspectiveVulkan(cam.fovY, aspect, cam.zNear, cam.zFar);
    } else {
      OrbitParams o = orbit;
      if (frames > 1) o.azimuthDeg += turntable * float(f) / float(frames);
      auto c = orbitCameraFit(m.positions, aspect, o);
      if (!c) return fail(c.error().message, 2);
      cam = *c;
    }
    (*renderer)->setCamera(cam);
    auto rf = (*renderer)->render();
    if (!rf) return fail(rf.error());
    gpuMs += rf->gpuMilliseconds;
    const std::string exr = (fs::path(out) / frameName(f, ".exr")).string();
    if (auto r = writeExrFrame(exr, exrFrameOf(*rf, cfg, cam)); !r) return fail(r.error().message);
    written.push_back(exr);
    for (const auto& [style, img] : rf->styles) {
      const std::string png = (fs::path(out) / frameName(f, (std::string("_") + styleName(style) + ".png").c_str())).string();
      if (auto r = writePng8(png, img, /*srgbEncode=*/true); !r) return fail(r.error().message);
      written.push_back(png);
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - tStart).count();
    progress(tty, f + 1, frames, elapsed, frameName(f, ""));
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - tStart).count();
  const double prep = std::chrono::duration<double>(tStart - t0).count();
  std::printf("ar-dump: %u frame%s of %ux%u (%s), %zu files in %s\n", frames, frames == 1 ? "" : "s", cfg.width, cfg.height,
              mesh.empty() ? "default scene" : mesh.c_str(), written.size(), fs::absolute(out).c_str());
  std::printf("ar-dump: %.1f ms per frame (graph timestamps %.1f ms), setup %.2f s\n", 1000.0 * total / frames, gpuMs / frames, prep);
  return 0;
}
