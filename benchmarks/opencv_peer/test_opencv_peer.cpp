// The OpenCV peer of the benchmark harness against the double-precision CPU reference of
// SPEC.md sections 3-8 (tests/support/reference.hpp), on fresh random G-buffers.
//
// Tolerances (absolute). The peer works in float32 (unit roundoff u = 6e-8) and the input
// is first rounded to float, so the reference runs on exactly the peer's input; what is left
// is the rounding of the peer's own arithmetic:
//  - k1s, k2s: numerator and denominator are sums of (2R+1)² products with non-negative
//    weights, each rounded in two 1-D passes: relative error of order √(2R+1)·u typically
//    (2(2R+1)·u ≈ 6e-6 worst case at σ = 8); |k̂| ≤ 1 and the denominator of a covered pixel
//    is at least g(0)² (the pixel's own weight), so the quotient is as accurate. Observed
//    ≤ 6e-7 over many seeds and σ = 0.5..8; 1e-5 leaves a 15× margin.
//  - lambda: quadratic in gradients of size ≲ 1 per pixel, each with an absolute error of a
//    few u: 1e-6 absolute plus 1e-5 relative (observed ≤ 1e-8).
//  - L = tanh(c·λ) with c = σ^(2γ)K/αL: dL = sech²(cλ)·c·dλ, and sech²(y)·y < 0.45 turns the
//    relative error of λ into ≤ 0.45·that; plus the float exp's few ulps: 1e-5 (observed
//    ≤ 4e-7).
//  - S = (k̂*/κ)·L', |S| ≤ 1, products of the above: 1e-5 (observed ≤ 3e-7).
// A wrong kernel, border, halo or formula gives errors of 1e-3 to 1, far above these bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "benchmarks/opencv_peer/opencv_peer.hpp"
#include "tests/support/random_gbuffer.hpp"
#include "tests/support/reference.hpp"

namespace ar {
namespace {

constexpr double kTolCurvature = 1e-5;
constexpr double kTolLambdaAbs = 1e-6;
constexpr double kTolLambdaRel = 1e-5;
constexpr double kTolL = 1e-5;
constexpr double kTolS = 1e-5;

struct Planes {
  cv::Mat nx, ny, mask, k1, k2, depth;
  peer::PeerGBuffer view() const { return {nx, ny, mask, k1, k2, depth}; }
};

Planes toPlanes(const test::GBufferF& g) {
  Planes p;
  p.nx.create(g.h, g.w, CV_32F);
  p.ny.create(g.h, g.w, CV_32F);
  for (int y = 0; y < g.h; ++y)
    for (int x = 0; x < g.w; ++x) {
      const size_t i = static_cast<size_t>(y) * static_cast<size_t>(g.w) + static_cast<size_t>(x);
      p.nx.at<float>(y, x) = g.normal[3 * i + 0];
      p.ny.at<float>(y, x) = g.normal[3 * i + 1];
    }
  auto plane = [&](const std::vector<float>& v) { return cv::Mat(g.h, g.w, CV_32F, const_cast<float*>(v.data())).clone(); };
  p.mask = plane(g.mask);
  p.k1 = plane(g.k1);
  p.k2 = plane(g.k2);
  p.depth = plane(g.depth);
  return p;
}

/// Largest |peer − ref| − relTol·|ref| over the image, with the pixel where it happens.
struct Diff {
  double excess = 0.0, abs = 0.0;
  int x = -1, y = -1;
};
Diff compare(const cv::Mat& peer, const ref::ImageD& ref, double relTol = 0.0) {
  Diff d;
  for (int y = 0; y < ref.h; ++y)
    for (int x = 0; x < ref.w; ++x) {
      const double r = ref.at(x, y);
      const double e = std::fabs(double(peer.at<float>(y, x)) - r);
      const double excess = std::isfinite(e) ? e - relTol * std::fabs(r) : 1e30;
      if (excess > d.excess || d.x < 0) d = {excess, std::isfinite(e) ? e : 1e30, x, y};
    }
  return d;
}
std::string where(const Diff& d) {
  std::ostringstream os;
  os << "max error " << std::scientific << std::setprecision(2) << d.abs << " at (" << d.x << ", " << d.y << ")";
  return os.str();
}

DescriptorParams baseParams(float sigma) {
  DescriptorParams p;
  p.sigma = sigma;
  p.alphaMode = AlphaMode::Fixed;
  p.alpha = 2.5f;
  return p;
}

void expectSingleScaleMatches(const DescriptorParams& params, int w, int h, const test::RandomGBufferOptions& opt,
                              const peer::PeerOptions& peerOptions = {}) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  SCOPED_TRACE("sigma = " + std::to_string(params.sigma) + ", " + std::to_string(w) + "x" + std::to_string(h));
  const test::GBufferF gf = test::toFloat(test::randomGBuffer(w, h, seed, opt));
  const ref::ScaleChannels want = ref::descriptorAtScale(test::toDouble(gf), params, params.sigma);
  const Planes in = toPlanes(gf);

