#include "benchmarks/harness/bench_report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace ar::bench {
namespace {

std::string escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += ch;
    }
  }
  return o;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Built by appending: GCC 12's -Wrestrict misfires on `"literal" + std::string`.
std::string str(const std::string& s) {
  std::string o(1, '"');
  o.append(escape(s)).append(1, '"');
  return o;
}

std::string summaryJson(const Summary& s) {
  return "{\"n\": " + std::to_string(s.n) + ", \"median\": " + num(s.median) + ", \"min\": " + num(s.min) +
         ", \"max\": " + num(s.max) + ", \"q1\": " + num(s.q1) + ", \"q3\": " + num(s.q3) + ", \"mean\": " + num(s.mean) +
         "}";
}

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// "12.3 [11.9–13.0]": median with min–max.
std::string spread(const Summary& s) {
  const int d = s.median >= 100.0 ? 0 : 1;
  return fixed(s.median, d) + " [" + fixed(s.min, d) + "–" + fixed(s.max, d) + "]";
}

// "1.23 [1.10–1.41]": a ratio's median with min–max.
std::string ratioSpread(const Summary& s) {
  return fixed(s.median, 2) + " [" + fixed(s.min, 2) + "–" + fixed(s.max, 2) + "]";
}

std::string resolution(const FrameCase& c) { return std::to_string(c.width) + "×" + std::to_string(c.height); }

} // namespace

