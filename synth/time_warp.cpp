#include "synth/time_warp.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace th {

namespace {

constexpr double kFrameTolerance = 1e-9; // seconds

int64_t firstFrameAtOrAfter(double t, double fps)
{
	return static_cast<int64_t>(std::ceil((t - kFrameTolerance) * fps));
}

} // namespace

Result<TimeWarp> TimeWarp::create(double targetStart, double targetEnd, double sourceStart,
                                  double sourceEnd)
{
	if (!std::isfinite(targetStart) || !std::isfinite(targetEnd) ||
	    !std::isfinite(sourceStart) || !std::isfinite(sourceEnd) ||
	    !(targetEnd > targetStart) || !(sourceEnd > sourceStart))
		return Error{ ErrorCode::InvalidArgument,
			      "time warp: intervals must be finite and of positive length, got [" +
			              std::to_string(targetStart) + ", " +
			              std::to_string(targetEnd) + "] onto [" +
			              std::to_string(sourceStart) + ", " +
			              std::to_string(sourceEnd) + "]" };
	return TimeWarp(targetStart, sourceStart,
	                (sourceEnd - sourceStart) / (targetEnd - targetStart));
}

FrameRange framesIn(double start, double end, double fps)
{
	FrameRange r;
	r.first = firstFrameAtOrAfter(start, fps);
	r.last = std::max(r.first, firstFrameAtOrAfter(end, fps));
	return r;
}

int64_t framesFor(double duration, double fps)
{
	return std::max<int64_t>(0, firstFrameAtOrAfter(duration, fps));
}

} // namespace th
