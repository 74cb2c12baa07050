// Checks of the double-precision CPU reference itself (tests/support/reference.hpp): every
// GPU test trusts it, so it is tested against independent computations and analytic
// shapes here. Random inputs use a fresh seed per run, printed on failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "tests/support/random_gbuffer.hpp"
#include "tests/support/reference.hpp"

namespace {

using ar::DescriptorParams;
using ar::ref::GBuffer;
using ar::ref::ImageD;
namespace ref = ar::ref;
namespace test = ar::test;

// --- Sections 3-4 -------------------------------------------------------------------------

TEST(Reference, ScalingAndEmphasis) {
  const double K = ref::scalingK(8);
  // S_α(α) = tanh(K) = 254/255 by definition of K; 1e-15 is double rounding of tanh/atanh.
  EXPECT_NEAR(ref::scaling(0.3, 0.3, K), 254.0 / 255.0, 1e-15);
  EXPECT_NEAR(ref::scaling(-0.3, 0.3, K), -254.0 / 255.0, 1e-15);
  EXPECT_EQ(ref::scaling(0.0, 0.3, K), 0.0);
  for (double x : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(ref::emphasis(x, 0.0), x, 1e-15) << x;  // β = 0 is the identity
    EXPECT_NEAR(ref::emphasis(x, 2.0), x / (std::exp(2.0) * (1 - x) + x), 1e-15);
  }
  EXPECT_EQ(ref::emphasis(1.0, 3.0), 1.0);
  EXPECT_LT(ref::emphasis(0.5, 1.0), 0.5);  // as printed: β > 0 lowers (SPEC section 6 note)
  EXPECT_GT(ref::emphasis(0.5, -1.0), 0.5);
  EXPECT_EQ(ref::smoothstep(0.0, 1.0, 0.5), 0.5);
  EXPECT_EQ(ref::smoothstep(0.0, 1.0, -3.0), 0.0);
  EXPECT_EQ(ref::smoothstep(0.0, 1.0, 7.0), 1.0);
}

TEST(Reference, KernelsSumToOneAndMatchFloatKernels) {
  for (float sigmaF : {0.5f, 0.8f, 1.0f, 2.0f, 3.7f, 8.0f, 64.0f}) {
    const double sigma = sigmaF;  // the very σ the float kernels see
    SCOPED_TRACE(sigma);
    const auto g = ref::gaussianKernel(sigma);
    const auto d = ref::gaussianDerivativeKernel(sigma);
    const int r = ref::kernelRadius(sigma);
    ASSERT_EQ(g.size(), size_t(2 * r + 1));
    ASSERT_EQ(d.size(), g.size());
    double sum = 0.0, second = 0.0;
    for (int t = -r; t <= r; ++t) {
      sum += g[size_t(t + r)];
      second += -double(t) * d[size_t(t + r)];
    }
    // ≤ 385 terms, each with a relative rounding of 2^-53: 1e-13 leaves a margin of ~5.
    EXPECT_NEAR(sum, 1.0, 1e-13);
    EXPECT_NEAR(second, 1.0, 1e-13);
    // The library's float kernels are these, rounded once (relative 2^-24 ≈ 6e-8).
    const auto gf = ar::gaussianWeights(sigmaF);
    const auto df = ar::gaussianDerivativeWeights(sigmaF);
    ASSERT_EQ(gf.size(), g.size());
    for (size_t i = 0; i < g.size(); ++i) {
      EXPECT_NEAR(gf[i], g[i], 1e-7 * std::abs(g[i]) + 1e-30);
      EXPECT_NEAR(df[i], d[i], 1e-7 * std::abs(d[i]) + 1e-30);
    }
  }
}

TEST(Reference, ConvolutionConventionIsFOfXMinusT) {
  // (δ_x0 ⊗ h)(x) = h(x − x0): a unit impulse reproduces the kernel, not its mirror image.
  const std::vector<double> h = {1.0, 2.0, 3.0, 5.0, 7.0};  // t = -2..2, deliberately asymmetric
  ImageD f(11, 3);
  for (int y = 0; y < 3; ++y) f.at(5, y) = 1.0;
  const ImageD out = ref::convolveX(f, h);
  for (int t = -2; t <= 2; ++t) EXPECT_EQ(out.at(5 + t, 1), h[size_t(t + 2)]) << t;
  ImageD fy(3, 11);
  fy.at(1, 5) = 1.0;
  const ImageD outY = ref::convolveY(fy, h);
  for (int t = -2; t <= 2; ++t) EXPECT_EQ(outY.at(1, 5 + t), h[size_t(t + 2)]) << t;
}

TEST(Reference, DerivativeOfRampIsPlusOneInTheInterior) {
  // f = 3x − 2y + 5 on an odd, non-square image; away from the border (distance ≥ R) the
  // derivative kernels must return exactly the slopes: 1e-12 is rounding on values ≤ 120.
  for (double sigma : {0.5, 1.3, 2.0, 3.0}) {
    SCOPED_TRACE(sigma);
    ImageD f(37, 23);
    for (int y = 0; y < f.h; ++y)
      for (int x = 0; x < f.w; ++x) f.at(x, y) = 3.0 * x - 2.0 * y + 5.0;
    const auto g = ref::gaussianKernel(sigma);
    const auto d = ref::gaussianDerivativeKernel(sigma);
    const ImageD fx = ref::convolve2D(f, d, g), fy = ref::convolve2D(f, g, d);
    const ImageD fs = ref::convolve2D(f, g, g);
    std::vector<double> mirrored(d.rbegin(), d.rend());
    const ImageD fxm = ref::convolve2D(f, mirrored, g);
    const int r = ref::kernelRadius(sigma);
    int checked = 0;
    for (int y = r; y < f.h - r; ++y)
      for (int x = r; x < f.w - r; ++x, ++checked) {
        EXPECT_NEAR(fx.at(x, y), 3.0, 1e-12);
        EXPECT_NEAR(fy.at(x, y), -2.0, 1e-12);
        EXPECT_NEAR(fs.at(x, y), f.at(x, y), 1e-12);  // symmetric g keeps a linear function
        EXPECT_NEAR(fxm.at(x, y), -3.0, 1e-12);       // the mirrored kernel flips the sign
      }
    EXPECT_GT(checked, 0);
  }
}

TEST(Reference, DerivativeOfConstantIsZeroEverywhere) {
  // Clamp-to-edge makes a constant image constant outside it too, so even border pixels
  // have zero derivative. Antisymmetric taps cancel to rounding: 1e-14 on a value of 7.25.
  ImageD f(9, 14, 2, 7.25);
  const auto g = ref::gaussianKernel(2.5);
  const auto d = ref::gaussianDerivativeKernel(2.5);
  const ImageD fx = ref::convolve2D(f, d, g), fy = ref::convolve2D(f, g, d), fs = ref::convolve2D(f, g, g);
  for (size_t i = 0; i < f.data.size(); ++i) {
    EXPECT_NEAR(fx.data[i], 0.0, 1e-14);
    EXPECT_NEAR(fy.data[i], 0.0, 1e-14);
    EXPECT_NEAR(fs.data[i], 7.25, 1e-14);
  }
}

TEST(Reference, BordersReplicateTheEdgePixel) {
  // A one-column image: every x read clamps to the column, so filtering along x returns it
  // unchanged and the x derivative is 0, while y filtering still acts.
  ImageD f(1, 15);
  for (int y = 0; y < f.h; ++y) f.at(0, y) = std::sin(0.7 * y) + 0.1 * y * y;
  const auto g = ref::gaussianKernel(1.5), d = ref::gaussianDerivativeKernel(1.5);
  const ImageD sx = ref::convolveX(f, g), dx = ref::convolveX(f, d), sy = ref::convolveY(f, g);
  double changed = 0.0;
  for (int y = 0; y < f.h; ++y) {
    EXPECT_NEAR(sx.at(0, y), f.at(0, y), 1e-14);
    EXPECT_NEAR(dx.at(0, y), 0.0, 1e-14);
    changed = std::max(changed, std::abs(sy.at(0, y) - f.at(0, y)));
  }
  EXPECT_GT(changed, 0.01);
  // At the top row, the value reads f(0) for every t > 0 reaching above the image.
  const int r = ref::kernelRadius(1.5);
  double expected = 0.0;
  for (int t = -r; t <= r; ++t) expected += f.at(0, std::clamp(0 - t, 0, f.h - 1)) * g[size_t(t + r)];
  EXPECT_NEAR(sy.at(0, 0), expected, 1e-14);
}

// --- Section 5 ----------------------------------------------------------------------------

TEST(Reference, SmoothingOfAConstantUnderAHoleyMaskIsThatConstant) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  test::RandomGBufferOptions o;
  o.garbageBackground = true;  // NaN and ±1e3 in the background must not leak
  o.specks = 6;
  GBuffer gb = test::randomGBuffer(37, 23, seed, o);
  const double c1 = 0.7, c2 = -1.9, alpha = 1.3, K = ref::scalingK(8);
  int covered = 0;
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x)
      if (gb.mask.at(x, y) == 1.0) {
        gb.k1.at(x, y) = c1;
        gb.k2.at(x, y) = c2;
        ++covered;
      }
  ASSERT_GT(covered, 0);
  ASSERT_LT(covered, gb.w * gb.h);  // there are holes
  for (double sigma : {0.5, 2.0, 6.0}) {
    SCOPED_TRACE(sigma);
    const auto s = ref::smoothCurvatures(gb, alpha, K, sigma);
    // A ratio of two sums of the same weights: 1e-13 relative rounding.
    for (int y = 0; y < gb.h; ++y)
      for (int x = 0; x < gb.w; ++x) {
        if (gb.mask.at(x, y) == 1.0) {
          EXPECT_NEAR(s.k1s.at(x, y), std::tanh(c1 * K / alpha), 1e-13) << x << "," << y;
          EXPECT_NEAR(s.k2s.at(x, y), std::tanh(c2 * K / alpha), 1e-13) << x << "," << y;
        } else {
          EXPECT_EQ(s.k1s.at(x, y), 0.0) << x << "," << y;
          EXPECT_EQ(s.k2s.at(x, y), 0.0) << x << "," << y;
        }
      }
  }
}

