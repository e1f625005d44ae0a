#pragma once

// Files that are never left half-written: writers go to a temporary file in the
// same directory, fsync, and rename over the target; readers check sizes before
// allocating.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "platform/error.h"

namespace th {

namespace fs = std::filesystem;

// Read a whole file; refuse files larger than `maxBytes` (before allocating).
Result<std::string> readFile(const fs::path &path, uint64_t maxBytes = uint64_t{ 1 } << 30);

// Write `data` to `path` atomically (temporary file + fsync + rename).
Status writeFileAtomic(const fs::path &path, std::string_view data);

// A temporary path beside `target` ("<dir>/.<name>.tmp-<pid>-<n>"), for writers
// that produce files through other libraries (OpenCV, libsndfile) before renaming.
fs::path temporarySibling(const fs::path &target);

// Rename `from` to `to` (same file system) and fsync the parent directory, so the
// rename itself survives a crash.
Status commitRename(const fs::path &from, const fs::path &to);

Status createDirectories(const fs::path &path);

// CRC-32 (zlib's polynomial), for checksums in model and codebook files.
uint32_t crc32(std::span<const uint8_t> data, uint32_t crc = 0);
uint32_t crc32(std::string_view data, uint32_t crc = 0);

} // namespace th
