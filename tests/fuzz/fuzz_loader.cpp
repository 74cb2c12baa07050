// AFL++ harness for every loader: `ar_fuzz_loader FORMAT [FILE]`, FORMAT one of obj ply off
// stl gltf glb (loadMesh) or png exr (loadArm, the texture path of --arm). With FILE it loads
// that file once (to replay a finding); without, it runs AFL++'s persistent loop (see the
// modes below). Each input is written
// to a private file with the format's extension, since loadMesh chooses the reader by it.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/mesh/mesh_io.hpp"
#include "engine/styles/textures.hpp"

// Three ways to run under AFL++ (tests/fuzz/CMakeLists.txt, AR_FUZZ_MODE):
// - plugin: afl-g++-fast's macros (__AFL_LOOP, shared-memory test cases);
// - tracepc: GCC's -fsanitize-coverage=trace-pc (afl_trace_pc.c) with AFL++'s runtime
//   linked in: the same persistent loop, called by name, input on stdin;
// - classic: afl-g++, fork server only, one input per process.
#if defined(__AFL_FUZZ_TESTCASE_LEN) && !defined(AR_FUZZ_NO_PERSISTENT)
#define AR_FUZZ_PERSISTENT 1
__AFL_FUZZ_INIT();
#elif defined(AR_FUZZ_TRACE_PC)
extern "C" int __afl_persistent_loop(unsigned int);
extern "C" void __afl_manual_init(void);
// afl-fuzz looks for these strings in the binary to run it persistent with a deferred fork
// server (what afl-cc embeds for __AFL_LOOP and __AFL_INIT).
[[gnu::used]] static const char kAflPersistentSig[] = "##SIG_AFL_PERSISTENT##";
[[gnu::used]] static const char kAflDeferSig[] = "##SIG_AFL_DEFER_FORKSRV##";
#endif

namespace {

bool isImage(const std::string& format) { return format == "png" || format == "exr"; }

// Loads one file; aborts (a crash for the fuzzer) when a success breaks the invariants.
void loadOne(const std::string& format, const std::string& path) {
  if (isImage(format)) {
    auto img = ar::loadArm(path);
    if (img && (img->width > ar::kMaxTextureSide || img->height > ar::kMaxTextureSide)) std::abort();
    return;
  }
  auto m = ar::loadMesh(path);
  if (!m) return;
  for (uint32_t i : m->indices)
    if (i >= m->positions.size()) std::abort();
  for (const auto& p : m->positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
}

void writeAll(const std::string& path, const unsigned char* data, size_t size) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s obj|ply|off|stl|gltf|glb|png|exr [file]\n", argv[0]);
    return 2;
  }
  const std::string format = argv[1];
  if (argc >= 3) {
    loadOne(format, argv[2]);
    return 0;
  }
  const char* tmp = std::getenv("AFL_TMPDIR");
  const std::string path = std::string(tmp ? tmp : "/tmp") + "/ar_fuzz_" + std::to_string(::getpid()) + "." + format;
#ifdef AR_FUZZ_PERSISTENT
  __AFL_INIT();
  const unsigned char* buf = __AFL_FUZZ_TESTCASE_BUF;
  while (__AFL_LOOP(10000)) {
    const size_t len = size_t(__AFL_FUZZ_TESTCASE_LEN);
    writeAll(path, buf, len);
    loadOne(format, path);
  }
#elif defined(AR_FUZZ_TRACE_PC)
  __afl_manual_init();
  std::vector<unsigned char> input;
  while (__afl_persistent_loop(10000)) {
    // afl-fuzz rewrites the input file behind stdin and rewinds it for each iteration.
    input.clear();
    unsigned char chunk[65536];
    for (ssize_t n; (n = ::read(0, chunk, sizeof chunk)) > 0;) input.insert(input.end(), chunk, chunk + n);
    writeAll(path, input.data(), input.size());
    loadOne(format, path);
  }
#else
  const std::string input((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
  writeAll(path, reinterpret_cast<const unsigned char*>(input.data()), input.size());
  loadOne(format, path);
#endif
  ::unlink(path.c_str());
  return 0;
}
