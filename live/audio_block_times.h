#pragma once

// Where each stretch of a driver's audio came from, so that a frame made for
// one instant of the audio gets that instant's time stamp on the audio's clock
// (the MP4 lays the sound beside it by that) and the time the sound of that
// instant was captured (latency counts from there). Shared by the drivers that
// turn audio into faces (live/speech_driver.h, live/text_driver.h).

#include <cstdint>
#include <deque>

#include "capture/audio_source.h"

namespace th {

class AudioBlockTimes
{
public:
	// A block as it arrives, `arrivalNs` on CLOCK_MONOTONIC.
	void add(const AudioBlock &block, int channels, int64_t arrivalNs);
	void clear() { times_.clear(); }

	// The instant of stream sample frame `sample` at `sampleRate`: the
	// newest block that starts at or before it says. Blocks before that one
	// are forgotten, so samples must be asked for in order.
	struct Stamp {
		int64_t timestampNs = 0;
		int64_t captureNs = 0;
	};
	Stamp stamp(int64_t sample, int sampleRate);

private:
	struct BlockTime {
		int64_t firstFrame = 0;
		int64_t timestampNs = 0;
		int64_t captureNs = 0;
		int64_t frames = 0;
		bool monotonic = false; // a device's clock: captureNs is the sample's own
	};
	std::deque<BlockTime> times_;
};

} // namespace th
