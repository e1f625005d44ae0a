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
// rename itself survives a crash. Refuses (checkOutputFile) to replace anything
// but a regular file.
Status commitRename(const fs::path &from, const fs::path &to);

// An input must be a regular file (a symlink to one is fine): a FIFO would block
// the reader forever, a device or directory is never meant. Checked without
// opening, so it cannot block.
Status checkInputFile(const fs::path &path);

// An output may be created, or replace a regular file; never a symlink (the rename
// would replace the link and leave its target stale), a FIFO, a device or a folder.
Status checkOutputFile(const fs::path &path);

// An output must not be one of the command's inputs (the same file under any
// name, or the same path): writing it would destroy what is being read.
Status checkOutputNotInput(const fs::path &output, std::span<const fs::path> inputs);

Status createDirectories(const fs::path &path);

// A journal written as it grows: each append() reaches the kernel at once, so
// that what was appended survives the process being killed (not a power cut:
// there is no fsync). For files that are rewritten whole when finished, such as
// a take's frames.csv while it is recorded.
class AppendFile
{
public:
	// Creates `path`, or empties it.
	static Result<AppendFile> create(const fs::path &path);
	AppendFile() = default; // closed
	AppendFile(AppendFile &&other) noexcept;
	AppendFile &operator=(AppendFile &&other) noexcept;
	~AppendFile();
	AppendFile(const AppendFile &) = delete;
	AppendFile &operator=(const AppendFile &) = delete;

	Status append(std::string_view data);
	Status close();
	bool isOpen() const { return fd_ >= 0; }

private:
	AppendFile(fs::path path, int fd) : path_(std::move(path)), fd_(fd) {}

	fs::path path_;
	int fd_ = -1;
};

// CRC-32 (zlib's polynomial), for checksums in model and codebook files.
uint32_t crc32(std::span<const uint8_t> data, uint32_t crc = 0);
uint32_t crc32(std::string_view data, uint32_t crc = 0);

} // namespace th
