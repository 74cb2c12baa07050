#include "engine/vk/pipeline_cache.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "engine/image/atomic_write.hpp"

namespace ar {
namespace fs = std::filesystem;
namespace {

constexpr char kMagic[8] = {'A', 'R', 'P', 'C', 'A', 'C', 'H', 'E'};
constexpr uint32_t kFormat = 1;

struct Header {
  char magic[8];
  uint32_t format;
  uint32_t vendorID;
  uint32_t deviceID;
  uint32_t driverVersion;
  uint8_t uuid[VK_UUID_SIZE];
  uint64_t size;
  uint64_t checksum;
};

uint64_t fnv1a(const uint8_t* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

Header headerFor(const VkPhysicalDeviceProperties& props) {
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.format = kFormat;
  h.vendorID = props.vendorID;
  h.deviceID = props.deviceID;
  h.driverVersion = props.driverVersion;
  std::memcpy(h.uuid, props.pipelineCacheUUID, VK_UUID_SIZE);
  return h;
}

} // namespace

std::string defaultPipelineCachePath(const VkPhysicalDeviceProperties& props) {
  fs::path base;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) base = x;
  else if (const char* home = std::getenv("HOME"); home && *home) base = fs::path(home) / ".cache";
  else return {};
  std::string uuid;
  char hex[3];
  for (uint8_t b : props.pipelineCacheUUID) {
    std::snprintf(hex, sizeof hex, "%02x", b);
    uuid += hex;
  }
  return (base / "apparent_relief" / ("pipelines-" + uuid + "-" AR_VERSION_STRING ".bin")).string();
}

std::vector<uint8_t> loadPipelineCacheFile(const std::string& path, const VkPhysicalDeviceProperties& props,
                                           std::string& warning) {
  warning.clear();
  std::error_code ec;
  if (path.empty() || !fs::is_regular_file(path, ec)) return {};
  const auto fileSize = fs::file_size(path, ec);
  if (ec || fileSize < sizeof(Header) || fileSize > (uint64_t(1) << 30)) {
    warning = "pipeline cache '" + path + "' has an impossible size: ignored";
    return {};
  }
  std::ifstream f(path, std::ios::binary);
  Header h{};
  f.read(reinterpret_cast<char*>(&h), sizeof h);
  const Header want = headerFor(props);
  if (!f || std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.format != kFormat) {
    warning = "pipeline cache '" + path + "' is not a cache file of this module: ignored";
    return {};
  }
  if (h.vendorID != want.vendorID || h.deviceID != want.deviceID || h.driverVersion != want.driverVersion ||
      std::memcmp(h.uuid, want.uuid, VK_UUID_SIZE) != 0)
    return {};  // another driver's: silently replaced
  if (h.size != fileSize - sizeof(Header)) {
    warning = "pipeline cache '" + path + "' is truncated: ignored";
    return {};
  }
  std::vector<uint8_t> data(h.size);
  f.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size()));
  if (!f || fnv1a(data.data(), data.size()) != h.checksum) {
    warning = "pipeline cache '" + path + "' is corrupt: ignored";
    return {};
  }
  // Vulkan's own header (VkPipelineCacheHeaderVersionOne) must name this device too.
  if (data.size() < 16 + VK_UUID_SIZE) return {};
  uint32_t vendor, device;
  std::memcpy(&vendor, data.data() + 8, 4);
  std::memcpy(&device, data.data() + 12, 4);
  if (vendor != props.vendorID || device != props.deviceID || std::memcmp(data.data() + 16, props.pipelineCacheUUID, VK_UUID_SIZE) != 0)
    return {};
  return data;
}

Result<void> savePipelineCacheFile(const std::string& path, const VkPhysicalDeviceProperties& props,
                                   const std::vector<uint8_t>& data) {
  if (path.empty() || data.empty()) return {};
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  Header h = headerFor(props);
  h.size = data.size();
  h.checksum = fnv1a(data.data(), data.size());
  auto tmp = createTempSibling(path);
  if (!tmp) return tmp.error();
  if (!writeAllBytes(tmp->fd, &h, sizeof h) || !writeAllBytes(tmp->fd, data.data(), data.size())) {
    discardTempFile(*tmp);
    return makeError(ErrorCode::IoError, "cannot write the pipeline cache '" + path + "'");
  }
  ::close(tmp->fd);
  tmp->fd = -1;
  return commitTempFile(*tmp, path);
}

} // namespace ar