TEST(Reference, SmoothingIgnoresBackgroundValues) {
  // A two-valued covered region next to background: the result at a covered pixel is the
  // average over covered pixels only, computed here by brute force in 2-D.
  GBuffer gb(12, 9);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      gb.mask.at(x, y) = (x < 7 && y > 1) ? 1.0 : 0.0;
      gb.k1.at(x, y) = gb.mask.at(x, y) == 1.0 ? (x < 3 ? 0.2 : 0.9) : 55.0;
      gb.k2.at(x, y) = gb.k1.at(x, y) - 1.0;
    }
  const double alpha = 1.0, K = ref::scalingK(8), sigma = 1.7;
  const auto s = ref::smoothCurvatures(gb, alpha, K, sigma);
  const auto g = ref::gaussianKernel(sigma);
  const int r = ref::kernelRadius(sigma);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      if (gb.mask.at(x, y) != 1.0) continue;
      double num = 0.0, den = 0.0;
      for (int v = -r; v <= r; ++v)
        for (int u = -r; u <= r; ++u) {
          const int xx = std::clamp(x - u, 0, gb.w - 1), yy = std::clamp(y - v, 0, gb.h - 1);
          const double wgt = g[size_t(u + r)] * g[size_t(v + r)] * gb.mask.at(xx, yy);
          num += wgt * std::tanh(gb.k1.at(xx, yy) * K / alpha);
          den += wgt;
        }
      // Same sums in another order: 1e-13 relative rounding.
      EXPECT_NEAR(s.k1s.at(x, y), num / den, 1e-13) << x << "," << y;
    }
}

