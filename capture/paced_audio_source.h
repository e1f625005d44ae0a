#pragma once

// Delivers another source's audio in real time. A block is due when its last
// sample would have been captured (its timestamp plus its duration), which is
// when a sound card could first hand it over; deadlines are absolute.

#include <memory>

#include "capture/audio_source.h"
#include "capture/pace_clock.h"

namespace th {

class PacedAudioSource : public AudioSource
{
public:
	// `clock` may be shared with a PacedFrameSource; null makes a private one.
	PacedAudioSource(std::unique_ptr<AudioSource> inner, std::shared_ptr<PaceClock> clock);

	const AudioFormat &format() const override { return inner_->format(); }
	Result<bool> read(AudioBlock &block, size_t maxFrames) override;
	const std::string &uri() const override { return inner_->uri(); }

private:
	std::unique_ptr<AudioSource> inner_;
	std::shared_ptr<PaceClock> clock_;
};

} // namespace th