std::string toJson(const BenchReport& r) {
  std::ostringstream o;
  const MachineInfo& m = r.machine;
  o << "{\n";
  o << "  \"tool\": \"ar-bench\",\n";
  o << "  \"version\": " << str(AR_VERSION_STRING) << ",\n";
  o << "  \"command\": " << str(r.command) << ",\n";
  o << "  \"date\": " << str(r.date) << ",\n";
  o << "  \"preset\": " << str(r.preset) << ",\n";
  o << "  \"warmup\": " << r.settings.warmup << ", \"repeats\": " << r.settings.repeats << ",\n";
  o << "  \"total_seconds\": " << num(r.totalSeconds) << ",\n";
  o << "  \"machine\": {\"cpu\": " << str(m.cpuModel) << ", \"cores\": " << m.cores
    << ", \"opencv\": " << str(m.opencvVersion) << ", \"opencv_threads\": " << m.opencvThreads << ",\n";
  o << "    \"device\": " << str(m.deviceName) << ", \"device_type\": " << str(m.deviceType)
    << ", \"driver_name\": " << str(m.driverName) << ", \"driver_info\": " << str(m.driverInfo)
    << ", \"driver_version\": " << str(m.driverVersion) << ", \"driver_version_raw\": " << m.driverVersionRaw
    << ", \"vulkan_api\": " << str(m.apiVersion) << "},\n";

  o << "  \"frames\": [";
  for (size_t i = 0; i < r.frames.size(); ++i) {
    const FrameResult& f = r.frames[i];
    const DescriptorParams& p = f.config.params;
    o << (i ? "," : "") << "\n    {\"mesh\": " << str(f.config.mesh) << ", \"triangles\": " << f.triangles
      << ", \"width\": " << f.config.width << ", \"height\": " << f.config.height << ", \"style\": "
      << str(styleName(f.config.style)) << ",\n     \"sigma\": " << num(p.sigma) << ", \"lod\": " << str(lodModeName(p.lod))
      << ", \"scales\": " << (p.lod == LodMode::Off ? 1 : p.scales) << ", \"sigma_min\": " << num(p.sigmaMin)
      << ", \"sigma_max\": " << num(p.sigmaMax) << ", \"alpha\": " << num(p.alpha)
      << ", \"filter\": " << str(filterModeName(p.filter)) << ", \"pyramid_min_sigma\": " << num(p.pyramidMinSigma)
      << ",\n";
    o << "     \"gpu_ms\": " << summaryJson(f.gpu) << ",\n";
    o << "     \"wall_ms\": " << summaryJson(f.wall) << ",\n";
    o << "     \"stages_ms\": {";
    for (int s = 0; s < kStageCount; ++s)
      o << (s ? ", " : "") << str(stageName(static_cast<Stage>(s))) << ": " << summaryJson(f.stages[static_cast<size_t>(s)]);
    o << "},\n";
    o << "     \"module_descriptor_ms\": " << summaryJson(f.moduleDescriptor) << ",\n";
    o << "     \"passes\": [";
    for (size_t j = 0; j < f.passes.size(); ++j)
      o << (j ? "," : "") << "\n       {\"name\": " << str(f.passes[j].name) << ", \"stage\": "
        << str(stageName(f.passes[j].stage)) << ", \"ms\": " << summaryJson(f.passes[j].ms) << "}";
    o << "],\n";
    if (f.peerRan)
      o << "     \"peer\": {\"ms\": " << summaryJson(f.peer) << ", \"every_pixel_ms\": " << summaryJson(f.peerEveryPixel)
        << ", \"max_abs_diff_S\": " << num(f.maxAbsDiffS)
        << ", \"ratio_peer_over_module\": " << num(f.peerRatio) << "}}";
    else
      o << "     \"peer\": null}";
  }
  o << "\n  ],\n";

  o << "  \"paired\": [";
  for (size_t i = 0; i < r.paired.size(); ++i) {
    const PairedResult& p = r.paired[i];
    o << (i ? "," : "") << "\n    {\"mesh\": " << str(p.base.mesh) << ", \"width\": " << p.base.width
      << ", \"height\": " << p.base.height << ", \"base\": " << str(p.base.scalesLabel())
      << ", \"other\": " << str(p.other.scalesLabel()) << ", \"style\": " << str(styleName(p.base.style))
      << ",\n     \"base_frame_ms\": " << summaryJson(p.baseFrame) << ", \"other_frame_ms\": " << summaryJson(p.otherFrame)
      << ",\n     \"base_descriptor_ms\": " << summaryJson(p.baseDescriptor)
      << ", \"other_descriptor_ms\": " << summaryJson(p.otherDescriptor)
      << ",\n     \"frame_ratio\": " << summaryJson(p.frameRatio) << ", \"descriptor_ratio\": " << summaryJson(p.descriptorRatio)
      << "}";
  }
  o << "\n  ],\n";

  o << "  \"curvature\": [";
  for (size_t i = 0; i < r.curvature.size(); ++i) {
    const CurvatureResult& c = r.curvature[i];
    o << (i ? "," : "") << "\n    {\"mesh\": " << str(c.mesh) << ", \"vertices\": " << c.vertices
      << ", \"triangles\": " << c.triangles << ", \"runs\": [";
    for (size_t j = 0; j < c.threads.size(); ++j) {
      o << (j ? ", " : "") << "{\"threads\": " << c.threads[j] << ", \"ms\": " << summaryJson(c.ms[j]);
      if (j < c.userMs.size() && j < c.kernelMs.size())
        o << ", \"user_ms\": " << summaryJson(c.userMs[j]) << ", \"kernel_ms\": " << summaryJson(c.kernelMs[j]);
      o << "}";
    }
    o << "]";
    if (c.gpu) o << ", \"gpu_per_frame_ms\": " << summaryJson(c.gpuMs);
    o << "}";
  }
  o << "\n  ],\n";

  o << "  \"start\": [";
  for (size_t i = 0; i < r.start.size(); ++i) {
    const StartResult& t = r.start[i];
    o << (i ? "," : "") << "\n    {\"width\": " << t.width << ", \"height\": " << t.height
      << ", \"cold_setup_ms\": " << t.coldSetupMs << ", \"cold_first_frame_ms\": " << t.coldFirstFrameMs
      << ", \"warm_setup_ms\": " << t.warmSetupMs << ", \"warm_first_frame_ms\": " << t.warmFirstFrameMs
      << ", \"cold_process_ms\": " << t.coldProcessMs << ", \"warm_process_ms\": " << t.warmProcessMs
      << ", \"cache_bytes\": " << t.shaderCacheBytes << "}";
  }
  o << "\n  ],\n";

  o << "  \"dump\": [";
  for (size_t i = 0; i < r.dump.size(); ++i) {
    const DumpResult& d = r.dump[i];
    o << (i ? "," : "") << "\n    {\"width\": " << d.width << ", \"height\": " << d.height << ", \"frames\": " << d.frames
      << ", \"wall_ms\": " << d.wallMs << ", \"graph_gpu_ms\": " << d.graphGpuMs << ", \"render_ms\": " << d.renderMs
      << ", \"readback_ms\": " << d.readbackMs << ", \"wait_ms\": " << d.waitMs << ", \"png_ms\": " << d.pngMs
      << ", \"exr_ms\": " << d.exrMs << ", \"steady_wall_ms\": " << d.steadyWallMs
      << ", \"steady_graph_gpu_ms\": " << d.steadyGpuMs << "}";
  }
  o << "\n  ],\n";

  o << "  \"skipped\": [";
  for (size_t i = 0; i < r.skipped.size(); ++i)
    o << (i ? "," : "") << "\n    {\"what\": " << str(r.skipped[i].what) << ", \"reason\": " << str(r.skipped[i].reason) << "}";
  o << "\n  ]\n}\n";
  return o.str();
}

