// Deterministic mutation test of every loader (OBJ, PLY, OFF, STL, glTF, GLB through
// loadMesh; PNG and EXR through loadArm): seed files are mutated with fixed seeds (bit flips,
// byte overwrites, insertions, deletions, truncation, repeated lines, huge or odd numbers,
// splices), and each mutant must load to a sane mesh or image or fail with a clean error.
// No wall-clock assertion: every loader bounds its work by construction (counts checked
// against the file's size, texture sides against kMaxTextureSide), so the test runs in
// seconds. The crashing inputs found by fuzzing are replayed from tests/data/fuzz.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/mesh/mesh_io.hpp"
#include "engine/styles/textures.hpp"
#include "tests/support/loader_seeds.hpp"

using namespace ar;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("ar_mutation_" + std::to_string(::getpid()) + "_" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

// std::mt19937 is specified bit for bit; the distributions are not, so draws are taken
// from the raw engine.
struct Rng {
  std::mt19937 engine;
  explicit Rng(uint32_t seed) : engine(seed) {}
  uint32_t below(uint32_t n) { return n ? uint32_t(engine() % n) : 0; }
};

const char* const kNumbers[] = {"4294967295", "4294967296", "18446744073709551615", "-1", "-2147483648",
                                "2147483647", "99999999999999999999", "1e999", "-1e999", "nan", "inf",
                                "0", "65536", "1e-999", "3.4028236e38", "-0", "0x10", "+5", "1//2", "/"};

// One mutation of `s`, chosen by the generator.
void mutateOnce(std::string& s, Rng& r) {
  const uint32_t op = r.below(10);
  const size_t n = s.size();
  switch (op) {
    case 0:  // flip one bit
      if (n) s[r.below(uint32_t(n))] ^= char(1u << r.below(8));
      break;
    case 1:  // overwrite a byte with an interesting value
      if (n) {
        static const unsigned char values[] = {0, 1, 0x7f, 0x80, 0xff, '\n', ' ', '-', '9', '/', '#', '\r', 0x1f};
        s[r.below(uint32_t(n))] = char(values[r.below(sizeof values)]);
      }
      break;
    case 2: {  // insert random bytes
      std::string ins(1 + r.below(8), '\0');
      for (char& c : ins) c = char(r.below(256));
      s.insert(r.below(uint32_t(n + 1)), ins);
      break;
    }
    case 3:  // delete a range
      if (n) {
        const size_t at = r.below(uint32_t(n));
        s.erase(at, 1 + r.below(std::min<uint32_t>(64, uint32_t(n - at))));
      }
      break;
    case 4:  // truncate
      s.resize(r.below(uint32_t(n + 1)));
      break;
    case 5: {  // repeat a line (header lines included)
      if (!n) break;
      const size_t at = s.rfind('\n', r.below(uint32_t(n)));
      const size_t b = at == std::string::npos ? 0 : at + 1;
      const size_t e = s.find('\n', b);
      const std::string line = s.substr(b, (e == std::string::npos ? n : e + 1) - b);
      s.insert(b, line);
      break;
    }
    case 6: {  // replace a digit run with a huge or odd number
      std::vector<size_t> starts;
      for (size_t i = 0; i < n && starts.size() < 4096; ++i)
        if (std::isdigit((unsigned char)s[i]) && (i == 0 || !std::isdigit((unsigned char)s[i - 1]))) starts.push_back(i);
      if (starts.empty()) break;
      const size_t b = starts[r.below(uint32_t(starts.size()))];
      size_t e = b;
      while (e < n && (std::isdigit((unsigned char)s[e]) || s[e] == '.')) ++e;
      s.replace(b, e - b, kNumbers[r.below(sizeof kNumbers / sizeof kNumbers[0])]);
      break;
    }
    case 7: {  // overwrite 4 bytes with a huge little- or big-endian integer (binary counts)
      if (n < 4) break;
      static const uint32_t values[] = {0xFFFFFFFFu, 0x7FFFFFFFu, 0x80000000u, 0x00010000u, 0x40000000u, 0xFFFFFFFCu};
      const uint32_t v = values[r.below(6)];
      const size_t at = r.below(uint32_t(n - 3));
      for (int k = 0; k < 4; ++k) s[at + size_t(k)] = char(r.below(2) ? (v >> (8 * k)) : (v >> (8 * (3 - k))));
      break;
    }
    case 8: {  // splice: copy a chunk of the file elsewhere
      if (n < 2) break;
      const size_t b = r.below(uint32_t(n)), len = 1 + r.below(std::min<uint32_t>(128, uint32_t(n - b)));
      s.insert(r.below(uint32_t(n)), s.substr(b, len));
      break;
    }
    default:  // add or subtract a small amount from a byte
      if (n) s[r.below(uint32_t(n))] += char(int(r.below(33)) - 16);
      break;
  }
}

std::string mutate(const std::string& seed, uint32_t index) {
  Rng r(0x9E3779B9u ^ (index * 2654435761u));
  std::string s = seed;
  const uint32_t rounds = 1 + r.below(4);
  for (uint32_t k = 0; k < rounds; ++k) mutateOnce(s, r);
  return s;
}

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// A loaded mesh holds only finite positions and normals and in-range indices.
::testing::AssertionResult saneMesh(const Mesh& m) {
  if (m.indices.empty() || m.indices.size() % 3) return ::testing::AssertionFailure() << "bad index count " << m.indices.size();
  for (uint32_t i : m.indices)
    if (i >= m.positions.size()) return ::testing::AssertionFailure() << "index " << i << " of " << m.positions.size();
  for (const auto& p : m.positions)
    if (!finite3(p)) return ::testing::AssertionFailure() << "non-finite position";
  if (m.normals.size() != m.positions.size()) return ::testing::AssertionFailure() << "normal count";
  for (const auto& p : m.normals)
    if (!finite3(p)) return ::testing::AssertionFailure() << "non-finite normal";
  return ::testing::AssertionSuccess();
}

bool cleanError(ErrorCode c) {
  return c == ErrorCode::ParseError || c == ErrorCode::InvalidMesh || c == ErrorCode::FileNotFound ||
         c == ErrorCode::OutOfMemory || c == ErrorCode::InvalidArgument;
}

// AR_MUTATION_KEEP=DIR keeps every mutant under DIR/FORMAT (to replay them through a
// sanitizer build of tests/fuzz's harness); by default each is removed once loaded.
void keepOrRemove(const fs::path& path, const std::string& ext) {
  std::error_code ec;
  if (const char* keep = std::getenv("AR_MUTATION_KEEP")) {
    const fs::path dir = fs::path(keep) / ext;
    fs::create_directories(dir, ec);
    fs::rename(path, dir / path.filename(), ec);
    if (!ec) return;
  }
  fs::remove(path, ec);
}

struct Tally {
  size_t loaded = 0, refused = 0;
};

constexpr uint32_t kMutantsPerFormat = 4000;

void mutateMeshes(const std::string& ext, Tally& tally) {
  const auto seeds = test::meshSeeds(ext);
  ASSERT_FALSE(seeds.empty());
  TempDir dir(ext);
  for (const auto& [name, bytes] : seeds) {
    const fs::path path = dir.path / name;
    writeFile(path, bytes);
    auto m = loadMesh(path.string());
    ASSERT_TRUE(m) << name << " (seed) should load: " << m.error().describe();
    EXPECT_TRUE(saneMesh(*m)) << name;
  }
  for (uint32_t i = 0; i < kMutantsPerFormat; ++i) {
    const auto& [name, bytes] = seeds[i % seeds.size()];
    char fileName[64];
    std::snprintf(fileName, sizeof fileName, "m%u.%s", i, ext.c_str());
    const fs::path path = dir.path / fileName;
    writeFile(path, mutate(bytes, i));
    auto m = loadMesh(path.string());
    if (m) {
      ++tally.loaded;
      ASSERT_TRUE(saneMesh(*m)) << "mutant " << i << " of " << name << " (kept at " << path << ")";
    } else {
      ++tally.refused;
      ASSERT_TRUE(cleanError(m.error().code)) << "mutant " << i << ": " << m.error().describe();
      ASSERT_FALSE(m.error().message.empty());
    }
    keepOrRemove(path, ext);
  }
}

void mutateImages(const std::string& ext, Tally& tally) {
  const auto seeds = test::imageSeeds(ext);
  ASSERT_FALSE(seeds.empty());
  TempDir dir(ext);
  for (uint32_t i = 0; i < kMutantsPerFormat; ++i) {
    const auto& [name, bytes] = seeds[i % seeds.size()];
    char fileName[64];
    std::snprintf(fileName, sizeof fileName, "m%u.%s", i, ext.c_str());
    const fs::path path = dir.path / fileName;
    writeFile(path, i < seeds.size() ? bytes : mutate(bytes, i));
    auto img = loadArm(path.string());
    if (img) {
      ++tally.loaded;
      ASSERT_LE(img->width, kMaxTextureSide);
      ASSERT_LE(img->height, kMaxTextureSide);
      ASSERT_EQ(img->pixels.size(), size_t(img->width) * img->height * img->channels);
      for (float v : img->pixels) ASSERT_TRUE(v >= 0.0f && v <= 1.0f) << "mutant " << i;
    } else {
      ++tally.refused;
      ASSERT_TRUE(cleanError(img.error().code) || img.error().code == ErrorCode::IoError)
          << "mutant " << i << ": " << img.error().describe();
    }
    keepOrRemove(path, ext);
  }
}

class LoaderMutation : public ::testing::TestWithParam<const char*> {};

TEST_P(LoaderMutation, MutantsLoadOrFailCleanly) {
  const std::string ext = GetParam();
  Tally tally;
  const auto start = std::chrono::steady_clock::now();
  if (ext == "png" || ext == "exr") mutateImages(ext, tally);
  else mutateMeshes(ext, tally);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ measure  ] %s: %zu mutants loaded, %zu refused, %.2f s\n", ext.c_str(), tally.loaded, tally.refused, s);
  EXPECT_EQ(tally.loaded + tally.refused, size_t(kMutantsPerFormat));
}

