#include "capture/frame_source.h"

namespace th {

const char *frameClockName(FrameClock clock)
{
	switch (clock) {
	case FrameClock::Monotonic:
		return "monotonic";
	case FrameClock::Media:
		return "media";
	}
	return "unknown";
}

FrameBuffer::~FrameBuffer() = default;

FrameSource::~FrameSource() = default;

Result<CapturedFrame> FrameSource::grab(int)
{
	return Error{ ErrorCode::Unsupported, uri() + ": frames can only be read, not grabbed" };
}

Status FrameSource::reopen(int)
{
	return Error{ ErrorCode::Unsupported, uri() + ": not a device that can be reopened" };
}

} // namespace th