std::string toMarkdown(const BenchReport& r) {
  std::ostringstream o;
  const MachineInfo& m = r.machine;
  o << "## ar-bench results (" << r.preset << ")\n\n";
  o << "- Command: `" << r.command << "`\n";
  o << "- Date: " << r.date << "; total " << fixed(r.totalSeconds, 1) << " s\n";
  o << "- CPU: " << m.cpuModel << ", " << m.cores << " hardware threads; OpenCV " << m.opencvVersion << " with "
    << m.opencvThreads << " threads\n";
  o << "- Device: " << m.deviceName << " (" << m.deviceType << "), driver " << m.driverName << " " << m.driverInfo
    << " (version " << m.driverVersion << "), Vulkan " << m.apiVersion << "\n";
  o << "- Each figure: median [min–max] over " << r.settings.repeats << " timed frames after " << r.settings.warmup
    << " warm-up frame(s), in ms. "
    << (m.deviceType == "CPU"
            ? "On this CPU device every GPU figure (frame GPU, raster, descriptor, style, per pass, ratio) is the host "
              "time of each pass submitted on its own (FrameRenderer::profilePasses, less an empty submission), "
              "because lavapipe's timestamps attribute compute work to later passes and undercount the frame; "
            : "GPU figures are the render graph's timestamps; ")
    << "wall is FrameRenderer::render() "
       "on the host (submit, wait, read-back of 7 channels and the style). \"Descriptor\" is SPEC sections 3–7 "
       "(+ section 8 with LOD); the peer computes the same from the module's own G-buffer, filtering only the "
       "columns of each row block where S can be non-zero (exact: \"peer, every pixel\" is the same peer filtering "
       "everything, its runs alternating with the first's, the same S to the bit); peer / module uses the first.\n\n";

  o << "| mesh | triangles | resolution | scales | style | frame GPU | raster | descriptor | style | frame wall | "
       "OpenCV peer | peer / module | max abs ΔS | peer, every pixel |\n";
  o << "|---|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const FrameResult& f : r.frames) {
    Summary styleStage = f.stages[static_cast<size_t>(Stage::Style)];
    o << "| " << f.config.mesh << " | " << f.triangles << " | " << resolution(f.config) << " | " << f.config.scalesLabel()
      << " | " << styleName(f.config.style) << " | " << spread(f.gpu) << " | "
      << spread(f.stages[static_cast<size_t>(Stage::Raster)]) << " | " << spread(f.moduleDescriptor) << " | "
      << spread(styleStage) << " | " << spread(f.wall) << " | ";
    if (f.peerRan) {
      char diff[32];
      std::snprintf(diff, sizeof diff, "%.1e", f.maxAbsDiffS);
      o << spread(f.peer) << " | " << fixed(f.peerRatio, 2) << " | " << diff << " | " << spread(f.peerEveryPixel) << " |\n";
    } else {
      o << "– | – | – | – |\n";
    }
  }

  if (!r.frames.empty()) {
    o << "\nPer pass (median ms; the M scales of an LOD frame summed per pass family):\n\n";
    // Pass families in the order of the first frame that has them.
    std::vector<std::string> families;
    for (const FrameResult& f : r.frames)
      for (const PassResult& p : f.passes) {
        const std::string fam = passFamily(p.name);
        bool seen = false;
        for (const std::string& s : families) seen = seen || s == fam;
        if (!seen) families.push_back(fam);
      }
    o << "| resolution | scales | style |";
    for (const std::string& fam : families) o << " " << fam << " |";
    o << "\n|---|---|---|";
    for (size_t i = 0; i < families.size(); ++i) o << "---:|";
    o << "\n";
    for (const FrameResult& f : r.frames) {
      o << "| " << resolution(f.config) << " " << f.config.mesh << " | " << f.config.scalesLabel() << " | "
        << styleName(f.config.style) << " |";
      for (const std::string& fam : families) {
        double sum = 0.0;
        bool any = false;
        for (const PassResult& p : f.passes)
          if (passFamily(p.name) == fam) {
            sum += p.ms.median;
            any = true;
          }
        o << " " << (any ? fixed(sum, 1) : std::string("–")) << " |";
      }
      o << "\n";
    }
  }

  if (!r.paired.empty()) {
    o << "\nPaired ratios (two configurations' frames rendered in alternation, so that both see the machine in the "
         "same state; each ratio per pair of frames, then median [min–max]; frame and descriptor as in the first "
         "table), ms:\n\n";
    o << "| mesh | resolution | style | base | other | base frame | other frame | frame ratio | base descriptor | "
         "other descriptor | descriptor ratio |\n|---|---|---|---|---|---:|---:|---:|---:|---:|---:|\n";
    for (const PairedResult& p : r.paired)
      o << "| " << p.base.mesh << " | " << resolution(p.base) << " | " << styleName(p.base.style) << " | "
        << p.base.scalesLabel() << " | " << p.other.scalesLabel() << " | " << spread(p.baseFrame) << " | "
        << spread(p.otherFrame) << " | **" << ratioSpread(p.frameRatio) << "** | " << spread(p.baseDescriptor) << " | "
        << spread(p.otherDescriptor) << " | **" << ratioSpread(p.descriptorRatio) << "** |\n";
  }

  if (!r.curvature.empty()) {
    o << "\nCurvature: CPU precompute (computeCurvatures, repair included) and the per-frame GPU passes of "
         "animated meshes (GpuCurvature), median [min–max] ms; CPU time of a call, every thread, medians: user "
         "(the precompute's work) / kernel (mostly first-touch page faults):\n\n";
    o << "| mesh | vertices | triangles | 1 thread | 2 threads | speed-up | CPU user / kernel, 1 thread | CPU user / "
         "kernel, 2 threads | GPU per frame |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const CurvatureResult& c : r.curvature) {
      o << "| " << c.mesh << " | " << c.vertices << " | " << c.triangles << " |";
      for (size_t j = 0; j < 2; ++j) o << " " << (j < c.ms.size() ? spread(c.ms[j]) : std::string("–")) << " |";
      const double su = c.ms.size() >= 2 && c.ms[1].median > 0.0 ? c.ms[0].median / c.ms[1].median : 0.0;
      o << " " << fixed(su, 2) << "× |";
      for (size_t j = 0; j < 2; ++j)
        o << " " << (j < c.userMs.size() && j < c.kernelMs.size() ? fixed(c.userMs[j].median, 1) + " / " + fixed(c.kernelMs[j].median, 1) : std::string("–"))
          << " |";
      o << " " << (c.gpu ? spread(c.gpuMs) : std::string("–")) << " |\n";
    }
  }
  if (!r.start.empty()) {
    o << "\nStart of a fresh process (default scene, σ = 2, cel; each run a child process with a private Mesa "
         "shader cache and pipeline cache: cold = both empty, warm = as the cold run left them), ms:\n\n";
    o << "| resolution | cold setup | cold first frame | warm setup | warm first frame | warm ÷ cold (first frame) | "
         "warm ÷ cold (process) | caches |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const StartResult& t : r.start) {
      o << "| " << t.width << "×" << t.height << " | " << fixed(t.coldSetupMs, 0) << " | " << fixed(t.coldFirstFrameMs, 0)
        << " | " << fixed(t.warmSetupMs, 0) << " | " << fixed(t.warmFirstFrameMs, 0) << " | "
        << fixed(t.coldFirstFrameMs > 0 ? t.warmFirstFrameMs / t.coldFirstFrameMs : 0.0, 2) << " | "
        << fixed(t.coldProcessMs > 0 ? t.warmProcessMs / t.coldProcessMs : 0.0, 2) << " | "
        << fixed(double(t.shaderCacheBytes) / 1024.0, 0) << " KiB |\n";
    }
  }
  if (!r.dump.empty()) {
    o << "\nFrame dumper (ar-dump on the default scene, every style and channel; main thread: render, readback, "
         "waiting for the writer; writer thread, beside the next frame: PNG, EXR; all frames averaged, the first "
         "with lavapipe's shader compilation; steady = frames 2..N, from the first frame's hand-off to the writer to the last's: each "
         "frame's render, readback and wait, without the last frame's files), "
         "ms per frame:\n\n";
    o << "| resolution | frames | wall | graph GPU | render | readback | waiting for the writer | PNG | EXR | wall ÷ GPU "
         "| steady wall | steady GPU | steady wall ÷ GPU |\n"
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const DumpResult& d : r.dump)
      o << "| " << d.width << "×" << d.height << " | " << d.frames << " | " << fixed(d.wallMs, 0) << " | "
        << fixed(d.graphGpuMs, 0) << " | " << fixed(d.renderMs, 0) << " | " << fixed(d.readbackMs, 0) << " | "
        << fixed(d.waitMs, 0) << " | " << fixed(d.pngMs, 0) << " | " << fixed(d.exrMs, 0) << " | "
        << fixed(d.graphGpuMs > 0 ? d.wallMs / d.graphGpuMs : 0.0, 2) << " | " << fixed(d.steadyWallMs, 0) << " | "
        << fixed(d.steadyGpuMs, 0) << " | " << fixed(d.steadyGpuMs > 0 ? d.steadyWallMs / d.steadyGpuMs : 0.0, 2)
        << " |\n";
  }
  if (!r.skipped.empty()) {
    o << "\nSkipped:\n\n";
    for (const SkippedRow& s : r.skipped) o << "- " << s.what << ": " << s.reason << "\n";
  }
  return o.str();
}

} // namespace ar::bench
