#include "platform/clock.h"

#include <cerrno>
#include <ctime>

namespace th {

int64_t monotonicNs()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void sleepUntilNs(int64_t deadlineNs)
{
	timespec ts{};
	ts.tv_sec = static_cast<time_t>(deadlineNs / kNsPerSecond);
	ts.tv_nsec = static_cast<long>(deadlineNs % kNsPerSecond);
	// Absolute sleep: no drift accumulates over a long paced replay.
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
	}
}

} // namespace th