INSTANTIATE_TEST_SUITE_P(Formats, LoaderMutation,
                         ::testing::Values("obj", "ply", "off", "stl", "gltf", "glb", "png", "exr"),
                         [](const auto& info) { return std::string(info.param); });

// Every input the fuzzers or the issue found (tests/data/fuzz/<format>/...) loads cleanly
// or fails cleanly, fast.
TEST(LoaderRegression, FuzzFindingsFailCleanly) {
  const fs::path root = fs::path(AR_TEST_DATA_DIR) / "fuzz";
  ASSERT_TRUE(fs::is_directory(root)) << root;
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string path = entry.path().string(), ext = entry.path().extension().string();
    if (ext == ".md") continue;
    ++files;
    if (ext == ".png" || ext == ".exr") {
      auto img = loadArm(path);
      if (!img) {
        EXPECT_TRUE(cleanError(img.error().code)) << path << ": " << img.error().describe();
      }
      continue;
    }
    auto m = loadMesh(path);
    if (m) {
      EXPECT_TRUE(saneMesh(*m)) << path;
    } else {
      EXPECT_TRUE(cleanError(m.error().code)) << path << ": " << m.error().describe();
    }
  }
  EXPECT_GE(files, 10u);
}

// A 261 KB PNG of 16384x16384 (5.3 GB and a device-memory failure before) and an EXR header
// of 100000x100000 are refused as ARMs from their headers, with the size and the limit.
TEST(LoaderRegression, OversizedTexturesRefusedFromTheirHeaders) {
  const fs::path root = fs::path(AR_TEST_DATA_DIR) / "fuzz";
  const std::pair<const char*, const char*> cases[] = {{"png/16384x16384-gray.png", "16384x16384"},
                                                       {"exr/100000x100000-header-only.exr", "100000x100000"}};
  for (const auto& [file, size] : cases) {
    const std::string path = (root / file).string();
    for (auto load : {&loadArm, &loadXToon}) {
      auto img = load(path);
      ASSERT_FALSE(img) << file;
      EXPECT_EQ(img.error().code, ErrorCode::InvalidArgument) << img.error().describe();
      EXPECT_NE(img.error().message.find(size), std::string::npos) << img.error().message;
      EXPECT_NE(img.error().message.find("4096x4096"), std::string::npos) << img.error().message;
      EXPECT_NE(img.error().message.find(path), std::string::npos) << img.error().message;
    }
  }
}

