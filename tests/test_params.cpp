// Descriptor parameters (engine/descriptor/params.hpp): SPEC.md defaults, range checks with
// messages that name the parameter, and the shared numeric helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <string>

#include "engine/descriptor/params.hpp"

namespace {

using ar::DescriptorParams;

TEST(Params, DefaultsEqualSpec) {
  const DescriptorParams p;
  // SPEC sections 3, 6, 7, 8 give these; sigma, lod and the depth/focus values are this
  // module's documented choices.
  EXPECT_EQ(p.alphaMode, ar::AlphaMode::Auto);  // section 3: alpha default `auto`
  EXPECT_EQ(p.bits, 8);
  EXPECT_EQ(p.gamma, 1.0f);
  EXPECT_EQ(p.alphaL, 0.1f);
  EXPECT_EQ(p.beta, 0.0f);
  EXPECT_EQ(p.epsilon, 0.05f);
  EXPECT_EQ(p.scales, 4);
  EXPECT_EQ(p.sigmaMin, 1.0f);
  EXPECT_EQ(p.sigmaMax, 8.0f);
  EXPECT_EQ(p.sigma, 2.0f);
  EXPECT_EQ(p.lod, ar::LodMode::Off);
  const auto v = ar::validate(p);
  EXPECT_TRUE(v.ok()) << (v.ok() ? "" : v.error().describe());
}

// One out-of-range case: the field to break, the value, and the name the message must carry.
struct BadCase {
  const char* name;
  std::function<void(DescriptorParams&)> apply;
  const char* valueText;  // how the offending value is printed ("" to skip that check)
};

TEST(Params, EveryOutOfRangeValueIsRejectedByName) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const BadCase cases[] = {
      {"sigma", [](auto& p) { p.sigma = 0.49f; }, "0.49"},
      {"sigma", [](auto& p) { p.sigma = 64.5f; }, "64.5"},
      {"sigma", [=](auto& p) { p.sigma = nan; }, "nan"},
      {"alpha", [](auto& p) { p.alpha = 0.0f; }, "0"},
      {"alpha", [](auto& p) { p.alpha = -1.0f; }, "-1"},
      {"alpha", [=](auto& p) { p.alpha = inf; }, "inf"},
      {"alphaMode", [](auto& p) { p.alphaMode = static_cast<ar::AlphaMode>(7); }, "7"},
      {"B", [](auto& p) { p.bits = 1; }, "1"},
      {"B", [](auto& p) { p.bits = 25; }, "25"},
      {"gamma", [](auto& p) { p.gamma = -0.1f; }, "-0.1"},
      {"gamma", [](auto& p) { p.gamma = 2.5f; }, "2.5"},
      {"gamma", [=](auto& p) { p.gamma = nan; }, "nan"},
      {"alphaL", [](auto& p) { p.alphaL = 0.0f; }, "0"},
      {"alphaL", [=](auto& p) { p.alphaL = inf; }, "inf"},
      {"beta", [](auto& p) { p.beta = 10.5f; }, "10.5"},
      {"beta", [](auto& p) { p.beta = -11.0f; }, "-11"},
      {"beta", [=](auto& p) { p.beta = nan; }, "nan"},
      {"epsilon", [](auto& p) { p.epsilon = 0.0f; }, "0"},
      {"epsilon", [](auto& p) { p.epsilon = 1.5f; }, "1.5"},
      {"lod", [](auto& p) { p.lod = static_cast<ar::LodMode>(9); }, "9"},
      {"scales", [](auto& p) { p.scales = 1; }, "1"},
      {"scales", [](auto& p) { p.scales = 9; }, "9"},
      {"sigmaMin", [](auto& p) { p.sigmaMin = 0.25f; }, "0.25"},
      {"sigmaMax", [](auto& p) { p.sigmaMax = 100.0f; }, "100"},
      {"sigmaMin", [](auto& p) { p.sigmaMin = 8.0f; }, "8"},  // not below sigmaMax
      {"sigmaMin", [](auto& p) { p.sigmaMin = 9.0f; }, "9"},
      {"sigmaNear", [](auto& p) { p.sigmaNear = 0.0f; }, "0"},
      {"sigmaFar", [=](auto& p) { p.sigmaFar = nan; }, "nan"},
      {"depthNear", [](auto& p) { p.depthNear = -1.0f; }, "-1"},
      {"depthFar", [=](auto& p) { p.depthFar = inf; }, "inf"},
      {"depthNear", [](auto& p) { p.depthNear = 20.0f; }, "20"},  // not below depthFar
      {"focusX", [=](auto& p) { p.focusX = nan; }, "nan"},
      {"focusY", [=](auto& p) { p.focusY = -inf; }, "inf"},
      {"focusRadius", [](auto& p) { p.focusRadius = 0.0f; }, "0"},
      {"focusRadius", [](auto& p) { p.focusRadius = -5.0f; }, "-5"},
  };
  for (const BadCase& c : cases) {
    DescriptorParams p;
    c.apply(p);
    const auto r = ar::validate(p);
    ASSERT_FALSE(r.ok()) << c.name << " = " << c.valueText << " was accepted";
    EXPECT_EQ(r.error().code, ar::ErrorCode::InvalidArgument) << c.name;
    const std::string& msg = r.error().message;
    // The message starts with the parameter's name, so "sigmaMin" cannot pass for "sigma".
    EXPECT_EQ(msg.rfind(std::string(c.name) + " = ", 0), 0u) << "message: " << msg;
    EXPECT_NE(msg.find(c.valueText), std::string::npos) << "message: " << msg;
  }
}

