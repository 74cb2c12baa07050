// The descriptor compute passes (SPEC.md sections 3-8) on the test device, against the
// double-precision CPU reference (tests/support/reference.hpp): each pass alone, the whole
// chain at one scale, the LOD blend in every mode, record-time parameters, refusals.
//
// Every GPU test runs on fresh random G-buffers (the seed is printed; AR_TEST_SEED replays
// it), with validation on and poisoned graph images (an unwritten pixel reads NaN, which no
// tolerance accepts).
//
// Tolerances are per pixel, derived from float32 error bounds (u = 2^-24) and propagated to
// first order through each formula with the reference's own values, so that they stay tight
// where the result is well conditioned and loose only where it is not (the direction K*/κ as
// κ → 0, tanh near its steep part):
//  - A filter stage sums 2R + 1 products with FMA into a float; its absolute error is at most
//    (2R + 1)·u·Σ|terms| (Higham's bound, linear in n). For k̂* = num/den both sums see the
//    same weights and Σ|terms of num| ≤ den, so k̂* errs by at most 2·(2R+1)·u per stage and
//    stage pair, plus arTanh's 1e-6 relative; we allow tolK = 8(2R+1)u + 2e-6 (|k̂*| ≤ 1).
//  - The gradients: |a_c| ≤ 1 and Σ|g| = 1, Σ|g'| ≤ 1 (≈ 0.8/σ, ≈ 1 at σ = 0.5), so each of the
//    two stages errs by ≤ (2R+1)u; tolGrad = 8(2R+1)u + 1e-7 (weights rounded to float: u rel.).
//  - λ is the squared spectral norm of the 2×2 Jacobian J of (a1, a2): a perturbation Δ of each
//    entry moves √λ by at most |ΔJ|_F ≤ 2Δ, so |Δλ| ≤ 4Δ√λ + 4Δ² (+ 1e-6 relative for the
//    float eigenvalue formula).
//  - L = E_β(tanh(s·λ)), s = σ^(2γ)K/αL: |ΔL| ≤ E'_max·(s·sech²(s·λ_low)·Δλ + 2e-6), with
//    E'_max = max(e^β, e^−β) and λ_low = max(0, λ − Δλ).
//  - S = D·L': |ΔS| ≤ ΔL' + L'·2ΔK/κ with ΔL' ≤ ΔL + ΔK(1 + 1.5|L − κ|/ε) (smoothstep' ≤ 1.5/ε),
//    capped by |S_gpu| + |S_ref| ≤ 2L'(κ + ΔK) + ΔL where the direction is ill-conditioned.
//  - LOD blend: max of the two levels' tolerances plus 4e-6·|v_{j+1} − v_j| (t from float logs);
//    σ(p): 1e-5 relative (float smoothstep and distance).
// That these are tight enough to catch real bugs is shown by TolerancesRejectWrongScaleAndSign:
// the GPU output compared with the reference at 1.1σ, or with the derivative sign flipped,
// must fail them.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/graph/compiled_graph.hpp"
#include "tests/reference_passes/curvature_smooth_pass.hpp"
#include "tests/reference_passes/curvedness_pass.hpp"
#include "passes/coverage_tiles_pass.hpp"
#include "passes/descriptor_chain.hpp"
#include "tests/reference_passes/descriptor_combine_pass.hpp"
#include "passes/gaussian_taps.hpp"
#include "passes/lod_blend_pass.hpp"
#include "tests/reference_passes/normal_gradient_pass.hpp"
#include "tests/support/gpu_chain.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/gpu_gbuffer.hpp"
#include "tests/support/random_gbuffer.hpp"
#include "tests/support/reference.hpp"

