#include "renderer/frame_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <future>
#include <map>
#include <system_error>

#include "engine/scene/gpu_mesh.hpp"
#include "engine/vk/transfer.hpp"
#include "passes/descriptor_chain.hpp"
#include "passes/gbuffer_pass.hpp"
#include "passes/style_pass.hpp"

namespace ar {
namespace {

// Which image and component a channel of SPEC.md section 11 comes from.
enum class Source { Normal, Curvature, Smoothed, Lambda, L, S, Sigma, Relief, Style };
struct ChannelSource {
  Source source;
  uint32_t component;
  Style style = Style::Cel;
};

std::map<std::string, ChannelSource> channelTable(const std::vector<Style>& styles) {
  std::map<std::string, ChannelSource> t{
      {"N.X", {Source::Normal, 0}},     {"N.Y", {Source::Normal, 1}},   {"N.Z", {Source::Normal, 2}},
      {"mask", {Source::Normal, 3}},    {"depth", {Source::Curvature, 2}}, {"k1", {Source::Curvature, 0}},
      {"k2", {Source::Curvature, 1}},   {"k1s", {Source::Smoothed, 0}}, {"k2s", {Source::Smoothed, 1}},
      {"lambda", {Source::Lambda, 0}},  {"L", {Source::L, 0}},          {"S.X", {Source::S, 0}},
      {"S.Y", {Source::S, 1}},          {"sigma", {Source::Sigma, 0}},  {"relief", {Source::Relief, 0}},
  };
  for (Style s : styles) {
    const std::string n = styleName(s);
    t[n + ".R"] = {Source::Style, 0, s};
    t[n + ".G"] = {Source::Style, 1, s};
    t[n + ".B"] = {Source::Style, 2, s};
  }
  return t;
}

// Bilinear resample of a σ map to the frame size (first channel), for LodMode::Map.
std::vector<float> resampleFirstChannel(const Image& img, uint32_t w, uint32_t h) {
  std::vector<float> out(static_cast<size_t>(w) * h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const float u = std::clamp((x + 0.5f) * img.width / w - 0.5f, 0.0f, float(img.width - 1));
      const float v = std::clamp((y + 0.5f) * img.height / h - 0.5f, 0.0f, float(img.height - 1));
      const uint32_t x0 = static_cast<uint32_t>(u), y0 = static_cast<uint32_t>(v);
      const uint32_t x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
      const float fx = u - x0, fy = v - y0;
      const float a = img.at(x0, y0) * (1 - fx) + img.at(x1, y0) * fx;
      const float b = img.at(x0, y1) * (1 - fx) + img.at(x1, y1) * fx;
      out[static_cast<size_t>(y) * w + x] = a * (1 - fy) + b * fy;
    }
  return out;
}

} // namespace

std::vector<std::string> allChannelNames(const std::vector<Style>& styles) {
  std::vector<std::string> names = {"N.X", "N.Y", "N.Z", "mask", "depth", "k1", "k2", "k1s",
                                    "k2s", "lambda", "L", "S.X", "S.Y", "sigma", "relief"};
  for (Style s : styles)
    for (const char* c : {".R", ".G", ".B"}) names.push_back(std::string(styleName(s)) + c);
  return names;
}

struct FrameRenderer::Impl {
  const VulkanContext* ctx = nullptr;
  GpuMesh mesh;
  std::unique_ptr<GBufferPass> gbuffer;
  std::unique_ptr<DescriptorChain> chain;
  std::unique_ptr<StyleStage> styles;
  DeviceImage sigmaMap;
  struct Export {
    std::string channel;
    ImageHandle image;
    uint32_t component;
  };
  std::vector<Export> exports;
  std::vector<std::pair<Style, ImageHandle>> styleOutputs;
  ReadbackStaging staging;  // kept across frames (see ReadbackStaging)
};

FrameRenderer::~FrameRenderer() {
  graph_.reset();  // the graph's callbacks point into impl_'s passes
  impl_.reset();
}

Result<std::unique_ptr<FrameRenderer>> FrameRenderer::create(const VulkanContext& ctx, const Mesh& mesh,
                                                             const FrameConfig& config, const Image* sigmaMap) {
  const uint32_t maxDim = ctx.properties().limits.maxImageDimension2D;
  if (config.width == 0 || config.height == 0 || config.width > maxDim || config.height > maxDim)
    return makeError(ErrorCode::InvalidArgument, "resolution " + std::to_string(config.width) + "x" +
                                                     std::to_string(config.height) + " is outside the device's limit of 1.." +
                                                     std::to_string(maxDim) + " per side");
  AR_TRY(validate(config.descriptor));
  AR_TRY(validate(config.style));
  if (config.descriptor.lod == LodMode::Map && (!sigmaMap || !sigmaMap->valid()))
    return makeError(ErrorCode::InvalidArgument, "LOD mode 'map' needs a sigma map image");
  if (sigmaMap && config.descriptor.lod == LodMode::Map) {
    for (size_t i = 0; i < sigmaMap->pixels.size(); i += sigmaMap->channels)
      if (!std::isfinite(sigmaMap->pixels[i]))
        return makeError(ErrorCode::InvalidArgument, "the sigma map holds a non-finite value");
  }
  const auto table = channelTable(config.styles);
  std::vector<std::string> wanted = config.channels.empty() ? allChannelNames(config.styles) : config.channels;
  for (const auto& c : wanted)
    if (!table.count(c)) return makeError(ErrorCode::InvalidArgument, "unknown channel '" + c + "'");

  // Device memory: a rough upper bound of what the graph holds at once (16 bytes per pixel
  // per image), checked against the largest heap before anything is allocated.
  const uint32_t scaleCount = config.descriptor.lod == LodMode::Off ? 1u : static_cast<uint32_t>(config.descriptor.scales);
  const double images = 8.0 + 6.0 * scaleCount + wanted.size() * 0.25 + config.styles.size() + config.style.levels;
  const double needBytes = images * 16.0 * config.width * config.height;
  VkDeviceSize heap = 0;
  for (uint32_t i = 0; i < ctx.memoryProperties().memoryHeapCount; ++i)
    heap = std::max(heap, ctx.memoryProperties().memoryHeaps[i].size);
  if (needBytes > static_cast<double>(heap))
    return makeError(ErrorCode::OutOfMemory, "resolution " + std::to_string(config.width) + "x" + std::to_string(config.height) +
                                                 " needs about " + std::to_string(static_cast<long long>(needBytes / (1 << 20))) +
                                                 " MiB of device memory; the device's largest heap has " +
                                                 std::to_string(heap >> 20) + " MiB");

  std::unique_ptr<FrameRenderer> fr(new FrameRenderer());
  fr->config_ = config;
  fr->impl_ = std::make_unique<Impl>();
  Impl& im = *fr->impl_;
  im.ctx = &ctx;

  auto stage = StyleStage::create(ctx, config.style, config.styles);
  if (!stage) return stage.error();
  im.styles = std::move(*stage);
  const uint32_t levels = static_cast<uint32_t>(im.styles->normalLevelCount());
  if (levels > 0 && mesh.normalLevels.size() < levels)
    return makeError(ErrorCode::InvalidArgument, "exaggerated shading needs " + std::to_string(levels) +
                                                     " multi-scale normal levels on the mesh (computeMultiScaleNormals)");
  auto gm = GpuMesh::upload(ctx, mesh);
  if (!gm) return gm.error();
  im.mesh = std::move(*gm);
  auto gp = GBufferPass::create(ctx, &im.mesh, levels);
  if (!gp) return gp.error();
  im.gbuffer = std::move(*gp);
  auto chain = DescriptorChain::create(ctx, config.descriptor);
  if (!chain) return chain.error();
  im.chain = std::move(*chain);

  RenderGraph g(config.width, config.height);
  const GBufferImages gb = im.gbuffer->addTo(g);
  ImageHandle sigmaHandle;
  if (config.descriptor.lod == LodMode::Map) {
    auto img = DeviceImage::create(ctx, {VK_FORMAT_R32_SFLOAT, config.width, config.height,
                                         VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
    if (!img) return img.error();
    im.sigmaMap = std::move(*img);
    const std::vector<float> texels = resampleFirstChannel(*sigmaMap, config.width, config.height);
    const ExternalState st = externalStateOf(Access::StorageReadCompute);
    AR_TRY(uploadImage(ctx, im.sigmaMap.handle(), VK_FORMAT_R32_SFLOAT, config.width, config.height, texels.data(),
                       texels.size() * sizeof(float), st));
    ImportedImageDesc d{im.sigmaMap.handle(), im.sigmaMap.view(), VK_FORMAT_R32_SFLOAT, config.width, config.height,
                        im.sigmaMap.info().usage, st, st};
    sigmaHandle = g.importImage("host.sigmaMap", d);
  }
  auto di = im.chain->addTo(g, gb, sigmaHandle);
  if (!di) return di.error();
  auto si = im.styles->addTo(g, di->S, gb);
  if (!si) return si.error();

  for (const auto& c : wanted) {
    const ChannelSource& src = table.at(c);
    ImageHandle h;
    switch (src.source) {
      case Source::Normal: h = gb.normal; break;
      case Source::Curvature: h = gb.curvature; break;
      case Source::Smoothed: h = di->smoothedCurvature; break;
      case Source::Lambda: h = di->lambda; break;
      case Source::L: h = di->L; break;
      case Source::S: h = di->S; break;
      case Source::Sigma: h = di->sigma; break;
      case Source::Relief: h = si->relief; break;
      case Source::Style: h = si->of(src.style); break;
    }
    if (!h.valid()) return makeError(ErrorCode::InvalidArgument, "channel '" + c + "' is not produced by this configuration");
    g.markOutput(h);
    im.exports.push_back({c, h, src.component});
  }
  for (Style s : im.styles->styles()) {
    g.markOutput(si->of(s));
    im.styleOutputs.emplace_back(s, si->of(s));
  }

  CompileOptions co;
  co.poisonImages = config.poisonImages;
  co.timestamps = config.timestamps;
  auto cg = CompiledGraph::compile(ctx, std::move(g), co);
  if (!cg) return cg.error();
  fr->graph_ = std::move(*cg);
  return fr;
}

void FrameRenderer::setCamera(const Camera& camera) { impl_->gbuffer->setCamera(camera); }

Result<void> FrameRenderer::updateMesh(const Mesh& mesh) {
  Impl& im = *impl_;
  if (mesh.indices.size() != im.mesh.indexCount() || mesh.normalLevels.size() < im.mesh.levelCount())
    return makeError(ErrorCode::InvalidArgument, "updateMesh: mesh '" + mesh.name + "' has another topology or fewer normal levels");
  auto gm = GpuMesh::upload(*im.ctx, mesh);
  if (!gm) return gm.error();
  im.mesh = std::move(*gm);
  return im.gbuffer->setMesh(&im.mesh);  // the pass draws buffer handles: give it the new ones
}

Result<void> FrameRenderer::setParams(const DescriptorParams& descriptor, const StyleParams& style) {
  AR_TRY(validate(descriptor));
  AR_TRY(validate(style));
  AR_TRY(impl_->chain->setParams(descriptor));
  AR_TRY(impl_->styles->setParams(style));
  config_.descriptor = descriptor;
  config_.style = style;
  return {};
}

void FrameRenderer::record(VkCommandBuffer cmd) { graph_->record(cmd); }

Result<std::vector<PassTiming>> FrameRenderer::profilePasses() {
  const VulkanContext& ctx = *impl_->ctx;
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); };
  // What a submission costs by itself (the fastest of a few empty ones) is taken off each pass.
  double overhead = 1e30;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    AR_TRY(ctx.submitAndWait([](VkCommandBuffer) {}));
    overhead = std::min(overhead, since(t0));
  }
  std::vector<PassTiming> out;
  const uint32_t n = graph_->slotCount();
  for (uint32_t slot = 0; slot < n; ++slot) {
    const auto t0 = Clock::now();
    AR_TRY(ctx.submitAndWait([&](VkCommandBuffer cmd) { graph_->recordSlots(cmd, slot, slot + 1, slot + 1 == n); }));
    out.push_back({graph_->slotName(slot), std::max(0.0, since(t0) - overhead)});
  }
  return out;
}

