#include "capture/paced_audio_source.h"

#include "platform/clock.h"

namespace th {

PacedAudioSource::PacedAudioSource(std::unique_ptr<AudioSource> inner,
                                   std::shared_ptr<PaceClock> clock)
        : inner_(std::move(inner)), clock_(clock ? std::move(clock) : std::make_shared<PaceClock>())
{}

Result<bool> PacedAudioSource::read(AudioBlock &block, size_t maxFrames)
{
	Result<bool> got = inner_->read(block, maxFrames);
	if (got && *got) {
		const AudioFormat &f = inner_->format();
		const int64_t frames = static_cast<int64_t>(block.frames(f.channels));
		const int64_t durationNs = frames * kNsPerSecond / f.sampleRate;
		sleepUntilNs(clock_->deadlineNs(block.timestampNs + durationNs));
	}
	return got;
}

} // namespace th
