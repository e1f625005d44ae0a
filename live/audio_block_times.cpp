#include "live/audio_block_times.h"

#include <cmath>

namespace th {

void AudioBlockTimes::add(const AudioBlock &block, int channels, int64_t arrivalNs)
{
	const bool monotonic = block.clock == AudioClock::Monotonic;
	times_.push_back({ block.firstFrame, block.timestampNs,
	                   monotonic ? block.timestampNs : arrivalNs,
	                   static_cast<int64_t>(block.frames(channels)), monotonic });
}

AudioBlockTimes::Stamp AudioBlockTimes::stamp(int64_t sample, int sampleRate)
{
	while (times_.size() > 1 && times_[1].firstFrame <= sample)
		times_.pop_front();
	if (times_.empty() || sampleRate <= 0)
		return {};
	const BlockTime &bt = times_.front();
	const int64_t offsetNs = static_cast<int64_t>(
	        std::llround(static_cast<double>(sample - bt.firstFrame) * 1e9 / sampleRate));
	Stamp s;
	s.timestampNs = bt.timestampNs + offsetNs;
	// A device's capture time moves with the sample. A block that came
	// without one arrived when its last sample was due: each sample was heard
	// that much before (latency counts from there, not from the arrival).
	const int64_t beforeArrivalNs = std::llround(
	        static_cast<double>(bt.firstFrame + bt.frames - sample) * 1e9 / sampleRate);
	s.captureNs = bt.monotonic ? bt.captureNs + offsetNs : bt.captureNs - beforeArrivalNs;
	return s;
}

} // namespace th
