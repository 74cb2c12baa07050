// The frame dumper's encoders on one real frame: writeExrFrame (ZIP) and writePng8 at level 1
// (the module's RunDeflater, ar-dump's default) against level 2 (libdeflate's and zlib's fastest
// level that the writers hand to those libraries), one encoder thread, files in the system's
// temporary folder. The frame is an ar-dump output named by the environment variable
// AR_BENCH_FRAME (its frame_NNNN.exr; the PNGs beside it with the same stem are the pictures):
//   build/tools/ar-dump --width 1920 --height 1080 -o /tmp/frame
//   AR_BENCH_FRAME=/tmp/frame/frame_0000.exr build/benchmarks/ar-microbench --benchmark_filter=BM_Write

#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "engine/image/exr_writer.hpp"
#include "engine/image/image_io.hpp"

namespace fs = std::filesystem;

namespace {

struct Frame {
  ar::ExrFrame exr;
  std::vector<ar::Image> pictures;
};

// Loaded once per process; nullptr, with the benchmark skipped and told why, when
// AR_BENCH_FRAME is unset or unreadable.
const Frame* benchFrame(benchmark::State& state) {
  static std::unique_ptr<Frame> frame;
  static std::string failure;
  if (!frame && failure.empty()) {
    const char* path = std::getenv("AR_BENCH_FRAME");
    if (!path) {
      failure = "set AR_BENCH_FRAME to an ar-dump frame_NNNN.exr";
    } else if (auto exr = ar::readExrFrame(path); !exr) {
      failure = exr.error().describe();
    } else {
      auto f = std::make_unique<Frame>();
      f->exr = std::move(*exr);
      const fs::path p(path);
      for (const auto& e : fs::directory_iterator(p.parent_path())) {
        const std::string name = e.path().filename().string();
        if (e.path().extension() == ".png" && name.rfind(p.stem().string() + "_", 0) == 0)
          if (auto img = ar::loadImage(e.path().string())) {
            // Back to linear, as ar-dump hands them over: written sRGB-encoded, the same codes.
            for (float& v : img->pixels) v = ar::srgbDecode(v);
            f->pictures.push_back(std::move(*img));
          }
      }
      frame = std::move(f);
    }
  }
  if (!frame) state.SkipWithError(failure.c_str());
  return frame.get();
}

std::string scratchPath(const char* what) {
  return (fs::temp_directory_path() / ("ar_encoder_bench_" + std::to_string(::getpid()) + what)).string();
}

void BM_WriteExrFrame(benchmark::State& state) {
  const Frame* f = benchFrame(state);
  if (!f) return;
  ar::ExrFrame exr = f->exr;  // the file's own attributes are not written back: OpenEXR's
  exr.attributes.clear();     // standard ones are reserved
  exr.compression = ar::ExrCompression::Zip;
  exr.zipLevel = int(state.range(0));
  ar::setExrWriterThreads(1);
  const std::string out = scratchPath(".exr");
  for (auto _ : state)
    if (auto r = ar::writeExrFrame(out, exr); !r) {
      state.SkipWithError(r.error().describe().c_str());
      break;
    }
  ar::setExrWriterThreads(0);
  std::error_code ec;  // no file when the write failed
  state.counters["MB"] = double(fs::file_size(out, ec)) / 1e6;
  state.counters["channels"] = double(exr.channels.size());
  fs::remove(out, ec);
}

void BM_WritePngs(benchmark::State& state) {
  const Frame* f = benchFrame(state);
  if (!f) return;
  if (f->pictures.empty()) {
    state.SkipWithError("no PNG beside AR_BENCH_FRAME");
    return;
  }
  const std::string out = scratchPath(".png");
  double bytes = 0.0;
  for (auto _ : state) {
    bytes = 0.0;
    for (const ar::Image& img : f->pictures) {
      if (auto r = ar::writePng8(out, img, /*srgbEncode=*/true, int(state.range(0))); !r) {
        state.SkipWithError(r.error().describe().c_str());
        return;
      }
      bytes += double(fs::file_size(out));
    }
  }
  state.counters["MB"] = bytes / 1e6;
  state.counters["pictures"] = double(f->pictures.size());
  fs::remove(out);
}

} // namespace

// Arg: the level (1 = the module's deflate, 2 = libdeflate's / zlib's).
BENCHMARK(BM_WriteExrFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WritePngs)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
