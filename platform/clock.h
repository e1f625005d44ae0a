#pragma once

// The capture clock: CLOCK_MONOTONIC in nanoseconds, the clock V4L2 and ALSA
// timestamp with, so that frames, audio and replayed takes share one time base.

#include <cstdint>

namespace th {

int64_t monotonicNs();

// Sleep until the monotonic clock reaches `deadlineNs` (returns at once if past).
void sleepUntilNs(int64_t deadlineNs);

constexpr int64_t kNsPerSecond = 1'000'000'000;

} // namespace th