// --- Section 6 ----------------------------------------------------------------------------

// λ by a Jacobi rotation, independently of the closed form: θ diagonalizes N, and the
// larger of the two Rayleigh quotients along the rotated axes is λ_max.
double jacobiLargest(double n11, double n12, double n22) {
  const double theta = 0.5 * std::atan2(2.0 * n12, n11 - n22);
  const double c = std::cos(theta), s = std::sin(theta);
  const double l1 = c * c * n11 + 2.0 * s * c * n12 + s * s * n22;
  const double l2 = s * s * n11 - 2.0 * s * c * n12 + c * c * n22;
  return std::max(l1, l2);
}

TEST(Reference, DiZenzoLambdaIsTheLargestEigenvalue) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-150, 150);
  for (int i = 0; i < 2000; ++i) {
    // N = Jᵀ J from random gradients (a, b) = ∂x, (c, d) = ∂y at random magnitudes, so it is
    // PSD as a real Di Zenzo tensor; every fourth case is nearly isotropic.
    const double scale = std::ldexp(1.0, expo(rng));
    double ax = u(rng) * scale, bx = u(rng) * scale, ay = u(rng) * scale, by = u(rng) * scale;
    if (i % 4 == 0) {  // ∂y ≈ ∂x rotated by 90°: N11 ≈ N22, N12 ≈ 0
      ay = -bx * (1.0 + 1e-9 * u(rng));
      by = ax * (1.0 + 1e-9 * u(rng));
    }
    const double n11 = ax * ax + bx * bx, n12 = ax * ay + bx * by, n22 = ay * ay + by * by;
    const double lam = ref::diZenzoLambda(n11, n12, n22);
    const double jac = jacobiLargest(n11, n12, n22);
    // Both forms are accurate to a few ulps of the trace (the Jacobi form's trig costs some):
    // 1e-13 relative to N11 + N22.
    EXPECT_NEAR(lam, jac, 1e-13 * (n11 + n22)) << n11 << " " << n12 << " " << n22;
    EXPECT_GE(lam, std::max(n11, n22) * (1.0 - 1e-15));  // Rayleigh bound
  }
  // Exact degenerate cases.
  EXPECT_EQ(ref::diZenzoLambda(2.5, 0.0, 2.5), 2.5);
  EXPECT_EQ(ref::diZenzoLambda(0.0, 0.0, 0.0), 0.0);
  EXPECT_EQ(ref::diZenzoLambda(3.0, 0.0, 1.0), 3.0);
  EXPECT_EQ(ref::diZenzoLambda(1.0, 0.0, 3.0), 3.0);
  // Where a naive sqrt(((N11 − N22)/2)² + N12²) underflows to 0 the stable form still holds:
  // N = diag(2e-170, 0) has λ = 2e-170, not the trace/2 = 1e-170 a naive form returns.
  EXPECT_NEAR(ref::diZenzoLambda(2e-170, 0.0, 0.0), 2e-170, 1e-184);
  EXPECT_NEAR(ref::diZenzoLambda(1e-170, 1e-170, 1e-170), 2e-170, 1e-184);
}