namespace ar {
namespace {

using test::GpuTest;
using ref::ImageD;

constexpr double kU = 1.0 / 16777216.0;  // 2^-24

using test::buildChain;
using test::ChainOutputs;
using test::ChainRun;
using test::kPoison;
using test::readOutput;
using test::recordAndRead;

// --- Tolerances (see the file comment) -----------------------------------------------------

double tolK(int R) { return 8.0 * (2 * R + 1) * kU + 2e-6; }
double tolGrad(int R) { return 8.0 * (2 * R + 1) * kU + 1e-7; }
double tolLambda(double lambda, double d) {
  const double l = std::max(lambda, 0.0);
  return 4.0 * d * std::sqrt(l) + 4.0 * d * d + 1e-6 * l + 1e-12;
}
double emphasisSlopeMax(double beta) { return std::max(std::exp(beta), std::exp(-beta)); }
double tolL(double lambda, double dLambda, double s, double beta) {
  const double low = std::max(0.0, lambda - dLambda);
  const double sech = 1.0 / std::cosh(std::min(s * low, 300.0));
  return emphasisSlopeMax(beta) * (s * sech * sech * dLambda + 2e-6);
}
double lPrime(double kappa, double L, double eps) { return ref::mix(kappa, L, ref::smoothstep(0.0, eps, kappa)); }
double tolS(double k1, double k2, double L, double dK, double dL, double eps) {
  const double kappa = std::hypot(k1, k2);
  const double cap = 2.0 * lPrime(kappa + dK, std::min(1.0, L + dL), eps) + dL + 1e-6;
  if (kappa <= dK) return cap;
  const double lp = lPrime(kappa, L, eps);
  const double dLp = dL + dK * (1.0 + 1.5 * std::abs(L - kappa) / eps);
  return std::min(cap, dLp + lp * 2.0 * dK / kappa + 1e-6);
}
double lambdaScale(const DescriptorParams& p, double sigma) {
  return std::pow(sigma, 2.0 * p.gamma) * ref::scalingK(p.bits) / p.alphaL;
}

// --- Comparison ----------------------------------------------------------------------------

// Worst |got − want| / tol over an image channel; NaN counts as infinitely wrong.
struct Worst {
  double ratio = 0.0;
  int x = -1, y = -1;
  double got = 0.0, want = 0.0, tol = 0.0;
  std::string describe(const char* what) const {
    std::ostringstream s;
    s << what << ": worst error/tolerance " << ratio << " at (" << x << "," << y << "): got " << got << ", want "
      << want << ", tolerance " << tol;
    return s.str();
  }
};

// got: interleaved texels with `channels` components, channel `ch`; want and tol per pixel.
template <typename TolFn>
Worst compare(const std::vector<float>& got, int channels, int ch, const ImageD& want, TolFn tol) {
  Worst w;
  for (int y = 0; y < want.h; ++y)
    for (int x = 0; x < want.w; ++x) {
      const double g = got[(static_cast<size_t>(y) * want.w + x) * channels + ch];
      const double r = want.at(x, y);
      const double t = tol(x, y);
      const double ratio = std::isnan(g) ? std::numeric_limits<double>::infinity() : std::abs(g - r) / t;
      if (ratio > w.ratio || (w.x < 0)) w = Worst{ratio, x, y, g, r, t};
    }
  return w;
}

#define EXPECT_WITHIN(worst, what) EXPECT_LE((worst).ratio, 1.0) << (worst).describe(what)

ref::GBuffer freshGBuffer(int w, int h, uint32_t seed, bool garbage = false) {
  test::RandomGBufferOptions o;
  o.garbageBackground = garbage;
  return test::contractGBuffer(test::randomGBuffer(w, h, seed, o), garbage);
}

DescriptorParams testParams() {
  DescriptorParams p;
  p.alphaMode = AlphaMode::Fixed;
  p.alpha = 2.0f;  // random curvatures reach about 4: the tanh sees its whole range
  return p;
}

struct Case {
  int w, h;
  float sigma;
  bool garbage;
};
std::string caseTrace(const Case& c) {
  std::ostringstream s;
  s << c.w << "x" << c.h << " sigma " << c.sigma << (c.garbage ? " garbage background" : "");
  return s.str();
}

// Sizes: odd and non-square (partial blocks and workgroups), a single row block, a single
// pixel; σ at both ends of its range (at 64, R = 192 exceeds the image: every tap clamps).
const Case kCases[] = {{37, 23, 2.0f, false}, {64, 9, 0.5f, true}, {1, 1, 1.0f, false}, {70, 52, 64.0f, false}};

// --- CPU-only -------------------------------------------------------------------------------

TEST(GaussianTaps, TableHoldsEachTapOnceForEveryOutputOfTheBlock) {
  for (int block : {kFilterBlock, kWideFilterBlock})
    for (float sigma : {0.5f, 1.7f, 64.0f}) {
      SCOPED_TRACE("block " + std::to_string(block) + ", sigma " + std::to_string(sigma));
      const std::vector<float> t = gaussianTapTable(sigma, block);
      const std::vector<float> g = gaussianWeights(sigma), d = gaussianDerivativeWeights(sigma);
      const int R = gaussianRadius(sigma);
      const size_t row = 2 * static_cast<size_t>(block);
      ASSERT_EQ(t.size(), static_cast<size_t>(2 * kFilterMaxRadius + block) * row);
      ASSERT_LE(t.size() * sizeof(float), 65536u) << "must fit the smallest maxUniformBufferRange";
      for (int o = 0; o < block; ++o) {
        double sg = 0.0, sd = 0.0, ramp = 0.0;
        for (int i = 0; i < 2 * kFilterMaxRadius + block; ++i) {
          sg += t[static_cast<size_t>(i) * row + o];
          sd += t[static_cast<size_t>(i) * row + block + o];
          ramp += (i - o) * double(t[static_cast<size_t>(i) * row + block + o]);  // f = position: sample at i − R, output at o
        }
        EXPECT_NEAR(sg, 1.0, 1e-6);
        EXPECT_NEAR(sd, 0.0, 1e-6);
        EXPECT_NEAR(ramp, 1.0, 1e-5) << "ramp response must be +1";
        // The centre tap of output o is sample i = R + o.
        EXPECT_EQ(t[static_cast<size_t>(R + o) * row + o], g[static_cast<size_t>(R)]);
        EXPECT_EQ(t[static_cast<size_t>(R + o + 1) * row + block + o], d[static_cast<size_t>(R - 1)]);
      }
    }
}

// --- Each pass alone -------------------------------------------------------------------------

TEST_F(GpuTest, CurvatureSmoothingMatchesReference) {
  for (const Case& c : kCases) {
    const uint32_t seed = test::freshSeed();
    SCOPED_TRACE(test::seedTrace(seed) + ", " + caseTrace(c));
    const ref::GBuffer gb = freshGBuffer(c.w, c.h, seed, c.garbage);
    DescriptorParams p = testParams();
    p.alpha = 1.5f;
    auto up = test::uploadGBuffer(ctx(), gb);
    AR_ASSERT_OK(up);
    auto taps = GaussianTaps::create(ctx(), c.sigma);
    AR_ASSERT_OK(taps);
    auto pass = CurvatureSmoothPass::create(ctx(), *taps, p);
    AR_ASSERT_OK(pass);
    RenderGraph g(static_cast<uint32_t>(c.w), static_cast<uint32_t>(c.h));
    const GBufferImages gi = up->import(g);
    const auto out = (*pass)->addTo(g, {gi.curvature});
    g.markOutput(out.smoothed);
    auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
    AR_ASSERT_OK(cg);
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
    auto k = readOutput(**cg, out.smoothed);
    AR_ASSERT_OK(k);
    const auto want = ref::smoothCurvatures(gb, p.alpha, ref::scalingK(p.bits), c.sigma);
    const double t = tolK(gaussianRadius(c.sigma));
    EXPECT_WITHIN(compare(*k, 2, 0, want.k1s, [&](int, int) { return t; }), "k1s");
    EXPECT_WITHIN(compare(*k, 2, 1, want.k2s, [&](int, int) { return t; }), "k2s");
  }
}

TEST_F(GpuTest, NormalGradientsMatchReference) {
  for (const Case& c : kCases) {
    const uint32_t seed = test::freshSeed();
    SCOPED_TRACE(test::seedTrace(seed) + ", " + caseTrace(c));
    const ref::GBuffer gb = freshGBuffer(c.w, c.h, seed, c.garbage);
    auto up = test::uploadGBuffer(ctx(), gb);
    AR_ASSERT_OK(up);
    auto taps = GaussianTaps::create(ctx(), c.sigma);
    AR_ASSERT_OK(taps);
    auto pass = NormalGradientPass::create(ctx(), *taps);
    AR_ASSERT_OK(pass);
    RenderGraph g(static_cast<uint32_t>(c.w), static_cast<uint32_t>(c.h));
    const GBufferImages gi = up->import(g);
    const auto out = (*pass)->addTo(g, {gi.normal});
    g.markOutput(out.gradients);
    auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
    AR_ASSERT_OK(cg);
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
    auto d = readOutput(**cg, out.gradients);
    AR_ASSERT_OK(d);
    const ref::NormalGradients want = ref::normalGradients(gb, c.sigma);
    const double t = tolGrad(gaussianRadius(c.sigma));
    auto tol = [&](int, int) { return t; };
    EXPECT_WITHIN(compare(*d, 4, 0, want.dxa1, tol), "dx a1");
    EXPECT_WITHIN(compare(*d, 4, 1, want.dya1, tol), "dy a1");
    EXPECT_WITHIN(compare(*d, 4, 2, want.dxa2, tol), "dx a2");
    EXPECT_WITHIN(compare(*d, 4, 3, want.dya2, tol), "dy a2");
  }
}

// Curvedness alone, on the reference gradients rounded to float (so only its own float math
// errs: the tensor, the eigenvalue, tanh, emphasis), with non-default γ, αL, β.
TEST_F(GpuTest, CurvednessMatchesReference) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 45, H = 31;
  const float sigma = 3.0f;
  const ref::GBuffer gb = freshGBuffer(W, H, seed);
  ref::NormalGradients grad = ref::normalGradients(gb, sigma);
  for (ImageD* im : {&grad.dxa1, &grad.dya1, &grad.dxa2, &grad.dya2})
    for (double& v : im->data) v = static_cast<float>(v);
  for (double beta : {0.0, 1.5}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    DescriptorParams p = testParams();
    p.gamma = 0.75f;
    p.alphaL = 0.05f;
    p.beta = static_cast<float>(beta);
    auto in = test::uploadFloatImage(ctx(), VK_FORMAT_R32G32B32A32_SFLOAT, W, H,
                                     test::interleave({&grad.dxa1, &grad.dya1, &grad.dxa2, &grad.dya2}, 4));
    AR_ASSERT_OK(in);
    auto pass = CurvednessPass::create(ctx(), sigma, p);
    AR_ASSERT_OK(pass);
    RenderGraph g(W, H);
    const auto out = (*pass)->addTo(g, {in->import(g, "gradients")});
    g.markOutput(out.lambda);
    g.markOutput(out.L);
    auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
    AR_ASSERT_OK(cg);
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
    auto lambda = readOutput(**cg, out.lambda);
    auto L = readOutput(**cg, out.L);
    AR_ASSERT_OK(lambda);
    AR_ASSERT_OK(L);
    const ImageD wantLambda = ref::diZenzoLambda(grad);
    const double s = lambdaScale(p, sigma), K = ref::scalingK(p.bits);
    ImageD wantL(W, H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        wantL.at(x, y) = ref::emphasis(ref::scaling(std::pow(sigma, 2.0 * p.gamma) * wantLambda.at(x, y), p.alphaL, K), p.beta);
    // λ from exact float inputs: a few roundings, 1e-6 relative (plus a floor for λ ≈ 0).
    auto tl = [&](int x, int y) { return 1e-6 * wantLambda.at(x, y) + 1e-12; };
    EXPECT_WITHIN(compare(*lambda, 1, 0, wantLambda, tl), "lambda");
    EXPECT_WITHIN(compare(*L, 1, 0, wantL, [&](int x, int y) { return tolL(wantLambda.at(x, y), tl(x, y), s, p.beta); }),
                  "L");
  }
}

// Combining alone, on reference k̂* and L rounded to float, with κ spread over [0, 1] so that
// the smooth transition near κ = 0 (ε) is exercised, and exact zeros.
TEST_F(GpuTest, DescriptorCombineMatchesReference) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 29, H = 17;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ImageD k1(W, H), k2(W, H), L(W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double kappa = (x + y) % 7 == 0 ? 0.0 : std::pow(unit(rng), 3.0);  // many small κ, some 0
      const double th = (unit(rng) - 0.5) * 3.2;
      k1.at(x, y) = static_cast<float>(kappa * std::cos(th));
      k2.at(x, y) = static_cast<float>(kappa * std::sin(th));
      L.at(x, y) = static_cast<float>(unit(rng));
    }
  DescriptorParams p = testParams();
  p.epsilon = 0.1f;
  auto kin = test::uploadFloatImage(ctx(), VK_FORMAT_R32G32_SFLOAT, W, H, test::interleave({&k1, &k2}, 2));
  auto lin = test::uploadFloatImage(ctx(), VK_FORMAT_R32_SFLOAT, W, H, test::interleave({&L}, 1));
  AR_ASSERT_OK(kin);
  AR_ASSERT_OK(lin);
  auto pass = DescriptorCombinePass::create(ctx(), 1.0f, p);
  AR_ASSERT_OK(pass);
  RenderGraph g(W, H);
  const auto out = (*pass)->addTo(g, {kin->import(g, "k"), lin->import(g, "L")});
  g.markOutput(out.S);
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  auto S = readOutput(**cg, out.S);
  AR_ASSERT_OK(S);
  ImageD Sx(W, H), Sy(W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) ref::combine(k1.at(x, y), k2.at(x, y), L.at(x, y), 1.0, p.epsilon, Sx.at(x, y), Sy.at(x, y));
  // Exact float inputs: only the pass's own roundings (a few u on κ, L').
  auto tol = [&](int x, int y) { return tolS(k1.at(x, y), k2.at(x, y), L.at(x, y), 4 * kU, 4 * kU, p.epsilon); };
  EXPECT_WITHIN(compare(*S, 2, 0, Sx, tol), "S.x");
  EXPECT_WITHIN(compare(*S, 2, 1, Sy, tol), "S.y");
}

// --- The chain -------------------------------------------------------------------------------

// Per-pixel tolerances of one scale's channels, from the reference's own values.
struct ScaleTolerance {
  ImageD k, lambda, L, S;
};
ScaleTolerance scaleTolerance(const ref::ScaleChannels& c, const DescriptorParams& p) {
  const int w = c.k1s.w, h = c.k1s.h;
  const int R = ref::kernelRadius(c.sigma);
  const double dK = tolK(R), dG = tolGrad(R), s = lambdaScale(p, c.sigma);
  ScaleTolerance t{ImageD(w, h, 1, dK), ImageD(w, h), ImageD(w, h), ImageD(w, h)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double lam = c.lambda.at(x, y);
      t.lambda.at(x, y) = tolLambda(lam, dG);
      t.L.at(x, y) = tolL(lam, t.lambda.at(x, y), s, p.beta);
      t.S.at(x, y) = tolS(c.k1s.at(x, y), c.k2s.at(x, y), c.L.at(x, y), dK, t.L.at(x, y), p.epsilon);
    }
  return t;
}

// Compares every channel of one scale; returns the worst ratio (for the negative test).
double checkScale(const ChainOutputs& o, const ref::ScaleChannels& want, const DescriptorParams& p, bool expect) {
  const ScaleTolerance t = scaleTolerance(want, p);
  const Worst w[] = {compare(o.k, 2, 0, want.k1s, [&](int x, int y) { return t.k.at(x, y); }),
                     compare(o.k, 2, 1, want.k2s, [&](int x, int y) { return t.k.at(x, y); }),
                     compare(o.lambda, 1, 0, want.lambda, [&](int x, int y) { return t.lambda.at(x, y); }),
                     compare(o.L, 1, 0, want.L, [&](int x, int y) { return t.L.at(x, y); }),
                     compare(o.S, 2, 0, want.Sx, [&](int x, int y) { return t.S.at(x, y); }),
                     compare(o.S, 2, 1, want.Sy, [&](int x, int y) { return t.S.at(x, y); })};
  const char* names[] = {"k1s", "k2s", "lambda", "L", "S.x", "S.y"};
  double worst = 0.0;
  for (int i = 0; i < 6; ++i) {
    if (expect) {
      EXPECT_WITHIN(w[i], names[i]);
    }
    worst = std::max(worst, w[i].ratio);
  }
  return worst;
}

TEST_F(GpuTest, ChainMatchesReferenceAtOneScale) {
  for (const Case& c : kCases) {
    const uint32_t seed = test::freshSeed();
    SCOPED_TRACE(test::seedTrace(seed) + ", " + caseTrace(c));
    const ref::GBuffer gb = freshGBuffer(c.w, c.h, seed, c.garbage);
    DescriptorParams p = testParams();
    p.sigma = c.sigma;
    auto run = buildChain(ctx(), gb, p);
    AR_ASSERT_OK(run);
    auto o = recordAndRead(ctx(), *run);
    AR_ASSERT_OK(o);
    const ref::Descriptor want = ref::descriptor(gb, p);
    checkScale(*o, want.levels[0], p, true);
    EXPECT_WITHIN(compare(o->sigma, 1, 0, want.sigma, [](int, int) { return 1e-6; }), "sigma");
  }
}

// The chain's two passes per scale (ScaleDescriptorPass) against the reference passes (each
// tested above against the double reference, none skipping anything): every channel equal to
// the bit.
void expectChainEqualsReferencePasses(const VulkanContext& ctx, const ref::GBuffer& gb, float sigma) {
  DescriptorParams p = testParams();
  p.sigma = sigma;
  auto run = buildChain(ctx, gb, p);
  AR_ASSERT_OK(run);
  auto o = recordAndRead(ctx, *run);
  AR_ASSERT_OK(o);

  auto up = test::uploadGBuffer(ctx, gb);
  AR_ASSERT_OK(up);
  auto taps = GaussianTaps::create(ctx, sigma);
  AR_ASSERT_OK(taps);
  auto smooth = CurvatureSmoothPass::create(ctx, *taps, p);
  AR_ASSERT_OK(smooth);
  auto gradient = NormalGradientPass::create(ctx, *taps);
  AR_ASSERT_OK(gradient);
  auto fused = FusedCurvednessPass::create(ctx, *taps, p);
  AR_ASSERT_OK(fused);
  RenderGraph g(static_cast<uint32_t>(gb.w), static_cast<uint32_t>(gb.h));
  const GBufferImages gi = up->import(g);
  const ImageHandle k = (*smooth)->addTo(g, {gi.curvature}).smoothed;
  const auto f = (*fused)->addTo(g, {(*gradient)->addHorizontalTo(g, {gi.normal}), k});
  for (ImageHandle h : {k, f.lambda, f.L, f.S}) g.markOutput(h);
  auto cg = CompiledGraph::compile(ctx, std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  AR_ASSERT_OK(ctx.submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  const std::pair<ImageHandle, const std::vector<float>*> want[] = {{k, &o->k}, {f.lambda, &o->lambda}, {f.L, &o->L}, {f.S, &o->S}};
  const char* names[] = {"k1s,k2s", "lambda", "L", "S"};
  for (int i = 0; i < 4; ++i) {
    auto r = readOutput(**cg, want[i].first);
    AR_ASSERT_OK(r);
    ASSERT_EQ(r->size(), want[i].second->size());
    size_t differ = 0;
    for (size_t j = 0; j < r->size(); ++j) differ += std::memcmp(&(*r)[j], &(*want[i].second)[j], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << names[i] << ": values that differ in their bits";
  }
}

// On fresh random G-buffers with garbage in the background, at several σ.
TEST_F(GpuTest, ScaleDescriptorPassEqualsTheReferencePassesBitForBit) {
  for (const Case& c : kCases) {
    const uint32_t seed = test::freshSeed();
    SCOPED_TRACE(test::seedTrace(seed) + ", " + caseTrace(c));
    expectChainEqualsReferencePasses(ctx(), freshGBuffer(c.w, c.h, seed, true), c.sigma);
  }
}

// Objects on an empty background: DescriptorH and V skip every window that meets no covered
// coverage tile (CoverageTilesPass), which must change nothing, to the bit, next to the
// reference passes that skip nothing: objects in the middle, at the edges and corners of
// the image, single pixels (one, at x = 71 with R = 9, at the very end of a horizontal block's
// window, the only covered pixel in it), nothing at all, windows from σ = 0.5 to 6.
TEST_F(GpuTest, ScaleDescriptorPassSkipsEmptyWindowsExactly) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 131, H = 77;
  const ref::GBuffer base = freshGBuffer(W, H, seed, true);
  const std::pair<const char*, std::function<bool(int, int)>> shapes[] = {
      {"a disc", [](int x, int y) { return (x - 60) * (x - 60) + (y - 40) * (y - 40) < 15 * 15; }},
      {"a rectangle at the right edge", [](int x, int y) { return x >= 120 && y >= 20 && y < 29; }},
      {"single pixels and a corner",
       [](int x, int y) {
         return (x == 3 && y == 70) || (x == 77 && y == 5) || (x == 71 && y == 60) || (x == 130 && y == 76) || (x < 2 && y < 2);
       }},
      {"rows at the top and the bottom", [](int, int y) { return y == 0 || y > 74; }},
      {"nothing", [](int, int) { return false; }},
  };
  for (const auto& [name, covered] : shapes)
    for (float sigma : {0.5f, 2.0f, 3.0f, 6.0f}) {  // R = 2, 6, 9, 18: windows that end inside tiles and on their edges
      SCOPED_TRACE(std::string(name) + ", sigma " + std::to_string(sigma));
      expectChainEqualsReferencePasses(ctx(), test::coveredOnly(base, covered), sigma);
    }
}

// CoverageTiles against its definition: a tile is covered where m > 0.5 at one of its pixels,
// m read from the curvature image (here the normal image's m differs, so that reading it
// instead fails; both hold NaN and values next to 0.5), on an image whose size is no
// multiple of the tile; the output poisoned first.
TEST_F(GpuTest, CoverageTilesMatchTheirDefinition) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 45, H = 30;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, 99);
  const float values[] = {0.0f, 0.25f, 0.5f, std::nextafter(0.5f, 1.0f), 1.0f, std::nanf(""), -1.0f};
  std::vector<float> normal(4 * W * H, 0.0f), curvature(4 * W * H, 0.0f);
  std::vector<bool> covered(static_cast<size_t>(W * H), false);
  for (int i = 0; i < W * H; ++i) {
    // Mostly empty, so that most tiles hang on one pixel or none.
    const float mn = pick(rng) < 3 ? values[pick(rng) % 7] : 0.0f, mc = pick(rng) < 3 ? values[pick(rng) % 7] : 0.0f;
    normal[4 * static_cast<size_t>(i) + 3] = mn;
    curvature[4 * static_cast<size_t>(i) + 3] = mc;
    covered[static_cast<size_t>(i)] = mc > 0.5f;
  }
  auto n = test::uploadFloatImage(ctx(), VK_FORMAT_R32G32B32A32_SFLOAT, W, H, normal);
  AR_ASSERT_OK(n);
  auto c = test::uploadFloatImage(ctx(), VK_FORMAT_R32G32B32A32_SFLOAT, W, H, curvature);
  AR_ASSERT_OK(c);
  auto pass = CoverageTilesPass::create(ctx());
  AR_ASSERT_OK(pass);
  RenderGraph g(W, H);
  const ImageHandle tiles = (*pass)->addTo(g, c->import(g, "curvature"));
  g.markOutput(n->import(g, "normal"));  // uploaded, not read: the pass must not need it
  g.markOutput(tiles);
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  auto got = readOutput(**cg, tiles);
  AR_ASSERT_OK(got);
  const int TW = (W + 7) / 8, TH = (H + 7) / 8;
  ASSERT_EQ(got->size(), static_cast<size_t>(TW * TH));
  int coveredTiles = 0;
  for (int ty = 0; ty < TH; ++ty)
    for (int tx = 0; tx < TW; ++tx) {
      bool any = false;
      for (int y = 8 * ty; y < std::min(H, 8 * ty + 8); ++y)
        for (int x = 8 * tx; x < std::min(W, 8 * tx + 8); ++x) any = any || covered[static_cast<size_t>(y * W + x)];
      coveredTiles += any;
      EXPECT_EQ((*got)[static_cast<size_t>(ty * TW + tx)], any ? 1.0f : 0.0f) << "tile (" << tx << ", " << ty << ")";
    }
  EXPECT_GT(coveredTiles, 0);
  EXPECT_LT(coveredTiles, TW * TH);
}

// The tolerances are tight enough to see a 10% error in σ and a flipped derivative sign.
TEST_F(GpuTest, TolerancesRejectWrongScaleAndSign) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const ref::GBuffer gb = freshGBuffer(48, 40, seed);
  DescriptorParams p = testParams();
  auto run = buildChain(ctx(), gb, p);
  AR_ASSERT_OK(run);
  auto o = recordAndRead(ctx(), *run);
  AR_ASSERT_OK(o);
  EXPECT_LE(checkScale(*o, ref::descriptorAtScale(gb, p, p.sigma), p, true), 1.0);
  EXPECT_GT(checkScale(*o, ref::descriptorAtScale(gb, p, 1.1 * p.sigma), p, false), 10.0) << "sigma off by 10%";

