#pragma once

// Section 5: each codebook segment is "temporally warped to the desired duration"
// before the segments of one phone are blended. The warp is linear: the target
// phone's interval maps onto the example's interval end to end, so the example's
// start, middle and end meet the target's start, middle and end.

#include <cstdint>

#include "platform/error.h"

namespace th {

class TimeWarp
{
public:
	TimeWarp() = default;

	// Maps [targetStart, targetEnd] onto [sourceStart, sourceEnd]. InvalidArgument
	// unless both intervals are finite with end > start.
	static Result<TimeWarp> create(double targetStart, double targetEnd, double sourceStart,
	                               double sourceEnd);

	// The source time for target time t (extrapolated linearly outside the interval).
	double source(double t) const { return sourceStart_ + (t - targetStart_) * rate_; }
	// Source seconds per target second.
	double rate() const { return rate_; }

private:
	TimeWarp(double targetStart, double sourceStart, double rate)
	        : targetStart_(targetStart), sourceStart_(sourceStart), rate_(rate)
	{}

	double targetStart_ = 0;
	double sourceStart_ = 0;
	double rate_ = 1;
};

// The frames f (frame f at time f / fps, as in a take) whose time lies in the
// half-open interval [start, end): f in [first, last). A time within 1e-9 s of a
// frame counts as that frame's time, so boundaries that fall on frames by
// construction (labels from frame counts) are not lost to rounding.
struct FrameRange {
	int64_t first = 0;
	int64_t last = 0;
	int64_t count() const { return last > first ? last - first : 0; }
};
FrameRange framesIn(double start, double end, double fps);

// Frames of an utterance that lasts `duration` seconds: those before its end.
int64_t framesFor(double duration, double fps);

} // namespace th
