#include "tests/support/reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ar::ref {

double ImageD::clamped(int x, int y, int ch) const {
  return at(std::clamp(x, 0, w - 1), std::clamp(y, 0, h - 1), ch);
}

ImageD ImageD::channel(int ch) const {
  ImageD out(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out.at(x, y) = at(x, y, ch);
  return out;
}

GBuffer::GBuffer(int width, int height)
    : w(width), h(height), normal(width, height, 3), k1(width, height), k2(width, height),
      depth(width, height, 1, 1.0), mask(width, height) {
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) normal.at(x, y, 2) = 1.0;
}

namespace {

bool covered(double m) { return m > 0.5; }

void requireSameSize(const ImageD& a, int w, int h, const char* what) {
  if (a.w != w || a.h != h || a.c != 1)
    throw std::invalid_argument(std::string("ar::ref: ") + what + " must be a one-channel " +
                                std::to_string(w) + "x" + std::to_string(h) + " image");
}

void requireValid(const GBuffer& gb) {
  if (gb.w <= 0 || gb.h <= 0) throw std::invalid_argument("ar::ref: empty G-buffer");
  if (gb.normal.w != gb.w || gb.normal.h != gb.h || gb.normal.c != 3)
    throw std::invalid_argument("ar::ref: normal must be a three-channel image of the G-buffer's size");
  requireSameSize(gb.k1, gb.w, gb.h, "k1");
  requireSameSize(gb.k2, gb.w, gb.h, "k2");
  requireSameSize(gb.depth, gb.w, gb.h, "depth");
  requireSameSize(gb.mask, gb.w, gb.h, "mask");
}

// e(t), t = -R..R.
std::vector<double> profile(double sigma) {
  const int r = kernelRadius(sigma);
  std::vector<double> e(static_cast<size_t>(2 * r + 1));
  for (int t = -r; t <= r; ++t) e[static_cast<size_t>(t + r)] = std::exp(-double(t) * t / (2.0 * sigma * sigma));
  return e;
}

} // namespace

// --- Section 3 ----------------------------------------------------------------------------

double scalingK(int bits) {
  const double levels = std::ldexp(1.0, bits);
  return std::atanh((levels - 2.0) / (levels - 1.0));
}

double scaling(double x, double alpha, double K) { return std::tanh(x * K / alpha); }

double emphasis(double x, double beta) { return x / (std::exp(beta) * (1.0 - x) + x); }

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double mix(double a, double b, double t) { return a + t * (b - a); }

// --- Section 4 ----------------------------------------------------------------------------

int kernelRadius(double sigma) { return static_cast<int>(std::ceil(3.0 * sigma)); }

std::vector<double> gaussianKernel(double sigma) {
  std::vector<double> e = profile(sigma);
  double sum = 0.0;
  for (double v : e) sum += v;
  for (double& v : e) v /= sum;
  return e;
}

std::vector<double> gaussianDerivativeKernel(double sigma) {
  std::vector<double> e = profile(sigma);
  const int r = static_cast<int>(e.size() / 2);
  double second = 0.0;
  for (int t = -r; t <= r; ++t) second += double(t) * t * e[static_cast<size_t>(t + r)];
  for (int t = -r; t <= r; ++t) e[static_cast<size_t>(t + r)] *= -double(t) / second;
  return e;
}

ImageD convolveX(const ImageD& f, const std::vector<double>& h) {
  const int r = static_cast<int>(h.size() / 2);
  ImageD out(f.w, f.h, f.c);
  for (int y = 0; y < f.h; ++y)
    for (int x = 0; x < f.w; ++x)
      for (int ch = 0; ch < f.c; ++ch) {
        double s = 0.0;
        for (int t = -r; t <= r; ++t) s += f.clamped(x - t, y, ch) * h[static_cast<size_t>(t + r)];
        out.at(x, y, ch) = s;
      }
  return out;
}

ImageD convolveY(const ImageD& f, const std::vector<double>& h) {
  const int r = static_cast<int>(h.size() / 2);
  ImageD out(f.w, f.h, f.c);
  for (int y = 0; y < f.h; ++y)
    for (int x = 0; x < f.w; ++x)
      for (int ch = 0; ch < f.c; ++ch) {
        double s = 0.0;
        for (int t = -r; t <= r; ++t) s += f.clamped(x, y - t, ch) * h[static_cast<size_t>(t + r)];
        out.at(x, y, ch) = s;
      }
  return out;
}

