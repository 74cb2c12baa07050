#include "benchmarks/harness/stats.hpp"

#include <algorithm>
#include <cctype>
#include <numeric>

namespace ar::bench {
namespace {

double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

} // namespace

Summary summarize(std::vector<double> samples) {
  Summary s;
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  s.n = static_cast<int>(samples.size());
  s.min = samples.front();
  s.max = samples.back();
  s.median = quantile(samples, 0.5);
  s.q1 = quantile(samples, 0.25);
  s.q3 = quantile(samples, 0.75);
  s.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / static_cast<double>(samples.size());
  return s;
}

const char* stageName(Stage stage) {
  switch (stage) {
    case Stage::Raster: return "raster";
    case Stage::Descriptor: return "descriptor";
    case Stage::Lod: return "lod";
    case Stage::Style: return "style";
  }
  return "?";
}

Stage classifyPass(const std::string& name) {
  if (startsWith(name, "GBufferRaster") || startsWith(name, "NormalLevelsRaster")) return Stage::Raster;
  if (startsWith(name, "CurvatureSmooth") || startsWith(name, "NormalGradient") || startsWith(name, "Curvedness") ||
      startsWith(name, "DescriptorCombine") || startsWith(name, "DescriptorH") || startsWith(name, "DescriptorV") ||
      startsWith(name, "Pyramid") || startsWith(name, "CoverageTiles"))
    return Stage::Descriptor;
  if (startsWith(name, "LodSigma") || startsWith(name, "LodBlend") || startsWith(name, "LodScaleTiles")) return Stage::Lod;
  return Stage::Style;
}

std::string passFamily(const std::string& name) {
  std::string f = name.substr(0, name.find('['));
  while (!f.empty() && std::isdigit(static_cast<unsigned char>(f.back()))) f.pop_back();
  return f.empty() ? name : f;
}

} // namespace ar::bench