  // Derivative sign flipped (g' → −g'): λ is even in it, so look at the gradients themselves.
  auto taps = GaussianTaps::create(ctx(), p.sigma);
  AR_ASSERT_OK(taps);
  auto pass = NormalGradientPass::create(ctx(), *taps);
  AR_ASSERT_OK(pass);
  RenderGraph g(48, 40);
  const auto out = (*pass)->addTo(g, {run->upload.normal.import(g, "normal")});
  g.markOutput(out.gradients);
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
  auto d = readOutput(**cg, out.gradients);
  AR_ASSERT_OK(d);
  ref::NormalGradients flipped = ref::normalGradients(gb, p.sigma);
  for (double& v : flipped.dxa1.data) v = -v;
  const double t = tolGrad(gaussianRadius(p.sigma));
  EXPECT_GT(compare(*d, 4, 0, flipped.dxa1, [&](int, int) { return t; }).ratio, 10.0) << "derivative sign flipped";
}

// --- LOD --------------------------------------------------------------------------------------

// Blends one channel of the reference levels at the reference σ(p), with the blended tolerance.
void expectBlend(const std::vector<float>& got, int channels, int ch, const ref::Descriptor& want,
                 const std::vector<ScaleTolerance>& tol, const std::vector<double>& scales,
                 const ImageD& (*channel)(const ref::ScaleChannels&), const ImageD& (*tolChannel)(const ScaleTolerance&),
                 const char* what) {
  const int w = want.sigma.w, h = want.sigma.h;
  ImageD blended(w, h), t(w, h);
  std::vector<double> v(scales.size()), tv(scales.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double spread = 0.0, worstTol = 0.0;
      for (size_t j = 0; j < scales.size(); ++j) {
        v[j] = channel(want.levels[j]).at(x, y);
        worstTol = std::max(worstTol, tolChannel(tol[j]).at(x, y));
        if (j > 0) spread = std::max(spread, std::abs(v[j] - v[j - 1]));
      }
      blended.at(x, y) = ref::blendScales(scales, v, want.sigma.at(x, y));
      t.at(x, y) = worstTol + 4e-6 * spread;
    }
  EXPECT_WITHIN(compare(got, channels, ch, blended, [&](int x, int y) { return t.at(x, y); }), what);
}

