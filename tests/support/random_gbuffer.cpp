#include "tests/support/random_gbuffer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>

namespace ar::test {

uint32_t freshSeed() {
  if (const char* env = std::getenv("AR_TEST_SEED"); env && *env)
    return static_cast<uint32_t>(std::strtoul(env, nullptr, 10));
  std::random_device rd;
  return rd();
}

std::string seedTrace(uint32_t seed) {
  return "seed = " + std::to_string(seed) + " (replay with AR_TEST_SEED=" + std::to_string(seed) + ")";
}

namespace {

// A smooth random field in about [-1, 1]: a few plane waves with periods of 6..40 px, so
// even a 1×1 or 37×23 image holds structure at the scales the filters care about.
class WaveField {
public:
  WaveField(std::mt19937& rng, int waves = 5) {
    std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
    std::uniform_real_distribution<double> period(6.0, 40.0);
    for (int i = 0; i < waves; ++i) {
      const double a = angle(rng), k = 2.0 * std::numbers::pi / period(rng);
      waves_.push_back({k * std::cos(a), k * std::sin(a), angle(rng)});
    }
    amp_ = 1.0 / std::sqrt(double(waves) / 2.0);  // unit RMS-ish
  }
  double operator()(double x, double y) const {
    double s = 0.0;
    for (const Wave& w : waves_) s += std::sin(w.fx * x + w.fy * y + w.phase);
    return std::clamp(amp_ * s, -1.0, 1.0);
  }

private:
  struct Wave {
    double fx, fy, phase;
  };
  std::vector<Wave> waves_;
  double amp_ = 1.0;
};

} // namespace

ref::GBuffer randomGBuffer(int w, int h, uint32_t seed, const RandomGBufferOptions& o) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const WaveField fnx(rng), fny(rng), fka(rng), fkb(rng), fdepth(rng), fmask(rng);
  // Threshold so that about `coverage` of the (roughly unit-normal) field lies above it:
  // the logistic approximation of the normal quantile; only "about" matters.
  const double c = std::clamp(o.coverage, 0.01, 0.99);
  const double threshold = std::log((1.0 - c) / c) / 1.702;

  ref::GBuffer gb(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double nx = 0.8 * fnx(x, y) + 0.05 * noise(rng);
      double ny = 0.8 * fny(x, y) + 0.05 * noise(rng);
      const double t = std::hypot(nx, ny);
      if (t > o.maxTilt) {
        nx *= o.maxTilt / t;
        ny *= o.maxTilt / t;
      }
      const double nz = std::sqrt(std::max(0.0, 1.0 - nx * nx - ny * ny));
      gb.normal.at(x, y, 0) = nx;
      gb.normal.at(x, y, 1) = ny;
      gb.normal.at(x, y, 2) = nz;
      const double a = o.curvatureScale * (fka(x, y) + 0.1 * noise(rng));
      const double b = o.curvatureScale * (fkb(x, y) + 0.1 * noise(rng));
      gb.k1.at(x, y) = std::max(a, b);
      gb.k2.at(x, y) = std::min(a, b);
      gb.depth.at(x, y) = 10.0 + 8.0 * fdepth(x, y);
      gb.mask.at(x, y) = fmask(x, y) > threshold ? 1.0 : 0.0;
    }
  // Isolated single pixels: islands of coverage and holes in it, the hardest cases for the
  // mask-normalized filters.
  std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1);
  for (int i = 0; i < o.specks; ++i) {
    gb.mask.at(px(rng), py(rng)) = 1.0;
    gb.mask.at(px(rng), py(rng)) = 0.0;
  }
  std::uniform_real_distribution<double> wild(-1e3, 1e3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (gb.mask.at(x, y) != 0.0) continue;
      const bool g = o.garbageBackground;
      for (int c = 0; c < 3; ++c) gb.normal.at(x, y, c) = g ? wild(rng) : 0.0;
      gb.k1.at(x, y) = g ? nan : 0.0;
      gb.k2.at(x, y) = g ? wild(rng) : 0.0;
      gb.depth.at(x, y) = g ? wild(rng) : 0.0;
    }
  return gb;
}

