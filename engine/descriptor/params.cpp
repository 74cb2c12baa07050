#include "engine/descriptor/params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace ar {

const char* lodModeName(LodMode mode) {
  switch (mode) {
    case LodMode::Off: return "off";
    case LodMode::Uniform: return "uniform";
    case LodMode::Depth: return "depth";
    case LodMode::Focus: return "focus";
    case LodMode::Map: return "map";
  }
  return "unknown";
}

Result<LodMode> parseLodMode(const std::string& name) {
  for (LodMode m : {LodMode::Off, LodMode::Uniform, LodMode::Depth, LodMode::Focus, LodMode::Map}) {
    if (name == lodModeName(m)) return m;
  }
  return makeError(ErrorCode::InvalidArgument,
                   "lod = '" + name + "' is not one of off, uniform, depth, focus, map");
}

const char* filterModeName(FilterMode mode) {
  switch (mode) {
    case FilterMode::Exact: return "exact";
    case FilterMode::Pyramid: return "pyramid";
  }
  return "unknown";
}

Result<FilterMode> parseFilterMode(const std::string& name) {
  for (FilterMode m : {FilterMode::Exact, FilterMode::Pyramid}) {
    if (name == filterModeName(m)) return m;
  }
  return makeError(ErrorCode::InvalidArgument, "filter = '" + name + "' is not one of exact, pyramid");
}

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// One range check; brackets in the message show whether each end is included.
std::optional<Error> checkRange(const char* name, double v, double lo, bool loIncluded, double hi,
                                bool hiIncluded) {
  const bool inside = std::isfinite(v) && (loIncluded ? v >= lo : v > lo) &&
                      (hiIncluded ? v <= hi : v < hi);
  if (inside) return std::nullopt;
  return makeError(ErrorCode::InvalidArgument,
                   std::string(name) + " = " + num(v) + " is outside " + (loIncluded ? "[" : "(") +
                       num(lo) + ", " + num(hi) + (hiIncluded ? "]" : ")"));
}

std::optional<Error> checkFinite(const char* name, double v) {
  if (std::isfinite(v)) return std::nullopt;
  return makeError(ErrorCode::InvalidArgument,
                   std::string(name) + " = " + num(v) + " is not a finite number");
}

} // namespace

Result<void> validate(const DescriptorParams& p) {
  const double sLo = kSigmaLowest, sHi = kSigmaHighest;
  const std::optional<Error> checks[] = {
      checkRange("sigma", p.sigma, sLo, true, sHi, true),
      (p.alphaMode == AlphaMode::Auto || p.alphaMode == AlphaMode::Fixed)
          ? std::nullopt
          : std::optional<Error>(makeError(
                ErrorCode::InvalidArgument,
                "alphaMode = " + std::to_string(static_cast<int>(p.alphaMode)) +
                    " is not one of auto (0), fixed (1)")),
      checkRange("alpha", p.alpha, 0.0, false, HUGE_VAL, false),
      checkRange("B", p.bits, 2, true, 24, true),
      checkRange("gamma", p.gamma, 0.0, true, 2.0, true),
      checkRange("alphaL", p.alphaL, 0.0, false, 1e6, true),
      (p.alphaLMode == AlphaMode::Auto || p.alphaLMode == AlphaMode::Fixed)
          ? std::nullopt
          : std::optional<Error>(makeError(
                ErrorCode::InvalidArgument,
                "alphaLMode = " + std::to_string(static_cast<int>(p.alphaLMode)) +
                    " is not one of auto (0), fixed (1)")),
      checkRange("alphaLPercentile", p.alphaLPercentile, 0.0, false, 100.0, true),
      checkRange("beta", p.beta, -10.0, true, 10.0, true),
      checkRange("epsilon", p.epsilon, 0.0, false, 1.0, true),
      (static_cast<int>(p.lod) >= 0 && static_cast<int>(p.lod) <= 4)
          ? std::nullopt
          : std::optional<Error>(makeError(
                ErrorCode::InvalidArgument,
                "lod = " + std::to_string(static_cast<int>(p.lod)) +
                    " is not one of off (0), uniform (1), depth (2), focus (3), map (4)")),
      checkRange("scales", p.scales, 2, true, 8, true),
      checkRange("sigmaMin", p.sigmaMin, sLo, true, sHi, true),
      checkRange("sigmaMax", p.sigmaMax, sLo, true, sHi, true),
      checkRange("sigmaNear", p.sigmaNear, sLo, true, sHi, true),
      checkRange("sigmaFar", p.sigmaFar, sLo, true, sHi, true),
      checkRange("depthNear", p.depthNear, 0.0, true, HUGE_VAL, false),
      checkRange("depthFar", p.depthFar, 0.0, false, HUGE_VAL, false),
      checkFinite("focusX", p.focusX),
      checkFinite("focusY", p.focusY),
      checkRange("focusRadius", p.focusRadius, 0.0, false, HUGE_VAL, false),
      (p.filter == FilterMode::Exact || p.filter == FilterMode::Pyramid)
          ? std::nullopt
          : std::optional<Error>(makeError(
                ErrorCode::InvalidArgument,
                "filter = " + std::to_string(static_cast<int>(p.filter)) + " is not one of exact (0), pyramid (1)")),
      checkRange("pyramidMinSigma", p.pyramidMinSigma, 2.0, true, 64.0, true),
  };
  for (const auto& e : checks) {
    if (e) return *e;
  }
  // Ordering constraints, checked once each value is known to be in range.
  if (!(p.sigmaMin < p.sigmaMax)) {
    return makeError(ErrorCode::InvalidArgument, "sigmaMin = " + num(p.sigmaMin) +
                                                     " must be less than sigmaMax = " +
                                                     num(p.sigmaMax));
  }
  if (!(p.depthNear < p.depthFar)) {
    return makeError(ErrorCode::InvalidArgument, "depthNear = " + num(p.depthNear) +
                                                     " must be less than depthFar = " +
                                                     num(p.depthFar));
  }
  return {};
}