void checkLod(const ChainOutputs& o, const ref::GBuffer& gb, const DescriptorParams& p, const ImageD* map) {
  const ref::Descriptor want = ref::descriptor(gb, p, map);
  const std::vector<double> scales = ref::lodScales(p);
  std::vector<ScaleTolerance> tol;
  for (const auto& lv : want.levels) tol.push_back(scaleTolerance(lv, p));
  EXPECT_WITHIN(compare(o.sigma, 1, 0, want.sigma, [&](int x, int y) { return 1e-5 * want.sigma.at(x, y); }), "sigma");
  expectBlend(o.S, 2, 0, want, tol, scales, [](const ref::ScaleChannels& c) -> const ImageD& { return c.Sx; },
              [](const ScaleTolerance& t) -> const ImageD& { return t.S; }, "S.x");
  expectBlend(o.S, 2, 1, want, tol, scales, [](const ref::ScaleChannels& c) -> const ImageD& { return c.Sy; },
              [](const ScaleTolerance& t) -> const ImageD& { return t.S; }, "S.y");
  expectBlend(o.k, 2, 0, want, tol, scales, [](const ref::ScaleChannels& c) -> const ImageD& { return c.k1s; },
              [](const ScaleTolerance& t) -> const ImageD& { return t.k; }, "k1s");
  expectBlend(o.k, 2, 1, want, tol, scales, [](const ref::ScaleChannels& c) -> const ImageD& { return c.k2s; },
              [](const ScaleTolerance& t) -> const ImageD& { return t.k; }, "k2s");
  expectBlend(o.lambda, 1, 0, want, tol, scales, [](const ref::ScaleChannels& c) -> const ImageD& { return c.lambda; },
              [](const ScaleTolerance& t) -> const ImageD& { return t.lambda; }, "lambda");
  expectBlend(o.L, 1, 0, want, tol, scales, [](const ref::ScaleChannels& c) -> const ImageD& { return c.L; },
              [](const ScaleTolerance& t) -> const ImageD& { return t.L; }, "L");
}

