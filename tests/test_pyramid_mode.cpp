// The pyramid fast mode (FilterMode::Pyramid, passes/pyramid_taps.hpp): its designed kernels,
// its GPU passes against their double-precision reference (tests/support/pyramid_reference),
// and its error against the exact form of SPEC.md, which is the budget the mode promises
// (max |ΔS| ≤ 0.01 at the default pyramidMinSigma, issue 11).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "passes/descriptor_chain.hpp"
#include "passes/pyramid_taps.hpp"
#include "tests/support/gpu_chain.hpp"
#include "tests/support/gpu_fixture.hpp"
#include "tests/support/gpu_gbuffer.hpp"
#include "tests/support/pyramid_reference.hpp"
#include "tests/support/random_gbuffer.hpp"
#include "tests/support/reference.hpp"

namespace ar {
namespace {

using ref::ImageD;
using test::GpuTest;

// SPEC section 4's kernels in double, and the untruncated Gaussian (what a recursive filter
// or a plain pyramid approximates), both on −span..span.
std::vector<double> specKernel(double sigma, bool derivative, int span, bool truncated) {
  const int r = truncated ? gaussianRadius(float(sigma)) : span;
  std::vector<double> k(static_cast<size_t>(2 * span + 1), 0.0);
  double norm = 0.0;
  for (int t = -r; t <= r; ++t) {
    const double e = std::exp(-double(t) * t / (2 * sigma * sigma));
    norm += derivative ? double(t) * t * e : e;
  }
  for (int t = -r; t <= r; ++t) {
    const double e = std::exp(-double(t) * t / (2 * sigma * sigma));
    k[static_cast<size_t>(t + span)] = (derivative ? -double(t) * e : e) / norm;
  }
  return k;
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(PyramidTaps, LevelsAndSizes) {
  EXPECT_EQ(pyramidLevel(7.9f, 4.0f), 0);
  EXPECT_EQ(pyramidLevel(8.0f, 4.0f), 1);
  EXPECT_EQ(pyramidLevel(15.9f, 4.0f), 1);
  EXPECT_EQ(pyramidLevel(16.0f, 4.0f), 2);
  EXPECT_EQ(pyramidLevel(64.0f, 4.0f), 4);
  EXPECT_EQ(pyramidLevel(64.0f, 2.0f), kPyramidMaxLevel);
  EXPECT_EQ(pyramidLevel(2.0f, 2.0f), 0);
  EXPECT_EQ(pyramidLevelSize(1920, 1), 960u);
  EXPECT_EQ(pyramidLevelSize(1081, 1), 541u);
  EXPECT_EQ(pyramidLevelSize(1, 3), 1u);
  EXPECT_EQ(pyramidLevelSize(17, 2), 5u);
  const std::vector<double> p1 = pyramidPrefilter(1), p2 = pyramidPrefilter(2);
  ASSERT_EQ(p1.size(), 5u);
  EXPECT_DOUBLE_EQ(p1[2], 6.0 / 16.0);
  ASSERT_EQ(p2.size(), 13u);  // half = 2·(4 − 1)
  double s = 0.0, v = 0.0;
  for (size_t i = 0; i < p2.size(); ++i) {
    const double u = double(i) - 6.0;
    s += p2[i];
    v += u * u * p2[i];
  }
  EXPECT_NEAR(s, 1.0, 1e-15);
  EXPECT_NEAR(v, 5.0, 1e-12);  // variance 1 + 4 fine px²
}

// The designed coarse kernels keep the moments exactly and follow SPEC's truncated kernels
// much more closely than the untruncated Gaussian does (which is why they are designed).
TEST(PyramidTaps, DesignedKernelsKeepTheMomentsAndMatchTheTruncatedGaussian) {
  struct C {
    float sigma;
    int level;
  };
  for (C c : {C{8, 1}, C{11.3f, 1}, C{16, 2}, C{32, 3}, C{64, 4}, C{4, 1}, C{16, 3}}) {
    SCOPED_TRACE("sigma " + std::to_string(c.sigma) + " level " + std::to_string(c.level));
    const PyramidKernels k = designPyramidKernels(c.sigma, c.level);
    ASSERT_EQ(k.smoothing.size(), size_t(2 * k.radius + 1));
    ASSERT_LE(k.radius, 192);
    const std::vector<double> g = pyramidEffectiveKernel(k.smoothing, c.level);
    const std::vector<double> d = pyramidEffectiveKernel(k.derivative, c.level);
    const int span = int(g.size() / 2);
    double sum = 0.0, dsum = 0.0, ramp = 0.0;
    for (int u = -span; u <= span; ++u) {
      sum += g[size_t(u + span)];
      dsum += d[size_t(u + span)];
      ramp += -double(u) * d[size_t(u + span)];
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_NEAR(dsum, 0.0, 1e-12);
    EXPECT_NEAR(ramp, 1.0, 1e-12);
    for (int u = 1; u <= span; ++u) {
      EXPECT_NEAR(g[size_t(span + u)], g[size_t(span - u)], 1e-12);
      EXPECT_NEAR(d[size_t(span + u)], -d[size_t(span - u)], 1e-12);
    }
    const std::vector<double> gt = specKernel(c.sigma, false, span, true), dt = specKernel(c.sigma, true, span, true);
    const std::vector<double> gi = specKernel(c.sigma, false, span, false), di = specKernel(c.sigma, true, span, false);
    const double peakG = gt[size_t(span)], peakD = *std::max_element(dt.begin(), dt.end());
    const double eg = maxAbsDiff(g, gt) / peakG, ed = maxAbsDiff(d, dt) / peakD;
    const double eig = maxAbsDiff(gi, gt) / peakG, eid = maxAbsDiff(di, dt) / peakD;
    std::printf("sigma %5.1f level %d: designed vs SPEC %.2e / %.2e of the peak, untruncated Gaussian %.2e / %.2e\n",
                double(c.sigma), c.level, eg, ed, eig, eid);
    // Measured 0.40–0.54 of the untruncated Gaussian's distance (both kernels).
    EXPECT_LT(eg, 0.6 * eig);
    EXPECT_LT(ed, 0.6 * eid);
  }
}

// --- GPU ---------------------------------------------------------------------------------

// The chain with every channel exported (tests/support/gpu_chain.hpp), recorded once; with
// `passNames`, the names of the compiled graph's passes.
Result<test::ChainOutputs> runChain(const VulkanContext& ctx, const ref::GBuffer& gb, const DescriptorParams& p,
                                    std::vector<std::string>* passNames = nullptr) {
  auto run = test::buildChain(ctx, gb, p);
  if (!run) return run.error();
  if (passNames)
    for (const auto& pass : run->graph->graph().passes()) passNames->push_back(pass.name);
  return test::recordAndRead(ctx, *run);
}

DescriptorParams pyramidParams(float sigma) {
  DescriptorParams p;
  p.alphaMode = AlphaMode::Fixed;
  p.alpha = 2.0f;
  p.sigma = sigma;
  p.filter = FilterMode::Pyramid;
  return p;
}

// Worst |gpu − ref| of an interleaved channel, and whether every value is finite.
struct Worst {
  double err = 0.0;
  bool finite = true;
};
Worst compare(const std::vector<float>& gpu, int channels, int c, const ImageD& r) {
  Worst w;
  for (int y = 0; y < r.h; ++y)
    for (int x = 0; x < r.w; ++x) {
      const float v = gpu[(size_t(y) * size_t(r.w) + size_t(x)) * size_t(channels) + size_t(c)];
      if (!std::isfinite(v)) w.finite = false;
      w.err = std::max(w.err, std::abs(double(v) - r.at(x, y)));
    }
  return w;
}

TEST_F(GpuTest, PyramidModeMatchesItsDoublePrecisionReference) {
  struct C {
    int w, h;
    float sigma;
    int level;
  };
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  for (C c : {C{61, 47, 4.0f, 1}, C{70, 41, 16.0f, 3}, C{9, 5, 8.0f, 2}}) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " sigma " + std::to_string(c.sigma));
    const ref::GBuffer gb = test::contractGBuffer(test::randomGBuffer(c.w, c.h, seed));
    const DescriptorParams p = pyramidParams(c.sigma);
    ASSERT_EQ(pyramidLevel(c.sigma, p.pyramidMinSigma), c.level);
    std::vector<std::string> names;
    auto out = runChain(ctx(), gb, p, &names);
    AR_ASSERT_OK(out);
    EXPECT_NE(std::find(names.begin(), names.end(), "PyramidExpand[" + sigmaLabel(c.sigma) + "]"), names.end());
    EXPECT_EQ(std::find(names.begin(), names.end(), "DescriptorH[" + sigmaLabel(c.sigma) + "]"), names.end());
    const ref::ScaleChannels r = ref::pyramidDescriptorAtScale(gb, p, c.sigma, c.level);
    const Worst k1 = compare(out->k, 2, 0, r.k1s), k2 = compare(out->k, 2, 1, r.k2s);
    const Worst lam = compare(out->lambda, 1, 0, r.lambda), L = compare(out->L, 1, 0, r.L);
    const Worst sx = compare(out->S, 2, 0, r.Sx), sy = compare(out->S, 2, 1, r.Sy);
    std::printf("pyramid GPU vs reference %dx%d sigma %g: k %.2e %.2e lambda %.2e L %.2e S %.2e %.2e\n", c.w, c.h,
                double(c.sigma), k1.err, k2.err, lam.err, L.err, sx.err, sy.err);
    // Float32 against double: each linear field is a sum of at most 25·l (reductions) +
    // 2·(2Rc + 1) (filters, Rc ≤ 14 here) + 36 (interpolation) terms of magnitude ≤ 1.3
    // (the quintic weights sum to 1, |w| ≤ 1.2), so it errs by ≤ ~200·u·1.3 ≈ 2e-5 at worst, and k̂*, L and S (ratios, tanh and combine of them,
    // all ≤ 1) by the same order; measured 1–4e-7. λ is tiny on these inputs (|∇a| ~ 0.01):
    // measured below 1e-9.
    for (const Worst* w : {&k1, &k2, &lam, &L, &sx, &sy}) EXPECT_TRUE(w->finite);
    EXPECT_LE(std::max(k1.err, k2.err), 1e-5);
    EXPECT_LE(lam.err, 1e-7);
    EXPECT_LE(L.err, 1e-5);
    EXPECT_LE(std::max(sx.err, sy.err), 1e-5);
    // That tolerance can fail: the reference of a scale 3% off is rejected by it.
    const ref::ScaleChannels off = ref::pyramidDescriptorAtScale(gb, p, 1.03 * c.sigma, c.level);
    EXPECT_GT(std::max(compare(out->S, 2, 0, off.Sx).err, compare(out->S, 2, 1, off.Sy).err), 1e-5);
  }
}

// The promise of the mode: against the exact SPEC form (the double reference), max |ΔS|
// within 0.01 at the default pyramidMinSigma, measured here on the analytic G-buffers and
// random ones.
TEST_F(GpuTest, PyramidModeStaysWithinItsBudgetOfTheExactForm) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  struct G {
    const char* name;
    ref::GBuffer gb;
  };
  std::vector<G> cases;
  cases.push_back({"sphere", test::contractGBuffer(test::sphereGBuffer(96, 80, 45.0, 38.0, 30.0, 0.5))});
  cases.push_back({"cylinder", test::contractGBuffer(test::cylinderGBuffer(96, 80, 50.0, 24.0))});
  cases.push_back({"random", test::contractGBuffer(test::randomGBuffer(96, 80, seed))});
  for (float sigma : {4.0f, 8.0f, 16.0f}) {
    for (const G& c : cases) {
      SCOPED_TRACE(std::string(c.name) + " sigma " + std::to_string(sigma));
      const DescriptorParams p = pyramidParams(sigma);
      auto out = runChain(ctx(), c.gb, p);
      AR_ASSERT_OK(out);
      const ref::ScaleChannels exact = ref::descriptorAtScale(c.gb, p, sigma);
      const Worst sx = compare(out->S, 2, 0, exact.Sx), sy = compare(out->S, 2, 1, exact.Sy);
      std::printf("pyramid vs exact, %s sigma %g: max |dS| %.4f\n", c.name, double(sigma), std::max(sx.err, sy.err));
      EXPECT_TRUE(sx.finite && sy.finite);
      EXPECT_LE(std::max(sx.err, sy.err), 0.01);
    }
  }
}

// Through the LOD blend (SPEC section 8, focus mode): scales 1, 2, 4, 8, of which 4 is filtered
// on level 1 and 8 on level 2 at the default pyramidMinSigma (2); with pyramidMinSigma 4 only 8,
// on level 1. Both within the budget, also where the levels' regions (lodLevelRegion()) leave
// most of the image out, so that the coarse passes compute only part of their level (the
// runs are poisoned: a read of an unwritten texel fails).
TEST_F(GpuTest, PyramidModeThroughTheLodBlend) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const ref::GBuffer gb = test::contractGBuffer(test::randomGBuffer(80, 64, seed));
  DescriptorParams exact = pyramidParams(2.0f);
  exact.filter = FilterMode::Exact;
  exact.lod = LodMode::Focus;
  exact.focusX = 30.0f;
  exact.focusY = 20.0f;
  exact.focusRadius = 40.0f;
  for (float radius : {40.0f, 12.0f}) {  // 12: the σ = 4 level's region a small part of the image
  SCOPED_TRACE("focus radius " + std::to_string(radius));
  exact.focusRadius = radius;
  auto e = runChain(ctx(), gb, exact);
  AR_ASSERT_OK(e);
  for (float minSigma : {4.0f, 2.0f}) {
    DescriptorParams fast = exact;
    fast.filter = FilterMode::Pyramid;
    fast.pyramidMinSigma = minSigma;
    std::vector<std::string> names;
    auto f = runChain(ctx(), gb, fast, &names);
    AR_ASSERT_OK(f);
    const size_t expands = size_t(std::count_if(names.begin(), names.end(), [](const std::string& n) {
      return n.rfind("PyramidExpand[", 0) == 0;
    }));
    EXPECT_EQ(expands, minSigma == 4.0f ? 1u : 2u);
    double worst = 0.0;
    for (size_t i = 0; i < f->S.size(); ++i) {
      ASSERT_TRUE(std::isfinite(f->S[i])) << i;
      worst = std::max(worst, double(std::abs(f->S[i] - e->S[i])));
    }
    std::printf("pyramid LOD (min sigma %g, focus radius %g) vs exact LOD: max |dS| %.4f\n", double(minSigma),
                double(radius), worst);
    EXPECT_LE(worst, 0.01);
  }
  }
  // The filtering is fixed by the graph: a chain refuses to switch it at record time.
  auto chain = DescriptorChain::create(ctx(), exact);
  AR_ASSERT_OK(chain);
  DescriptorParams other = exact;
  other.filter = FilterMode::Pyramid;
  auto r = (*chain)->setParams(other);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("filter"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace ar