Result<void> FrameRenderer::setGeometry(const GBufferGeometry& geometry) {
  if (geometry.indexCount != impl_->mesh.indexCount())
    return makeError(ErrorCode::InvalidArgument, "setGeometry: another index count than the mesh the renderer was made for");
  return impl_->gbuffer->setGeometry(geometry);
}

namespace {

// One chunk of texels stays in cache while each wanted component is copied out of it, so the
// staging memory is read once however many planes it feeds. The non-finite check is an
// integer test of the exponent bits, OR-reduced (a float sum would not vectorize).
template <size_t C>
bool splitChunked(const float* src, size_t pixels, float* const* dst, float* rgb) {
  constexpr size_t kChunk = 1024;
  uint32_t bad = 0;
  for (size_t k0 = 0; k0 < pixels; k0 += kChunk) {
    const size_t n = std::min(kChunk, pixels - k0);
    const float* s = src + k0 * C;
    for (size_t c = 0; c < C; ++c) {
      if (!dst[c]) continue;
      float* d = dst[c] + k0;
      for (size_t k = 0; k < n; ++k) {
        const float v = s[k * C + c];
        uint32_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        bad |= uint32_t((bits & 0x7F800000u) == 0x7F800000u);
        d[k] = v;
      }
    }
    if constexpr (C >= 3) {
      if (rgb) {
        float* d = rgb + 3 * k0;
        for (size_t k = 0; k < n; ++k)
          for (size_t c = 0; c < 3; ++c) d[3 * k + c] = s[k * C + c];
      }
    }
  }
  return bad == 0;
}

} // namespace

