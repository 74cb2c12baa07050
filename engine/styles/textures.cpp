#include "engine/styles/textures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>

#include <glm/glm.hpp>

#include "engine/image/image_io.hpp"

namespace ar {

namespace {

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double mix(double a, double b, double t) { return a + t * (b - a); }

// Koenderink's shape index written with the shape-domain angle: cap 1, ridge 0.5, saddle 0,
// valley −0.5, cup −1. Folding θ as descriptorAngleDegrees does makes it symmetric across
// the diagonal k1 = k2 (computed in double so the mirror images agree to ~1e-14).
double shapeIndex(double sx, double sy) {
  if (sx == 0.0 && sy == 0.0) return 1.0;
  double theta = std::atan2(sy, sx) * (180.0 / M_PI);
  if (theta > 45.0 || theta < -135.0) { // k2 > k1: the mirror image across the diagonal
    theta = 90.0 - theta;
    if (theta > 180.0) theta -= 360.0;
  }
  return (std::clamp(theta, -135.0, 45.0) + 45.0) / 90.0;
}

// Selection maps: relief rises with |S| from 0 (|S| ≤ 0.55) to 1 (|S| ≥ 0.9). With the
// automatic αL a body's gentle curvature reaches |S| ≈ 0.2-0.6 and silhouettes and creases
// saturate (docs/STYLES.md): only the strong cues get ink, the rest stays light.
double rising(double rho) { return smoothstep(0.55, 0.9, rho); }
// Tone maps (convex-concave, three-tone): a crisper cut-off, so that cel shows flat tones.
double toneCut(double rho) { return smoothstep(0.55, 0.75, rho); }
// Region weights over the shape index.
double convexWeight(double s) { return smoothstep(0.1, 0.4, s); }
double notSaddleWeight(double s) { return smoothstep(0.1, 0.4, std::abs(s)); }
// Convex (1) versus concave (0) side of the saddle, for the tone maps.
double convexSide(double s) { return smoothstep(-0.15, 0.15, s); }

using ArmFunction = std::function<double(double s, double rho)>;

struct ArmDef {
  const char* name;
  ArmFunction f;
};

const std::vector<ArmDef>& armDefs() {
  static const std::vector<ArmDef> kDefs = {
      {"nonplanar", [](double, double rho) { return rising(rho); }},
      {"convex", [](double s, double rho) { return rising(rho) * convexWeight(s); }},
      // r is the amount of ink cel shows (docs/STYLES.md): convex 1, concave 0.2 (light gray), planes 0.
      {"convex-concave", [](double s, double rho) { return toneCut(rho) * mix(0.2, 1.0, convexSide(s)); }},
      // Convex 1 (black in cel), concave 0 (white), planes 0.5 (gray).
      {"three-tone", [](double s, double rho) { return 0.5 - 0.5 * toneCut(rho) * (1.0 - 2.0 * convexSide(s)); }},
      {"no-planes-no-saddles", [](double s, double rho) { return rising(rho) * notSaddleWeight(s); }},
      // Fig. 9: concave cues only (the mirror of `convex` across the saddle).
      {"concave", [](double s, double rho) { return rising(rho) * convexWeight(-s); }},
  };
  return kDefs;
}

Image generateArm(const ArmFunction& f) {
  const uint32_t n = kBuiltinArmSize;
  Image img = Image::filled(n, n, 1);
  for (uint32_t row = 0; row < n; ++row) {
    const double sy = 1.0 - 2.0 * (row + 0.5) / n;
    for (uint32_t col = 0; col < n; ++col) {
      const double sx = 2.0 * (col + 0.5) / n - 1.0;
      const double rho = std::min(std::hypot(sx, sy), 1.0);
      img.at(col, row) = static_cast<float>(std::clamp(f(shapeIndex(sx, sy), rho), 0.0, 1.0));
    }
  }
  return img;
}

using XToonFunction = std::function<glm::dvec4(double d, double r)>;

struct XToonDef {
  const char* name;
  XToonFunction f;
};

glm::dvec3 mix3(glm::dvec3 a, glm::dvec3 b, double t) { return a + t * (b - a); }

const std::vector<XToonDef>& xtoonDefs() {
  static const std::vector<XToonDef> kDefs = {
      // Fig. 7b: a warm soft three-band toon; relief darkens the dark side with a smooth
      // gradation that fades out towards the lit side.
      {"warm-fade",
       [](double d, double r) {
         const glm::dvec3 dark(0.30, 0.14, 0.08), mid(0.80, 0.50, 0.28), light(1.00, 0.92, 0.78);
         glm::dvec3 c = mix3(dark, mid, smoothstep(0.25, 0.35, d));
         c = mix3(c, light, smoothstep(0.60, 0.70, d));
         const double fade = 1.0 - smoothstep(0.15, 0.85, d);
         return glm::dvec4(c * (1.0 - 0.75 * r * fade), 1.0);
       }},
      // Fig. 7c: lights and darks reversed inside shape cues, with continuous shading there.
      {"inverted",
       [](double d, double r) {
         const glm::dvec3 dark(0.08, 0.10, 0.22), light(0.85, 0.90, 1.00);
         const glm::dvec3 toon = mix3(dark, light, smoothstep(0.40, 0.50, d));
         const glm::dvec3 reversed = mix3(light, dark, d);
         return glm::dvec4(mix3(toon, reversed, smoothstep(0.2, 0.6, r)), 1.0);
       }},
      // Fig. 7d: a very subtle gradient; alpha trims strong relief, so the base colour shows
      // through and cues are removed (flattened).
      {"subtle-trim",
       [](double d, double r) {
         const glm::dvec3 shade(0.70, 0.72, 0.80), lit(0.95, 0.95, 0.97);
         const glm::dvec3 c = mix3(shade, lit, smoothstep(0.0, 1.0, d)) * (1.0 - 0.35 * r);
         return glm::dvec4(c, 1.0 - smoothstep(0.55, 0.85, r));
       }},
  };
  return kDefs;
}

Image generateXToon(const XToonFunction& f) {
  const uint32_t w = kBuiltinXToonWidth, h = kBuiltinXToonHeight;
  Image img = Image::filled(w, h, 4);
  for (uint32_t row = 0; row < h; ++row) {
    const double r = 1.0 - (row + 0.5) / h; // bottom row r ≈ 0
    for (uint32_t col = 0; col < w; ++col) {
      const double d = (col + 0.5) / w;
      const glm::dvec4 c = f(d, r);
      for (int k = 0; k < 4; ++k) img.at(col, row, k) = static_cast<float>(std::clamp(c[k], 0.0, 1.0));
    }
  }
  return img;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

Result<Image> checkLoaded(Result<Image> img, const std::string& what, const std::string& path) {
  if (!img) return img;
  Image& im = *img;
  if (im.width < 2 || im.height < 2)
    return makeError(ErrorCode::InvalidArgument, what + " '" + path + "' must be at least 2x2, it is " +
                                                     std::to_string(im.width) + "x" + std::to_string(im.height));
  if (im.channels < 1 || im.channels > 4)
    return makeError(ErrorCode::InvalidArgument,
                     what + " '" + path + "' has " + std::to_string(im.channels) + " channels, expected 1 to 4");
  for (float& v : im.pixels) {
    if (!std::isfinite(v)) return makeError(ErrorCode::ParseError, what + " '" + path + "' contains NaN or Inf");
    v = std::clamp(v, 0.0f, 1.0f);
  }
  return img;
}

Result<Image> loadTexture(const std::string& fileOrName, const std::vector<std::string>& builtins,
                          Result<Image> (*builtin)(const std::string&), const std::string& what) {
  if (std::find(builtins.begin(), builtins.end(), fileOrName) != builtins.end()) return builtin(fileOrName);
  std::error_code ec;
  if (!std::filesystem::exists(fileOrName, ec))
    return makeError(ErrorCode::FileNotFound, "'" + fileOrName + "' is neither a built-in " + what + " (" +
                                                  joinNames(builtins) + ") nor an existing file");
  // A lookup texture needs no more than a few thousand texels a side (the built-ins are
  // 256): a larger header is refused before it is decoded or uploaded.
  ImageLimits limits;
  limits.maxSide = kMaxTextureSide;
  limits.what = what.c_str();
  return checkLoaded(loadImage(fileOrName, limits), what, fileOrName);
}

} // namespace

std::vector<std::string> builtinArmNames() {
  std::vector<std::string> names;
  for (const auto& d : armDefs()) names.emplace_back(d.name);
  return names;
}

Result<Image> builtinArm(const std::string& name) {
  for (const auto& d : armDefs())
    if (name == d.name) return generateArm(d.f);
  return makeError(ErrorCode::InvalidArgument,
                   "unknown built-in ARM '" + name + "' (known: " + joinNames(builtinArmNames()) + ")");
}

std::vector<std::string> builtinXToonNames() {
  std::vector<std::string> names;
  for (const auto& d : xtoonDefs()) names.emplace_back(d.name);
  return names;
}

Result<Image> builtinXToon(const std::string& name) {
  for (const auto& d : xtoonDefs())
    if (name == d.name) return generateXToon(d.f);
  return makeError(ErrorCode::InvalidArgument,
                   "unknown built-in X-Toon texture '" + name + "' (known: " + joinNames(builtinXToonNames()) + ")");
}

Image collapseGrayArm(Image img) {
  if (img.channels < 3 || !img.valid()) return img;
  // A gray picture saved as RGB(A) is a gray ARM (cel shows it as ink on paper): drop the
  // repeated channels so that it behaves exactly like the one-channel file.
  const uint32_t c = img.channels;
  const size_t n = static_cast<size_t>(img.width) * img.height;
  for (size_t i = 0; i < n; ++i) {
    const float* p = &img.pixels[i * c];
    if (p[0] != p[1] || p[0] != p[2]) return img;
  }
  Image gray = Image::filled(img.width, img.height, c - 2);
  for (size_t i = 0; i < n; ++i) {
    gray.pixels[i * (c - 2)] = img.pixels[i * c];
    if (c == 4) gray.pixels[i * 2 + 1] = img.pixels[i * c + 3];
  }
  return gray;
}

Result<Image> loadArm(const std::string& fileOrName) {
  auto img = loadTexture(fileOrName, builtinArmNames(), &builtinArm, "ARM");
  if (!img) return img;
  return collapseGrayArm(std::move(*img));
}

Result<Image> loadXToon(const std::string& fileOrName) {
  return loadTexture(fileOrName, builtinXToonNames(), &builtinXToon, "X-Toon texture");
}

Result<void> exportBuiltinTextures(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    return makeError(ErrorCode::IoError, "cannot create texture folder '" + dir + "': " + ec.message());
  const std::filesystem::path base(dir);
  for (const auto& name : builtinArmNames()) {
    auto img = builtinArm(name);
    if (!img) return img.error();
    AR_TRY(writePng16((base / ("arm-" + name + ".png")).string(), *img, false));
  }
  for (const auto& name : builtinXToonNames()) {
    auto img = builtinXToon(name);
    if (!img) return img.error();
    AR_TRY(writePng16((base / ("xtoon-" + name + ".png")).string(), *img, false));
  }
  return {};
}

} // namespace ar