  auto peer = peer::OpenCvPeer::create(params, peerOptions);
  ASSERT_TRUE(peer) << peer.error().describe();
  peer::PeerOutput out;
  auto ran = peer->run(in.view(), out);
  ASSERT_TRUE(ran) << ran.error().describe();

  Diff d = compare(out.k1s, want.k1s);
  EXPECT_LE(d.excess, kTolCurvature) << "k1s " << where(d);
  d = compare(out.k2s, want.k2s);
  EXPECT_LE(d.excess, kTolCurvature) << "k2s " << where(d);
  d = compare(out.lambda, want.lambda, kTolLambdaRel);
  EXPECT_LE(d.excess, kTolLambdaAbs) << "lambda " << where(d);
  d = compare(out.L, want.L);
  EXPECT_LE(d.excess, kTolL) << "L " << where(d);
  d = compare(out.Sx, want.Sx);
  EXPECT_LE(d.excess, kTolS) << "S.x " << where(d);
  d = compare(out.Sy, want.Sy);
  EXPECT_LE(d.excess, kTolS) << "S.y " << where(d);
  EXPECT_TRUE(out.sigma.empty());

  // S alone (what ar-bench times): the same S to the bit, and nothing else stored.
  peer::PeerOptions lean = peerOptions;
  lean.sOnly = true;
  auto leanPeer = peer::OpenCvPeer::create(params, lean);
  ASSERT_TRUE(leanPeer) << leanPeer.error().describe();
  peer::PeerOutput s;
  ran = leanPeer->run(in.view(), s);
  ASSERT_TRUE(ran) << ran.error().describe();
  EXPECT_TRUE(s.k1s.empty() && s.k2s.empty() && s.lambda.empty() && s.L.empty() && s.sigma.empty());
  ASSERT_EQ(s.Sx.size(), out.Sx.size());
  EXPECT_EQ(cv::norm(s.Sx, out.Sx, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(s.Sy, out.Sy, cv::NORM_INF), 0.0);
}

TEST(OpenCvPeer, SingleScaleMatchesReferenceAtEverySigma) {
  for (float sigma : {0.5f, 1.0f, 2.0f, 4.0f, 8.0f}) expectSingleScaleMatches(baseParams(sigma), 83, 61, {});
}

TEST(OpenCvPeer, BackgroundGarbageNeverLeaks) {
  test::RandomGBufferOptions opt;
  opt.garbageBackground = true;  // NaN and wild values under mask 0
  for (float sigma : {1.0f, 3.0f}) expectSingleScaleMatches(baseParams(sigma), 57, 49, opt);
}

TEST(OpenCvPeer, NonDefaultParametersMatchReference) {
  DescriptorParams p = baseParams(2.0f);
  p.gamma = 0.5f;
  p.alphaL = 0.7f;
  p.beta = -1.5f;
  p.epsilon = 0.2f;
  p.bits = 6;
  p.alpha = 0.8f;
  expectSingleScaleMatches(p, 45, 52, {});
}

// Halo handling: one stripe, more stripes than the kernel radius allows per stripe, and row
// blocks far smaller than the radius (a block's halo then spans several other blocks).
TEST(OpenCvPeer, StripesAndBlocksDoNotChangeTheResult) {
  for (int stripes : {1, 2, 3, 7})
    for (int blockRows : {0, 1, 5}) {
      SCOPED_TRACE("stripes " + std::to_string(stripes) + ", blockRows " + std::to_string(blockRows));
      expectSingleScaleMatches(baseParams(4.0f), 40, 37, {}, peer::PeerOptions{stripes, blockRows});
    }
}

TEST(OpenCvPeer, TinyImages) {
  for (auto [w, h] : {std::pair{1, 1}, std::pair{1, 9}, std::pair{13, 1}, std::pair{2, 3}})
    expectSingleScaleMatches(baseParams(2.0f), w, h, {}, peer::PeerOptions{2, 0});
}

// skipBackground filters only the columns of a block where an output can be non-zero: the
// same outputs to the bit as filtering everything, on G-buffers whose coverage leaves whole
// blocks, rows and column ranges empty (and against the reference).
TEST(OpenCvPeer, SkippingTheBackgroundChangesNothing) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  const int w = 97, h = 83;
  struct Region {
    const char* name;
    bool (*covered)(int x, int y);
  };
  const Region regions[] = {
      {"a rectangle", [](int x, int y) { return x >= 30 && x < 51 && y >= 20 && y < 36; }},
      {"two blobs in other rows and columns",
       [](int x, int y) { return (x - 10) * (x - 10) + (y - 8) * (y - 8) < 30 || (x - 80) * (x - 80) + (y - 70) * (y - 70) < 50; }},
      {"the image corners", [](int x, int y) { return (x == 0 && y == 0) || (x == 96 && y == 82) || (x < 3 && y > 79); }},
      {"the left and right edges", [](int x, int) { return x < 2 || x > 93; }},
      {"nothing", [](int, int) { return false; }},
  };
  test::RandomGBufferOptions opt;
  opt.garbageBackground = true;
  const test::GBufferF base = test::toFloat(test::randomGBuffer(w, h, seed, opt));
  for (const Region& region : regions) {
    SCOPED_TRACE(region.name);
    test::GBufferF gf = base;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (!region.covered(x, y)) gf.mask[static_cast<size_t>(y) * w + static_cast<size_t>(x)] = 0.0f;
    const Planes in = toPlanes(gf);
    for (float sigma : {1.0f, 4.0f})
      for (int blockRows : {0, 3})
        for (bool sOnly : {false, true})
          for (LodMode lod : {LodMode::Off, LodMode::Uniform}) {
            if (lod != LodMode::Off && sOnly) continue;
            SCOPED_TRACE("sigma " + std::to_string(sigma) + ", blockRows " + std::to_string(blockRows) +
                         (sOnly ? ", S only" : "") + (lod != LodMode::Off ? ", LOD" : ""));
            DescriptorParams p = baseParams(sigma);
            p.lod = lod;
            p.scales = 3;
            p.sigmaMin = 1.0f;
            p.sigmaMax = 4.0f;
            peer::PeerOutput outs[2];
            for (int skip = 0; skip < 2; ++skip) {
              peer::PeerOptions o{2, blockRows};
              o.sOnly = sOnly;
              o.skipBackground = skip == 1;
              auto peer = peer::OpenCvPeer::create(p, o);
              ASSERT_TRUE(peer) << peer.error().describe();
              // Outputs poisoned first: a pixel the skipping run leaves unwritten fails.
              for (cv::Mat* m : {&outs[skip].Sx, &outs[skip].Sy, &outs[skip].k1s, &outs[skip].k2s, &outs[skip].lambda,
                                 &outs[skip].L}) {
                m->create(h, w, CV_32F);
                m->setTo(std::nanf(""));
              }
              auto ran = peer->run(in.view(), outs[skip]);
              ASSERT_TRUE(ran) << ran.error().describe();
            }
            const cv::Mat peer::PeerOutput::*channels[] = {&peer::PeerOutput::Sx, &peer::PeerOutput::Sy,
                                                           &peer::PeerOutput::k1s, &peer::PeerOutput::k2s,
                                                           &peer::PeerOutput::lambda, &peer::PeerOutput::L};
            for (const auto c : channels) {
              const cv::Mat &all = outs[0].*c, &skipped = outs[1].*c;
              ASSERT_EQ(all.empty(), skipped.empty());
              if (all.empty()) continue;
              EXPECT_TRUE(cv::checkRange(skipped)) << "an unwritten (poisoned) pixel";
              EXPECT_EQ(cv::norm(all, skipped, cv::NORM_INF), 0.0);
            }
            if (lod == LodMode::Off && !sOnly) {
              const ref::ScaleChannels want = ref::descriptorAtScale(test::toDouble(gf), p, sigma);
              Diff d = compare(outs[1].Sx, want.Sx);
              EXPECT_LE(d.excess, kTolS) << "S.x " << where(d);
              d = compare(outs[1].lambda, want.lambda, kTolLambdaRel);
              EXPECT_LE(d.excess, kTolLambdaAbs) << "lambda " << where(d);
              d = compare(outs[1].k1s, want.k1s);
              EXPECT_LE(d.excess, kTolCurvature) << "k1s " << where(d);
            }
          }
  }
}

void expectLodMatches(DescriptorParams p, int w, int h) {
  const uint32_t seed = test::freshSeed();
  SCOPED_TRACE(test::seedTrace(seed));
  SCOPED_TRACE(std::string("lod = ") + lodModeName(p.lod));
  const test::GBufferF gf = test::toFloat(test::randomGBuffer(w, h, seed));
  const ref::Descriptor want = ref::descriptor(test::toDouble(gf), p);
  const Planes in = toPlanes(gf);
  auto peer = peer::OpenCvPeer::create(p, peer::PeerOptions{2, 7});
  ASSERT_TRUE(peer) << peer.error().describe();
  EXPECT_EQ(peer->scales().size(), static_cast<size_t>(p.scales));
  peer::PeerOutput out;
  auto ran = peer->run(in.view(), out);
  ASSERT_TRUE(ran) << ran.error().describe();
  // σ(p) in float from float inputs: a few ulps of σ ≤ 64.
  Diff d = compare(out.sigma, want.sigma);
  EXPECT_LE(d.excess, 1e-5) << "sigma " << where(d);
  // The blend is a convex combination of two scales' S, each within kTolS; t carries a float
  // log error of a few 1e-7, times |S_j − S_{j+1}| ≤ 2: 2·kTolS.
  d = compare(out.Sx, want.Sx);
  EXPECT_LE(d.excess, 2 * kTolS) << "S.x " << where(d);
  d = compare(out.Sy, want.Sy);
  EXPECT_LE(d.excess, 2 * kTolS) << "S.y " << where(d);
  EXPECT_TRUE(out.k1s.empty() && out.lambda.empty());
}

TEST(OpenCvPeer, LodBlendMatchesReference) {
  DescriptorParams p = baseParams(2.7f);
  p.lod = LodMode::Uniform;
  expectLodMatches(p, 64, 48);

  p.lod = LodMode::Focus;
  p.focusX = 20.0f;
  p.focusY = 30.0f;
  p.focusRadius = 35.0f;
  p.scales = 3;
  p.sigmaMin = 0.7f;
  p.sigmaMax = 6.0f;
  expectLodMatches(p, 64, 48);

  p.lod = LodMode::Depth;
  p.scales = 4;
  p.sigmaNear = 1.5f;
  p.sigmaFar = 5.0f;
  p.depthNear = 0.5f;
  p.depthFar = 3.0f;
  expectLodMatches(p, 50, 41);
}

TEST(OpenCvPeer, RefusesBadInput) {
  DescriptorParams p = baseParams(2.0f);
  p.sigma = 100.0f;
  auto bad = peer::OpenCvPeer::create(p);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
  EXPECT_NE(bad.error().message.find("sigma"), std::string::npos) << bad.error().message;

  p = baseParams(2.0f);
  p.lod = LodMode::Map;
  EXPECT_FALSE(peer::OpenCvPeer::create(p));

  auto peer = peer::OpenCvPeer::create(baseParams(2.0f));
  ASSERT_TRUE(peer);
  Planes in = toPlanes(test::toFloat(test::randomGBuffer(16, 12, 1u)));
  peer::PeerOutput out;
  Planes wrongSize = in;
  wrongSize.k2 = cv::Mat(12, 15, CV_32F, cv::Scalar(0));
  auto r = peer->run(wrongSize.view(), out);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  EXPECT_NE(r.error().message.find("k2"), std::string::npos) << r.error().message;
  Planes wrongType = in;
  wrongType.mask = cv::Mat(12, 16, CV_8U, cv::Scalar(1));
  EXPECT_FALSE(peer->run(wrongType.view(), out));
  EXPECT_FALSE(peer->run(peer::PeerGBuffer{}, out));
}

} // namespace
} // namespace ar