// Uniform, depth and focus on one compiled graph (the mode is a record-time parameter), then
// the map on its own graph.
// Takes `p` (the chain's own parameters or a mode its graph can switch to), records once
// and checks the blend against the reference.
void setRecordAndCheckLod(const VulkanContext& ctx, ChainRun& run, const ref::GBuffer& gb, const DescriptorParams& p,
                          const char* mode) {
  SCOPED_TRACE(mode);
  AR_ASSERT_OK(run.chain->setParams(p));
  auto o = recordAndRead(ctx, run);
  AR_ASSERT_OK(o);
  checkLod(*o, gb, p, nullptr);
}

TEST_F(GpuTest, LodBlendMatchesReferenceInEveryMode) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 53, H = 38;
  const ref::GBuffer gb = freshGBuffer(W, H, seed);
  double zmin = 1e30, zmax = -1e30;
  for (int i = 0; i < W * H; ++i)
    if (gb.mask.data[static_cast<size_t>(i)] > 0.5) {
      zmin = std::min(zmin, gb.depth.data[static_cast<size_t>(i)]);
      zmax = std::max(zmax, gb.depth.data[static_cast<size_t>(i)]);
    }
  DescriptorParams p = testParams();
  p.lod = LodMode::Uniform;
  p.sigma = 3.0f;  // between σ_1 = 2 and σ_2 = 4
  auto run = buildChain(ctx(), gb, p);
  AR_ASSERT_OK(run);
  setRecordAndCheckLod(ctx(), *run, gb, p, "uniform");
  p.lod = LodMode::Depth;
  p.depthNear = static_cast<float>(zmin + 0.2 * (zmax - zmin));
  p.depthFar = static_cast<float>(zmax - 0.2 * (zmax - zmin));
  p.sigmaNear = 0.7f;  // below σ_0: clamped
  p.sigmaFar = 6.0f;
  setRecordAndCheckLod(ctx(), *run, gb, p, "depth");
  p.lod = LodMode::Focus;
  p.focusX = W / 3.0f;
  p.focusY = H / 2.0f;
  p.focusRadius = W / 2.0f;
  setRecordAndCheckLod(ctx(), *run, gb, p, "focus");
  {
    SCOPED_TRACE("map");
    p.lod = LodMode::Map;
    std::mt19937 rng(seed ^ 0x9e3779b9u);
    std::uniform_real_distribution<double> s(0.3, 12.0);  // outside [1, 8] on both sides: clamped
    ImageD map(W, H);
    for (double& v : map.data) v = static_cast<float>(s(rng));
    EXPECT_FALSE(run->chain->setParams(p).ok()) << "switching to the map needs a new graph";
    auto mapRun = buildChain(ctx(), gb, p, &map);
    AR_ASSERT_OK(mapRun);
    auto o = recordAndRead(ctx(), *mapRun);
    AR_ASSERT_OK(o);
    checkLod(*o, gb, p, &map);
  }
}

