#include "capture/paced_frame_source.h"

#include "platform/clock.h"

namespace th {

PacedFrameSource::PacedFrameSource(std::unique_ptr<FrameSource> inner,
                                   std::shared_ptr<PaceClock> clock)
        : inner_(std::move(inner)), clock_(clock ? std::move(clock) : std::make_shared<PaceClock>())
{}

Result<bool> PacedFrameSource::read(Frame &frame)
{
	// Decode first, then wait: the decoding time is hidden inside the wait.
	Result<bool> got = inner_->read(frame);
	if (got && *got)
		sleepUntilNs(clock_->deadlineNs(frame.timestampNs));
	return got;
}

} // namespace th
