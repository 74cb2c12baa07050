#include "engine/styles/style_params.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ar {

const std::vector<Style>& allStyles() {
  static const std::vector<Style> kAll = {Style::Cel, Style::Cartoon, Style::Minimal, Style::Exaggerated,
                                          Style::Descriptor};
  return kAll;
}

const char* styleName(Style style) {
  switch (style) {
    case Style::Cel: return "cel";
    case Style::Cartoon: return "cartoon";
    case Style::Minimal: return "minimal";
    case Style::Exaggerated: return "exaggerated";
    case Style::Descriptor: return "descriptor";
  }
  return "unknown";
}

Result<Style> parseStyle(std::string_view name) {
  for (Style s : allStyles())
    if (name == styleName(s)) return s;
  return makeError(ErrorCode::InvalidArgument, "unknown style '" + std::string(name) +
                                                   "' (known: cel, cartoon, minimal, exaggerated, descriptor, all)");
}

Result<std::vector<Style>> parseStyleList(std::string_view list) {
  if (list == "all") return allStyles();
  std::vector<Style> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view item = list.substr(start, comma - start);
    if (item.empty()) return makeError(ErrorCode::InvalidArgument, "empty style name in '" + std::string(list) + "'");
    if (item == "all") {
      for (Style s : allStyles())
        if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
    } else {
      auto s = parseStyle(item);
      if (!s) return s.error();
      if (std::find(out.begin(), out.end(), *s) == out.end()) out.push_back(*s);
    }
    start = comma + 1;
  }
  return out;
}

namespace {

Result<void> rangeError(const char* field, double value, const char* range) {
  std::ostringstream os;
  os << "style parameter " << field << " = " << value << " is outside " << range;
  return makeError(ErrorCode::InvalidArgument, os.str());
}

Result<void> checkColor(const char* field, glm::vec3 c) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(c[i]) || c[i] < 0.0f || c[i] > 1.0f) return rangeError(field, c[i], "[0, 1] (per component)");
  return {};
}

} // namespace

Result<void> validate(const StyleParams& p) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(p.light[i])) return rangeError("light", p.light[i], "the finite numbers");
  if (glm::length(p.light) <= 1e-6f)
    return makeError(ErrorCode::InvalidArgument, "style parameter light has zero length: it needs a direction");
  AR_TRY(checkColor("background", p.background));
  AR_TRY(checkColor("baseColor", p.baseColor));
  if (p.arm.empty()) return makeError(ErrorCode::InvalidArgument, "style parameter arm is empty");
  if (p.xtoon.empty()) return makeError(ErrorCode::InvalidArgument, "style parameter xtoon is empty");
  if (!(p.minimalBand >= 0.0f && p.minimalBand <= 1.0f)) return rangeError("minimalBand", p.minimalBand, "[0, 1]");
  if (!(p.exaggerationA > 0.0f && p.exaggerationA <= 1000.0f))
    return rangeError("exaggerationA", p.exaggerationA, "(0, 1000]");
  if (!(p.ambient >= 0.0f && p.ambient <= 1.0f)) return rangeError("ambient", p.ambient, "[0, 1]");
  if (!(p.betaMax >= 0.0f && p.betaMax <= 30.0f)) return rangeError("betaMax", p.betaMax, "[0, 30]");
  if (p.levels < 1 || p.levels > 16) return rangeError("levels", p.levels, "[1, 16]");
  return {};
}

glm::vec3 lightDirection(const StyleParams& params) { return glm::normalize(params.light); }

} // namespace ar