TEST(Params, RangeEndsAreAccepted) {
  const std::function<void(DescriptorParams&)> ok[] = {
      [](auto& p) { p.sigma = 0.5f; },     [](auto& p) { p.sigma = 64.0f; },
      [](auto& p) { p.bits = 2; },         [](auto& p) { p.bits = 24; },
      [](auto& p) { p.gamma = 0.0f; },     [](auto& p) { p.gamma = 2.0f; },
      [](auto& p) { p.beta = -10.0f; },    [](auto& p) { p.beta = 10.0f; },
      [](auto& p) { p.epsilon = 1.0f; },   [](auto& p) { p.scales = 2; },
      [](auto& p) { p.scales = 8; },       [](auto& p) { p.depthNear = 0.0f; },
      [](auto& p) { p.sigmaMin = 0.5f; p.sigmaMax = 64.0f; },
      [](auto& p) { p.alphaMode = ar::AlphaMode::Fixed; p.alpha = 1e-4f; },
  };
  for (size_t i = 0; i < std::size(ok); ++i) {
    DescriptorParams p;
    ok[i](p);
    const auto r = ar::validate(p);
    EXPECT_TRUE(r.ok()) << "case " << i << ": " << (r.ok() ? "" : r.error().describe());
  }
}

TEST(Params, LodModeNamesRoundTrip) {
  for (auto m : {ar::LodMode::Off, ar::LodMode::Uniform, ar::LodMode::Depth, ar::LodMode::Focus,
                 ar::LodMode::Map}) {
    const auto r = ar::parseLodMode(ar::lodModeName(m));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(*r, m);
  }
  const auto bad = ar::parseLodMode("blurry");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("blurry"), std::string::npos);
}

TEST(Params, ScalingConstantMatchesSpec) {
  // atanh(x) = ½·ln((1 + x)/(1 − x)), so K(8) = atanh(254/255) = ½·ln(509) ≈ 3.116224, a
  // closed form independent of std::atanh (1e-14: double rounding of log and atanh).
  // SPEC section 3 prints "K ≈ 3.10630", which does not satisfy SPEC's own formula (it is
  // off by 0.0099); the formula is the definition, so it is what is tested.
  EXPECT_NEAR(ar::scalingK(8), 0.5 * std::log(509.0), 1e-14);
  // Defining property: S_α(α) = tanh(K) = (2^B − 2)/(2^B − 1), to double rounding.
  for (int b = 2; b <= 24; ++b) {
    const double levels = std::ldexp(1.0, b);
    EXPECT_NEAR(std::tanh(ar::scalingK(b)), (levels - 2.0) / (levels - 1.0), 1e-14) << "B = " << b;
  }
}

TEST(Params, FloatKernelsFollowSpecSection4) {
  for (float sigma : {0.5f, 0.7f, 1.0f, 2.0f, 3.3f, 8.0f, 64.0f}) {
    SCOPED_TRACE(sigma);
    const auto g = ar::gaussianWeights(sigma);
    const auto d = ar::gaussianDerivativeWeights(sigma);
    const int r = ar::gaussianRadius(sigma);
    EXPECT_EQ(r, static_cast<int>(std::ceil(3.0 * sigma)));
    ASSERT_EQ(g.size(), size_t(2 * r + 1));
    ASSERT_EQ(d.size(), g.size());
    // Sums in double of float taps: each tap is rounded once (relative 2^-24), so the sum is
    // 1 within (2R+1)·2^-24 ≤ 1e-5 for R ≤ 192; ramp response the same.
    double sum = 0.0, ramp = 0.0, odd = 0.0;
    for (int t = -r; t <= r; ++t) {
      sum += g[size_t(t + r)];
      ramp += -double(t) * d[size_t(t + r)];  // Σ_t f(x − t)g'(t) for f(x) = x at x = 0
      odd += d[size_t(t + r)];
      EXPECT_EQ(g[size_t(t + r)], g[size_t(r - t)]);   // symmetric exactly
      EXPECT_EQ(d[size_t(t + r)], -d[size_t(r - t)]);  // antisymmetric exactly
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
    EXPECT_NEAR(ramp, 1.0, 1e-5);
    EXPECT_EQ(odd, 0.0);
    EXPECT_GT(d[size_t(r - 1)], 0.0f);  // g'(−1) > 0: the sign that makes the ramp +1
  }
}

TEST(Params, LodScalesAreGeometric) {
  DescriptorParams p;
  p.scales = 5;
  p.sigmaMin = 0.75f;
  p.sigmaMax = 12.0f;
  const auto s = ar::lodScales(p);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s.front(), 0.75f);
  EXPECT_EQ(s.back(), 12.0f);
  // Constant ratio (12/0.75)^(1/4) = 2 between neighbours, within float rounding (1e-6).
  for (size_t j = 0; j + 1 < s.size(); ++j) EXPECT_NEAR(s[j + 1] / s[j], 2.0, 1e-6) << j;
}

} // namespace
