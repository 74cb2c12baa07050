// Writes the hand-made seed files of tests/support/loader_seeds.cpp for one format into a
// folder: `ar_fuzz_seeds FORMAT DIR`.
#include <cstdio>
#include <fstream>
#include <string>

#include "tests/support/loader_seeds.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s FORMAT DIR\n", argv[0]);
    return 2;
  }
  const std::string format = argv[1], dir = argv[2];
  auto seeds = (format == "png" || format == "exr") ? ar::test::imageSeeds(format) : ar::test::meshSeeds(format);
  for (const auto& [name, bytes] : seeds) {
    std::ofstream f(dir + "/" + name, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
  }
  std::printf("%zu seeds written to %s\n", seeds.size(), dir.c_str());
  return seeds.empty() ? 1 : 0;
}