// --- Section 7 ----------------------------------------------------------------------------

TEST(Reference, CombineFollowsSection7) {
  double sx = 0, sy = 0;
  ref::combine(0.0, 0.0, 0.8, 1.0, 0.05, sx, sy);  // κ = 0
  EXPECT_EQ(sx, 0.0);
  EXPECT_EQ(sy, 0.0);
  ref::combine(0.6, -0.8, 0.8, 0.0, 0.05, sx, sy);  // background
  EXPECT_EQ(sx, 0.0);
  EXPECT_EQ(sy, 0.0);
  ref::combine(0.6, -0.8, 0.3, 1.0, 0.05, sx, sy);  // κ = 1 ≥ ε: L' = L, D = (0.6, −0.8)
  EXPECT_NEAR(sx, 0.18, 1e-15);
  EXPECT_NEAR(sy, -0.24, 1e-15);
  // κ = 0.025 = ε/2: smoothstep = 0.5, L' = (κ + L)/2.
  ref::combine(0.015, 0.02, 0.5, 1.0, 0.05, sx, sy);
  const double lp = 0.5 * (0.025 + 0.5);
  EXPECT_NEAR(sx, 0.6 * lp, 1e-15);
  EXPECT_NEAR(sy, 0.8 * lp, 1e-15);
}

