#pragma once
/// @file atomic_write.hpp
/// Atomic file replacement for every output the module writes: the data goes to a unique
/// temporary file in the destination's own folder (so that the final rename never crosses a
/// file system), which is renamed over the destination only once it is complete. A reader
/// therefore sees either the old file or the whole new one, never a partial file, and a failed
/// write leaves no temporary behind.

#include <cstddef>
#include <string>

#include "engine/core/result.hpp"

namespace ar {

/// A temporary file created next to its destination, open for writing.
struct TempFile {
  std::string path;        ///< `destination + ".tmp-XXXXXX"`, the X's made unique
  int fd = -1;             ///< open descriptor (O_RDWR), owned by the caller until commit/discard
};

/// Creates `destination + ".tmp-XXXXXX"` (mkstemp) with permissions 0644.
/// Errors: IoError naming the folder when it does not exist or is not writable.
Result<TempFile> createTempSibling(const std::string& destination);

/// Writes all `n` bytes to `fd`, retrying short writes and EINTR. Returns false on failure with
/// errno set (ENOSPC for a write that stored nothing).
bool writeAllBytes(int fd, const void* data, std::size_t n);

/// Renames the finished temporary over `destination`. The descriptor must already be closed.
/// On failure the temporary is removed and an IoError is returned.
Result<void> commitTempFile(const TempFile& temp, const std::string& destination);

/// Closes the descriptor if still open and removes the temporary; never fails.
void discardTempFile(TempFile& temp);

} // namespace ar
