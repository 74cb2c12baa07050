#pragma once
// The regular files of a folder, name -> bytes (empty when the folder does not exist): what the
// tool tests compare between runs.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

inline std::map<std::string, std::string> filesOf(const std::string& dir) {
  std::map<std::string, std::string> m;
  if (!std::filesystem::exists(dir)) return m;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream f(e.path(), std::ios::binary);
    m[e.path().filename().string()] = std::string(std::istreambuf_iterator<char>(f), {});
  }
  return m;
}