// AFL++ (ASan harness, this project's 32-minute campaign): EXR files of 400–1500 bytes whose
// data window or chunk sizes claim far more than the file holds made OpenEXR allocate
// 240–800 MB and spend 0.5–1.6 s. Refused before OpenEXR runs: the window must fit the
// texture limit and be encodable in the file, and every chunk of the offset table must lie in it.
TEST(LoaderRegression, TinyExrClaimingAHugeWindowIsRefused) {
  const fs::path root = fs::path(AR_TEST_DATA_DIR) / "fuzz" / "exr";
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (entry.path().filename().string().rfind("afl-hang-", 0) != 0) continue;
    ++files;
    auto img = loadArm(entry.path().string());
    ASSERT_FALSE(img) << entry.path();
    EXPECT_TRUE(img.error().code == ErrorCode::ParseError || img.error().code == ErrorCode::InvalidArgument)
        << img.error().describe();
    const std::string& m = img.error().message;
    EXPECT_TRUE(m.find("chunk") != std::string::npos || m.find("can encode") != std::string::npos ||
                m.find("allowed for it") != std::string::npos)
        << m;
    EXPECT_EQ(m.find("cannot be read"), std::string::npos) << "reached OpenEXR: " << m;
  }
  EXPECT_EQ(files, 7u);
}

} // namespace
