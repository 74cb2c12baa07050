#include "tests/support/pyramid_reference.hpp"

#include <algorithm>
#include <cmath>

#include "passes/pyramid_taps.hpp"

namespace ar::ref {
namespace {

// One reduction along x of every channel: binomial at the even samples, clamp-to-edge.
ImageD reduceX(const ImageD& f) {
  static constexpr double b[5] = {1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0};
  ImageD o((f.w + 1) / 2, f.h, f.c);
  for (int y = 0; y < f.h; ++y)
    for (int x = 0; x < o.w; ++x)
      for (int c = 0; c < f.c; ++c) {
        double s = 0.0;
        for (int t = -2; t <= 2; ++t) s += b[t + 2] * f.clamped(2 * x + t, y, c);
        o.at(x, y, c) = s;
      }
  return o;
}

ImageD transpose(const ImageD& f) {
  ImageD o(f.h, f.w, f.c);
  for (int y = 0; y < f.h; ++y)
    for (int x = 0; x < f.w; ++x)
      for (int c = 0; c < f.c; ++c) o.at(y, x, c) = f.at(x, y, c);
  return o;
}

// The expansion's quintic Lagrange interpolation (pyramidInterpolationWeights()) at coarse
// position (x / 2^l + offset, y / 2^l + offset).
double sampleAt(const ImageD& c, int x, int y, int ch, int level, int offset) {
  const int cx = x >> level, cy = y >> level, bx = cx + offset, by = cy + offset;
  const double tx = double(x - (cx << level)) / double(1 << level), ty = double(y - (cy << level)) / double(1 << level);
  const auto wx = pyramidInterpolationWeights(tx), wy = pyramidInterpolationWeights(ty);
  double v = 0.0;
  for (int j = 0; j < kPyramidInterpolationTaps; ++j) {
    double row = 0.0;
    for (int i = 0; i < kPyramidInterpolationTaps; ++i) row += wx[size_t(i)] * c.clamped(bx - 2 + i, by - 2 + j, ch);
    v += wy[size_t(j)] * row;
  }
  return v;
}

} // namespace

ScaleChannels pyramidDescriptorAtScale(const GBuffer& gb, const DescriptorParams& P, double sigma, int level) {
  if (level == 0) return descriptorAtScale(gb, P, sigma);
  const double K = scalingK(P.bits);
  // The inputs on the G-buffer extended by clamp-to-edge (as SPEC's filters see it) by
  // `margin` coarse pixels, far enough that no clamp below reaches back into the image.
  const PyramidKernels kern = designPyramidKernels(float(sigma), level);
  const int margin = kern.radius + 8, extra = margin << level;
  ImageD in(gb.w + 2 * extra, gb.h + 2 * extra, 5);
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      const int gx = std::clamp(x - extra, 0, gb.w - 1), gy = std::clamp(y - extra, 0, gb.h - 1);
      const bool m = gb.mask.at(gx, gy) > 0.5;
      in.at(x, y, 0) = m ? scaling(gb.k1.at(gx, gy), P.alpha, K) : 0.0;
      in.at(x, y, 1) = m ? scaling(gb.k2.at(gx, gy), P.alpha, K) : 0.0;
      in.at(x, y, 2) = m ? 1.0 : 0.0;
      in.at(x, y, 3) = m ? gb.normal.at(gx, gy, 0) : 0.0;
      in.at(x, y, 4) = m ? gb.normal.at(gx, gy, 1) : 0.0;
    }
  ImageD c = in;
  for (int k = 0; k < level; ++k) c = transpose(reduceX(transpose(reduceX(c))));
  const ImageD smooth = convolve2D(c, kern.smoothing, kern.smoothing);
  const ImageD dx = convolve2D(c, kern.derivative, kern.smoothing), dy = convolve2D(c, kern.smoothing, kern.derivative);
  ScaleChannels out;
  out.sigma = sigma;
  out.k1s = ImageD(gb.w, gb.h);
  out.k2s = ImageD(gb.w, gb.h);
  out.lambda = ImageD(gb.w, gb.h);
  out.L = ImageD(gb.w, gb.h);
  out.Sx = ImageD(gb.w, gb.h);
  out.Sy = ImageD(gb.w, gb.h);
  const double Kl = scalingK(P.bits), norm = std::pow(sigma, 2.0 * P.gamma);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const double n0 = sampleAt(smooth, x, y, 0, level, margin), n1 = sampleAt(smooth, x, y, 1, level, margin);
      const double den = sampleAt(smooth, x, y, 2, level, margin);
      const double g1x = sampleAt(dx, x, y, 3, level, margin), g1y = sampleAt(dy, x, y, 3, level, margin);
      const double g2x = sampleAt(dx, x, y, 4, level, margin), g2y = sampleAt(dy, x, y, 4, level, margin);
      const bool m = gb.mask.at(x, y) > 0.5;
      const double k1 = m && den > kMaskDenominatorThreshold ? n0 / den : 0.0;
      const double k2 = m && den > kMaskDenominatorThreshold ? n1 / den : 0.0;
      const double lam = diZenzoLambda(g1x * g1x + g2x * g2x, g1x * g1y + g2x * g2y, g1y * g1y + g2y * g2y);
      const double L = emphasis(scaling(norm * lam, P.alphaL, Kl), P.beta);
      out.k1s.at(x, y) = k1;
      out.k2s.at(x, y) = k2;
      out.lambda.at(x, y) = lam;
      out.L.at(x, y) = L;
      combine(k1, k2, L, m ? 1.0 : 0.0, P.epsilon, out.Sx.at(x, y), out.Sy.at(x, y));
    }
  return out;
}

} // namespace ar::ref