ImageD convolve2D(const ImageD& f, const std::vector<double>& hx, const std::vector<double>& hy) {
  return convolveY(convolveX(f, hx), hy);
}

// --- Section 5 ----------------------------------------------------------------------------

SmoothedCurvature smoothCurvatures(const GBuffer& gb, double alpha, double K, double sigma) {
  requireValid(gb);
  // Numerators and the denominator in one 3-channel image, so that all three see the same
  // filter. Background contributes exact zeros, whatever its curvature channels hold.
  ImageD f(gb.w, gb.h, 3);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const double m = gb.mask.at(x, y);
      const bool in = covered(m);
      f.at(x, y, 0) = in ? m * scaling(gb.k1.at(x, y), alpha, K) : 0.0;
      f.at(x, y, 1) = in ? m * scaling(gb.k2.at(x, y), alpha, K) : 0.0;
      f.at(x, y, 2) = in ? m : 0.0;
    }
  const std::vector<double> g = gaussianKernel(sigma);
  const ImageD s = convolve2D(f, g, g);
  SmoothedCurvature out{ImageD(gb.w, gb.h), ImageD(gb.w, gb.h)};
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const double den = s.at(x, y, 2);
      if (!covered(gb.mask.at(x, y)) || !(den > kMaskDenominatorThreshold)) continue;
      out.k1s.at(x, y) = s.at(x, y, 0) / den;
      out.k2s.at(x, y) = s.at(x, y, 1) / den;
    }
  return out;
}

// --- Section 6 ----------------------------------------------------------------------------

NormalGradients normalGradients(const GBuffer& gb, double sigma) {
  requireValid(gb);
  ImageD a(gb.w, gb.h, 2);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const double m = gb.mask.at(x, y);
      const bool in = covered(m);
      a.at(x, y, 0) = in ? m * gb.normal.at(x, y, 0) : 0.0;
      a.at(x, y, 1) = in ? m * gb.normal.at(x, y, 1) : 0.0;
    }
  const std::vector<double> g = gaussianKernel(sigma);
  const std::vector<double> d = gaussianDerivativeKernel(sigma);
  const ImageD gx = convolve2D(a, d, g);  // g_x = g'(x)g(y)
  const ImageD gy = convolve2D(a, g, d);  // g_y = g(x)g'(y)
  return NormalGradients{gx.channel(0), gy.channel(0), gx.channel(1), gy.channel(1)};
}

double diZenzoLambda(double n11, double n12, double n22) {
  return 0.5 * (n11 + n22) + std::hypot(0.5 * (n11 - n22), n12);
}

ImageD diZenzoLambda(const NormalGradients& g) {
  const int w = g.dxa1.w, h = g.dxa1.h;
  ImageD out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double ax = g.dxa1.at(x, y), bx = g.dxa2.at(x, y);  // ∂x = (∂x a1, ∂x a2)
      const double ay = g.dya1.at(x, y), by = g.dya2.at(x, y);  // ∂y = (∂y a1, ∂y a2)
      out.at(x, y) = diZenzoLambda(ax * ax + bx * bx, ax * ay + bx * by, ay * ay + by * by);
    }
  return out;
}

// --- Section 7 ----------------------------------------------------------------------------

void combine(double k1s, double k2s, double L, double mask, double epsilon, double& Sx, double& Sy) {
  Sx = Sy = 0.0;
  const double kappa = std::hypot(k1s, k2s);
  if (!covered(mask) || !(kappa > 0.0)) return;
  const double Lp = mix(kappa, L, smoothstep(0.0, epsilon, kappa));
  Sx = k1s / kappa * Lp;
  Sy = k2s / kappa * Lp;
}

ScaleChannels descriptorAtScale(const GBuffer& gb, const DescriptorParams& p, double sigma) {
  requireValid(gb);
  const double K = scalingK(p.bits);
  ScaleChannels c;
  c.sigma = sigma;
  SmoothedCurvature sc = smoothCurvatures(gb, p.alpha, K, sigma);
  c.k1s = std::move(sc.k1s);
  c.k2s = std::move(sc.k2s);
  c.lambda = diZenzoLambda(normalGradients(gb, sigma));
  c.L = ImageD(gb.w, gb.h);
  c.Sx = ImageD(gb.w, gb.h);
  c.Sy = ImageD(gb.w, gb.h);
  const double norm = std::pow(sigma, 2.0 * p.gamma);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const double L0 = scaling(norm * c.lambda.at(x, y), p.alphaL, K);
      c.L.at(x, y) = emphasis(L0, p.beta);
      combine(c.k1s.at(x, y), c.k2s.at(x, y), c.L.at(x, y), gb.mask.at(x, y), p.epsilon, c.Sx.at(x, y),
              c.Sy.at(x, y));
    }
  return c;
}

