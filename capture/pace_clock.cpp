#include "capture/pace_clock.h"

#include "platform/clock.h"

namespace th {

int64_t PaceClock::deadlineNs(int64_t timestampNs)
{
	std::lock_guard<std::mutex> lock(mutex_);
	if (!anchored_) {
		anchored_ = true;
		originTimestampNs_ = timestampNs;
		originMonotonicNs_ = monotonicNs();
	}
	return originMonotonicNs_ + (timestampNs - originTimestampNs_);
}

} // namespace th
