// AFL++ harness for every loader: `ar_fuzz_loader FORMAT [FILE]`, FORMAT one of obj ply off
// stl gltf glb (loadMesh) or png exr (loadArm, the texture path of --arm). With FILE it loads
// that file once (to replay a finding); without, it runs AFL++'s persistent shared-memory
// loop when built with afl-g++-fast, else reads the input from stdin (fork server). Each input is written
// to a private file with the format's extension, since loadMesh chooses the reader by it.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include <unistd.h>

#include "engine/mesh/mesh_io.hpp"
#include "engine/styles/textures.hpp"

// Persistent mode needs the runtime of afl-g++-fast (GCC plugin); the classic afl-g++
// instrumentation has only the fork server (the build defines AR_FUZZ_NO_PERSISTENT).
#if defined(__AFL_FUZZ_TESTCASE_LEN) && !defined(AR_FUZZ_NO_PERSISTENT)
#define AR_FUZZ_PERSISTENT 1
__AFL_FUZZ_INIT();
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
#else
  const std::string input((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
  writeAll(path, reinterpret_cast<const unsigned char*>(input.data()), input.size());
  loadOne(format, path);
#endif
  ::unlink(path.c_str());
  return 0;
}
