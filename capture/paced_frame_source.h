#pragma once

// Delivers another source's frames in real time: each frame no earlier than its
// timestamp relative to the first, as a camera would. Deadlines are absolute
// (sleepUntilNs), so a slow read delays one frame, not all that follow.

#include <memory>

#include "capture/frame_source.h"
#include "capture/pace_clock.h"

namespace th {

class PacedFrameSource : public FrameSource
{
public:
	// `clock` may be shared with a PacedAudioSource; null makes a private one.
	PacedFrameSource(std::unique_ptr<FrameSource> inner, std::shared_ptr<PaceClock> clock);

	const FrameFormat &format() const override { return inner_->format(); }
	Result<bool> read(Frame &frame) override;
	int64_t frameCount() const override { return inner_->frameCount(); }
	const std::string &uri() const override { return inner_->uri(); }

private:
	std::unique_ptr<FrameSource> inner_;
	std::shared_ptr<PaceClock> clock_;
};

} // namespace th
