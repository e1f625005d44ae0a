#pragma once

// A take's frame timestamps: "frame,timestamp_ns", one row per frame, frames
// numbered 0,1,2,... and timestamps on the capture clock (CLOCK_MONOTONIC ns),
// non-decreasing.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "platform/error.h"
#include "platform/file.h"

namespace th {

// Timestamps indexed by frame.
Result<std::vector<int64_t>> readFramesCsv(const fs::path &path);
// The same from the file's text; `path` names it in messages.
Result<std::vector<int64_t>> parseFramesCsv(std::string_view text, const fs::path &path);

// Atomic; refuses decreasing timestamps.
Status writeFramesCsv(const fs::path &path, std::span<const int64_t> timestampsNs);

} // namespace th