// --- Section 8 ----------------------------------------------------------------------------

std::vector<double> lodScales(const DescriptorParams& p) {
  const int m = p.scales;
  const double lo = p.sigmaMin, hi = p.sigmaMax;
  std::vector<double> s(static_cast<size_t>(m));
  for (int j = 0; j < m; ++j) s[static_cast<size_t>(j)] = lo * std::pow(hi / lo, double(j) / (m - 1));
  s.front() = lo;
  s.back() = hi;
  return s;
}

ImageD targetSigma(const GBuffer& gb, const DescriptorParams& p, const ImageD* sigmaMap) {
  requireValid(gb);
  ImageD out(gb.w, gb.h, 1, p.sigma);
  switch (p.lod) {
    case LodMode::Off:
    case LodMode::Uniform:
      break;
    case LodMode::Depth:
      for (int y = 0; y < gb.h; ++y)
        for (int x = 0; x < gb.w; ++x) {
          double z = gb.depth.at(x, y);
          if (!std::isfinite(z)) z = p.depthFar;
          out.at(x, y) = p.sigmaNear + (double(p.sigmaFar) - p.sigmaNear) * smoothstep(p.depthNear, p.depthFar, z);
        }
      break;
    case LodMode::Focus:
      for (int y = 0; y < gb.h; ++y)
        for (int x = 0; x < gb.w; ++x) {
          const double dist = std::hypot(x - double(p.focusX), y - double(p.focusY));
          out.at(x, y) = p.sigmaMin + (double(p.sigmaMax) - p.sigmaMin) * smoothstep(0.0, p.focusRadius, dist);
        }
      break;
    case LodMode::Map:
      if (!sigmaMap) throw std::invalid_argument("ar::ref: LodMode::Map needs a sigma map");
      requireSameSize(*sigmaMap, gb.w, gb.h, "sigma map");
      out = *sigmaMap;
      break;
  }
  return out;
}

double blendScales(const std::vector<double>& scales, const std::vector<double>& values, double sigma) {
  const size_t m = scales.size();
  if (m < 2 || values.size() != m) throw std::invalid_argument("ar::ref: blendScales needs >= 2 matching scales");
  sigma = std::clamp(sigma, scales.front(), scales.back());
  size_t j = 0;  // the largest j ≤ M−2 with σ_j ≤ σ
  while (j + 2 < m && scales[j + 1] <= sigma) ++j;
  const double t = std::log(sigma / scales[j]) / std::log(scales[j + 1] / scales[j]);
  return (1.0 - t) * values[j] + t * values[j + 1];
}

Descriptor descriptor(const GBuffer& gb, const DescriptorParams& p, const ImageD* sigmaMap) {
  if (auto v = validate(p); !v) throw std::invalid_argument("ar::ref: " + v.error().describe());
  Descriptor d;
  d.sigma = targetSigma(gb, p, sigmaMap);
  if (p.lod == LodMode::Off) {
    d.levels.push_back(descriptorAtScale(gb, p, p.sigma));
    d.Sx = d.levels[0].Sx;
    d.Sy = d.levels[0].Sy;
    return d;
  }
  const std::vector<double> scales = ar::ref::lodScales(p);  // qualified: ADL would also find ar::lodScales
  for (double s : scales) d.levels.push_back(descriptorAtScale(gb, p, s));
  d.Sx = ImageD(gb.w, gb.h);
  d.Sy = ImageD(gb.w, gb.h);
  std::vector<double> vx(scales.size()), vy(scales.size());
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      for (size_t j = 0; j < scales.size(); ++j) {
        vx[j] = d.levels[j].Sx.at(x, y);
        vy[j] = d.levels[j].Sy.at(x, y);
      }
      d.Sx.at(x, y) = blendScales(scales, vx, d.sigma.at(x, y));
      d.Sy.at(x, y) = blendScales(scales, vy, d.sigma.at(x, y));
    }
  return d;
}

} // namespace ar::ref