TEST(Reference, DescriptorIsBoundedAndZeroOnTheBackground) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int sizes[][2] = {{37, 23}, {1, 1}, {2, 5}, {16, 16}, {64, 9}, {7, 31}};
  int nonzero = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int w = sizes[trial % 6][0], h = sizes[trial % 6][1];
    DescriptorParams p;
    p.alphaMode = ar::AlphaMode::Fixed;
    p.alpha = float(0.2 + 5.0 * u(rng));
    p.gamma = float(2.0 * u(rng));
    p.alphaL = float(0.01 + u(rng));
    p.beta = float(-4.0 + 8.0 * u(rng));
    p.epsilon = float(0.01 + 0.5 * u(rng));
    p.sigma = float(0.5 + 3.5 * u(rng));
    ASSERT_TRUE(ar::validate(p).ok());
    test::RandomGBufferOptions o;
    o.garbageBackground = true;
    const GBuffer gb = test::randomGBuffer(w, h, uint32_t(rng()), o);
    const ref::ScaleChannels c = ref::descriptorAtScale(gb, p, p.sigma);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " " << w << "x" << h << " sigma " << p.sigma);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double sx = c.Sx.at(x, y), sy = c.Sy.at(x, y);
        ASSERT_TRUE(std::isfinite(sx) && std::isfinite(sy)) << x << "," << y;
        ASSERT_TRUE(std::isfinite(c.lambda.at(x, y)) && c.lambda.at(x, y) >= 0.0);
        ASSERT_TRUE(c.L.at(x, y) >= 0.0 && c.L.at(x, y) <= 1.0);
        // |S| ≤ 1 with 1e-12 of rounding headroom.
        EXPECT_LE(std::hypot(sx, sy), 1.0 + 1e-12) << x << "," << y;
        if (gb.mask.at(x, y) == 0.0) {
          EXPECT_EQ(sx, 0.0) << x << "," << y;
          EXPECT_EQ(sy, 0.0) << x << "," << y;
          EXPECT_EQ(c.k1s.at(x, y), 0.0);
        } else {
          EXPECT_GE(c.k1s.at(x, y), c.k2s.at(x, y) - 1e-15);  // k1 ≥ k2 survives smoothing
          nonzero += (sx != 0.0 || sy != 0.0);
        }
      }
  }
  EXPECT_GT(nonzero, 100);  // the bound was not met trivially
}

// --- Section 8 ----------------------------------------------------------------------------

TEST(Reference, LodBlendAtAScaleEqualsThatScale) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  std::mt19937 rng(seed);
  const GBuffer gb = test::randomGBuffer(29, 18, seed);
  DescriptorParams p;
  p.alphaMode = ar::AlphaMode::Fixed;
  p.alpha = 3.0f;
  p.lod = ar::LodMode::Map;
  p.scales = 4;
  p.sigmaMin = 0.75f;
  p.sigmaMax = 5.0f;
  const std::vector<double> scales = ref::lodScales(p);
  std::vector<ref::ScaleChannels> direct;
  for (double s : scales) direct.push_back(ref::descriptorAtScale(gb, p, s));

  // Each pixel gets one of: σ_j (any j), the geometric midpoint of σ_j and σ_{j+1}, or a
  // value beyond either end.
  ImageD map(gb.w, gb.h);
  std::vector<int> kind(size_t(gb.w * gb.h)), level(size_t(gb.w * gb.h));
  std::uniform_int_distribution<int> pick(0, 3), pickJ(0, int(scales.size()) - 1);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const size_t i = size_t(y * gb.w + x);
      kind[i] = pick(rng);
      level[i] = pickJ(rng);
      if (kind[i] == 1) level[i] = std::min(level[i], int(scales.size()) - 2);
      const double s = scales[size_t(level[i])];
      map.at(x, y) = kind[i] == 0 ? s
                   : kind[i] == 1 ? std::sqrt(s * scales[size_t(level[i]) + 1])
                   : kind[i] == 2 ? 0.3 * scales.front()
                                  : 2.0 * scales.back();
    }
  const ref::Descriptor d = ref::descriptor(gb, p, &map);
  ASSERT_EQ(d.levels.size(), scales.size());
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x) {
      const size_t i = size_t(y * gb.w + x);
      const size_t j = kind[i] == 2 ? 0 : kind[i] == 3 ? scales.size() - 1 : size_t(level[i]);
      double ex = direct[j].Sx.at(x, y), ey = direct[j].Sy.at(x, y);
      if (kind[i] == 1) {  // t = 1/2 at the geometric midpoint
        ex = 0.5 * (ex + direct[j + 1].Sx.at(x, y));
        ey = 0.5 * (ey + direct[j + 1].Sy.at(x, y));
      }
      // t is exactly 0 or 1 at σ_j and for clamped values; at the midpoint t = 1/2 to
      // rounding of two logs: 1e-14 absolute on |S| ≤ 1.
      EXPECT_NEAR(d.Sx.at(x, y), ex, 1e-14) << x << "," << y << " kind " << kind[i];
      EXPECT_NEAR(d.Sy.at(x, y), ey, 1e-14) << x << "," << y << " kind " << kind[i];
    }
  // Uniform mode at σ = σ_1 is S_1 everywhere.
  p.lod = ar::LodMode::Uniform;
  p.sigma = float(scales[1]);
  const ref::Descriptor du = ref::descriptor(gb, p);
  // σ_1 rounded to float is off by ≤ 2^-24 relative, so t ≈ 1e-7 / log(σ_2/σ_1): 1e-6 on |S| ≤ 1.
  for (size_t i = 0; i < du.Sx.data.size(); ++i) EXPECT_NEAR(du.Sx.data[i], direct[1].Sx.data[i], 1e-6);
}

