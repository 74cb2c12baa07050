#include "passes/style_pass.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "engine/styles/textures.hpp"
#include "passes/relief_pass.hpp"

namespace ar {

namespace {

constexpr uint32_t kMaxLevelBindings = 17;  // levels n_0..n_16 (StyleParams::levels ≤ 16)

Result<void> checkFormat(const RenderGraph& g, ImageHandle h, VkFormat want, const char* what, const char* wantName) {
  if (!h.valid() || h.index >= g.images().size())
    return makeError(ErrorCode::InvalidArgument, std::string("style stage: ") + what + " is not an image of the graph");
  if (g.images()[h.index].desc.format != want)
    return makeError(ErrorCode::InvalidArgument,
                     std::string("style stage: ") + what + " '" + g.images()[h.index].name + "' must be " + wantName);
  return {};
}

Result<void> checkSize(const RenderGraph& g, ImageHandle h, ImageHandle ref, const char* what) {
  if (g.imageWidth(h) != g.imageWidth(ref) || g.imageHeight(h) != g.imageHeight(ref))
    return makeError(ErrorCode::InvalidArgument, std::string("style stage: ") + what + " '" + g.images()[h.index].name +
                                                     "' is not the size of the descriptor image");
  return {};
}

// cel shows a gray ARM (1 or 2 source channels) as ink on paper, a colour ARM as painted
// (docs/STYLES.md): the kernel reads the choice from light.w.
void setCelInk(StyleResources& r) {
  r.push.light.w = r.arm && r.arm->sourceChannels() <= 2 ? 1.0f : 0.0f;
}

} // namespace

Result<void> checkStyleTexture(const Image& image, const std::string& what) {
  if (!image.valid() || image.width < 2 || image.height < 2 || image.channels < 1 || image.channels > 4)
    return makeError(ErrorCode::InvalidArgument, what + " must be at least 2x2 with 1 to 4 channels, it is " +
                                                     std::to_string(image.width) + "x" + std::to_string(image.height) +
                                                     "x" + std::to_string(image.channels));
  for (float v : image.pixels)
    if (!(v >= 0.0f && v <= 1.0f))  // also refuses NaN
      return makeError(ErrorCode::InvalidArgument, what + " holds a value outside [0, 1] (" + std::to_string(v) + ")");
  return {};
}

TexelData toTexelData(const Image& image) {
  TexelData t;
  t.width = image.width;
  t.height = image.height;
  t.sourceChannels = image.channels;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  t.rgba.resize(n * 4);
  for (size_t i = 0; i < n; ++i) {
    const float* s = &image.pixels[i * image.channels];
    float* d = &t.rgba[i * 4];
    switch (image.channels) {
      case 1: d[0] = d[1] = d[2] = s[0]; d[3] = 1.0f; break;
      case 2: d[0] = d[1] = d[2] = s[0]; d[3] = s[1]; break;
      case 3: d[0] = s[0]; d[1] = s[1]; d[2] = s[2]; d[3] = 1.0f; break;
      default: std::copy(s, s + 4, d); break;
    }
  }
  return t;
}

StylePushConstants makeStylePushConstants(const StyleParams& p) {
  StylePushConstants c;
  c.light = glm::vec4(lightDirection(p), 0.0f);
  c.background = glm::vec4(p.background, 1.0f);
  c.baseColor = glm::vec4(p.baseColor, 1.0f);
  c.minimalBand = p.minimalBand;
  c.exaggerationA = p.exaggerationA;
  c.ambient = p.ambient;
  c.betaMax = p.betaMax;
  return c;
}

StyleStage::~StyleStage() = default;

bool StyleStage::hasStyle(Style style) const {
  return std::find(styles_.begin(), styles_.end(), style) != styles_.end();
}

int StyleStage::normalLevelCount() const {
  return needsNormalLevels() ? static_cast<int>(params_.levels) + 1 : 0;
}

Result<std::unique_ptr<StyleStage>> StyleStage::create(const VulkanContext& ctx, const StyleParams& params,
                                                       const std::vector<Style>& styles) {
  AR_TRY(validate(params));
  std::unique_ptr<StyleStage> stage(new StyleStage());
  for (Style s : styles)
    if (!stage->hasStyle(s)) stage->styles_.push_back(s);
  stage->params_ = params;
  stage->resources_ = std::make_shared<StyleResources>();
  stage->resources_->ctx = &ctx;
  stage->resources_->push = makeStylePushConstants(params);

  auto arm = loadArm(params.arm);
  if (!arm) return arm.error();
  AR_TRY(checkStyleTexture(*arm, "ARM '" + params.arm + "'"));
  auto armTex = SampledTexture::create(ctx, toTexelData(*arm), "ARM");
  if (!armTex) return armTex.error();
  stage->resources_->arm = std::move(*armTex);
  setCelInk(*stage->resources_);

  if (stage->hasStyle(Style::Cartoon)) {
    auto xt = loadXToon(params.xtoon);
    if (!xt) return xt.error();
    AR_TRY(checkStyleTexture(*xt, "X-Toon texture '" + params.xtoon + "'"));
    auto xtTex = SampledTexture::create(ctx, toTexelData(*xt), "X-Toon texture");
    if (!xtTex) return xtTex.error();
    stage->resources_->xtoon = std::move(*xtTex);
  }
  return stage;
}

Result<StyleImages> StyleStage::addTo(RenderGraph& g, ImageHandle S, const GBufferImages& gb) const {
  AR_TRY(checkFormat(g, S, VK_FORMAT_R32G32_SFLOAT, "the descriptor S", "RG32F"));
  AR_TRY(checkFormat(g, gb.normal, kGBufferNormalFormat, "the G-buffer normal", "RGBA32F"));
  AR_TRY(checkSize(g, gb.normal, S, "the G-buffer normal"));
  if (needsNormalLevels()) {
    if (gb.normalLevels.size() != static_cast<size_t>(normalLevelCount()))
      return makeError(ErrorCode::InvalidArgument,
                       "style stage: exaggerated shading with levels = " + std::to_string(params_.levels) + " needs " +
                           std::to_string(normalLevelCount()) + " normal-level images (n_0..n_N), the G-buffer has " +
                           std::to_string(gb.normalLevels.size()));
    for (ImageHandle h : gb.normalLevels) {
      AR_TRY(checkFormat(g, h, kGBufferNormalFormat, "a normal level", "RGBA32F"));
      AR_TRY(checkSize(g, h, S, "a normal level"));
    }
  }

  const uint32_t w = g.imageWidth(S), h = g.imageHeight(S);
  StyleImages out;
  out.relief = g.createImage("relief", {VK_FORMAT_R32_SFLOAT, w, h});
  addReliefPass(g, S, gb.normal, out.relief, resources_);

  for (Style style : styles_) {
    const std::string name = styleName(style);
    const ImageHandle img = g.createImage("style." + name, {VK_FORMAT_R32G32B32A32_SFLOAT, w, h});
    out.styles[static_cast<size_t>(style)] = img;
    StyleKernelPass pass;
    pass.name = "Style " + name;
    pass.shader = "style_" + name + ".comp";
    pass.output = img;
    switch (style) {
      case Style::Cel:
        pass.storageInputs = {S, gb.normal};
        pass.texture = StyleTextureSlot::Arm;
        break;
      case Style::Cartoon:
        pass.storageInputs = {out.relief, gb.normal};
        pass.texture = StyleTextureSlot::XToon;
        break;
      case Style::Minimal: pass.storageInputs = {out.relief, gb.normal}; break;
      case Style::Descriptor: pass.storageInputs = {S, gb.normal}; break;
      case Style::Exaggerated: {
        pass.storageInputs = {out.relief};
        // Bindings 1..17 hold n_0..n_16; those past n_N repeat n_N (never read by the kernel,
        // whose loop runs to the specialization constant N).
        for (uint32_t i = 0; i < kMaxLevelBindings; ++i)
          pass.storageInputs.push_back(gb.normalLevels[std::min<size_t>(i, gb.normalLevels.size() - 1)]);
        pass.specConstants = {SpecConstant{0, params_.levels}};
        break;
      }
    }
    addStyleKernelPass(g, pass, resources_);
  }
  return out;
}

Result<void> StyleStage::setParams(const StyleParams& params) {
  AR_TRY(validate(params));
  if (needsNormalLevels() && params.levels != params_.levels)
    return makeError(ErrorCode::InvalidArgument,
                     "style parameter levels = " + std::to_string(params.levels) + " differs from the " +
                         std::to_string(params_.levels) +
                         " this stage was created with: the number of normal levels is part of the graph; create a "
                         "new StyleStage and recompile the graph");
  // Load everything before changing anything, so that a failure leaves the stage as it was.
  std::optional<TexelData> arm, xtoon;
  if (params.arm != params_.arm) {
    auto img = loadArm(params.arm);
    if (!img) return img.error();
    AR_TRY(checkStyleTexture(*img, "ARM '" + params.arm + "'"));
    arm = toTexelData(*img);
  }
  if (resources_->xtoon && params.xtoon != params_.xtoon) {
    auto img = loadXToon(params.xtoon);
    if (!img) return img.error();
    AR_TRY(checkStyleTexture(*img, "X-Toon texture '" + params.xtoon + "'"));
    xtoon = toTexelData(*img);
  }
  if (arm) AR_TRY(resources_->arm->replace(*arm));
  if (xtoon) AR_TRY(resources_->xtoon->replace(*xtoon));
  resources_->push = makeStylePushConstants(params);
  setCelInk(*resources_);
  params_ = params;
  return {};
}

Result<void> StyleStage::setArm(const Image& arm) {
  AR_TRY(checkStyleTexture(arm, "ARM image"));
  AR_TRY(resources_->arm->replace(toTexelData(arm)));
  setCelInk(*resources_);
  return {};
}

Result<void> StyleStage::setArm(const Image& arm, const std::string& name) {
  AR_TRY(setArm(arm));
  params_.arm = name;
  return {};
}

Result<void> StyleStage::setXToon(const Image& xtoon) {
  if (!resources_->xtoon)
    return makeError(ErrorCode::InvalidArgument, "setXToon: the cartoon style is not enabled in this stage");
  AR_TRY(checkStyleTexture(xtoon, "X-Toon image"));
  return resources_->xtoon->replace(toTexelData(xtoon));
}

} // namespace ar
