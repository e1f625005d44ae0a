#pragma once

// Maps recorded timestamps onto the monotonic clock for real-time replay. The
// first item asked about is due at once; every later item is due its timestamp
// difference after that. A frame source and an audio source that share one
// PaceClock stay in step with each other, as the devices of a real capture do.

#include <cstdint>
#include <mutex>

namespace th {

class PaceClock
{
public:
	// Monotonic time (ns) at which an item stamped `timestampNs` is due. Thread-safe.
	int64_t deadlineNs(int64_t timestampNs);

private:
	std::mutex mutex_;
	bool anchored_ = false;
	int64_t originTimestampNs_ = 0;
	int64_t originMonotonicNs_ = 0;
};

} // namespace th