// The same blend on an object on an empty background, where the exact scales' kernels skip
// the windows that meet no covered tile (poisoned images: nothing the blend reads is left
// unwritten).
TEST_F(GpuTest, LodBlendOnAnObjectOnAnEmptyBackground) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 90, H = 61;
  const ref::GBuffer gb = test::coveredOnly(freshGBuffer(W, H, seed, true), [](int x, int y) {
    return (x - 30) * (x - 30) + (y - 25) * (y - 25) < 14 * 14 || (x > 70 && y > 50);
  });
  DescriptorParams p = testParams();
  p.lod = LodMode::Uniform;
  p.sigma = 3.0f;
  auto run = buildChain(ctx(), gb, p);
  AR_ASSERT_OK(run);
  setRecordAndCheckLod(ctx(), *run, gb, p, "uniform");
  p.lod = LodMode::Focus;
  p.focusX = 40.0f;
  p.focusY = 30.0f;
  p.focusRadius = 30.0f;
  setRecordAndCheckLod(ctx(), *run, gb, p, "focus");
}

// The levels the blend reads at σ (SPEC section 8, in double): bit j for a non-zero weight on
// S_j, read at log σ shifted by `shift` (the tolerance of the float computation on the device).
uint32_t blendReadBits(const std::vector<double>& scales, double sigma, double shift) {
  const size_t m = scales.size();
  const double ls = std::clamp(std::log(sigma) + shift, std::log(scales.front()), std::log(scales.back()));
  size_t j = 0;
  for (size_t k = 1; k + 1 < m; ++k)
    if (std::log(scales[k]) <= ls) j = k;
  const double t = std::clamp((ls - std::log(scales[j])) / (std::log(scales[j + 1]) - std::log(scales[j])), 0.0, 1.0);
  uint32_t bits = 0;
  if (t < 1.0) bits |= 1u << j;
  if (t > 0.0) bits |= 1u << (j + 1);
  return bits;
}

// The LOD passes refuse what they cannot declare, with a message naming it, and declare
// nothing then: a blend without the LOD, with the wrong level count, without the tile mask,
// without the coverage tiles or of another format, and the map mode without its map.
TEST_F(GpuTest, LodPassesRefuseInputsTheyCannotDeclare) {
  DescriptorParams p = testParams();
  p.lod = LodMode::Focus;
  auto lod = LodBlendPass::create(ctx(), p);
  AR_ASSERT_OK(lod);
  RenderGraph g(16, 16);
  const ImageHandle curvature = g.createImage("curvature", {VK_FORMAT_R32G32B32A32_SFLOAT});
  const ImageHandle coverage = g.createImage("coverage", {VK_FORMAT_R32_SFLOAT, 2, 2});
  const LodBlendPass::SigmaInputs in{curvature, {}, coverage};
  std::vector<ImageHandle> levels;
  for (int j = 0; j < p.scales; ++j) levels.push_back(g.createImage(scaledName("S", float(j + 1)), {VK_FORMAT_R32G32_SFLOAT}));
  auto tiles = (*lod)->addScaleTiles(g, in);
  AR_ASSERT_OK(tiles);
  const size_t passes = g.passes().size();
  auto expectRefused = [&](const Result<ImageHandle>& r, const char* what) {
    ASSERT_FALSE(r.ok()) << what;
    EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument) << what;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  };
  const std::span<const ImageHandle> fewer(levels.data(), levels.size() - 1);
  expectRefused((*lod)->addBlend(g, "S", in, *tiles, fewer, VK_FORMAT_R32G32_SFLOAT), "levels for");
  expectRefused((*lod)->addBlendInPlace(g, "S", in, *tiles, fewer), "levels for");
  expectRefused((*lod)->addBlend(g, "S", in, ImageHandle{}, levels, VK_FORMAT_R32G32_SFLOAT), "tile mask");
  expectRefused((*lod)->addBlendInPlace(g, "S", in, ImageHandle{}, levels), "tile mask");
  expectRefused((*lod)->addBlend(g, "S", in, *tiles, levels, VK_FORMAT_R16G16_SFLOAT), "RG32F");
  const LodBlendPass::SigmaInputs noCoverage{curvature, {}, {}};
  expectRefused((*lod)->addBlend(g, "S", noCoverage, *tiles, levels, VK_FORMAT_R32G32_SFLOAT), "coverage tiles");
  expectRefused((*lod)->addBlendInPlace(g, "S", noCoverage, *tiles, levels), "coverage tiles");
  EXPECT_EQ(g.passes().size(), passes) << "a refused blend declared a pass";

  p.lod = LodMode::Map;
  auto mapLod = LodBlendPass::create(ctx(), p);
  AR_ASSERT_OK(mapLod);
  expectRefused((*mapLod)->addTargetSigma(g, in), "sigma map");
  expectRefused((*mapLod)->addScaleTiles(g, in), "sigma map");
  expectRefused((*mapLod)->addBlend(g, "S", in, *tiles, levels, VK_FORMAT_R32G32_SFLOAT), "sigma map");
  expectRefused((*mapLod)->addBlendInPlace(g, "S", in, *tiles, levels), "sigma map");

  p.lod = LodMode::Off;
  auto off = LodBlendPass::create(ctx(), p);
  AR_ASSERT_OK(off);
  expectRefused((*off)->addScaleTiles(g, in), "LOD blend is off");
  expectRefused((*off)->addBlendInPlace(g, "S", in, *tiles, levels), "LOD blend is off");
  EXPECT_EQ(g.passes().size(), passes);
}