bool splitComponents(const float* src, size_t components, size_t pixels, float* const* dst, float* rgb) {
  switch (components) {
    case 1: return splitChunked<1>(src, pixels, dst, nullptr);
    case 2: return splitChunked<2>(src, pixels, dst, nullptr);
    case 3: return splitChunked<3>(src, pixels, dst, rgb);
    case 4: return splitChunked<4>(src, pixels, dst, rgb);
    default: return false;
  }
}

bool copyComponent(const float* src, size_t components, size_t component, size_t pixels, float* dst) {
  float* planes[4] = {nullptr, nullptr, nullptr, nullptr};
  if (components == 0 || components > 4 || component >= components) return false;
  planes[component] = dst;
  return splitComponents(src, components, pixels, planes);
}

Result<RenderedFrame> FrameRenderer::render(const std::function<void(VkCommandBuffer)>& before, RenderedFrame recycled) {
  const VulkanContext& ctx = *impl_->ctx;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  RenderedFrame out;
  out.channels = std::move(recycled.channels);  // buffers only: every sample is written below
  out.styles = std::move(recycled.styles);
  out.width = config_.width;
  out.height = config_.height;
  const size_t pixels = static_cast<size_t>(out.width) * out.height;
  Impl& im = *impl_;
  // The frame's planes and pictures sized while the graph runs: without a recycled frame
  // (a process's first, a render farm's one-frame job) that is 370 MB of fresh memory at 1080p
  // with every channel and style, zero-filled and faulted in on one thread, which the read-back
  // below would otherwise pay after the device is done (the host waits idle meanwhile on a
  // GPU). A recycled frame of this size needs nothing. What the read-back fills (as it decides
  // below) is worked out here, and the lists and names set: the sizing thread touches only the
  // buffers, and reads nothing the recording touches.
  out.channels.resize(im.exports.size());
  out.styles.resize(im.styleOutputs.size());
  std::vector<uint8_t> planeWanted(im.exports.size()), pictureWanted(im.styleOutputs.size());
  auto planeFits = [&](size_t i) { return !planeWanted[i] || out.channels[i].data.size() == pixels; };
  auto pictureFits = [&](size_t i) {
    const Image& pic = out.styles[i].second;
    return !pictureWanted[i] ||
           (pic.width == out.width && pic.height == out.height && pic.channels == 3 && pic.pixels.size() == 3 * pixels);
  };
  bool unsized = false;
  for (size_t i = 0; i < im.exports.size(); ++i) {
    out.channels[i].name = im.exports[i].channel;
    planeWanted[i] = im.exports[i].component < formatChannels(graph_->format(im.exports[i].image));
    unsized = unsized || !planeFits(i);
  }
  for (size_t i = 0; i < im.styleOutputs.size(); ++i) {
    pictureWanted[i] = formatChannels(graph_->format(im.styleOutputs[i].second)) >= 3;
    unsized = unsized || !pictureFits(i);
  }
  auto presize = [&]() -> Result<void> {
    try {
      for (size_t i = 0; i < im.exports.size(); ++i)
        if (!planeFits(i)) out.channels[i].data.resize(pixels);
      for (size_t i = 0; i < im.styleOutputs.size(); ++i)
        if (!pictureFits(i)) out.styles[i].second = Image::filled(out.width, out.height, 3);
      return {};
    } catch (const std::bad_alloc&) {
      return makeError(ErrorCode::OutOfMemory, "out of memory for the frame's read-back buffers");
    }
  };
  std::future<Result<void>> sized;
  if (unsized) {
    try {
      sized = std::async(std::launch::async, presize);
    } catch (const std::system_error&) {  // no thread to spare: sized after the submission
    }
  }
  const Result<void> submitted = ctx.submitAndWait([&](VkCommandBuffer cmd) {
    if (before) before(cmd);
    graph_->record(cmd);
  });
  const auto t1 = Clock::now();  // a sizing that outlasts the graph counts as read-back
  const Result<void> ready = sized.valid() ? sized.get() : unsized ? presize() : Result<void>{};
  if (!submitted) return submitted.error();
  if (!ready) return ready.error();
  out.submitMilliseconds = std::chrono::duration<double, std::milli>(t1 - t0).count();
  auto t = graph_->timings();
  if (!t) return t.error();
  out.timings = std::move(*t);
  for (const auto& p : out.timings) out.gpuMilliseconds += p.milliseconds;

  // Each image once, its channels and style picture split straight out of the mapped staging
  // memory (while the next image is copied), in the order of the exports.
  std::vector<ReadbackSource> sources;
  std::vector<ImageHandle> handles;  // handles[i] is sources[i]'s image
  auto add = [&](ImageHandle h) {
    if (std::any_of(handles.begin(), handles.end(), [&](ImageHandle r) { return r.index == h.index; })) return;
    handles.push_back(h);
    sources.push_back({graph_->image(h), graph_->format(h), out.width, out.height, externalStateOf(Access::TransferRead)});
  };
  for (const auto& e : im.exports) add(e.image);
  for (const auto& so : im.styleOutputs) add(so.second);
  std::vector<size_t> nonFinite;  // exported channels holding a NaN or an infinity
  AR_TRY(im.staging.readAll(ctx, sources, [&](size_t which, const void* p, size_t bytes) {
    const ImageHandle h = handles[which];
    const uint32_t comps = formatChannels(sources[which].format);
    (void)bytes;  // pixels · comps floats, as imageBytes computed it
    // Every plane this image feeds, filled in one pass over it.
    float* planes[4] = {nullptr, nullptr, nullptr, nullptr};
    std::vector<size_t> fed;  // the exports read from this image
    for (size_t i = 0; i < im.exports.size(); ++i) {
      const auto& e = im.exports[i];
      if (e.image.index != h.index || e.component >= comps) continue;
      planes[e.component] = out.channels[i].data.data();  // sized by presize()
      fed.push_back(i);
    }
    float* rgb = nullptr;  // the first style picture of this image
    std::vector<size_t> pictures;
    for (size_t i = 0; i < im.styleOutputs.size(); ++i) {
      const auto& [style, sh] = im.styleOutputs[i];
      if (sh.index != h.index || comps < 3) continue;
      out.styles[i].first = style;
      if (!rgb) rgb = out.styles[i].second.pixels.data();
      pictures.push_back(i);
    }
    const bool finite = splitComponents(static_cast<const float*>(p), comps, pixels, planes, rgb);
    for (size_t i : pictures)  // styles sharing one image (not made by create())
      if (out.styles[i].second.pixels.data() != rgb)
        std::copy(rgb, rgb + 3 * pixels, out.styles[i].second.pixels.data());
    for (size_t i : fed) {  // exports sharing one component, likewise
      float* d = out.channels[i].data.data();
      const float* from = planes[im.exports[i].component];
      if (d != from) std::copy(from, from + pixels, d);
    }
    if (!finite)  // name the channel that holds it
      for (size_t i : fed) {
        const std::vector<float>& d = out.channels[i].data;
        if (std::any_of(d.begin(), d.end(), [](float v) { return !std::isfinite(v); })) {
          nonFinite.push_back(i);
          break;
        }
      }
  }));
  if (!nonFinite.empty())
    return makeError(ErrorCode::Internal, "channel '" + out.channels[nonFinite.front()].name +
                                              "' holds a non-finite value (a pass left it unwritten?)");
  out.readbackMilliseconds = std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
  return out;
}

} // namespace ar