TEST(Reference, FocusSigmaFollowsItsFormula) {
  GBuffer gb(40, 30);
  DescriptorParams p;
  p.lod = ar::LodMode::Focus;
  p.focusX = 10.0f;
  p.focusY = 7.0f;
  p.focusRadius = 12.0f;
  p.sigmaMin = 1.0f;
  p.sigmaMax = 8.0f;
  const ImageD s = ref::targetSigma(gb, p);
  EXPECT_EQ(s.at(10, 7), 1.0);              // at f: σ_min
  EXPECT_NEAR(s.at(16, 7), 4.5, 1e-15);     // |p − f| = r/2: smoothstep = 1/2
  EXPECT_NEAR(s.at(10, 1), 4.5, 1e-15);     // the same distance upward (y is the row)
  EXPECT_EQ(s.at(22, 7), 8.0);              // |p − f| = r: σ_max
  EXPECT_EQ(s.at(39, 29), 8.0);             // beyond r
  const double t = 5.0 / 12.0;              // pixel (13, 11): |p − f| = 5
  EXPECT_NEAR(s.at(13, 11), 1.0 + 7.0 * t * t * (3.0 - 2.0 * t), 1e-14);
  // Monotone in distance along a row.
  for (int x = 11; x < 40; ++x) EXPECT_GE(s.at(x, 7), s.at(x - 1, 7));
}

TEST(Reference, DepthSigmaFollowsItsFormula) {
  GBuffer gb(5, 1);
  const double z[] = {0.5, 2.0, 5.0, 8.0, 20.0};
  for (int x = 0; x < 5; ++x) gb.depth.at(x, 0) = z[x];
  DescriptorParams p;
  p.lod = ar::LodMode::Depth;
  p.depthNear = 2.0f;
  p.depthFar = 8.0f;
  p.sigmaNear = 1.5f;
  p.sigmaFar = 6.0f;
  const ImageD s = ref::targetSigma(gb, p);
  EXPECT_EQ(s.at(0, 0), 1.5);  // nearer than z_near: σ_near
  EXPECT_EQ(s.at(1, 0), 1.5);
  EXPECT_NEAR(s.at(2, 0), 3.75, 1e-15);  // midway: smoothstep = 1/2
  EXPECT_EQ(s.at(3, 0), 6.0);
  EXPECT_EQ(s.at(4, 0), 6.0);
}

// --- Meaning on analytic shapes -----------------------------------------------------------

// |S| at a pixel where n1 and n2 are linear over the whole kernel support and κ ≥ ε:
// ∂x a1 = gx, ∂y a2 = gy exactly (ramp response), so λ = max(gx², gy²) and |S| = L.
double expectedMagnitude(const DescriptorParams& p, double sigma, double lambda) {
  const double K = ref::scalingK(p.bits);
  return ref::emphasis(ref::scaling(std::pow(sigma, 2.0 * p.gamma) * lambda, p.alphaL, K), p.beta);
}