// lodLevelRegion against every pixel: σ(p) and the blend's choice computed in float as
// glsl/lod_sigma.glsl does, for random focus and uniform settings; every level a pixel reads
// must have the pixel inside its region, and the regions must leave something out (else the
// check proves nothing).
TEST(LodRegion, HoldsEveryPixelThatReadsTheLevel) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  size_t outside = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const uint32_t W = 40 + uint32_t(u(rng) * 200), H = 30 + uint32_t(u(rng) * 150);
    DescriptorParams p = testParams();
    p.scales = 2 + int(u(rng) * 5);
    p.sigmaMin = float(0.6 + u(rng) * 2.0);
    p.sigmaMax = float(p.sigmaMin * (1.5 + u(rng) * 8.0));
    p.lod = trial % 4 == 3 ? LodMode::Uniform : LodMode::Focus;
    p.sigma = float(std::clamp(p.sigmaMin * 0.5 + u(rng) * p.sigmaMax * 1.2, 0.5, 64.0));  // below and above the scales
    if (trial % 8 == 7) p.sigma = lodScales(p)[size_t(trial / 8) % size_t(p.scales)];  // exactly at a scale
    p.focusX = float(-20.0 + u(rng) * (W + 40.0));
    p.focusY = float(-20.0 + u(rng) * (H + 40.0));
    p.focusRadius = float(2.0 + u(rng) * 1.2 * W);
    {
      auto v = validate(p);
      ASSERT_TRUE(v.ok()) << v.error().message;
    }
    const std::vector<float> scales = lodScales(p);
    const int M = p.scales;
    float logScale[8];
    for (int j = 0; j < M; ++j) logScale[j] = std::log(scales[size_t(j)]);
    std::vector<TexelRect> region;
    for (int j = 0; j < M; ++j) region.push_back(lodLevelRegion(p, j, W, H));
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x) {
        float s = p.sigma;
        if (p.lod == LodMode::Focus) {
          const float dx = float(x) - p.focusX, dy = float(y) - p.focusY;
          const float t = std::clamp(std::sqrt(dx * dx + dy * dy) / p.focusRadius, 0.0f, 1.0f);
          const float w = t * t * (3.0f - 2.0f * t);
          s = w >= 1.0f ? p.sigmaMax : p.sigmaMin + (p.sigmaMax - p.sigmaMin) * w;
        }
        int j = 0;
        float t = 0.0f;
        if (s >= scales.back()) {
          j = M - 2;
          t = 1.0f;
        } else if (s > scales.front()) {
          const float ls = std::clamp(std::log(s), logScale[0], logScale[M - 1]);
          for (int k = 1; k + 1 < M; ++k) j = logScale[k] <= ls ? k : j;
          t = std::clamp((ls - logScale[j]) / (logScale[j + 1] - logScale[j]), 0.0f, 1.0f);
        }
        for (int level : {t < 1.0f ? j : -1, t > 0.0f ? j + 1 : -1}) {
          if (level < 0) continue;
          const TexelRect& r = region[size_t(level)];
          ASSERT_TRUE(x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1)
              << "trial " << trial << ": pixel " << x << "," << y << " reads level " << level << " outside its region ["
              << r.x0 << "," << r.x1 << ")x[" << r.y0 << "," << r.y1 << ")";
        }
      }
    for (const TexelRect& r : region) outside += size_t(W) * H - size_t(r.x1 - r.x0) * (r.y1 - r.y0);
  }
  EXPECT_GT(outside, 0u) << "no region ever left a pixel out";
}

// With the blend on, a scale's descriptor kernels skip the 8×8 tiles no blend reads at that
// scale (LodScaleTiles). Checked here: the mask against the levels SPEC section 8 reads at
// each pixel's σ (every level with a weight is in it; nothing beyond what a 1e-5 shift of
// log σ could read: in focus mode a tile takes the levels of its σ interval, which for this
// focus point, on a pixel, adds none), every pixel of a masked-out tile of S_j still holds the
// poison (the work was skipped), every pixel of a kept tile is written (the last level
// excepted: S is blended into it in place, so it must equal the exported S), and the blended
// channels against the
// double reference, which the poison in skipped tiles would fail if a blend read it.
TEST_F(GpuTest, LodTilesSkipTheScalesNoBlendReads) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int W = 76, H = 58;  // 10 × 8 tiles, the last column and row partial
  const ref::GBuffer gb = freshGBuffer(W, H, seed);
  for (FilterMode filter : {FilterMode::Exact, FilterMode::Pyramid}) {
  SCOPED_TRACE(filterModeName(filter));
  DescriptorParams p = testParams();
  p.lod = LodMode::Focus;
  p.focusX = 9.0f;
  p.focusY = 12.0f;
  p.focusRadius = 45.0f;
  p.filter = filter;  // pyramid: σ 4 on level 1 and 8 on level 2, their PyramidExpand masked
  auto run = buildChain(ctx(), gb, p, nullptr, true);
  AR_ASSERT_OK(run);
  const std::vector<double> scales = ref::lodScales(p);
  const size_t M = scales.size();
  for (int mode = 0; mode < 2; ++mode) {
    SCOPED_TRACE(mode == 0 ? "focus" : "uniform, between the second and third scale");
    if (mode == 1) {
      p.lod = LodMode::Uniform;
      p.sigma = 3.0f;
      AR_ASSERT_OK(run->chain->setParams(p));
    }
    auto o = recordAndRead(ctx(), *run);
    AR_ASSERT_OK(o);
    if (filter == FilterMode::Exact) checkLod(*o, gb, p, nullptr);
    else  // the fast mode's own budget is tested in test_pyramid_mode.cpp; here: no poison read
      for (float v : o->S) ASSERT_TRUE(std::isfinite(v)) << "the blend read a skipped texel";
    auto tiles = readOutput(*run->graph, run->images.lodTiles);
    AR_ASSERT_OK(tiles);
    std::vector<std::vector<float>> levelS;
    for (const DescriptorLevelImages& li : run->images.levels) {
      auto r = readOutput(*run->graph, li.S);
      AR_ASSERT_OK(r);
      levelS.push_back(std::move(*r));
    }
    const int TW = (W + 7) / 8, TH = (H + 7) / 8;
    ASSERT_EQ(tiles->size(), size_t(TW * TH));
    std::vector<int> kept(M, 0), skipped(M, 0);
    for (int ty = 0; ty < TH; ++ty)
      for (int tx = 0; tx < TW; ++tx) {
        const float stored = (*tiles)[size_t(ty * TW + tx)];
        ASSERT_TRUE(stored >= 0.0f && stored < 256.0f && stored == std::floor(stored)) << stored;
        const uint32_t bits = static_cast<uint32_t>(stored);
        uint32_t must = 0, may = 0;
        for (int y = ty * 8; y < std::min(H, ty * 8 + 8); ++y)
          for (int x = tx * 8; x < std::min(W, tx * 8 + 8); ++x) {
            const double sigma = o->sigma[size_t(y * W + x)];
            must |= blendReadBits(scales, sigma, 0.0);
            may |= blendReadBits(scales, sigma, -1e-5) | blendReadBits(scales, sigma, 1e-5) | must;
          }
        EXPECT_EQ(bits & must, must) << "tile " << tx << "," << ty << ": mask " << bits << " lacks a level SPEC reads (" << must << ")";
        EXPECT_EQ(bits & ~may, 0u) << "tile " << tx << "," << ty << ": mask " << bits << " asks for more than " << may;
        for (size_t j = 0; j < M; ++j) {
          const bool on = (bits >> j) & 1u;
          (on ? kept : skipped)[j]++;
          for (int y = ty * 8; y < std::min(H, ty * 8 + 8); ++y)
            for (int x = tx * 8; x < std::min(W, tx * 8 + 8); ++x)
              for (int c = 0; c < 2; ++c) {
                const size_t i = size_t(2 * (y * W + x) + c);
                const float v = levelS[j][i];
                if (j + 1 == M) {  // S is blended in place into the last level: it holds the blend
                  ASSERT_EQ(v, o->S[i]) << "pixel " << x << "," << y;
                  continue;
                }
                if (on) ASSERT_TRUE(std::isfinite(v)) << "level " << j << " pixel " << x << "," << y << ": kept but unwritten";
                else ASSERT_TRUE(std::isnan(v)) << "level " << j << " pixel " << x << "," << y << ": skipped but written";
              }
        }
      }
    for (size_t j = 0; j < M; ++j) std::printf("level %zu (sigma %g): %d tiles kept, %d skipped\n", j, scales[j], kept[j], skipped[j]);
    if (mode == 0) {
      for (size_t j = 0; j < M; ++j) {
        EXPECT_GT(kept[j], 0) << "level " << j;
        EXPECT_GT(skipped[j], 0) << "level " << j << ": the focus setup must leave tiles out at every scale";
      }
    } else {
      EXPECT_EQ(kept[0] + kept[3], 0) << "at sigma 3 only the scales 2 and 4 are read";
      EXPECT_EQ(skipped[1] + skipped[2], 0);
    }
  }
  }
}

