#pragma once

// The write-fault check every writer passes: with the file size
// limited so that its writes fail part-way, the write reports an error naming
// the file and the fault, the previous file is intact, and nothing is left
// beside it.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "platform/error.h"

namespace th::test {

// Every entry under `dir` (recursively, by relative path) with its contents
// ("" for a folder): what a fault must leave unchanged.
std::map<std::string, std::string> snapshotFolder(const std::filesystem::path &dir);

// `write(path)` writes the output to `path`. `target` is made to hold earlier
// contents first (a file, or for a writer of folders a folder with a file in
// it). The check learns the output's size from one unlimited write beside the
// target, then writes with the limit at 0 bytes, at half and at one byte short
// of that size, in a child process each (limited_child.h), and finally with
// room enough, which must succeed. Failures are reported to GoogleTest.
enum class OutputKind { File, Folder };
void checkWriteFaults(const std::filesystem::path &target,
                      const std::function<Status(const std::filesystem::path &)> &write,
                      OutputKind kind = OutputKind::File);

} // namespace th::test
