#pragma once
// Small seed files of every format loadMesh and loadArm read, shared by the deterministic
// mutation test (test_loader_mutation.cpp) and the fuzz campaign's seed writer.

#include <string>
#include <utility>
#include <vector>

namespace ar::test {

/// (file name with its extension, bytes) pairs: a cube or a few triangles per variant.
std::vector<std::pair<std::string, std::string>> meshSeeds(const std::string& ext);

/// Small PNG (8 and 16 bit, gray, RGB, palette) and EXR textures.
std::vector<std::pair<std::string, std::string>> imageSeeds(const std::string& ext);

} // namespace ar::test