ref::GBuffer sphereGBuffer(int w, int h, double cx, double cy, double radius, double curvature,
                           double depthCentre) {
  if (curvature == 0.0) curvature = 1.0 / radius;
  ref::GBuffer gb(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (x - cx) / radius, v = -(y - cy) / radius;  // camera Y is up
      const double r2 = u * u + v * v;
      if (r2 >= 1.0) {
        gb.normal.at(x, y, 2) = 0.0;
        gb.depth.at(x, y) = 0.0;
        continue;
      }
      const double nz = std::sqrt(1.0 - r2);
      gb.normal.at(x, y, 0) = u;
      gb.normal.at(x, y, 1) = v;
      gb.normal.at(x, y, 2) = nz;
      gb.k1.at(x, y) = curvature;
      gb.k2.at(x, y) = curvature;
      gb.depth.at(x, y) = depthCentre - radius * nz;
      gb.mask.at(x, y) = 1.0;
    }
  return gb;
}

ref::GBuffer coveredOnly(const ref::GBuffer& gb, const std::function<bool(int, int)>& covered) {
  ref::GBuffer out = gb;
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x)
      if (!covered(x, y)) out.mask.at(x, y) = 0.0;
  return out;
}

ref::GBuffer cylinderGBuffer(int w, int h, double cx, double radius, double depthAxis) {
  ref::GBuffer gb(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (x - cx) / radius;
      if (std::abs(u) >= 1.0) {
        gb.normal.at(x, y, 2) = 0.0;
        gb.depth.at(x, y) = 0.0;
        continue;
      }
      const double nz = std::sqrt(1.0 - u * u);
      gb.normal.at(x, y, 0) = u;
      gb.normal.at(x, y, 1) = 0.0;
      gb.normal.at(x, y, 2) = nz;
      gb.k1.at(x, y) = 1.0 / radius;
      gb.k2.at(x, y) = 0.0;
      gb.depth.at(x, y) = depthAxis - radius * nz;
      gb.mask.at(x, y) = 1.0;
    }
  return gb;
}

ref::GBuffer planeGBuffer(int w, int h, double a, double b, double depthCentre) {
  ref::GBuffer gb(w, h);
  const double len = std::sqrt(a * a + b * b + 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Plane n·P = const with P = (X, Y, −depth): depth = d0 + (a·X + b·Y).
      const double X = x - 0.5 * (w - 1), Y = -(y - 0.5 * (h - 1));
      gb.normal.at(x, y, 0) = a / len;
      gb.normal.at(x, y, 1) = b / len;
      gb.normal.at(x, y, 2) = 1.0 / len;
      gb.depth.at(x, y) = depthCentre + a * X + b * Y;
      gb.mask.at(x, y) = 1.0;
    }
  return gb;
}

namespace {

std::vector<float> toF(const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); }

ref::ImageD toD(const std::vector<float>& v, int w, int h, int c) {
  ref::ImageD img(w, h, c);
  std::copy(v.begin(), v.end(), img.data.begin());
  return img;
}

} // namespace

GBufferF toFloat(const ref::GBuffer& gb) {
  return GBufferF{gb.w, gb.h, toF(gb.normal.data), toF(gb.k1.data), toF(gb.k2.data), toF(gb.depth.data),
                  toF(gb.mask.data)};
}

ref::GBuffer toDouble(const GBufferF& f) {
  ref::GBuffer gb;
  gb.w = f.w;
  gb.h = f.h;
  gb.normal = toD(f.normal, f.w, f.h, 3);
  gb.k1 = toD(f.k1, f.w, f.h, 1);
  gb.k2 = toD(f.k2, f.w, f.h, 1);
  gb.depth = toD(f.depth, f.w, f.h, 1);
  gb.mask = toD(f.mask, f.w, f.h, 1);
  return gb;
}

ref::GBuffer roundToFloat(const ref::GBuffer& gb) { return toDouble(toFloat(gb)); }

} // namespace ar::test
