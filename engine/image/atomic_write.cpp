#include "engine/image/atomic_write.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace ar {

Result<TempFile> createTempSibling(const std::string& destination) {
  if (destination.empty()) return makeError(ErrorCode::InvalidArgument, "empty output path");
  std::string templ = destination + ".tmp-XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  const int fd = ::mkstemp(buf.data());
  if (fd < 0) {
    return makeError(ErrorCode::IoError, "cannot create a temporary file next to '" + destination +
                                             "': " + std::strerror(errno));
  }
  // mkstemp creates 0600; outputs are ordinary files meant to be shared.
  (void)::fchmod(fd, 0644);
  return TempFile{std::string(buf.data()), fd};
}

bool writeAllBytes(int fd, const void* data, std::size_t n) {
  const char* c = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, c, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      if (w == 0) errno = ENOSPC;
      return false;
    }
    c += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

Result<void> commitTempFile(const TempFile& temp, const std::string& destination) {
  if (std::rename(temp.path.c_str(), destination.c_str()) != 0) {
    const int err = errno;
    std::remove(temp.path.c_str());
    return makeError(ErrorCode::IoError,
                     "cannot rename '" + temp.path + "' to '" + destination + "': " + std::strerror(err));
  }
  return {};
}

void discardTempFile(TempFile& temp) {
  if (temp.fd >= 0) {
    ::close(temp.fd);
    temp.fd = -1;
  }
  if (!temp.path.empty()) std::remove(temp.path.c_str());
}

} // namespace ar