// --- Parameters ---------------------------------------------------------------------------------

TEST_F(GpuTest, SetParamsChangesTheNextRecordingAndRefusesWhatNeedsANewGraph) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const ref::GBuffer gb = freshGBuffer(40, 28, seed);
  DescriptorParams p = testParams();
  auto run = buildChain(ctx(), gb, p);
  AR_ASSERT_OK(run);
  auto first = recordAndRead(ctx(), *run);
  AR_ASSERT_OK(first);
  checkScale(*first, ref::descriptorAtScale(gb, p, p.sigma), p, true);

  DescriptorParams q = p;
  q.alpha = 0.7f;
  q.bits = 10;
  q.gamma = 0.5f;
  q.alphaL = 0.3f;
  q.beta = -1.0f;
  q.epsilon = 0.2f;
  AR_ASSERT_OK(run->chain->setParams(q));
  auto second = recordAndRead(ctx(), *run);  // same compiled graph, no recompilation
  AR_ASSERT_OK(second);
  checkScale(*second, ref::descriptorAtScale(gb, q, q.sigma), q, true);
  double change = 0.0;
  for (size_t i = 0; i < first->S.size(); ++i) change = std::max(change, double(std::abs(first->S[i] - second->S[i])));
  EXPECT_GT(change, 0.05) << "the new parameters must visibly change S";

  // Refused, with a message naming the field, and nothing changes.
  DescriptorParams bad = q;
  bad.alphaL = -1.0f;
  auto r1 = run->chain->setParams(bad);
  ASSERT_FALSE(r1.ok());
  EXPECT_NE(r1.error().message.find("alphaL"), std::string::npos) << r1.error().message;
  bad = q;
  bad.sigma = 3.0f;  // valid, but the Gaussian of the graph
  auto r2 = run->chain->setParams(bad);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("sigma"), std::string::npos) << r2.error().message;
  bad = q;
  bad.lod = LodMode::Uniform;
  bad.alpha = 5.0f;
  EXPECT_FALSE(run->chain->setParams(bad).ok());
  EXPECT_EQ(run->chain->params().alpha, q.alpha) << "a refused setParams must change nothing";
  auto third = recordAndRead(ctx(), *run);
  AR_ASSERT_OK(third);
  EXPECT_EQ(third->S, second->S);

  // Invalid parameters never get as far as a graph.
  DescriptorParams invalid = p;
  invalid.sigma = 100.0f;
  auto c = DescriptorChain::create(ctx(), invalid);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, ErrorCode::InvalidArgument);
  EXPECT_NE(c.error().message.find("sigma"), std::string::npos) << c.error().message;
}

// With only S exported, the exports' extra passes (and LodSigma) are culled.
TEST_F(GpuTest, UnexportedChannelsAreCulled) {
  const ref::GBuffer gb = freshGBuffer(16, 16, 7u);
  DescriptorParams p = testParams();
  p.lod = LodMode::Uniform;
  auto chain = DescriptorChain::create(ctx(), p);
  AR_ASSERT_OK(chain);
  auto up = test::uploadGBuffer(ctx(), gb);
  AR_ASSERT_OK(up);
  RenderGraph g(16, 16);
  auto images = (*chain)->addTo(g, up->import(g));
  AR_ASSERT_OK(images);
  g.markOutput(images->S);
  auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
  AR_ASSERT_OK(cg);
  const auto& passes = (*cg)->graph().passes();
  for (size_t i = 0; i < passes.size(); ++i) {
    // σ(p) is computed where it is used (the tile mask, the blend): LodSigma only stores it.
    const bool exportBlend = passes[i].name.rfind("LodBlend.", 0) == 0 && passes[i].name != "LodBlend.S";
    EXPECT_EQ(static_cast<bool>((*cg)->plan().culled[i]), exportBlend || passes[i].name == "LodSigma") << passes[i].name;
  }
  // What the lean kernels key on: a level's k̂*, λ and L are read only by the culled export
  // blends, σ(p) by nobody (its pass is culled); S by the live S blend, and the exported S by the host.
  const DescriptorLevelImages& level = images->levels.front();
  EXPECT_FALSE((*cg)->isConsumed(level.smoothedCurvature));
  EXPECT_FALSE((*cg)->isConsumed(level.lambda));
  EXPECT_FALSE((*cg)->isConsumed(level.L));
  EXPECT_FALSE((*cg)->isConsumed(images->sigma));
  EXPECT_TRUE((*cg)->isConsumed(level.S));
  EXPECT_TRUE((*cg)->isConsumed(images->S));
}

// With only S exported, DescriptorV runs its lean kernel (k̂*, λ, L not stored) and LodSigma is
// culled: S must be what the full graph gives, to the bit, with and without LOD.
TEST_F(GpuTest, LeanKernelsGiveTheSameS) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const ref::GBuffer gb = freshGBuffer(45, 33, seed);
  for (LodMode mode : {LodMode::Off, LodMode::Focus}) {
    SCOPED_TRACE(lodModeName(mode));
    DescriptorParams p = testParams();
    p.lod = mode;
    p.focusX = 20.0f;
    p.focusY = 15.0f;
    p.focusRadius = 25.0f;
    auto full = buildChain(ctx(), gb, p);  // every channel exported: the full kernels
    AR_ASSERT_OK(full);
    auto all = recordAndRead(ctx(), *full);
    AR_ASSERT_OK(all);
    auto chain = DescriptorChain::create(ctx(), p);
    AR_ASSERT_OK(chain);
    auto up = test::uploadGBuffer(ctx(), gb);
    AR_ASSERT_OK(up);
    RenderGraph g(uint32_t(gb.w), uint32_t(gb.h));
    auto images = (*chain)->addTo(g, up->import(g));
    AR_ASSERT_OK(images);
    g.markOutput(images->S);
    auto cg = CompiledGraph::compile(ctx(), std::move(g), kPoison);
    AR_ASSERT_OK(cg);
    EXPECT_FALSE((*cg)->isConsumed(images->levels.front().lambda));
    AR_ASSERT_OK(ctx().submitAndWait([&](VkCommandBuffer cmd) { (*cg)->record(cmd); }));
    auto S = readOutput(**cg, images->S);
    AR_ASSERT_OK(S);
    ASSERT_EQ(S->size(), all->S.size());
    for (size_t i = 0; i < S->size(); ++i) ASSERT_EQ((*S)[i], all->S[i]) << "texel " << i / 2;
  }
}

} // namespace
} // namespace ar
