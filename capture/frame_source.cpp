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

} // namespace th