double scalingK(int bits) {
  const double levels = std::ldexp(1.0, bits);  // 2^B
  return std::atanh((levels - 2.0) / (levels - 1.0));
}

int gaussianRadius(float sigma) { return static_cast<int>(std::ceil(3.0 * static_cast<double>(sigma))); }

namespace {

// e(t) for t = -R..R, in double.
std::vector<double> gaussianProfile(float sigma) {
  const int r = gaussianRadius(sigma);
  const double s = sigma;
  std::vector<double> e(static_cast<size_t>(2 * r + 1));
  for (int t = -r; t <= r; ++t) e[static_cast<size_t>(t + r)] = std::exp(-(t * t) / (2.0 * s * s));
  return e;
}

} // namespace

std::vector<double> gaussianWeightsExact(float sigma) {
  std::vector<double> e = gaussianProfile(sigma);
  double sum = 0.0;
  for (double v : e) sum += v;
  for (double& v : e) v /= sum;
  return e;
}

std::vector<double> gaussianDerivativeWeightsExact(float sigma) {
  std::vector<double> e = gaussianProfile(sigma);
  const int r = static_cast<int>(e.size() / 2);
  double second = 0.0;  // Σ u²e(u)
  for (int t = -r; t <= r; ++t) second += double(t) * t * e[static_cast<size_t>(t + r)];
  for (int t = -r; t <= r; ++t) e[static_cast<size_t>(t + r)] = -t * e[static_cast<size_t>(t + r)] / second;
  return e;
}

std::vector<float> gaussianWeights(float sigma) {
  const std::vector<double> w = gaussianWeightsExact(sigma);
  return std::vector<float>(w.begin(), w.end());
}

std::vector<float> gaussianDerivativeWeights(float sigma) {
  const std::vector<double> w = gaussianDerivativeWeightsExact(sigma);
  return std::vector<float>(w.begin(), w.end());
}

Result<float> autoAlphaL(const std::vector<float>& lambda, const std::vector<float>& mask, float sigma, float gamma,
                         float percentile) {
  if (lambda.size() != mask.size())
    return makeError(ErrorCode::InvalidArgument, "automatic alphaL: lambda and mask differ in size");
  if (!(percentile > 0.0f && percentile <= 100.0f))
    return makeError(ErrorCode::InvalidArgument, "automatic alphaL: percentile = " + num(percentile) + " is outside (0, 100]");
  const double norm = std::pow(static_cast<double>(sigma), 2.0 * gamma);
  std::vector<double> v;
  v.reserve(lambda.size());
  for (size_t i = 0; i < lambda.size(); ++i)
    if (mask[i] > 0.5f && std::isfinite(lambda[i])) v.push_back(norm * std::max(0.0f, lambda[i]));
  if (v.empty()) return makeError(ErrorCode::InvalidArgument, "automatic alphaL: the first frame covers no pixel");
  std::sort(v.begin(), v.end());
  const double pos = percentile / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  const double value = v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  if (!(value > 0.0) || !std::isfinite(value) || value > 1e6)
    return makeError(ErrorCode::InvalidArgument, "automatic alphaL: the " + num(percentile) +
                                                     "th percentile of lambda_n is " + num(value) +
                                                     " (normals do not vary in the first frame); pass --alpha-l");
  return static_cast<float>(value);
}

std::vector<float> lodScales(const DescriptorParams& p) {
  const int m = p.scales;
  std::vector<float> s(static_cast<size_t>(m));
  const double lo = p.sigmaMin, hi = p.sigmaMax;
  for (int j = 0; j < m; ++j) s[static_cast<size_t>(j)] = static_cast<float>(lo * std::pow(hi / lo, double(j) / (m - 1)));
  s.front() = p.sigmaMin;  // exact ends, whatever pow rounds to
  s.back() = p.sigmaMax;
  return s;
}

std::vector<float> pipelineScales(const DescriptorParams& p) {
  return p.lod == LodMode::Off ? std::vector<float>{p.sigma} : lodScales(p);
}

float scalingOverAlpha(const DescriptorParams& params) {
  return static_cast<float>(scalingK(params.bits) / static_cast<double>(params.alpha));
}

float curvednessScale(float sigma, const DescriptorParams& params) {
  const double norm = std::pow(static_cast<double>(sigma), 2.0 * params.gamma);
  return static_cast<float>(norm * scalingK(params.bits) / params.alphaL);
}

float emphasisExp(const DescriptorParams& params) { return static_cast<float>(std::exp(static_cast<double>(params.beta))); }

} // namespace ar