TEST(Reference, SphereCentreGivesSAlongTheDiagonal) {
  const double R = 15.0;
  const GBuffer gb = test::sphereGBuffer(41, 37, 20.0, 18.0, R);
  DescriptorParams p;
  p.alphaMode = ar::AlphaMode::Fixed;
  p.alpha = float(1.0 / R);
  p.sigma = 2.0f;
  const ref::Descriptor d = ref::descriptor(gb, p);
  const double sx = d.Sx.at(20, 18), sy = d.Sy.at(20, 18);
  ASSERT_GT(std::hypot(sx, sy), 0.1);
  // k1 = k2 everywhere, and both go through identical arithmetic: exactly 45°.
  EXPECT_NEAR(std::atan2(sy, sx), std::numbers::pi / 4.0, 1e-12);
  EXPECT_NEAR(std::hypot(sx, sy), expectedMagnitude(p, 2.0, 1.0 / (R * R)), 1e-12);
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x)
      if (gb.mask.at(x, y) == 1.0) {
        EXPECT_GT(d.Sx.at(x, y), 0.0);
        EXPECT_NEAR(d.Sx.at(x, y), d.Sy.at(x, y), 1e-15);
      }
  // The inside of a bowl (negative curvature) points the other way: −(1, 1)/√2.
  const GBuffer bowl = test::sphereGBuffer(41, 37, 20.0, 18.0, R, -1.0 / R);
  const ref::Descriptor db = ref::descriptor(bowl, p);
  EXPECT_NEAR(std::atan2(db.Sy.at(20, 18), db.Sx.at(20, 18)), -3.0 * std::numbers::pi / 4.0, 1e-12);
}

TEST(Reference, CylinderGivesSAlongK1) {
  const double R = 12.0;
  const GBuffer gb = test::cylinderGBuffer(40, 21, 20.0, R);
  DescriptorParams p;
  p.alphaMode = ar::AlphaMode::Fixed;
  p.alpha = float(1.0 / R);
  p.sigma = 2.0f;
  const ref::Descriptor d = ref::descriptor(gb, p);
  int covered = 0;
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x)
      if (gb.mask.at(x, y) == 1.0) {
        ++covered;
        EXPECT_GT(d.Sx.at(x, y), 0.0) << x << "," << y;
        EXPECT_EQ(d.Sy.at(x, y), 0.0) << x << "," << y;  // k2 = 0 exactly
      }
  EXPECT_GT(covered, 0);
  // On the axis n1 = (x − cx)/R is linear over the support, n2 = 0: λ = 1/R².
  EXPECT_NEAR(d.Sx.at(20, 10), expectedMagnitude(p, 2.0, 1.0 / (R * R)), 1e-12);
  EXPECT_NEAR(d.levels[0].lambda.at(20, 10), 1.0 / (R * R), 1e-15);
}

TEST(Reference, TiltedPlaneHasNoRelief) {
  const GBuffer gb = test::planeGBuffer(23, 17, 0.4, -0.7);
  DescriptorParams p;
  p.alphaMode = ar::AlphaMode::Fixed;
  const ref::Descriptor d = ref::descriptor(gb, p);
  for (size_t i = 0; i < d.Sx.data.size(); ++i) {
    EXPECT_EQ(d.Sx.data[i], 0.0);
    EXPECT_EQ(d.Sy.data[i], 0.0);
    EXPECT_NEAR(d.levels[0].lambda.data[i], 0.0, 1e-28);  // constant normals: zero gradient
  }
}

TEST(Reference, FloatRoundTripIsExact) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const GBuffer gb = test::randomGBuffer(13, 8, seed);
  const test::GBufferF f = test::toFloat(gb);
  ASSERT_EQ(f.normal.size(), size_t(3 * 13 * 8));
  const GBuffer back = test::toDouble(f);
  const GBuffer again = test::roundToFloat(back);
  EXPECT_EQ(back.k1.data, again.k1.data);  // float → double → float → double is exact
  for (size_t i = 0; i < gb.k1.data.size(); ++i)
    EXPECT_NEAR(back.k1.data[i], gb.k1.data[i], 1e-6 * std::abs(gb.k1.data[i]) + 1e-30);
  // Random normals are unit with n.z > 0 where covered.
  for (int y = 0; y < gb.h; ++y)
    for (int x = 0; x < gb.w; ++x)
      if (gb.mask.at(x, y) == 1.0) {
        const double nx = gb.normal.at(x, y, 0), ny = gb.normal.at(x, y, 1), nz = gb.normal.at(x, y, 2);
        EXPECT_NEAR(nx * nx + ny * ny + nz * nz, 1.0, 1e-14);
        EXPECT_GT(nz, 0.0);
        EXPECT_GE(gb.k1.at(x, y), gb.k2.at(x, y));
      }
}

} // namespace
