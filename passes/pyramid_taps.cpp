#include "passes/pyramid_taps.hpp"

#include <algorithm>
#include <cmath>

#include "engine/descriptor/params.hpp"

namespace ar {

int pyramidLevel(float sigma, float minCoarseSigma) {
  int level = 0;
  while (level < kPyramidMaxLevel && double(sigma) / std::ldexp(1.0, level + 1) >= double(minCoarseSigma)) ++level;
  return level;
}

unsigned pyramidLevelSize(unsigned size, int level) {
  const unsigned step = 1u << level;
  return (size + step - 1) / step;
}

std::array<double, kPyramidInterpolationTaps> pyramidInterpolationWeights(double t) {
  std::array<double, kPyramidInterpolationTaps> w{};
  for (int q = 0; q < kPyramidInterpolationTaps; ++q) {
    double v = 1.0;
    for (int m = 0; m < kPyramidInterpolationTaps; ++m)
      if (m != q) v *= (t - double(m - 2)) / double(q - m);
    w[size_t(q)] = v;
  }
  return w;
}

std::vector<double> pyramidPrefilter(int level) {
  static constexpr double b[5] = {1 / 16.0, 4 / 16.0, 6 / 16.0, 4 / 16.0, 1 / 16.0};
  std::vector<double> p = {1.0};
  int half = 0;
  for (int k = 0; k < level; ++k) {
    // One more reduction: the binomial taps sit 2^k fine pixels apart.
    const int step = 1 << k, next = half + 2 * step;
    std::vector<double> q(static_cast<size_t>(2 * next + 1), 0.0);
    for (int j = -2; j <= 2; ++j)
      for (int u = -half; u <= half; ++u) q[static_cast<size_t>(u + j * step + next)] += b[j + 2] * p[static_cast<size_t>(u + half)];
    p = std::move(q);
    half = next;
  }
  return p;
}

namespace {

// Least squares min |B c − target|² subject to m·c = 1, through its KKT system (n + 1
// unknowns), by Gaussian elimination with partial pivoting. n ≤ 2·100 + 1: small. The rows of
// B are the fine-domain kernels at every phase of the expansion: fitting the sample positions
// alone (phase 0) left the interpolated pixels 3–5× further off S (2026-12-21: a coarse σ of
// 2 level pixels, max |ΔS| 0.009–0.015 against 0.002–0.005 with the phases and the quintic).
std::vector<double> constrainedFit(int level, int rc, const std::vector<double>& target, bool derivative) {
  const std::vector<double> P = pyramidPrefilter(level);
  const int half = static_cast<int>(P.size() / 2), step = 1 << level;
  const int r = static_cast<int>(target.size() / 2);
  const int span = std::max(r, rc * step + half) + 3 * step;
  const int n = 2 * rc + 1, k = n + 1;
  auto basis = [&](int t, int u) {  // column t (−rc..rc) at fine offset u
    const int v = u - t * step;
    return v >= -half && v <= half ? P[static_cast<size_t>(v + half)] : 0.0;
  };
  // Every phase of the expansion (fine pixel 2^l·i + ph reads coarse pixels i − 2 .. i + 3
  // with the weights of ph / 2^l), equally weighted: the kernel the fine image sees at phase ph
  // is Σ_q w_q(ph/2^l)·K(u + (q − 2)·2^l − ph), and each should match the target.
  const int phases = step;
  std::vector<double> A(static_cast<size_t>(k * k), 0.0), rhs(static_cast<size_t>(k), 0.0);
  std::vector<double> b(static_cast<size_t>(n));
  for (int ph = 0; ph < phases; ++ph) {
    const std::array<double, kPyramidInterpolationTaps> w = pyramidInterpolationWeights(double(ph) / step);
    for (int u = -span; u <= span; ++u) {
      const double tg = u >= -r && u <= r ? target[static_cast<size_t>(u + r)] : 0.0;
      const double moment = derivative ? -double(u) : 1.0;
      bool any = false;
      for (int i = 0; i < n; ++i) {
        double bi = 0.0;  // at phase 0 the weights are exactly (0, 0, 1, 0, 0, 0): the samples' kernel
        for (int q = 0; q < kPyramidInterpolationTaps; ++q) bi += w[size_t(q)] * basis(i - rc, u + (q - 2) * step - ph);
        b[static_cast<size_t>(i)] = bi;
        any = any || bi != 0.0;
      }
      if (!any) continue;
      for (int i = 0; i < n; ++i) {
        const double bi = b[static_cast<size_t>(i)];
        if (bi == 0.0) continue;
        rhs[static_cast<size_t>(i)] += bi * tg;
        if (ph == 0) A[static_cast<size_t>(i * k + n)] += bi * moment;  // constraint row/column
        for (int j = 0; j < n; ++j) A[static_cast<size_t>(i * k + j)] += bi * b[static_cast<size_t>(j)];
      }
    }
  }
  for (int i = 0; i < n; ++i) A[static_cast<size_t>(n * k + i)] = A[static_cast<size_t>(i * k + n)];
  rhs[static_cast<size_t>(n)] = 1.0;
  for (int c = 0; c < k; ++c) {
    int piv = c;
    for (int row = c + 1; row < k; ++row)
      if (std::abs(A[static_cast<size_t>(row * k + c)]) > std::abs(A[static_cast<size_t>(piv * k + c)])) piv = row;
    if (piv != c) {
      for (int j = 0; j < k; ++j) std::swap(A[static_cast<size_t>(c * k + j)], A[static_cast<size_t>(piv * k + j)]);
      std::swap(rhs[static_cast<size_t>(c)], rhs[static_cast<size_t>(piv)]);
    }
    const double d = A[static_cast<size_t>(c * k + c)];
    for (int row = c + 1; row < k; ++row) {
      const double f = A[static_cast<size_t>(row * k + c)] / d;
      if (f == 0.0) continue;
      for (int j = c; j < k; ++j) A[static_cast<size_t>(row * k + j)] -= f * A[static_cast<size_t>(c * k + j)];
      rhs[static_cast<size_t>(row)] -= f * rhs[static_cast<size_t>(c)];
    }
  }
  for (int row = k - 1; row >= 0; --row) {
    double s = rhs[static_cast<size_t>(row)];
    for (int j = row + 1; j < k; ++j) s -= A[static_cast<size_t>(row * k + j)] * rhs[static_cast<size_t>(j)];
    rhs[static_cast<size_t>(row)] = s / A[static_cast<size_t>(row * k + row)];
  }
  rhs.resize(static_cast<size_t>(n));
  return rhs;
}

} // namespace

PyramidKernels designPyramidKernels(float sigma, int level) {
  PyramidKernels out;
  out.level = level;
  const int r = gaussianRadius(sigma), half = 2 * ((1 << level) - 1);
  out.radius = (r + half + (1 << level) - 1) >> level;  // ceil((R + half) / 2^l): K covers g
  // SPEC section 4's kernels in double (gaussianWeights() rounds them to float).
  const std::vector<double> g = gaussianWeightsExact(sigma), d = gaussianDerivativeWeightsExact(sigma);
  out.smoothing = constrainedFit(level, out.radius, g, false);
  out.derivative = constrainedFit(level, out.radius, d, true);
  return out;
}

std::vector<double> pyramidEffectiveKernel(const std::vector<double>& coarse, int level) {
  const std::vector<double> P = pyramidPrefilter(level);
  const int half = static_cast<int>(P.size() / 2), step = 1 << level, rc = static_cast<int>(coarse.size() / 2);
  const int span = rc * step + half;
  std::vector<double> k(static_cast<size_t>(2 * span + 1), 0.0);
  for (int t = -rc; t <= rc; ++t)
    for (int v = -half; v <= half; ++v)
      k[static_cast<size_t>(t * step + v + span)] += coarse[static_cast<size_t>(t + rc)] * P[static_cast<size_t>(v + half)];
  return k;
}

} // namespace ar
